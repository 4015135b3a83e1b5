"""MATLAB ``.mat`` recordings: v5/v7 through ``scipy.io``, v7.3 (HDF5) through h5py.

The variables are what an NPZ archive holds (:mod:`planetias.scenarios.read_arrays`):
``pulse_times_s``, or ``ticks`` with ``clock_hz``; or sampled channels (``A``, ``B``, ``Z``,
any name) with ``sample_rate_hz`` (and ``start_time_s``); optional ``ppr`` and the char array
``metadata_json``. Row and column vectors are both 1-D channels.
"""

from __future__ import annotations

import io
import warnings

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


def read_mat(data: bytes, source: str, channel: str | None = None) -> Recording:
    """A MATLAB recording from its bytes (module docstring)."""
    if data.startswith(MAT73_SIGNATURE):
        import h5py

        try:
            handle = h5py.File(io.BytesIO(data), "r")
        except (OSError, ValueError) as error:
            raise ValueError(
                f"{source}: truncated or corrupt MATLAB 7.3 (HDF5) file ({_one_line(error)})"
            ) from None
        with handle:
            return recording_from_hdf5(handle, source, _KIND, channel)
    import scipy.io

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            listing = scipy.io.whosmat(io.BytesIO(data))
    except Exception as error:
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
            except Exception as error:
                raise ValueError(
                    f"{source}: truncated or corrupt MATLAB file ({_one_line(error)})"
                ) from None
        if name not in loaded:
            raise ValueError(f"{source}: truncated or corrupt MATLAB file: {name} is missing")
        value = np.asarray(loaded[name])
        if classes.get(name) == "char":
            return np.asarray("".join(np.ravel(value).astype(str)))
        if value.dtype.kind in "OV":
            raise ValueError(
                f"{source}: {name} is a MATLAB {classes.get(name)}, not a numeric array"
            )
        return value.squeeze() if value.ndim > 1 else value

    channels, props = _channels(dict.fromkeys(shapes), shapes, load, source, _KIND)
    return recording_from_channels(channels, source, _KIND, selection=channel, properties=props)
