"""The encoder's line errors from a file (``encoder.line_error_file``).

A calibration (issue 15's ``encoder-calibrate``) or a manufacturer's sheet gives the angular
error of each line of the disc [rad]; ``planetias record`` then lays exactly that pattern on
the simulated edges instead of drawing one. Two layouts: JSON with a ``line_errors_rad`` list
(other keys, such as standard deviations and the method, are ignored here), or text with one
value a line (``#`` starts a comment). Line 0 is the line of the index pulse.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

__all__ = ["load_line_errors"]


def load_line_errors(path: str, ppr: int) -> np.ndarray:
    """The ``ppr`` line errors [rad] in the file at ``path`` (module docstring).

    Raises
    ------
    ValueError
        One line naming the file and, for text, the line: unreadable, not numbers, not
        finite, or not ``ppr`` of them.
    """
    file = Path(path)
    try:
        text = file.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f"encoder.line_error_file: {path}: cannot be read ({error})") from None
    try:
        document = json.loads(text)
    except json.JSONDecodeError:
        document = None
    if isinstance(document, dict):
        values = document.get("line_errors_rad")
        if values is None:
            raise ValueError(f"encoder.line_error_file: {path}: no 'line_errors_rad' list")
    else:
        values = []
        for number, line in enumerate(text.splitlines(), 1):
            s = line.split("#")[0].strip()
            if not s:
                continue
            try:
                values.append(float(s))
            except ValueError:
                raise ValueError(
                    f"encoder.line_error_file: {path}: line {number}: {s!r} is not a number [rad]"
                ) from None
    try:
        offsets = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"encoder.line_error_file: {path}: line errors must be numbers") from None
    if offsets.shape != (ppr,):
        raise ValueError(
            f"encoder.line_error_file: {path}: holds {offsets.size} line errors, the encoder "
            f"has ppr={ppr} lines"
        )
    if not np.isfinite(offsets).all():
        k = int(np.argmin(np.isfinite(offsets)))
        raise ValueError(
            f"encoder.line_error_file: {path}: line error {k} (of 0..{ppr - 1}) is not finite"
        )
    return offsets
