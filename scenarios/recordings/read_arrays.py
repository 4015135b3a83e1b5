"""NPZ and HDF5 recordings: arrays of edge times or ticks, or sampled channels.

NPZ (``numpy.savez``)
    Array ``pulse_times_s``, or ``ticks`` with the scalar ``clock_hz``; optional scalar
    ``ppr`` and string ``metadata_json``. Sampled channels: 1-D arrays (``A``, ``B``, ``Z``,
    any name) with the scalar ``sample_rate_hz`` (and ``start_time_s``).
HDF5 (h5py)
    Dataset ``pulse_times_s`` or ``ticks`` at the root, with attributes ``clock_hz``
    (needed for ticks), ``ppr`` and ``metadata_json`` (on the dataset or the root); sampled
    channels as datasets with a ``sample_rate_hz`` attribute (on them or the root).
"""

from __future__ import annotations

import io
from typing import Any

import numpy as np

from .read_channels import (
    Channel,
    file_properties,
    printable,
    property_name,
    recording_from_channels,
)
from .recording import Recording

__all__ = ["read_hdf5", "read_npz", "recording_from_hdf5"]


def _one_line(error: BaseException) -> str:
    return f"{type(error).__name__}: {' '.join(str(error).split())}"[:200]


def _channels(arrays: dict[str, Any], shapes: dict[str, tuple], load, source: str, kind: str):
    """Channels and properties of a container: known scalars are properties, the rest
    channels (sampled when the file gives ``sample_rate_hz``)."""
    scalars = {name: load(name) for name in arrays if property_name(name)}
    props = file_properties(scalars, source)
    rate = props.get("sample_rate_hz")
    start = props.get("start_time_s", 0.0)
    channels = []
    for name in arrays:
        if property_name(name):
            continue
        size = int(np.prod(shapes[name], dtype=np.float64)) if shapes[name] is not None else None
        sampled = rate if name.lower() not in ("pulse_times_s", "ticks") else None
        channels.append(
            Channel(
                name,
                lambda name=name: load(name),
                length=size,
                sample_rate=sampled,
                start_time=start,
            )
        )
    return channels, props


def read_npz(data: bytes, source: str, channel: str | None = None, clock_hz=None) -> Recording:
    """An NPZ recording from its bytes (module docstring)."""
    try:
        archive = np.load(io.BytesIO(data), allow_pickle=False)
    except Exception as error:  # damaged files fail in the library in many ways
        raise ValueError(
            f"{source}: truncated or corrupt NPZ (zip) archive ({_one_line(error)})"
        ) from None
    with archive:

        def load(name: str):
            try:
                return archive[name]
            except ValueError as error:  # object arrays need pickle: refused
                message = " ".join(str(error).split())
                raise ValueError(f"{source}: {name!r} cannot be read ({message})") from None
            except Exception as error:  # damaged files fail in the library in many ways
                raise ValueError(
                    f"{source}: truncated or corrupt NPZ (zip) archive: {name!r} "
                    f"({_one_line(error)})"
                ) from None

        shapes = {name: _npz_shape(archive, name) for name in archive.files}
        channels, props = _channels(
            dict.fromkeys(archive.files), shapes, load, source, "an NPZ archive"
        )
        return recording_from_channels(
            channels,
            source,
            "an NPZ archive",
            selection=channel,
            properties=props,
            clock_hz=clock_hz,
        )


def _npz_shape(archive, name: str):
    """Shape of an NPZ member from its header, before reading it (None if unreadable)."""
    try:
        with archive.zip.open(f"{name}.npy") as member:
            version = np.lib.format.read_magic(member)
            reader = (
                np.lib.format.read_array_header_1_0
                if version == (1, 0)
                else np.lib.format.read_array_header_2_0
            )
            shape, _, _ = reader(member)
    except Exception:  # any damage shows when the array is loaded
        return None
    return shape


def read_hdf5(data: bytes, source: str, channel: str | None = None, clock_hz=None) -> Recording:
    """An HDF5 recording from its bytes (module docstring); also MATLAB v7.3 files."""
    import h5py

    try:
        handle = h5py.File(io.BytesIO(data), "r")
    except Exception as error:  # damaged files fail in the library in many ways
        raise ValueError(f"{source}: truncated or corrupt HDF5 file ({_one_line(error)})") from None
    with handle:
        return recording_from_hdf5(handle, source, "an HDF5 file", channel, clock_hz)


def _own_storage(dataset, name: str, source: str) -> None:
    """Refuse a dataset whose values are stored in other files (external raw storage, a
    virtual dataset): reading it would read those files, whatever they are."""
    if dataset.external:
        raise ValueError(
            f"{source}: {printable(name)!r} keeps its values in another file (HDF5 external "
            "storage): refused, a recording holds its own data"
        )
    if dataset.is_virtual:
        raise ValueError(
            f"{source}: {printable(name)!r} is a virtual dataset (its values are in other "
            "files): refused, a recording holds its own data"
        )


def recording_from_hdf5(
    handle, source: str, kind: str, channel: str | None, clock_hz=None
) -> Recording:
    """The recording in an open h5py file: root datasets are channels, attributes (of the
    root and of the edge or sampled datasets) and scalar datasets are properties."""
    import h5py

    try:
        items = []
        for key in handle:
            name = key if isinstance(key, str) else bytes(key).decode("utf-8", "replace")
            if isinstance(handle.get(key, getlink=True), h5py.ExternalLink):
                raise ValueError(f"{source}: {printable(name)!r} links to another file: refused")
            item = handle.get(key)
            if isinstance(item, h5py.Dataset):
                _own_storage(item, name, source)
                items.append((name, item))
        attrs: dict[str, Any] = {}
        for _, item in items:
            attrs.update({k: v for k, v in item.attrs.items() if property_name(k)})
        attrs.update({k: v for k, v in handle.attrs.items() if property_name(k)})
        shapes = {key: item.shape for key, item in items}
    except ValueError as error:
        if str(error).startswith(source):
            raise
        raise ValueError(f"{source}: truncated or corrupt HDF5 file ({_one_line(error)})") from None
    except Exception as error:  # damaged files fail in the library in many ways
        raise ValueError(f"{source}: truncated or corrupt HDF5 file ({_one_line(error)})") from None
    datasets = dict(items)
    for key, _ in items:
        if property_name(key) and key not in attrs:
            attrs[key] = None  # read below, as a scalar dataset

    def load(name: str):
        if name in attrs and attrs[name] is not None:
            return np.asarray(attrs[name])
        try:
            value = datasets[name][()]
            matlab_class = datasets[name].attrs.get("MATLAB_class")
        except Exception as error:  # damaged files fail in the library in many ways
            raise ValueError(
                f"{source}: truncated or corrupt HDF5 file: {name!r} ({_one_line(error)})"
            ) from None
        if isinstance(value, bytes):
            return np.asarray(value.decode("utf-8", "replace"))
        value = np.asarray(value)
        if isinstance(matlab_class, (bytes, str)) and matlab_class in (b"char", "char"):
            return np.asarray("".join(map(chr, value.ravel().astype(np.uint32) % 0x110000)))
        if value.dtype.kind == "O":
            raise ValueError(f"{source}: {name!r} cannot be read (dtype {value.dtype})")
        return value

    names = dict.fromkeys([*datasets, *(k for k in attrs if attrs[k] is not None)])
    shapes.update({k: () for k in attrs if k not in shapes})
    channels, props = _channels(names, shapes, load, source, kind)
    return recording_from_channels(
        channels, source, kind, selection=channel, properties=props, clock_hz=clock_hz
    )
