"""Encoder recordings: read any file a rig writes, write every format ``record`` offers.

A recording is the list of the carrier encoder's rising-edge times, in seconds or as counter
ticks with the counter's clock (the paper's FPGA, Section 6), and optionally the encoder's
pulses per revolution (:class:`~planetias.scenarios.recordings.recording.Recording`).
:func:`read_recording` recognises the format from the file's content, not its suffix, and
hands it to its reader:

=========================  ===============================================================
CSV text                   :mod:`~planetias.scenarios.recordings.read_text` (one column, or columns)
NPZ (zip), HDF5            :mod:`~planetias.scenarios.recordings.read_arrays`
MATLAB v5/v7, v7.3         :mod:`~planetias.scenarios.recordings.read_mat`
NI TDMS                    :mod:`~planetias.scenarios.recordings.read_tdms`
WAV                        :mod:`~planetias.scenarios.recordings.read_wav`
=========================  ===============================================================

Each file may hold edge times, counter ticks or sampled channels of a DAQ (the encoder's TTL or
analog A/B/Z signals, whose edges are found at sub-sample resolution);
:mod:`~planetias.scenarios.recordings.read_channels` says how a channel is chosen (``--channel``)
and
read. Every problem is a ``ValueError`` of one line naming the file, the channel and the line,
index or sample: an empty, truncated or undecodable file, a non-numeric value, NaN, a negative
or non-increasing timestamp, ticks without a clock, a channel that is not there.

HDF5, MATLAB and TDMS files are read in a forked child
(:mod:`~planetias.scenarios.recordings.reader_guard`):
their libraries crashed or looped on damaged files, which becomes a one-line refusal.

Writing (:func:`recording_bytes`, :mod:`~planetias.scenarios.recordings.write_formats`) covers every
format in edge times or ticks, and the sampled forms in every format but one-column CSV.

:func:`simulated_recording` turns ideal edge times (a simulation's
``Solution.carrier_pulse_times()``) into what a real encoder and counter would have recorded:
line-spacing error, timing jitter, speed noise and counter quantization, all seeded.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np

from .recording import Recording, _check_timestamps, _positive_ppr
from .write_formats import FORMATS, format_of, recording_bytes

__all__ = [
    "FORMATS",
    "Recording",
    "format_of",
    "read_recording",
    "recording_bytes",
    "simulated_recording",
    "write_recording",
]

#: Largest recording file read [bytes] (2 GiB: 10 minutes of three channels at 2 MHz as int16).
MAX_RECORDING_BYTES = 2**31

_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
_ZIP_SIGNATURES = (b"PK\x03\x04", b"PK\x05\x06")
_NPY_SIGNATURE = b"\x93NUMPY"


def read_recording(
    path, ppr: int | None = None, channel: str | int | None = None, clock_hz: float | None = None
) -> Recording:
    """Read an encoder recording, its format recognised from the content.

    Parameters
    ----------
    path : path-like
        A CSV, NPZ, HDF5, MATLAB, TDMS or WAV recording (module docstring), whatever its
        suffix.
    ppr : int, optional
        Pulses per revolution given by the caller (``--ppr``). When the file also says, the
        two must agree; the recording's ``ppr`` is whichever is known.
    channel : str or int, optional
        ``--channel NAME|INDEX`` (or ``A,B[,Z]``): which channel of the file
        (:mod:`~planetias.scenarios.recordings.read_channels`); names are matched without regard to
        case, an int is an index.
    clock_hz : float, optional
        The counter's clock [Hz] (``--clock-hz``) of a file of ticks that does not say it;
        when the file says, the two must agree.

    Returns
    -------
    Recording

    Raises
    ------
    ValueError
        One line naming the file and what is wrong where.
    FileNotFoundError
        When there is no such file.
    """
    from .input_files import read_input_bytes, shown_path
    from .read_arrays import read_hdf5, read_npz
    from .read_mat import MAT5_SIGNATURE, MAT73_SIGNATURE, read_mat
    from .read_tdms import TDMS_SIGNATURE, read_tdms
    from .read_text import read_text
    from .read_wav import read_wav
    from .reader_guard import guarded, read_timeout

    if not isinstance(path, str | bytes | os.PathLike):
        raise TypeError(f"recording={path!r} must be a path")
    source = shown_path(path)
    if isinstance(channel, int) and not isinstance(channel, bool):
        channel = str(channel)  # an index, as --channel 5
    if channel is not None and not isinstance(channel, str):
        raise TypeError(f"channel={channel!r} must be a name, an index or 'A,B[,Z]'")
    data = read_input_bytes(path, "recording", MAX_RECORDING_BYTES)
    if not data:
        raise ValueError(f"{source}: is empty")
    limit = read_timeout(len(data))
    if data.startswith(_HDF5_SIGNATURE):
        recording = guarded(
            read_hdf5, data, source, channel, clock_hz, source=source, what="h5py", timeout=limit
        )
    elif data.startswith(_ZIP_SIGNATURES):
        recording = read_npz(data, source, channel, clock_hz)
    elif data.startswith((MAT5_SIGNATURE, MAT73_SIGNATURE)):
        recording = guarded(
            read_mat,
            data,
            source,
            channel,
            clock_hz,
            source=source,
            what="the MATLAB reader",
            timeout=limit,
        )
    elif data.startswith(TDMS_SIGNATURE):
        recording = guarded(
            read_tdms, data, source, channel, clock_hz, source=source, what="npTDMS", timeout=limit
        )
    elif data.startswith(b"RIFF") and data[8:12] == b"WAVE":
        recording = read_wav(data, source, channel, clock_hz)
    elif data.startswith(_NPY_SIGNATURE):
        raise ValueError(
            f"{source}: is a single .npy array, not a recording: save it with "
            "numpy.savez(file, pulse_times_s=...) (or ticks=..., clock_hz=...)"
        )
    else:
        recording = read_text(data, source, channel, clock_hz)
    if ppr is not None:
        ppr = _positive_ppr(ppr, source, "--ppr")
        if recording.ppr is not None and recording.ppr != ppr:
            raise ValueError(
                f"{source}: the file says ppr={recording.ppr} but ppr={ppr} was given: the "
                "encoder's pulses per revolution disagree"
            )
        if recording.ppr is None:
            recording = dataclasses.replace(recording, ppr=ppr)
    return recording


def write_recording(path, recording: Recording, fmt: str | None = None) -> Path:
    """Write ``recording`` atomically in format ``fmt`` (default: the suffix of ``path``).

    Returns
    -------
    Path
        The file written; on any error (Ctrl-C included) it is untouched.
    """
    from ...infrastructure.atomic import atomic_write_bytes

    data = recording_bytes(recording, fmt or format_of(path))
    return atomic_write_bytes(path, data)


# -- simulated recordings -----------------------------------------------------------------------
def simulated_recording(
    pulse_times,
    ppr: int,
    *,
    counter_clock_Hz: float | None = None,
    line_error_rms_rad: float = 0.0,
    timing_jitter_s: float = 0.0,
    ias_noise_rad_per_s: float = 0.0,
    seed: int = 0,
    line_pattern_seed: int | None = None,
    line_offsets=None,
    source: str = "<simulation>",
    metadata: dict | None = None,
) -> Recording:
    """What an encoder and counter would record from ideal line-crossing times.

    Parameters
    ----------
    pulse_times : array_like, shape (n,)
        Ideal rising-edge times [s], pulse ``i`` at line ``i mod ppr`` (e.g.
        ``Solution.carrier_pulse_times()``).
    ppr : int
        Lines per revolution.
    counter_clock_Hz : float, optional
        Counter clock [Hz]: the times are latched as ``floor(t * clock)`` ticks and the
        recording holds ticks. Default None: exact times.
    line_error_rms_rad : float, optional
        RMS angular position error of the lines [rad]: one fixed offset per line (zero mean),
        the same every revolution; the edge comes ``offset / speed`` later.
    timing_jitter_s : float, optional
        RMS white jitter of each edge time [s].
    ias_noise_rad_per_s : float, optional
        RMS white speed noise [rad/s], added to the speed of each line interval before the
        times are accumulated, so the elapsed-time IAS ``(2 pi / ppr) / dt`` carries exactly
        that noise (on top of what the other artefacts add).
    seed : int, optional
        Seed; the three random artefacts draw from independent streams of it, so the line
        offsets do not change with the record length or the other settings.
    line_pattern_seed : int, optional
        Seed of the line offsets alone (the encoder's own pattern, the same whatever
        ``seed``); default None: from ``seed``.
    line_offsets : array_like, shape (ppr,), optional
        The line offsets [rad] themselves (a calibration file), instead of drawn ones; offset
        ``k`` belongs to line ``k``, the first pulse being line
        ``metadata['first_pulse_line']`` (default 0).
    source : str, optional
        :attr:`Recording.source`.
    metadata : dict, optional
        :attr:`Recording.metadata`.

    Returns
    -------
    Recording

    Raises
    ------
    ValueError
        When an artefact is so large that the speed turns negative or the edges fall out of
        order (naming the setting), or the clock is too slow to tell two edges apart.

    Notes
    -----
    The artefacts are applied in the order of the signal chain: speed noise (a property of
    the motion), line offsets (the disc), jitter (the electronics), quantization (the
    counter). The local speed converting a line offset into time is the mean of the two
    intervals around the edge.
    """
    from planetias.diagnostics import add_encoder_artefacts, quantize_pulse_times

    t = np.array(pulse_times, dtype=np.float64)
    _check_timestamps(t, source, lambda k: f"pulse_times[{k}]")
    ppr = _positive_ppr(ppr, source, "ppr")
    t = add_encoder_artefacts(
        t,
        ppr,
        ias_noise_rad_per_s=ias_noise_rad_per_s,
        line_error_rms_rad=line_error_rms_rad,
        timing_jitter_s=timing_jitter_s,
        seed=seed,
        line_pattern_seed=line_pattern_seed,
        line_offsets=line_offsets,
        first_line=int((metadata or {}).get("first_pulse_line", 0)),
    )
    meta = dict(metadata or {})
    if counter_clock_Hz is None:
        return Recording(pulse_times=t, ppr=ppr, source=source, metadata=meta)
    ticks = quantize_pulse_times(t, counter_clock_Hz)
    same = np.diff(ticks) <= 0
    if same.any():
        k = int(np.argmax(same))
        raise ValueError(
            f"counter_clock_Hz={counter_clock_Hz!r} is too slow: pulses {k} and {k + 1} fall "
            "on the same tick"
        )
    return Recording(
        pulse_times=ticks / float(counter_clock_Hz),
        ppr=ppr,
        clock_frequency=float(counter_clock_Hz),
        source=source,
        metadata=meta,
        ticks=ticks,
    )
