"""The paper's results, tier 2 (literature) and tier 3 (golden master).

Table 2 exactly; the qualitative pattern of Tables 3-4 (SER zero for the healthy set and
rising for both fault and eccentricity; the reconstructed kurtosis rising for the fault, with
or without eccentricity, and staying for the eccentricity), each claim written out here; the
numbers of Tables 3-4 against the paper's within stated bands, and the one known miss as a
strict xfail; and the shipped scenarios' numbers against ``tests/golden/paper_conditions.json``
(regenerate: ``python tests/golden/regenerate.py``). docs/validation.md records the numbers.
"""

import json
import sys
from pathlib import Path

import pytest

from planetias.model.orders import characteristic_orders
from planetias.scenarios.reports.paper_report import PAPER_TABLE_3, PAPER_TABLE_4

GOLDEN = Path(__file__).resolve().parent / "golden"
sys.path.insert(0, str(GOLDEN))
from regenerate import compute  # noqa: E402


def test_table_2_exactly():
    o = characteristic_orders(21, 31, 84, 3)
    assert (o.carrier, o.sun, o.mesh, o.sun_relative, o.sun_fault) == (1, 5, 84, 4, 12)
    sun = o.to_dict("sun")
    assert (sun["carrier"], sun["sun"], sun["mesh"], sun["sun_relative"], sun["sun_fault"]) == (
        0.2,
        1.0,
        16.8,
        0.8,
        2.4,
    )


@pytest.fixture(scope="module")
def computed():
    return compute()


@pytest.mark.slow
def test_the_papers_pattern_holds(computed):
    """Section 5.2's claims, each against a number (not the report's own pattern checks).

    The healthy set's reconstruction is numerical residue (its rms is 1e-5 of the raw one),
    so the reconstructed kurtoses are compared with a Gaussian's 3, not with it.
    """
    h, f = computed["healthy"], computed["sun_fault"]
    e, b = computed["sun_eccentricity"], computed["sun_fault_eccentricity"]
    assert h["reconstructed_rms_ratio"] < 1e-4
    assert max(h["ser"]) < 1e-4  # Table 4: zero for the healthy set (measured 4e-6)
    assert min(f["ser"]) > 0.1 and min(b["ser"]) > 0.1  # the fault raises every SER
    assert min(e["ser"]) > 0.01  # and so does the eccentricity: SER cannot tell them apart
    for faulty in (f, b):  # Table 3: the fault's jitters raise the reconstructed kurtosis
        assert faulty["kurtosis_reconstructed"] > 3.0 + 1.5
        assert faulty["kurtosis_reconstructed"] > e["kurtosis_reconstructed"] + 1.5
    assert abs(e["kurtosis_reconstructed"] - 3.0) < 1.0  # and the eccentricity's does not


@pytest.mark.slow
def test_table_3_within_the_stated_bands(computed):
    """Raw kurtosis: all four near-Gaussian, within 0.7 of the paper's (ours 2.91-3.25, the
    paper's 3.34-3.54). Reconstructed: the eccentricity's within 0.1 of the paper's 3.46; the
    fault's above the paper's, by at most 2.5 (9.14 and 8.41 against 6.87 and 6.23: the
    fault size is assumed, docs/validation.md section 2)."""
    for name, (raw, _) in PAPER_TABLE_3.items():
        assert computed[name]["kurtosis_raw"] == pytest.approx(raw, abs=0.7), name
    ecc = computed["sun_eccentricity"]["kurtosis_reconstructed"]
    assert ecc == pytest.approx(PAPER_TABLE_3["sun_eccentricity"][1], abs=0.1)
    for name in ("sun_fault", "sun_fault_eccentricity"):
        excess = computed[name]["kurtosis_reconstructed"] - PAPER_TABLE_3[name][1]
        assert 0.0 < excess < 2.5, (name, excess)


@pytest.mark.slow
def test_table_4_within_the_stated_bands(computed):
    """The cells the simulation matches: the healthy zeros; the eccentricity's 1x within 25 %
    (0.110 against 0.094, by the choice of depth); the 2x SER of the fault with and without
    eccentricity within 15 % (0.94 and 0.97 against 1.044 and 1.053)."""
    assert max(computed["healthy"]["ser"]) < 1e-4
    assert computed["sun_eccentricity"]["ser"][0] == pytest.approx(
        PAPER_TABLE_4["sun_eccentricity"][0], rel=0.25
    )
    for name in ("sun_fault", "sun_fault_eccentricity"):
        assert computed[name]["ser"][1] == pytest.approx(PAPER_TABLE_4[name][1], rel=0.15)


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="known miss (docs/validation.md section 2): Table 4's fault SER grows from 1x to "
    "3x (0.184, 1.044, 1.661); ours falls (1.61, 0.94, 0.27), pointing to a stiffness series "
    "with less content around the 2nd-3rd mesh harmonics than the paper's",
)
def test_table_4_fault_ser_grows_with_the_mesh_harmonic(computed):
    for name in ("sun_fault", "sun_fault_eccentricity"):
        first, second, third = computed[name]["ser"]
        assert first < second < third, name


@pytest.mark.slow
def test_golden_master(computed):
    """The shipped scenarios' numbers, to 1e-4, where the physics sets them.

    What the simulator's own error sets is not a golden number: CVODES is adaptive, and the
    same code on another machine (an AMD EPYC, December 2026, against the machine the file
    was written on) moved the healthy record's lines at the fault orders, which are zero in
    the physics, from 4e-10 to 8e-10 rad/s, its SER by 6-9 %, its reconstruction's rms by
    18 % and that residue's kurtosis from 2.27 to 2.64, while the other numbers moved by at
    most 2.5e-5 of themselves, but for the eccentricity's reconstructed kurtosis (2.7e-4) and
    its line at order 24, 3.4e-7 rad/s off by 2.4e-10 (the residue) (measured). So the
    healthy record's residue is bounded in ``test_the_papers_pattern_holds``, not compared
    here; a line's amplitude is compared to 1e-8 of the peak-to-peak IAS (2e-9 rad/s, five
    times that residue) or 1e-4 of itself; and the reconstructed kurtosis, a fourth moment of
    a reconstruction 4e-3 of the raw rms, to 1e-3 (the eccentricity's moved 2.7e-4)."""
    golden = json.loads((GOLDEN / "paper_conditions.json").read_text())
    for name, expected in golden.items():
        got = computed[name]
        residue = name == "healthy"
        for key in ("kurtosis_raw", "carrier_ias_peak_to_peak"):
            assert got[key] == pytest.approx(expected[key], rel=1e-4), (name, key)
        if not residue:
            assert got["kurtosis_reconstructed"] == pytest.approx(
                expected["kurtosis_reconstructed"], rel=1e-3
            ), name
            assert got["ser"] == pytest.approx(expected["ser"], rel=1e-4), name
        floor = 1e-8 * expected["carrier_ias_peak_to_peak"]
        for order, amplitude in expected["amplitude_at_order"].items():
            if residue and amplitude < floor:
                continue  # zero in the physics: the residue (above)
            assert got["amplitude_at_order"][order] == pytest.approx(
                amplitude, rel=1e-4, abs=floor
            ), (name, order)
