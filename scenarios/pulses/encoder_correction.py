"""``--encoder FILE.json``: a calibration's line errors taken out of a recording's edge times.

The pulse pipeline (:func:`.pulse_pipeline.process_pulses`) calls
:func:`apply_encoder_calibration` after the pulse-train check and repair, before the IAS: every
edge is moved to where an ideal line would have put it
(:func:`planetias.diagnostics.line_calibration.corrected_edge_times`). The line of the first
pulse comes from the caller (``identify --first-line``), else the recording (its metadata or its
index channel), else from matching the recording's own line pattern to the calibration's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MIN_CORRELATION", "EncoderCorrection", "apply_encoder_calibration"]

#: Below this correlation of a recording's pattern with the calibration's, the alignment by
#: pattern is reported as doubtful (a random 2500-line pattern against its own shifted copy
#: correlates at ~1, against an unrelated one at ~0.02).
MIN_CORRELATION = 0.5


@dataclass(frozen=True)
class EncoderCorrection:
    """What ``--encoder`` did.

    Attributes
    ----------
    path : str
        The calibration file.
    calibration : LineCalibration
        As read.
    first_line : int
        Line of the recording's first pulse used.
    aligned : bool
        Whether ``first_line`` was found by matching patterns.
    correlation : float or None
        Normalised correlation of the recording's own line pattern with the calibration's
        at ``first_line`` (None for fewer than three revolutions).
    """

    path: str
    calibration: object
    first_line: int
    aligned: bool
    correlation: float | None

    @property
    def matches(self) -> bool | None:
        """Whether the recording's line pattern is the calibration's (None: not known)."""
        return None if self.correlation is None else self.correlation >= MIN_CORRELATION

    def to_dict(self) -> dict:
        """Plain JSON data."""
        c = self.calibration
        return {
            "file": self.path,
            "method": c.method,
            "separated": c.separated,
            "pattern_rms_rad": c.pattern_rms,
            "noise_rms_rad": c.noise_rms,
            "first_line": self.first_line,
            "aligned_by_pattern": self.aligned,
            "alignment_correlation": self.correlation,
        }


def apply_encoder_calibration(
    path: str, train, clock_hz, ppr: int, recording, *, first_line=None, gear_orders=()
) -> tuple[np.ndarray, EncoderCorrection, list[str]]:
    """Corrected edge times [s], what was done, and warnings (one line each).

    Raises
    ------
    ValueError
        A bad calibration file
        (:func:`~planetias.scenarios.recordings.encoder_calibration_file.read_encoder_calibration`),
        or one of an encoder with another PPR than the recording's (naming both).
    """
    from planetias.diagnostics.line_calibration import corrected_edge_times, pattern_correlation

    from ..recordings.encoder_calibration_file import read_encoder_calibration

    calibration = read_encoder_calibration(path)
    if calibration.ppr != ppr:
        raise ValueError(
            f"--encoder {path}: a calibration of a ppr={calibration.ppr} encoder; "
            f"{recording.source} has ppr={ppr}"
        )
    warnings = []
    if not calibration.separated:
        warnings.append(
            f"--encoder {path}: the calibration ({calibration.method}) did not separate the "
            "gear orders: the line error stays there"
        )
    if first_line is None:
        first_line = recording.metadata.get("first_pulse_line")
    aligned = first_line is None
    try:
        match = pattern_correlation(
            train, ppr, calibration.line_errors, clock_hz=clock_hz, gear_orders=gear_orders
        )
    except ValueError as error:  # fewer than three revolutions: nothing to match
        if aligned:
            raise ValueError(
                f"{recording.source}: --encoder: no first line known and {error}"
            ) from None
        match = None
    best = None if match is None else int(np.argmax(match))
    if aligned:
        first_line = best
    correlation = None if match is None else float(match[int(first_line) % ppr])
    if correlation is not None and correlation < MIN_CORRELATION:
        warnings.append(_mismatch(path, correlation, int(first_line) % ppr, aligned, match))
    times = corrected_edge_times(
        train, ppr, calibration.line_errors, first_line=int(first_line), clock_hz=clock_hz
    )
    correction = EncoderCorrection(path, calibration, int(first_line) % ppr, aligned, correlation)
    return times, correction, warnings


def _mismatch(path: str, correlation: float, first: int, aligned: bool, match) -> str:
    """The warning for a recording whose line pattern is not the calibration's."""
    best = int(np.argmax(match))
    if aligned:
        return (
            f"--encoder {path}: the recording's line pattern matches the calibration's only "
            f"at correlation {correlation:.2f} (best at line {best}): a calibration of another "
            "encoder's disc, or a recording too noisy to align; give the first line, or "
            "calibrate this encoder (planetias encoder-calibrate)"
        )
    if match[best] >= MIN_CORRELATION:
        return (
            f"--encoder {path}: the recording's line pattern matches the calibration's at "
            f"line {best} (correlation {match[best]:.2f}), not at its first line {first} "
            f"({correlation:.2f}): the first line is wrong (--first-line {best})"
        )
    return (
        f"--encoder {path}: the recording's line pattern does not match the calibration's "
        f"(correlation {correlation:.2f} at its first line {first}, at most "
        f"{match[best]:.2f} at any line): a calibration of another disc, or of this one "
        "remounted; calibrate this encoder (planetias encoder-calibrate with a no-load or "
        "light-load recording of it)"
    )
