"""``planetias orders``: Table 2 exactly, and the formulas for other gear sets."""

from __future__ import annotations

import json
from fractions import Fraction

import pytest

from planetias.cli import main
from planetias.model.orders import ORDER_KEYS

TABLE_2 = {  # the paper's Table 2: (carrier reference, sun reference)
    "carrier": (1, 0.2),
    "sun": (5, 1),
    "mesh": (84, 16.8),
    "sun_relative": (4, 0.8),
    "sun_fault": (12, 2.4),
}


def orders_json(capsys, *extra: str) -> dict:
    assert main(["orders", "paper/healthy", "--json", *extra]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    return json.loads(out)


def test_table_2_exactly(capsys):
    report = orders_json(capsys)
    assert set(ORDER_KEYS) <= set(report)
    assert set(ORDER_KEYS) <= set(report["per_sun_revolution"])
    for key, (per_carrier, per_sun) in TABLE_2.items():
        assert round(report[key], 12) == per_carrier, key
        assert round(report["per_sun_revolution"][key], 12) == per_sun, key
    assert report["reference"] == "carrier"
    assert report["gearset"] == {
        "sun_teeth": 21,
        "planet_teeth": 31,
        "ring_teeth": 84,
        "planets": 3,
    }


def expected_orders(zs: int, zp: int, zr: int, n: int) -> dict[str, Fraction]:
    """Eqs. 15-17 and the fault orders, per carrier revolution."""
    return {
        "carrier": Fraction(1),
        "sun": 1 + Fraction(zr, zs),
        "sun_relative": Fraction(zr, zs),
        "planet_relative": Fraction(zr, zp),
        "planet_absolute": abs(1 - Fraction(zr, zp)),
        "mesh": Fraction(zr),
        "sun_fault": n * Fraction(zr, zs),
        "planet_fault": Fraction(zr, zp),
        "ring_fault": Fraction(n),
    }


@pytest.mark.parametrize(
    ("zs", "zp", "zr", "n"),
    [(21, 31, 84, 3), (19, 32, 83, 3), (24, 30, 84, 3), (20, 22, 64, 4), (25, 20, 65, 5)],
)
def test_orders_of_other_gear_sets_follow_the_formulas(zs, zp, zr, n, capsys):
    report = orders_json(
        capsys,
        *("--set", f"gearset.teeth.sun={zs}"),
        *("--set", f"gearset.teeth.planet={zp}"),
        *("--set", f"gearset.teeth.ring={zr}"),
        *("--set", f"gearset.planets={n}"),
    )
    expected = expected_orders(zs, zp, zr, n)
    sun = expected["sun"]
    for key, value in expected.items():
        assert report[key] == pytest.approx(float(value), rel=1e-15), key
        assert report["per_sun_revolution"][key] == pytest.approx(float(value / sun), rel=1e-15)
        assert Fraction(report["exact_per_carrier_revolution"][key]) == value, key
    # The mesh order is the same seen from every member (Eq. 16).
    assert report["mesh"] == pytest.approx(zs * report["sun_relative"])
    assert report["mesh"] == pytest.approx(zp * report["planet_relative"])


def test_text_table_has_both_references(capsys):
    assert main(["orders", "paper/healthy"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(
        "Characteristic orders of paper/healthy: Zs = 21, Zp = 31, Zr = 84, N = 3"
    )
    assert "carrier ref." in out and "sun ref." in out
    rows = {line.split("  ")[0]: line.split() for line in out.splitlines()}
    assert rows["meshing"][-3:] == ["84", "16.8", "84"]
    assert rows["sun rotation relative to the carrier"][-3:] == ["4", "0.8", "4"]
    assert rows["sun abnormal: tooth fault / eccentricity"][-3:] == ["12", "2.4", "12"]
