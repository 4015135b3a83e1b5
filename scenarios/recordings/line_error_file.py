"""The encoder's line errors from a file (``encoder.line_error_file``).

A calibration (``planetias encoder-calibrate``) or a manufacturer's sheet gives the angular
error of each line of the disc [rad]; ``planetias record`` then lays exactly that pattern on
the simulated edges instead of drawing one. Two layouts: JSON with a ``line_errors_rad`` list
(other keys, such as standard deviations and the method, are ignored here), or text with one
value a line (``#`` starts a comment). Line 0 is the line of the index pulse.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_BYTES", "load_line_errors"]

#: Largest line-error file read [bytes] (a 2**24-line disc at 24 characters a value).
MAX_BYTES = 2**29


def load_line_errors(path: str, ppr: int) -> np.ndarray:
    """The ``ppr`` line errors [rad] in the file at ``path`` (module docstring).

    Raises
    ------
    ValueError
        One line naming the file and, for text, the line: unreadable, not numbers, not
        finite, or not ``ppr`` of them.
    """
    from .input_files import parse_json, read_input_text, shown_path

    where = f"encoder.line_error_file: {shown_path(path)}"
    text = read_input_text(path, "encoder.line_error_file", MAX_BYTES)
    document = None
    if text.lstrip().startswith(("{", "[")):
        document = parse_json(text, where)
    if isinstance(document, list):
        raise ValueError(f"{where}: a JSON list; the file is an object with 'line_errors_rad'")
    if isinstance(document, dict):
        values = document.get("line_errors_rad")
        if values is None:
            raise ValueError(f"{where}: no 'line_errors_rad' list")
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
                    f"{where}: line {number}: {s[:40]!r} is not a number [rad]"
                ) from None
    try:
        offsets = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: line errors must be numbers") from None
    if offsets.shape != (ppr,):
        raise ValueError(
            f"{where}: holds {offsets.size} line errors, the encoder has ppr={ppr} lines"
        )
    if not np.isfinite(offsets).all():
        k = int(np.argmin(np.isfinite(offsets)))
        raise ValueError(f"{where}: line error {k} (of 0..{ppr - 1}) is not finite")
    pitch = 2 * np.pi / ppr
    wide = np.abs(offsets) >= 0.5 * pitch
    if wide.any():
        k = int(np.argmax(wide))
        raise ValueError(
            f"{where}: line error {k} is {offsets[k]:.4g} rad, not less than half the line "
            f"pitch ({0.5 * pitch:.4g} rad at ppr={ppr}): not a line error"
        )
    return offsets
