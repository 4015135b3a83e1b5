"""The file ``planetias ias`` writes: the carrier IAS with its quality report."""

from __future__ import annotations

import io
import json

__all__ = ["ias_bytes"]


def ias_bytes(processed, fmt: str, report: dict) -> bytes:
    """The ``ias`` output file: NPZ arrays or CSV columns, with the report as JSON."""
    import numpy as np

    ias = processed.ias
    text = json.dumps(report, allow_nan=False)
    if fmt == "npz":
        buffer = io.BytesIO()
        np.savez(
            buffer,
            carrier_angle_rad=ias.angle,
            time_s=ias.time,
            ias_rad_per_s=ias.speed,
            ppr=np.int64(processed.ppr),
            report=np.array(text),
        )
        return buffer.getvalue()
    rows = np.column_stack([ias.angle, ias.time, ias.speed])
    buffer = io.StringIO()
    buffer.write(f"# planetias IAS (elapsed-time method) of {processed.recording.source}\n")
    buffer.write(f"# ppr={processed.ppr}\n# report={text}\n")
    buffer.write("carrier_angle_rad,time_s,ias_rad_per_s\n")
    np.savetxt(buffer, rows, fmt="%.17g", delimiter=",")
    return buffer.getvalue().encode("utf-8")
