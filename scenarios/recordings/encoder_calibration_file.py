"""The encoder calibration file ``planetias encoder-calibrate`` writes and ``--encoder`` reads.

JSON, versioned::

    {
      "format": "planetias encoder calibration",
      "version": 1,
      "ppr": 2500,
      "line_errors_rad": [...],          # ppr angular errors, line 0 the index line, mean 0
      "line_errors_std_rad": [...],      # their standard deviations
      "method": "no-load" | "loads" | "light load" | "equal loads",
      "separated": true,                 # false: the gear orders were left uncorrected
      "gear_orders": [4, 8, ...],
      "separation_gain": 1.0,            # null when not separated
      "residual_ratio": null,            # scatter of the recordings about the fit / noise
      "subtracted_rms_rad": null,        # light load: the gears' predicted response taken out
      "bias_rms_rad": null,              # light load: the error that leaves (in the std)
      "gear_response": {...},            # light load: how it was predicted, and its limits
      "recordings": [{"file": ..., "load_torque_Nm": ..., ...}],
      ...
    }

``line_errors_rad`` is also what ``encoder.line_error_file`` reads, so a calibrated pattern
can be laid on simulated recordings. Every check on reading raises a one-line ``ValueError``
naming the file and the field.
"""

from __future__ import annotations

import math

import numpy as np

from planetias.diagnostics.line_calibration import LineCalibration

from .recording import MOST_LINES

__all__ = ["FORMAT", "VERSION", "calibration_document", "read_encoder_calibration"]

FORMAT = "planetias encoder calibration"
VERSION = 1
METHODS = ("no-load", "loads", "light load", "equal loads")

#: Largest calibration file read [bytes] (two lists of 2**24 numbers).
MAX_BYTES = 2**30


def show(value) -> str:
    """A value of the file for a one-line message: its repr, at most 60 characters."""
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:45]}... ({len(text)} characters)"


def calibration_document(calibration: LineCalibration, **context) -> dict:
    """The file's JSON data for a calibration, with ``context`` (recordings, scenario, ...)."""
    from planetias import __version__

    gain = calibration.separation_gain
    return {
        "format": FORMAT,
        "version": VERSION,
        "ppr": calibration.ppr,
        "method": calibration.method,
        "separated": calibration.separated,
        "pattern_rms_rad": calibration.pattern_rms,
        "noise_rms_rad": calibration.noise_rms,
        "separation_gain": gain if math.isfinite(gain) else None,
        "residual_ratio": calibration.residual_ratio,
        "subtracted_rms_rad": calibration.subtracted_rms,
        "bias_rms_rad": calibration.bias_rms,
        "gear_orders": [int(k) for k in calibration.gear_orders],
        **context,
        "planetias_version": __version__,
        "line_errors_rad": calibration.line_errors.tolist(),
        "line_errors_std_rad": calibration.line_errors_std.tolist(),
    }


def _array(doc: dict, field: str, ppr: int, where: str, *, nonnegative: bool = False):
    values = doc.get(field)
    if not isinstance(values, list) or len(values) != ppr:
        size = len(values) if isinstance(values, list) else type(values).__name__
        raise ValueError(
            f"{where}: field {field!r} must be a list of ppr={ppr} numbers, got {size}"
        )
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        k = next(
            i
            for i, v in enumerate(values)
            if isinstance(v, bool) or not isinstance(v, (int, float))
        )
        raise ValueError(f"{where}: field {field!r}[{k}]={show(values[k])} is not a number")
    array = np.asarray(values, dtype=np.float64)
    bad = ~np.isfinite(array) | ((array < 0) if nonnegative else False)
    if bad.any():
        k = int(np.argmax(bad))
        need = "finite and >= 0" if nonnegative else "finite"
        raise ValueError(f"{where}: field {field!r}[{k}]={show(values[k])} must be {need}")
    return array


def read_encoder_calibration(path: str) -> LineCalibration:
    """Read and check a calibration file (module docstring).

    Raises
    ------
    ValueError
        One line naming the file and the field: unreadable, not JSON, another format or
        version, a wrong count or a non-finite value.
    """
    from .input_files import parse_json, read_input_text, shown_path

    where = f"--encoder {shown_path(path)}"
    doc = parse_json(read_input_text(path, "--encoder", MAX_BYTES), where)
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        got = doc.get("format") if isinstance(doc, dict) else type(doc).__name__
        raise ValueError(f"{where}: field 'format' must be {FORMAT!r}, got {show(got)}")
    if doc.get("version") != VERSION:
        raise ValueError(
            f"{where}: field 'version' is {show(doc.get('version'))}; this planetias reads "
            f"{VERSION}"
        )
    ppr = doc.get("ppr")
    if isinstance(ppr, bool) or not isinstance(ppr, int) or not 4 <= ppr <= MOST_LINES:
        raise ValueError(f"{where}: field 'ppr'={show(ppr)} must be an integer in 4..{MOST_LINES}")
    errors = _array(doc, "line_errors_rad", ppr, where)
    std = _array(doc, "line_errors_std_rad", ppr, where, nonnegative=True)
    half_pitch = math.pi / ppr
    for name, values in (("line_errors_rad", errors), ("line_errors_std_rad", std)):
        wide = np.abs(values) >= half_pitch
        if wide.any():
            k = int(np.argmax(wide))
            raise ValueError(
                f"{where}: field {name!r}[{k}]={values[k]:.4g} rad is not less than half the "
                f"line pitch ({half_pitch:.4g} rad at ppr={ppr}): not a line error"
            )
    method = doc.get("method")
    if not isinstance(method, str) or method not in METHODS:
        raise ValueError(f"{where}: field 'method'={show(method)} is not one of {list(METHODS)}")
    separated = doc.get("separated")
    if not isinstance(separated, bool):
        raise ValueError(f"{where}: field 'separated'={show(separated)} must be true or false")
    orders = doc.get("gear_orders", [])
    if not isinstance(orders, list) or not all(
        isinstance(k, int) and not isinstance(k, bool) and 0 < k <= ppr // 2 for k in orders
    ):
        raise ValueError(
            f"{where}: field 'gear_orders' must be a list of integer orders in 1..{ppr // 2} "
            f"(ppr/2), got {show(orders)}"
        )
    gain, ratio = doc.get("separation_gain"), doc.get("residual_ratio")
    subtracted, bias = doc.get("subtracted_rms_rad"), doc.get("bias_rms_rad")
    for name, value in (
        ("separation_gain", gain),
        ("residual_ratio", ratio),
        ("subtracted_rms_rad", subtracted),
        ("bias_rms_rad", bias),
    ):
        if value is not None and (
            isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0
        ):
            raise ValueError(f"{where}: field {name!r}={show(value)} must be a number >= 0 or null")
    return LineCalibration(
        line_errors=errors,
        line_errors_std=std,
        ppr=ppr,
        method=method,
        separated=separated,
        gear_orders=np.asarray(orders, dtype=np.intp),
        separation_gain=math.inf if gain is None else float(gain),
        residual_ratio=None if ratio is None else float(ratio),
        subtracted_rms=None if subtracted is None else float(subtracted),
        bias_rms=None if bias is None else float(bias),
    )
