"""The paper's Sections 4-5 recomputed end to end on the four shipped scenarios.

Table 2 (characteristic orders), Table 3 (kurtosis of the raw and reconstructed IAS) and
Table 4 (SER at 1x-3x the meshing order) beside the paper's values, the qualitative pattern
the paper claims, and the figures (Figs. 2-4, 7-12).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["CONDITIONS", "PAPER_TABLE_3", "PAPER_TABLE_4", "PaperCase", "pattern_checks"]

CONDITIONS = ("healthy", "sun_fault", "sun_eccentricity", "sun_fault_eccentricity")
TITLES = {
    "healthy": "(a) healthy gear",
    "sun_fault": "(b) sun gear localized fault",
    "sun_eccentricity": "(c) sun gear eccentricity",
    "sun_fault_eccentricity": "(d) sun gear localized fault with eccentricity",
}
# Table 3: kurtosis of the raw and of the reconstructed simulated IAS.
PAPER_TABLE_3 = {
    "healthy": (3.34, 3.36),
    "sun_fault": (3.52, 6.87),
    "sun_eccentricity": (3.50, 3.46),
    "sun_fault_eccentricity": (3.54, 6.23),
}
# Table 4: SER at 1x, 2x, 3x the meshing order.
PAPER_TABLE_4 = {
    "healthy": (0.0, 0.0, 0.0),
    "sun_fault": (0.184, 1.044, 1.661),
    "sun_eccentricity": (0.094, 0.671, 0.542),
    "sun_fault_eccentricity": (0.207, 1.053, 2.137),
}
# Table 2: (carrier reference, sun reference).
PAPER_TABLE_2 = {
    "carrier": (1, 0.2),
    "sun": (5, 1),
    "mesh": (84, 16.8),
    "sun_relative": (4, 0.8),
    "sun_fault": (12, 2.4),
}
TABLE_2_LABELS = {
    "carrier": "Rotation order of the carrier (O_c)",
    "sun": "Rotation order of the sun gear (O_s)",
    "mesh": "Meshing order (O_m)",
    "sun_relative": "Sun relative to the carrier (O_s - O_c)",
    "sun_fault": "Sun gear abnormal order (O_as)",
}
# Below this rms ratio the reconstruction is the integrator's numerical residue.
RESIDUE_RMS_RATIO = 1e-4
# An SER below this is zero to the simulation's accuracy: the periodic orbit is found to the
# period map's integration error, about 1e-6 of the state, and a sideband of that size over a
# mesh line of 1e-3 of the IAS reads as an SER of order 1e-5 to 1e-6.
SER_ZERO = 1e-4
FAULT_KURTOSIS_RISE = 1.5


@dataclass(frozen=True)
class PaperCase:
    """One condition's simulation and analysis."""

    name: str
    run: object
    analysis: object

    @property
    def reconstructed_rms_ratio(self) -> float:
        """rms of the reconstruction over rms of the raw IAS fluctuation [-]."""
        raw = self.run.solution.carrier_ias_fluctuation
        rebuilt = self.analysis.reconstruction.signal
        return float(np.sqrt(np.mean(rebuilt**2)) / np.sqrt(np.mean(raw**2)))

    def entry(self) -> dict:
        """The summary.json entry of this condition."""
        ser = [None if math.isnan(v) else float(v) for v in self.analysis.ser.values]
        return {
            "kurtosis_raw": float(self.analysis.kurtosis_raw),
            "kurtosis_reconstructed": float(self.analysis.kurtosis_reconstructed),
            "ser": ser,
            "reconstructed_rms_ratio": self.reconstructed_rms_ratio,
            "floquet_max_abs": self.run.solution.orbit.max_multiplier,
            "carrier_ias_peak_to_peak_rad_per_s": float(np.ptp(self.run.solution.carrier_ias)),
            "paper_kurtosis": list(PAPER_TABLE_3[self.name]),
            "paper_ser": list(PAPER_TABLE_4[self.name]),
        }


def pattern_checks(entries: dict) -> dict:
    """The paper's qualitative claims, each True or False with the numbers behind it."""
    h, f = entries["healthy"], entries["sun_fault"]
    e, b = entries["sun_eccentricity"], entries["sun_fault_eccentricity"]
    base = h["kurtosis_reconstructed"]
    if h["reconstructed_rms_ratio"] < RESIDUE_RMS_RATIO:
        base = 3.0  # the healthy reconstruction is numerical residue: compare with Gaussian
    checks = {
        "ser_zero_for_healthy": all((v or 0.0) < SER_ZERO for v in h["ser"]),
        "ser_rises_for_fault": all((v or 0.0) > 100 * SER_ZERO for v in f["ser"]),
        "ser_rises_for_eccentricity": all((v or 0.0) > 100 * SER_ZERO for v in e["ser"]),
        "reconstructed_kurtosis_rises_for_fault": f["kurtosis_reconstructed"]
        > base + FAULT_KURTOSIS_RISE,
        "reconstructed_kurtosis_rises_for_fault_with_eccentricity": b["kurtosis_reconstructed"]
        > base + FAULT_KURTOSIS_RISE,
        "reconstructed_kurtosis_stays_for_eccentricity": abs(e["kurtosis_reconstructed"] - base)
        < 1.0,
    }
    checks["reference_kurtosis"] = base
    checks["all_hold"] = all(v for k, v in checks.items() if k != "reference_kurtosis")
    return checks


def _row(values) -> str:
    return "| " + " | ".join(values) + " |"


def markdown_report(cases: dict, orders, figures: list[str], scenario_notes: str) -> str:
    """The report: tables beside the paper's values, the pattern, the figures."""
    entries = {name: case.entry() for name, case in cases.items()}
    checks = pattern_checks(entries)
    lines = [
        "# The paper's Sections 4-5 recomputed",
        "",
        "Four simulations of the Table 1 planetary set (900 r/min, 75 N m) with the "
        "scenarios shipped in `scenarios/paper/`, analysed with the paper's abnormal-preserving "
        "reconstruction (Eqs. 18-20), Pearson kurtosis and the SER (Eq. 21).",
        "",
        scenario_notes,
        "",
        "## Table 2: characteristic orders",
        "",
        _row(["item", "carrier ref.", "paper", "sun ref.", "paper"]),
        _row(["---"] * 5),
    ]
    carrier, sun = orders.to_dict("carrier"), orders.to_dict("sun")
    for key, label in TABLE_2_LABELS.items():
        pc, ps = PAPER_TABLE_2[key]
        lines.append(_row([label, f"{carrier[key]:g}", f"{pc:g}", f"{sun[key]:g}", f"{ps:g}"]))
    lines += _table_3(entries)
    lines += _table_4(entries)
    lines += _pattern(checks)
    lines += [
        "",
        f"All claims hold: {'yes' if checks['all_hold'] else '**no**'} (reference kurtosis "
        f"{checks['reference_kurtosis']:.2f}).",
        "",
        "## Why the numbers differ from the paper's",
        "",
        "- The paper does not give the face width, the shaft dimensions, the damping ratios, "
        "the planet-pin stiffness k_pi, the fault's size or the eccentricity's depth; the "
        "shipped scenarios state each assumption beside its value. The kurtosis and SER "
        "scale with all of them.",
        "- The paper does not say how many sidebands its SER sums; here M = 6 per side "
        "(the usual definition). Its Table 4 grows from 1x to 3x, ours falls: the sidebands "
        "around the higher mesh harmonics depend on how the stiffness's Fourier series "
        "(15 harmonics here, unstated in the paper) carries the faulty tooth's short drop.",
        "- Eqs. 1-4 as printed flutter for stiff planet pins (k_pi above about 1.2e8 N/m); the "
        "scenarios use 1e7 N/m, so the literal model's response depends on an unphysically "
        "soft pin (docs/tutorial-torque-balance.md).",
        "- The three equally spaced planets cancel an eccentricity's stiffness modulation to "
        "second order in the carrier, so a visible eccentricity SER needs a deep modulation "
        "(depth 0.5 here).",
        "",
    ]
    if figures:
        lines += ["## Figures", ""]
        for path in figures:
            lines.append(f"![{path}]({path})")
            lines.append("")
    return "\n".join(lines)


def _table_3(entries: dict) -> list[str]:
    """Table 3's rows: kurtosis beside the paper's."""
    lines = [
        "",
        "## Table 3: kurtosis of the raw and the reconstructed carrier IAS",
        "",
        _row(
            [
                "condition",
                "raw",
                "paper",
                "difference",
                "reconstructed",
                "paper",
                "difference",
                "reconstruction rms / raw",
            ]
        ),
        _row(["---"] * 8),
    ]
    for name, entry in entries.items():
        pr, pc = PAPER_TABLE_3[name]
        lines.append(
            _row(
                [
                    TITLES[name],
                    f"{entry['kurtosis_raw']:.2f}",
                    f"{pr:.2f}",
                    f"{entry['kurtosis_raw'] - pr:+.2f}",
                    f"{entry['kurtosis_reconstructed']:.2f}",
                    f"{pc:.2f}",
                    f"{entry['kurtosis_reconstructed'] - pc:+.2f}",
                    f"{entry['reconstructed_rms_ratio']:.2e}",
                ]
            )
        )
    return lines


def _table_4(entries: dict) -> list[str]:
    """Table 4's rows: the SER beside the paper's (with the healthy set's note before it)."""
    lines = [
        "",
        "The healthy set's three planets mesh in phase, so its IAS holds only mesh harmonics: "
        "its reconstruction is the integrator's numerical residue (rms ratio above), whose "
        "kurtosis means nothing. The paper's 3.36 suggests noise in its healthy signal.",
        "",
        "## Table 4: SER at the meshing harmonics",
        "",
        "Each cell: ours, the paper's, and ours minus the paper's.",
        "",
        _row(["condition", "1x", "2x", "3x"]),
        _row(["---"] * 4),
    ]
    for name, entry in entries.items():
        cells = [TITLES[name]]
        for ours, theirs in zip(entry["ser"], PAPER_TABLE_4[name], strict=True):
            if ours is None:
                cells.append(f"n/a ({theirs:.3f})")
            else:
                cells.append(f"{ours:.3f} ({theirs:.3f}, {ours - theirs:+.3f})")
        lines.append(_row(cells))
    return lines


def _pattern(checks: dict) -> list[str]:
    """The paper's pattern: each claim and whether it holds."""
    lines = [
        "",
        "## The paper's pattern",
        "",
        _row(["claim", "holds"]),
        _row(["---", "---"]),
    ]
    for key, value in checks.items():
        if key in {"reference_kurtosis", "all_hold"}:
            continue
        lines.append(_row([key.replace("_", " "), "yes" if value else "**no**"]))
    return lines
