"""Recordings to IAS by line, the period average, the problem's scaling, and bad input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from planetias.estimation import (
    ConvergenceError,
    EstimationProblem,
    IdentificationSettings,
    MeasuredIAS,
    RecordingError,
    SolverSettings,
    assess_recording,
)
from planetias.model.dynamics import PARAMETER_NAMES


def test_intervals_belong_to_the_line_that_ends_them():
    step = 2 * math.pi / 100
    times = np.arange(11) * step / 20.0  # 20 rad/s
    data = MeasuredIAS.from_pulse_times(times, 100, first_line=5)
    np.testing.assert_allclose(data.speed, 20.0)
    assert list(data.end_line) == list(range(6, 16))
    average = data.periodic_average(4)
    assert average.counts.tolist() == [2.0, 2.0, 3.0, 3.0]  # lines 6..15 modulo 4
    np.testing.assert_allclose(average.mean, 20.0)
    assert average.within_sum_of_squares == pytest.approx(0.0, abs=1e-20)


def test_a_record_shorter_than_the_period_averages_the_phases_it_reaches():
    # lines 6..8 of a 10-line period, 2, 3 and 4 rad/s: one interval each, the rest unseen
    data = MeasuredIAS(np.array([2.0, 3.0, 4.0]), np.array([6, 7, 8]), 100)
    average = data.periodic_average(10, partial=True)
    assert average.counts.tolist() == [0, 0, 0, 0, 0, 0, 1, 1, 1, 0]
    assert average.mean.tolist() == [0, 0, 0, 0, 0, 0, 2.0, 3.0, 4.0, 0]
    assert average.observed == 3 and average.periods == 1.0
    # 1 / sqrt(0.5^2 / 1 + 0.1^2) where an interval is, nothing where none is
    weights = average.weights(0.5, 0.1)
    np.testing.assert_allclose(weights[6:9], 1.0 / math.sqrt(0.26))
    assert np.count_nonzero(weights) == 3
    # a whole average's weights: sigma of a mean of c intervals, 2 and 3 here
    whole = MeasuredIAS(np.ones(10), np.arange(6, 16), 100).periodic_average(4)
    expected = [math.sqrt(2) / 0.3] * 2 + [math.sqrt(3) / 0.3] * 2
    np.testing.assert_allclose(whole.weights(0.3), expected)


def test_bad_values_are_echoed():
    with pytest.raises(ValueError, match=r"speed\[1\]=-1.0"):
        MeasuredIAS(np.array([1.0, -1.0]), np.array([1, 2]), 100)
    with pytest.raises(ValueError, match=r"first_line=1\.5"):
        MeasuredIAS.from_pulse_times(np.arange(5) * 1e-3, 100, first_line=1.5)
    with pytest.raises(ValueError, match="ppr=8"):
        MeasuredIAS(np.ones(3), np.arange(3), 8)
    with pytest.raises(ValueError, match="fewer than one excitation period"):
        MeasuredIAS(np.ones(3), np.arange(3), 100).periodic_average(4 * 2)


def test_problem_scaling_and_bounds_from_the_one_table(identifier):
    ref = dict(zip(PARAMETER_NAMES, identifier.model.nominal_parameters, strict=True))
    ref.update(encoder_offset=0.0, ias_offset=0.0)
    names = ("stiffness_loss", "eccentricity_offset_a", "eccentricity_offset_b", "load_torque")
    problem = EstimationProblem(identifier.model, 2500, names, ref)
    theta = problem.theta_of(
        {"stiffness_loss": 0.3, "eccentricity_offset_a": 20e-6, "load_torque": 80.0}
    )
    values = problem.values(theta)
    assert values["load_torque"] == pytest.approx(80.0)
    assert theta[3] == pytest.approx((80.0 - 75.0) / 7.5)  # 0.1 of the reference per unit
    assert theta[1] == pytest.approx(20.0)  # the offset in metres, one unit a micrometre
    lower, upper = problem.bounds()
    assert (lower[0], upper[0]) == (0.0, 1.0)
    assert upper[1] == pytest.approx(500.0)  # +- 500 um
    # a start outside the bounds is moved into them
    assert problem.theta_of({"stiffness_loss": 2.0})[0] == 1.0
    with pytest.raises(ValueError, match="unknown 'phase'"):
        EstimationProblem(identifier.model, 2500, ("phase",), ref)
    with pytest.raises(ValueError, match="estimated together"):
        EstimationProblem(identifier.model, 2500, ("eccentricity_a",), ref)


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"mode": "newton"}, "mode='newton'"),
        ({"nuisance": ("speed",)}, r"nuisance \['speed'\]"),
        ({"nuisance": ("input_speed",)}, r"lacks \['load_torque'\]"),
        ({"nuisance": "input_speed"}, "sequence of names"),
        ({"fault_candidates": 2.5}, "fault_candidates=2.5"),
        ({"adequacy_threshold": 0.9}, "adequacy_threshold=0.9"),
        ({"remove_drift": "yes"}, "remove_drift='yes'"),
        ({"eccentricity_model": "wobble"}, "eccentricity_model='wobble'"),
    ],
)
def test_settings_echo_bad_values(settings, message):
    with pytest.raises(ValueError, match=message):
        IdentificationSettings(**settings)


@pytest.mark.parametrize(
    ("solver", "message"),
    [
        ({"max_iterations": 2.5}, "max_iterations=2.5"),
        ({"max_iterations": 0}, "max_iterations=0"),
        ({"max_iterations": True}, "max_iterations=True"),
        ({"chi_square_tolerance": -1}, "chi_square_tolerance=-1"),
        ({"xtol": 2.0}, "xtol=2.0"),
    ],
)
def test_solver_settings_echo_bad_values(solver, message):
    with pytest.raises(ValueError, match=message):
        SolverSettings(**solver)


def test_a_recording_shorter_than_one_period_is_refused(identifier, recorded):
    data, _, _ = recorded("paper/sun_fault", revolutions=1, seed=2)
    short = MeasuredIAS(data.speed[:400], data.end_line[:400], 2500, "short")
    with pytest.raises(
        RecordingError, match=r"400 line intervals .* fewer than one excitation"
    ) as e:
        identifier.identify(short)
    assert not e.value.quality.identifiable
    assert isinstance(e.value, ValueError)  # bad input: exit code 2 on the command line


def test_a_recording_drowned_in_noise_is_refused_with_its_snr(identifier, recorded):
    data, _, _ = recorded("paper/sun_fault", revolutions=0.5, seed=2, noise=1.5, jitter=0.0)
    quality = assess_recording(data, identifier.lines, 12.0, 84.0)
    assert not quality.identifiable
    assert quality.snr_abnormal < 3 and quality.snr_mesh < 3
    with pytest.raises(RecordingError, match=r"too noisy: .*abnormal order 12 at SNR \d"):
        identifier.identify(data)
    clean, _, _ = recorded("paper/sun_fault", revolutions=0.5, seed=2)
    good = assess_recording(clean, identifier.lines, 12.0, 84.0)
    assert good.identifiable and good.snr_mesh > 5  # measured 8.6 over two periods
    omega = 18.85
    jitter_part = math.sqrt(2) * 10e-9 * omega**2 / (2 * math.pi / 2500)  # d(2pi/N/dt)
    assert good.noise_rms == pytest.approx(math.hypot(0.002, jitter_part), rel=0.1)


def test_a_fit_that_does_not_converge_says_so_with_its_last_iterate(identifier, recorded):
    data, _, _ = recorded("paper/healthy", revolutions=1, seed=2)
    stingy = dataclasses.replace(identifier.settings, solver=SolverSettings(max_iterations=1))
    original = identifier.settings
    identifier.settings = stingy
    try:
        with pytest.raises(ConvergenceError, match="no candidate fit converged") as e:
            identifier.identify(data)
    finally:
        identifier.settings = original
    fit = e.value.fit
    assert not fit.converged
    assert fit.covariance is None and fit.std == {}
    last = fit.last_iterate()
    assert set(last) == set(original.nuisance)
    assert all(math.isfinite(v) for v in last.values())


def _quality_of(revolutions, noise, seed=3):
    """The quality of a paper/sun_fault recording with white IAS noise, its noise by kind
    measured as ``identify`` measures it."""
    from planetias.diagnostics import add_encoder_artefacts, noise_by_kind
    from planetias.model.dynamics import PlanetaryModel
    from planetias.model.encoder_edges import FIRST_EDGE_LINE, ideal_edge_times
    from planetias.model.orders import characteristic_orders
    from planetias.scenarios.loader import load_scenario

    scenario = load_scenario("paper/sun_fault", [f"simulation.carrier_revolutions={revolutions}"])
    times = ideal_edge_times(PlanetaryModel(scenario.parameters), scenario.simulation, 2500)
    times = add_encoder_artefacts(times, 2500, ias_noise_rad_per_s=noise, seed=seed)
    g = scenario.parameters.gearset
    orders = characteristic_orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)
    data = MeasuredIAS.from_pulse_times(times, 2500, first_line=FIRST_EDGE_LINE)
    noise = noise_by_kind(times, 2500, protect_orders=(orders.sun_fault, orders.mesh))
    data = dataclasses.replace(data, noise=noise)
    return assess_recording(data, 625, orders.sun_fault, orders.mesh)


@pytest.mark.slow
def test_the_record_length_advice_holds_against_the_truth():
    """White noise limits, and the refusal names a record length (or a least one): checked
    against the lines' true size (from the same recording without noise) and the white noise
    at that length, over four seeds. A named length must bring the truer of the two orders to
    SNR 3 at least (the advice aims at 4); a least length must not exceed what is needed."""
    import re

    clean = _quality_of(2, 1e-9)
    truth = {clean.abnormal_order: clean.abnormal_amplitude, clean.mesh_order: clean.mesh_amplitude}
    named = 0
    for seed in (3, 4, 5, 6):
        quality = _quality_of(2, 0.018, seed=seed)
        if quality.identifiable:
            continue
        white = {at["order"]: at["white_rad_per_s"] for at in quality.noise_at_orders}

        def best_snr_at(n, white=white):
            """The truer order's SNR at n revolutions: the white noise falls as 1/sqrt(n)."""
            return max(truth[o] / (white[o] * math.sqrt(2 / n)) for o in truth)

        length = re.search(r"about ([0-9.e+]+) carrier revolutions would bring", quality.reason)
        least = re.search(r"at least ([0-9.e+]+) carrier revolutions", quality.reason)
        assert length or least, quality.reason
        if length:
            named += 1
            assert best_snr_at(float(length.group(1))) >= 3.0, (seed, quality.reason)
        else:
            assert best_snr_at(float(least.group(1))) <= 4.0, (seed, quality.reason)
    assert named >= 1  # the line measurable in at least one of them (true SNR 3.1 at 2 rev)


def test_a_line_buried_in_noise_names_no_record_length():
    """At SNR 0.1 the measured amplitude is the noise's own: the old advice named 18.8
    revolutions where about 2600 would be needed; now no length is named."""
    quality = _quality_of(2, 0.6)
    assert not quality.identifiable
    assert "no record length can be named" in quality.reason
    assert "carrier revolutions would" not in quality.reason
    assert "at least" in quality.reason
