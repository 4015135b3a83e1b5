"""MATLAB ``.mat`` recordings: v5/v7 through ``scipy.io``, v7.3 (HDF5) through h5py.

The variables are what an NPZ archive holds (:mod:`planetias.scenarios.recordings.read_arrays`):
``pulse_times_s``, or ``ticks`` with ``clock_hz``; or sampled channels (``A``, ``B``, ``Z``,
any name) with ``sample_rate_hz`` (and ``start_time_s``); optional ``ppr`` and the char array
``metadata_json``. Row and column vectors are both 1-D channels.
"""

from __future__ import annotations

import io
import struct
import warnings
import zlib

import numpy as np

from .read_arrays import _channels, recording_from_hdf5
from .read_channels import recording_from_channels
from .recording import Recording

__all__ = ["MAT5_SIGNATURE", "MAT73_SIGNATURE", "read_mat"]

MAT5_SIGNATURE = b"MATLAB 5.0 MAT-file"
MAT73_SIGNATURE = b"MATLAB 7.3 MAT-file"
_KIND = "a MATLAB file"


def _one_line(error: BaseException) -> str:
    return f"{type(error).__name__}: {' '.join(str(error).split())}"[:200]


#: MAT v5 data types (mi*) that may tag a data element; scipy's reader indexes a table by the
#: tag, and an unknown one read from a damaged file crashed the interpreter (scipy 1.17.1).
_MI_ITEMSIZE = {1: 1, 2: 1, 3: 2, 4: 2, 5: 4, 6: 4, 7: 4, 9: 8, 12: 8, 13: 8, 16: 1, 17: 2, 18: 4}
_MI_MATRIX, _MI_COMPRESSED = 14, 15
_MOST_INFLATED = 2**31


def _check_mat5(data: bytes, source: str) -> None:
    """Walk the data elements of a MAT v5 file and refuse a damaged one before scipy reads it:
    every tag a known type, every size inside its parent, compressed elements inflating to a
    bounded, well-formed body, byte order ``IM`` (little-endian) or ``MI``."""
    if len(data) < 128:
        raise ValueError(f"{source}: truncated MATLAB file ({len(data)} bytes, header is 128)")
    order = data[126:128]
    if order not in (b"IM", b"MI"):
        raise ValueError(f"{source}: corrupt MATLAB file (byte order mark {order!r})")
    endian = "<" if order == b"IM" else ">"

    def walk(body: bytes, start: int, end: int, depth: int, where: str) -> None:
        pos = start
        while pos < end:
            if end - pos < 8:
                raise ValueError(f"{where}: a data element is cut at byte {pos}")
            kind, size = struct.unpack(endian + "II", body[pos : pos + 8])
            if kind >> 16:  # small data element: size and type in the first word
                small_size, kind = kind >> 16, kind & 0xFFFF
                if kind not in _MI_ITEMSIZE or small_size > 4:
                    raise ValueError(f"{where}: byte {pos}: bad small data element")
                pos += 8
                continue
            if size > end - pos - 8:
                raise ValueError(f"{where}: byte {pos}: element of {size} bytes runs past the end")
            if kind == _MI_MATRIX:
                if depth > 16:
                    raise ValueError(f"{where}: byte {pos}: arrays nested too deep")
                walk(body, pos + 8, pos + 8 + size, depth + 1, where)
            elif kind == _MI_COMPRESSED:
                if depth:
                    raise ValueError(f"{where}: byte {pos}: compressed element inside an array")
                try:
                    inflater = zlib.decompressobj()
                    inner = inflater.decompress(body[pos + 8 : pos + 8 + size], _MOST_INFLATED)
                except zlib.error as error:
                    raise ValueError(
                        f"{where}: byte {pos}: bad compressed element ({error})"
                    ) from None
                if inflater.unconsumed_tail:
                    raise ValueError(f"{where}: byte {pos}: compressed element inflates too far")
                walk(inner, 0, len(inner), depth, f"{where} (compressed element at {pos})")
            elif kind not in _MI_ITEMSIZE:
                raise ValueError(f"{where}: byte {pos}: unknown data type {kind}")
            elif depth == 0:
                raise ValueError(f"{where}: byte {pos}: a bare data element outside an array")
            pos += 8 + size + (-size % 8 if depth or kind != _MI_COMPRESSED else 0)

    try:
        walk(data, 128, len(data), 0, "corrupt MATLAB file")
    except ValueError as error:
        raise ValueError(f"{source}: {error}") from None


def read_mat(data: bytes, source: str, channel: str | None = None, clock_hz=None) -> Recording:
    """A MATLAB recording from its bytes (module docstring)."""
    if data.startswith(MAT73_SIGNATURE):
        import h5py

        try:
            handle = h5py.File(io.BytesIO(data), "r")
        except Exception as error:  # damaged files fail in the library in many ways
            raise ValueError(
                f"{source}: truncated or corrupt MATLAB 7.3 (HDF5) file ({_one_line(error)})"
            ) from None
        with handle:
            return recording_from_hdf5(handle, source, _KIND, channel, clock_hz)
    import scipy.io

    _check_mat5(data, source)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            listing = scipy.io.whosmat(io.BytesIO(data))
    except Exception as error:  # damaged files fail in the library in many ways
        raise ValueError(
            f"{source}: truncated or corrupt MATLAB file ({_one_line(error)})"
        ) from None
    shapes = {name: tuple(shape) for name, shape, _ in listing}
    classes = {name: cls for name, _, cls in listing}
    loaded: dict = {}

    def load(name: str):
        if not loaded:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    loaded.update(scipy.io.loadmat(io.BytesIO(data), chars_as_strings=True))
            except Exception as error:  # damaged files fail in the library in many ways
                raise ValueError(
                    f"{source}: truncated or corrupt MATLAB file ({_one_line(error)})"
                ) from None
        if name not in loaded:
            raise ValueError(f"{source}: truncated or corrupt MATLAB file: {name!r} is missing")
        value = np.asarray(loaded[name])
        if classes.get(name) == "char":
            return np.asarray("".join(np.ravel(value).astype(str)))
        if value.dtype.kind in "OV":
            raise ValueError(
                f"{source}: {name!r} is a MATLAB {classes.get(name)}, not a numeric array"
            )
        return value.squeeze() if value.ndim > 1 else value

    channels, props = _channels(dict.fromkeys(shapes), shapes, load, source, _KIND)
    return recording_from_channels(
        channels, source, _KIND, selection=channel, properties=props, clock_hz=clock_hz
    )
