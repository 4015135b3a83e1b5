"""The report ``planetias baseline`` writes beside a tuned scenario (``TUNED.json``), read
back by ``identify`` for the tuned values' uncertainty.

JSON, versioned: ``format`` ("planetias baseline report"), ``version`` 1, ``tuned`` (the
values with their estimates and relative standard deviations), ``covariance_of_log_ratios``
(in ``tuned``'s order; a planet's position error's entries of the error itself, in rad),
``recordings`` and, optionally, ``position_branches`` (the other orders of the planets'
position errors the recordings fit as well, each with its ``errors_deg``). Every check on
reading raises a one-line ``ValueError`` naming the file and the field.
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..recordings.input_files import check_input_file, shown_path

__all__ = ["FORMAT", "VERSION", "read_baseline_report"]

FORMAT = "planetias baseline report"
VERSION = 1

#: Largest report read [bytes] (what baseline writes is a few kB).
MAX_BYTES = 2**22


def read_baseline_report(path) -> dict:
    """``{"names", "covariance", "recordings", "source", "position_branches"}`` of a baseline
    report (the branches' errors in rad).

    Raises
    ------
    FileNotFoundError
        No such file.
    ValueError
        Not a baseline report, or a field of the wrong shape (the file and field named).
    """
    shown = shown_path(path)
    check_input_file(path, "baseline.file", MAX_BYTES)
    try:
        with open(path, encoding="utf-8") as stream:
            document = json.load(stream)
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ValueError(f"{shown}: not a baseline report (not JSON: {error})") from None
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise ValueError(f"{shown}: not a baseline report (format must be {FORMAT!r})")
    if document.get("version") != VERSION:
        raise ValueError(
            f"{shown}: version={document.get('version')!r}, this planetias reads {VERSION}"
        )
    tuned = document.get("tuned")
    if not isinstance(tuned, list) or not all(
        isinstance(v, dict) and isinstance(v.get("name"), str) for v in tuned
    ):
        raise ValueError(f"{shown}: tuned must be a list of values with their names")
    names = [v["name"] for v in tuned]
    covariance = document.get("covariance_of_log_ratios")
    try:
        matrix = np.array(covariance, dtype=float).reshape(len(names), len(names))
    except (TypeError, ValueError):
        raise ValueError(
            f"{shown}: covariance_of_log_ratios must be a {len(names)} x {len(names)} "
            "matrix of numbers"
        ) from None
    if not all(math.isfinite(x) for x in matrix.ravel()):
        raise ValueError(f"{shown}: covariance_of_log_ratios holds a value that is not finite")
    recordings = [
        str(r.get("file", "")) for r in document.get("recordings", []) if isinstance(r, dict)
    ]
    branches = []
    listed = document.get("position_branches", [])
    if not isinstance(listed, list):
        raise ValueError(f"{shown}: position_branches must be a list, not {listed!r}")
    for branch in listed:
        errors = branch.get("errors_deg") if isinstance(branch, dict) else None
        if not (
            isinstance(errors, list)
            and all(isinstance(e, int | float) and not isinstance(e, bool) for e in errors)
            and all(math.isfinite(e) and abs(e) < 10.0 for e in errors)
        ):
            raise ValueError(
                f"{shown}: position_branches must hold errors_deg lists of finite numbers "
                f"below 10 deg, not {branch!r}"
            )
        branches.append(tuple(math.radians(e) for e in errors))
    return {
        "names": names,
        "covariance": matrix,
        "recordings": recordings,
        "source": shown,
        "position_branches": tuple(branches),
    }
