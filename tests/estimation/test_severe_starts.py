"""The severe starts' rule (estimation/severe_faults.py) on a stand-in ladder: when they are
tried, which tooth they pick, which parameters they set for each gear, and which fit is kept.

Tier 1 (invariants), without a model: the stand-in's chi-square is a hand-written function of
the start's values, so what the rule picks can be said beforehand. The end-to-end test on a
recording is test_severe_fault.py.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

import pytest

from planetias.estimation.candidates import Start
from planetias.estimation.severe_faults import SEVERE_LOSS, severe_fault_start, the_better_fit

DOF = 100


@dataclass(frozen=True)
class Fit:
    """What the rule reads of a candidate fit."""

    chi_square: float
    converged: bool = True
    dof: int = DOF
    unknowns: tuple = ("load_torque",)
    values: dict = field(
        default_factory=lambda: {
            "input_speed": 94.0,
            "load_torque": 80.0,
            "mesh_damping_ratio": 0.09,
        }
    )
    starts: tuple = ({"start": "screen"},)
    iterations: int = 10
    seconds: float = 1.0


fit = Fit


class StandIn:
    """A ladder whose residuals' chi-square is ``score(values)``; it records what it saw."""

    def __init__(self, score, reference=None):
        self.settings = SimpleNamespace(adequacy_threshold=1.5)
        self.reference = reference or {}
        self.score = score
        self.seen = []

    def residuals(self, unknowns, values):
        self.seen.append(dict(values))
        return SimpleNamespace(
            problem=SimpleNamespace(theta_of=lambda v: v),
            chi_square=lambda theta: self.score(theta),
        )


def sun_score(values):
    """Lowest at tooth 4 and at the scenario's load of 75 N m."""
    return 1e3 * (1 + abs(values["fault_tooth"] - 4)) + abs(values["load_torque"] - 75.0)


def test_nothing_is_tried_where_a_candidate_explains_the_recording():
    ladder = StandIn(sun_score)
    unexplained, healthy = fit(50 * DOF), fit(60 * DOF)
    # residual 1.1 times the noise: explained (an eccentricity a fault alone cannot fit)
    start, note = severe_fault_start(ladder, unexplained, healthy, range(7), Start,
                                     others=(fit(1.21 * DOF),))  # fmt: skip
    assert (start, note) == (None, None) and not ladder.seen
    # nor where the fault fit itself explains it
    assert severe_fault_start(ladder, fit(DOF), healthy, range(7), Start) == (None, None)
    # 1.73 times the noise, or a fit that did not converge, explains nothing
    for other in (fit(3.0 * DOF), fit(DOF, converged=False)):
        start, _ = severe_fault_start(
            ladder, unexplained, healthy, range(7), Start, others=(other,)
        )
        assert start is not None


def test_the_best_tooth_starts_at_the_severe_loss_from_the_better_operating_point():
    ladder = StandIn(sun_score, reference={"load_torque": 75.0, "fault_tooth": 2.0})
    start, note = severe_fault_start(ladder, fit(50e3), fit(60e3), range(7), Start)
    assert start.tooth == 4
    assert start.values["fault_tooth"] == 4.0 and start.values["stiffness_loss"] == SEVERE_LOSS
    assert start.values["load_torque"] == 75.0  # the scenario's operating point scored lower
    assert start.values["input_speed"] == 94.0  # the healthy fit's, where the scenario is silent
    assert len(ladder.seen) == 14  # 7 teeth at two operating points
    assert "tooth 4 at a loss of 0.95 starts at 1000" in note and "chi-square 5e+04" in note


def test_no_start_where_no_tooth_beats_the_fault_fit():
    ladder = StandIn(sun_score)
    start, note = severe_fault_start(ladder, fit(900.0), fit(60e3), range(7), Start)
    assert start is None and "no tooth" in note and "900" in note


@pytest.mark.parametrize(
    ("gear", "teeth", "loss", "placed"),
    [
        ("ring", range(28), "ring_fault_loss", {"ring_fault_tooth": 10.0}),
        (
            "planet",
            [(i, t) for i in range(3) for t in range(31)],
            "planet_fault_loss",
            {"planet_fault_tooth": 5.0, "planet_fault_planet": 1.0},
        ),
    ],
)
def test_each_gear_sets_its_own_tooth_and_loss(gear, teeth, loss, placed):
    def score(values):
        return sum(abs(values.get(k, -99.0) - v) for k, v in placed.items()) + 1.0

    ladder = StandIn(score)
    start, _ = severe_fault_start(ladder, fit(50e3), fit(60e3), teeth, Start, gear)
    assert start.values[loss] == SEVERE_LOSS
    for name, value in placed.items():
        assert start.values[name] == value
    assert "stiffness_loss" not in start.values and "fault_tooth" not in start.values
    assert len(ladder.seen) == len(list(teeth))  # no scenario operating point: one base


def test_a_scenario_that_agrees_with_the_healthy_fit_is_not_predicted_twice():
    healthy = fit(60e3)
    ladder = StandIn(sun_score, reference=dict(healthy.values))
    severe_fault_start(ladder, fit(50e3), healthy, range(7), Start)
    assert len(ladder.seen) == 7


def test_a_refit_is_kept_only_where_it_converged_lower():
    fault = fit(500.0)
    assert the_better_fit(fault, fit(400.0, converged=False)) is fault
    assert the_better_fit(fault, fit(600.0)) is fault
    kept = the_better_fit(fault, fit(400.0, starts=({"start": "severe"},)))
    assert kept.chi_square == 400.0
    assert len(kept.starts) == 2 and kept.iterations == 20 and kept.seconds == 2.0
