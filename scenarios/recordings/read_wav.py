"""WAV recordings: the encoder's channels sampled by a sound card or DAQ.

Every WAV channel is a sampled channel at the file's rate: one channel is A (a TTL or analog
line signal), two are A and B (quadrature), three are A, B and Z (the index); more are named
by their index. The samples may be integers (an ADC's counts) or floats. A ``LIST``/``INFO``
chunk whose ``ICMT`` comment is a JSON object may say ``ppr``, ``start_time_s`` and
``metadata`` (``planetias record --format wav`` writes one).
"""

from __future__ import annotations

import io
import json
import struct
import warnings

from .input_files import parse_json
from .read_channels import Channel, file_properties, recording_from_channels
from .recording import Recording

__all__ = ["read_wav", "wav_comment"]

_KIND = "a WAV file"
_NAMES = {1: ("A",), 2: ("A", "B"), 3: ("A", "B", "Z")}


def wav_comment(data: bytes) -> str | None:
    """The ``ICMT`` text of the first ``LIST``/``INFO`` chunk of a RIFF file, if any."""
    pos = 12
    while pos + 8 <= len(data):
        chunk_id, size = data[pos : pos + 4], struct.unpack("<I", data[pos + 4 : pos + 8])[0]
        body = data[pos + 8 : pos + 8 + size]
        if chunk_id == b"LIST" and body[:4] == b"INFO":
            sub = 4
            while sub + 8 <= len(body):
                sub_id = body[sub : sub + 4]
                sub_size = struct.unpack("<I", body[sub + 4 : sub + 8])[0]
                if sub_id == b"ICMT":
                    return (
                        body[sub + 8 : sub + 8 + sub_size]
                        .rstrip(b"\x00")
                        .decode("utf-8", "replace")
                    )
                sub += 8 + sub_size + (sub_size & 1)
        pos += 8 + size + (size & 1)
    return None


def read_wav(data: bytes, source: str, channel: str | None = None, clock_hz=None) -> Recording:
    """A WAV recording from its bytes (module docstring)."""
    import scipy.io.wavfile

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rate, samples = scipy.io.wavfile.read(io.BytesIO(data))
    except Exception as error:  # damaged files fail in the library in many ways
        message = " ".join(str(error).split())[:200]
        raise ValueError(
            f"{source}: truncated or corrupt WAV file ({type(error).__name__}: {message})"
        ) from None
    scalars: dict = {}
    comment = wav_comment(data)
    if comment:
        try:
            info = parse_json(comment, source)
        except ValueError:  # another program's comment: not ours to read
            info = None
        if isinstance(info, dict):
            scalars = {k: info[k] for k in ("ppr", "start_time_s") if k in info}
            if isinstance(info.get("metadata"), dict):
                scalars["metadata_json"] = json.dumps(info["metadata"])
    props = file_properties(scalars, source)
    samples = samples.reshape(samples.shape[0], -1)
    count = samples.shape[1]
    names = _NAMES.get(count, tuple(str(k) for k in range(count)))
    start = props.get("start_time_s", 0.0)
    channels = [
        Channel(
            name,
            lambda k=k: samples[:, k],
            length=samples.shape[0],
            sample_rate=float(rate),
            start_time=start,
        )
        for k, name in enumerate(names)
    ]
    return recording_from_channels(
        channels, source, _KIND, selection=channel, properties=props, clock_hz=clock_hz
    )
