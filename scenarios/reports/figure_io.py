"""Writing a figure to a file: the one place where a drawn figure becomes a PNG.

The figure functions of this room (``*_figures.py``) build a
:class:`matplotlib.figure.Figure` and return it; they never save, never select a backend and
never show. A command writes the figure with :func:`save_figure`, which renders it in memory,
writes the file atomically (a reader never sees half a PNG) and closes the figure.

>>> figure = fit_figure(result, ppr)                      # doctest: +SKIP
>>> save_figure(figure, out.path("fit.png"))              # doctest: +SKIP
"""

from __future__ import annotations

import io
import os
import sys
from pathlib import Path
from typing import Any

from ...infrastructure.atomic import atomic_write_bytes

__all__ = ["figure_bytes", "new_figure", "panels", "save_figure"]


def new_figure(width: float, height: float, *, dpi: float = 130) -> Any:
    """A :class:`matplotlib.figure.Figure` with constrained layout, not tied to pyplot.

    Parameters
    ----------
    width, height : float
        Size [inch].
    dpi : float
        Resolution of the saved file [dots/inch].

    Returns
    -------
    matplotlib.figure.Figure
        Drawn without any backend: in a notebook it displays as itself, and
        :func:`save_figure` renders it to a file.
    """
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=dpi, layout="constrained")


def panels(target: Any, count: int, width: float, height: float, *, sharex: bool = False):
    """The figure and ``count`` axes to draw a figure's panels on, whatever the caller gave.

    Parameters
    ----------
    target : None, Figure, Axes or sequence of Axes
        None: a new figure (:func:`new_figure`, ``width`` x ``height`` inch) with ``count``
        panels one above the other; a Figure: ``count`` new panels on it; one Axes (only
        for ``count == 1``) or a sequence of ``count`` axes: those.
    count : int
        Panels the figure has.
    width, height : float
        Size of a new figure [inch].
    sharex : bool
        New panels share their x axis.

    Returns
    -------
    (Figure, list of Axes)

    Raises
    ------
    TypeError
        One Axes for a figure of several panels, or something that is no Figure or Axes.
    ValueError
        A sequence of another length than ``count``.
    """
    from matplotlib.axes import Axes
    from matplotlib.figure import FigureBase

    if target is None:
        target = new_figure(width, height)
    if isinstance(target, FigureBase):
        axes = target.subplots(count, 1, sharex=sharex, squeeze=False)[:, 0]
        return target, list(axes)
    if isinstance(target, Axes):
        if count != 1:
            raise TypeError(
                f"ax={target!r}: this figure has {count} panels: give a Figure or a sequence "
                f"of {count} axes"
            )
        return target.get_figure(), [target]
    try:
        axes = list(target)
    except TypeError:
        raise TypeError(f"ax={target!r} must be None, a Figure, or Axes") from None
    if not all(isinstance(a, Axes) for a in axes):
        raise TypeError(f"ax={target!r}: every item must be a matplotlib Axes")
    if len(axes) != count:
        raise ValueError(f"ax: {len(axes)} axes given; this figure has {count} panels")
    return axes[0].get_figure(), axes


def save_figure(figure: Any, path: str | os.PathLike[str]) -> Path:
    """Write ``figure`` to ``path`` atomically (format from the suffix) and close it.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The figure to write, at its own dpi.
    path : path-like
        The file; its folder must exist. ``.png`` unless the suffix names another format
        matplotlib writes (``.pdf``, ``.svg``).

    Returns
    -------
    Path
        ``path``.
    """
    target = Path(path)
    return atomic_write_bytes(target, figure_bytes(figure, target.suffix.lstrip(".") or "png"))


def figure_bytes(figure: Any, kind: str = "png") -> bytes:
    """``figure`` rendered in memory in format ``kind`` (at its own dpi), and closed: for a
    file written with others as a set
    (:func:`~planetias.infrastructure.atomic.atomic_write_files`)."""
    buffer = io.BytesIO()
    try:
        figure.savefig(buffer, format=kind.lower())
    finally:
        pyplot = sys.modules.get("matplotlib.pyplot")
        if pyplot is not None:  # a figure made with pyplot is held by it until closed
            pyplot.close(figure)
    return buffer.getvalue()
