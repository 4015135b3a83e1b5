"""A ring's and a planet's tooth fault among the candidates (estimation/ring_candidates.py,
estimation/planet_candidates.py).

Recordings by the recorder (CVODES at the scenario's tolerances, the encoder's crossings and
artefacts), values nobody tuned to; the fit is the collocation's over the ring's period."""

import dataclasses

import numpy as np
import pytest

import planetias
from planetias.estimation import IdentificationSettings, MeasuredIAS
from planetias.estimation.planet_candidates import paired_scatter_noise, scatter_excess
from planetias.estimation.ring_candidates import ring_tooth_classes
from planetias.model.parameters import PlanetaryGearSet

BENCH_ENCODER = {
    "simulation.carrier_revolutions": 10,
    "encoder.ias_noise_rad_per_s": 0.002,
    "encoder.timing_jitter_ns": 10,
}


def _gearset(**changes):
    return dataclasses.replace(
        planetias.load_scenario("paper/healthy").parameters.gearset, **changes
    )


def test_ring_tooth_classes_follow_the_planets_that_meet_each_tooth():
    table1 = _gearset()
    assert isinstance(table1, PlanetaryGearSet)
    # three identical planets 120 deg apart on 84 ring teeth: tooth k and k + 28 are met alike
    assert ring_tooth_classes(table1, symmetric=True) == 28
    # planets that differ (position errors, pins): every tooth is its own
    assert ring_tooth_classes(table1, symmetric=False) == 84


def test_fault_gears_are_validated():
    assert IdentificationSettings().fault_gears == ("sun", "ring", "planet")
    assert IdentificationSettings(fault_gears=["sun"]).fault_gears == ("sun",)
    for bad in (("ring",), ("sun", "moon"), "sun", None):
        with pytest.raises(ValueError, match="fault_gears"):
            IdentificationSettings(fault_gears=bad)


def test_tooth_scores_refuse_a_gear_they_do_not_know():
    from planetias.estimation.starts import tooth_scores

    with pytest.raises(ValueError, match="moon"):
        tooth_scores(_FakeResiduals(), None, None, range(3), gear="moon")


class _FakeResiduals:
    class problem:
        @staticmethod
        def model_parameters(theta):
            return [0.0], 0.0, 0.0

    class prediction:
        model = type("M", (), {"excitation": None})


def _recording_starts(monkeypatch, ladder, candidate) -> dict:
    """The values of the starts ``ladder`` gives ``candidate``'s fit, as it runs."""
    started = {}
    run = ladder.run

    def recording_run(self, name, starts):
        if name == candidate:
            started.setdefault("values", [dict(st.values) for st in starts])
        return run(self, name, starts)

    monkeypatch.setattr(ladder, "run", recording_run)
    return started


def _assert_started_on_the_branch_it_ended(started, fitted, planets=3):
    """Each start's eccentricity nearer the end's phase than any other branch (branches
    ``360/N`` deg apart); without the branch choice these records start 119 and 155 deg off."""
    end = np.angle(fitted["eccentricity_a"] + 1j * fitted["eccentricity_b"], deg=True)
    for values in started["values"]:
        begin = np.angle(values["eccentricity_a"] + 1j * values["eccentricity_b"], deg=True)
        assert abs((begin - end + 180.0) % 360.0 - 180.0) < 180.0 / planets


@pytest.mark.slow
def test_a_ring_fault_beside_an_eccentricity_is_both_at_the_ring(monkeypatch):
    """Also: the joint fit starts on the eccentricity's phase branch it ends on (the ring
    tooth is a representative of its class; estimation/beside_starts.py)."""
    from planetias.estimation.ring_candidates import RingLadder

    started = _recording_starts(monkeypatch, RingLadder, "ring fault and eccentricity")
    over = dict(
        BENCH_ENCODER,
        **{
            "condition.ring_fault.stiffness_loss": 0.22,
            "condition.ring_fault.tooth": 47,
            "condition.sun_eccentricity.model": "modulation",
            "condition.sun_eccentricity.depth": 0.45,
            "condition.sun_eccentricity.phase_deg": 23.0,
        },
    )
    recording = planetias.record(planetias.load_scenario("paper/ring_fault", over), seed=11)
    doc = planetias.identify(recording, "paper/healthy").to_dict()
    assert doc["verdict"] == "both"
    assert doc["fault_location"] == "ring"
    assert doc["best_candidate"] == "ring fault and eccentricity"
    loss = doc["tooth_stiffness_loss"]
    assert abs(loss["value"] - 0.22) < 0.02
    assert loss["ci95"][0] <= 0.22 <= loss["ci95"][1]
    assert doc["fault_tooth"] == 47 % 28
    assert abs(doc["eccentricity_depth"]["value"] - 0.45) < 0.02
    assert abs(doc["eccentricity_phase_deg"]["value"] - 23.0) < 2.0
    assert doc["adequacy"]["adequate"]
    _assert_started_on_the_branch_it_ended(
        started, doc["fits"]["ring fault and eccentricity"]["values"]
    )
    # the sun's candidates were compared on the same observation and lost by far
    by_name = {e["candidate"]: e["delta_bic"] for e in doc["evidence"]}
    assert min(by_name[n] for n in ("healthy", "localized fault", "eccentricity", "both")) > 100


@pytest.mark.slow
def test_a_sun_fault_stays_at_the_sun_with_the_ring_candidates_on():
    over = dict(
        BENCH_ENCODER,
        **{"condition.sun_fault.stiffness_loss": 0.18, "condition.sun_fault.tooth": 4},
    )
    recording = planetias.record(planetias.load_scenario("paper/sun_fault", over), seed=12)
    doc = planetias.identify(recording, "paper/healthy").to_dict()
    assert doc["verdict"] == "localized fault"
    assert doc["fault_location"] == "sun"
    assert doc["fault_gear"] == "sun"
    assert abs(doc["tooth_stiffness_loss"]["value"] - 0.18) < 0.02


def _ringing(cycles):
    """A tooth's pulse as the carrier rings after it, decaying over 3 mesh cycles: 10 mrad/s
    at its peak, 1.6 mrad/s rms (the recording of a 0.3 loss on the paper's set holds about
    4 mrad/s rms at the planet's period: docs/validation.md 10.7)."""
    return 10e-3 * np.exp(-cycles / 3.0) * np.cos(2.0 * np.pi * cycles)


def _record(signal, lines=25_000, seed=3):
    rng = np.random.default_rng(seed)
    k = np.arange(lines)
    speed = 19.0 + 2e-3 * rng.standard_normal(lines) + signal(k)
    return MeasuredIAS(speed, 2 + k, 2500, "synthetic")


@pytest.mark.parametrize(
    ("name", "signal", "planet_periodic"),
    [
        ("noise alone", lambda k: 0.0 * k, False),
        ("a sun-periodic pulse", lambda k: 4e-3 * (k % 625 < 20), False),
        ("a ring-periodic pulse", lambda k: 4e-3 * (k % 2500 < 20), False),
        ("the encoder's line pattern", lambda k: 2e-3 * np.sin(0.37 * (k % 2500) ** 1.3), False),
        ("a planet tooth's ringing", lambda k: _ringing(np.mod(k * 84 / 2500, 31)), True),
    ],
)
def test_the_planet_gate_fires_on_planet_periodic_signals_only(name, signal, planet_periodic):
    ratio, threshold = scatter_excess(_record(signal), 19375, 625)
    assert (ratio > threshold) == planet_periodic, (name, ratio, threshold)


def test_the_noise_over_the_planets_period_ignores_what_repeats_over_it():
    planet = _record(lambda k: _ringing(np.mod(k * 84 / 2500, 31)))
    average = planet.periodic_average(19375)
    assert abs(paired_scatter_noise(planet, average) / 2e-3 - 1.0) < 0.05


def test_a_healthy_orbit_over_the_planet_period_is_the_sun_s_repeated(identifier):
    """The planet's tooth scores start from the healthy fit's residual and Jacobian over the
    planet's period: the sun's prediction repeated, checked against the planet period's own
    grid (another discretisation, read by its collocation polynomials). A record shorter
    than the period, as the shipped 5-turn scenario's, weighs the phases it holds."""
    from planetias.estimation.fit import PeriodicResiduals
    from planetias.estimation.period_prediction import RepeatedPrediction
    from planetias.estimation.planet_candidates import PlanetLadder

    data = _record(lambda k: 1e-3 * np.cos(2 * np.pi * k * 12 / 2500), lines=12_500)
    ladder = PlanetLadder(identifier, data, 2e-3, 0.0)
    values = identifier.reference(data)
    res = ladder.residuals(identifier.settings.nuisance, values)
    theta = res.problem.theta_of(values)
    repeated = PeriodicResiduals(
        res.problem, RepeatedPrediction(identifier.prediction, ladder.lines),
        ladder.average, ladder.noise, ladder.floor,
    )  # fmt: skip
    held = ladder.average.counts > 0
    assert np.count_nonzero(held) == 12_500 and ladder.average.observed == 12_500
    grid, tiled = res.jacobian(theta), repeated.jacobian(theta)
    assert not np.any(grid[~held]) and not np.any(tiled[~held])
    scale = np.max(np.abs(grid), axis=0)
    assert np.all(np.max(np.abs(tiled - grid), axis=0) < 1e-5 * scale)
    r_grid, r_tiled = res.residuals(theta), repeated.residuals(theta)
    assert np.max(np.abs(r_tiled - r_grid)) < 1e-5 * np.max(np.abs(r_grid))  # 3.1e-6
    # (measured: columns 0.9-5.5e-6 apart; a phase shift of one line puts them 0.9-2 apart)


def test_a_planet_candidate_that_cannot_be_built_is_said_not_raised(identifier, monkeypatch):
    """Where the planet's ladder cannot be had (its noise, or a planet period's grid that
    does not resolve), identify goes on with the other gears and says why."""
    from planetias.estimation import planet_candidates

    def refuse(*args, **kwargs):
        raise ValueError("the planet period's grid did not resolve this model's IAS")

    monkeypatch.setattr(planet_candidates, "PlanetLadder", refuse)
    planet = _record(lambda k: _ringing(np.mod(k * 84 / 2500, 31)))
    notes = {}
    assert planet_candidates.planet_outcome(identifier, planet, {}, 2e-3, 0.0, notes) is None
    assert notes["planet_candidates"] == (
        "not fitted: the planet period's grid did not resolve this model's IAS"
    )


@pytest.mark.slow
def test_the_shipped_planet_fault_as_recorded_is_found_at_the_planet():
    """The shipped scenario's 5 turns are shorter than the planet's period (7.75 turns): no
    phase of it repeats, so the record's own average is fitted, with the sun period's
    scatter for the noise. Before, the planet's candidate was not fitted and this record
    read a 0.02 loss on a ring tooth at 1.42 times the noise (a held-out draw)."""
    over = {
        "encoder.ias_noise_rad_per_s": 0.0025,
        "encoder.timing_jitter_ns": 6,
        "condition.planet_fault.planet": 2,
        "condition.planet_fault.tooth": 19,
        "condition.planet_fault.stiffness_loss": 0.23,
    }
    scenario = planetias.load_scenario("paper/planet_fault", over)
    assert scenario.simulation.carrier_revolutions == 5.0  # as shipped (Fig. 9's length)
    doc = planetias.identify(planetias.record(scenario, seed=23), "paper/healthy").to_dict()
    assert doc["verdict"] == "localized fault"
    assert doc["fault_location"] == "planet"
    assert doc["fault_tooth"] == 19  # counted on whichever planet (a symmetric carrier)
    loss = doc["tooth_stiffness_loss"]
    assert abs(loss["value"] - 0.23) < 0.03
    assert loss["ci95"][0] <= 0.23 <= loss["ci95"][1]
    assert "too short to test" in doc["identification_notes"]["planet_candidates"]


@pytest.mark.slow
def test_a_planet_fault_beside_an_eccentricity_is_both_at_the_planet(monkeypatch):
    """Also: the joint fit starts on the eccentricity's phase branch it ends on. The sun's
    fit tells the phase modulo 120 deg only, and beside planet 0's tooth (the carrier cannot
    tell which planet) the branches differ; on this record the sun's branch is 120 deg off."""
    from planetias.estimation.planet_candidates import PlanetLadder

    started = _recording_starts(monkeypatch, PlanetLadder, "planet fault and eccentricity")
    over = dict(
        BENCH_ENCODER,
        **{
            "condition.planet_fault.stiffness_loss": 0.24,
            "condition.planet_fault.tooth": 17,
            "condition.planet_fault.planet": 2,
            "condition.sun_eccentricity.model": "modulation",
            "condition.sun_eccentricity.depth": 0.5,
            "condition.sun_eccentricity.phase_deg": 71.0,
        },
    )
    recording = planetias.record(planetias.load_scenario("paper/planet_fault", over), seed=13)
    doc = planetias.identify(recording, "paper/healthy").to_dict()
    assert doc["verdict"] == "both"
    assert doc["fault_location"] == "planet"
    assert doc["best_candidate"] == "planet fault and eccentricity"
    loss = doc["tooth_stiffness_loss"]
    assert abs(loss["value"] - 0.24) < 0.02
    assert loss["ci95"][0] <= 0.24 <= loss["ci95"][1]
    assert doc["fault_tooth"] == 17
    assert doc["fault_planet"] is None  # three identical planets: which one is not told
    assert abs(doc["eccentricity_depth"]["value"] - 0.5) < 0.02
    assert abs((doc["eccentricity_phase_deg"]["value"] - 71.0 + 60.0) % 120.0 - 60.0) < 2.0
    assert doc["adequacy"]["adequate"]
    _assert_started_on_the_branch_it_ended(
        started, doc["fits"]["planet fault and eccentricity"]["values"]
    )


@pytest.mark.slow
def test_a_baseline_s_uncertainty_widens_the_ring_s_interval(recorded):
    """Against a tuned scenario the ring's loss interval holds the tuned values'
    uncertainty, as the sun's does (estimation/baseline_fold.py): the pin stiffness, known to
    15 %, moves a tooth's signature. (The planet's fits fold it the same way, through their
    own prediction: tests/estimation/test_period_prediction.py checks its structure
    directions.)"""
    from planetias.estimation import Identifier
    from planetias.estimation.baseline_fold import TunedUncertainty

    overrides = ("condition.ring_fault.stiffness_loss=0.33",)
    data, _, _ = recorded("paper/ring_fault", overrides, noise=0.001, jitter=5e-9, seed=23)
    healthy = planetias.load_scenario("paper/healthy")
    tuned = TunedUncertainty(["planet_pin_stiffness"], [[0.15**2]], "a test's baseline")
    bare = Identifier(healthy.parameters, healthy.simulation, 2500).identify(data)
    against = Identifier(
        healthy.parameters, healthy.simulation, 2500, IdentificationSettings(), tuned
    ).identify(data)
    for result in (bare, against):
        assert result.fault_gear == "ring" and result.verdict == "localized fault"
    loss, plain = (r.estimates["tooth_stiffness_loss"] for r in (against, bare))
    assert loss.value == plain.value  # the fit is the same; only its covariance gains
    assert loss.std > 1.05 * plain.std, (loss.std, plain.std)
    assert against.baseline["report"] == "a test's baseline"
