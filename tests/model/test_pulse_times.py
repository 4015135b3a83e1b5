"""The simulator's encoder: line crossings against an independent search on a finer record."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline
from scipy.optimize import brentq

from planetias.model.dynamics import PlanetaryModel
from planetias.model.simulation import Simulator
from planetias.scenarios.loader import load_scenario


def _crossings(solution, model, lines):
    """Times [s] at which the carrier's actual angle reaches each of ``lines`` [rad].

    scipy's Hermite spline of ``phi + theta_c`` through a 16 times finer record (the orbit's
    own state at phi = 0 prepended) and Brent's method on each line: another interpolant,
    another root finder and another grid than the simulator's Newton steps.
    """
    c = solution.dofs.index("carrier")
    omega = solution.carrier_angle[-1] / solution.time[-1]
    speed = float(solution.parameters[4])
    q0, qdot0 = model.unscale(solution.orbit.initial_state[:, None], speed)
    phi = np.concatenate([[0.0], solution.carrier_angle])
    theta = np.concatenate([q0[c], solution.displacement[c]])
    rate = np.concatenate([qdot0[c], solution.velocity[c]]) / omega
    actual = CubicHermiteSpline(phi, phi + theta, 1.0 + rate)
    half = 0.5 * (phi[1] - phi[0])
    times = []
    for line in lines:
        guess = line - float(np.interp(line, phi, theta))
        times.append(brentq(lambda x, a=line: actual(x) - a, guess - half, guess + half))
    return np.array(times) / omega


@pytest.mark.slow
def test_carrier_ias_is_the_line_angle_over_the_time_between_crossings():
    """Every sample, the two ends included, within 1 % of the fluctuation of the exact IAS.

    A fault's IAS has content up to the encoder's Nyquist order, and the crossings sit a few
    per cent of a line from the samples (the carrier's static twist): the edges must be
    interpolated with the rate (Hermite), not linearly (5.8e-3 rad/s rms off, measured).
    Measured 2.0e-4 rad/s rms; the interval mean at the nominal angles is 4.9e-3 off (11 %).
    """
    scenario = load_scenario("paper/sun_fault")
    model = PlanetaryModel(scenario.parameters)
    coarse = dataclasses.replace(
        scenario.simulation, carrier_revolutions=1.0, rtol=1e-10, atol=1e-10
    )
    ppr = coarse.samples_per_revolution
    fine = dataclasses.replace(
        coarse, samples_per_revolution=16 * ppr, carrier_revolutions=1.0 + 2.0 / ppr
    )
    run = Simulator(model, coarse).run(floquet=False)
    ref = Simulator(model, fine).run(floquet=False)
    step = 2 * math.pi / ppr
    lines = step * np.arange(run.carrier_angle.size + 1)  # lines 0..K
    exact = step / np.diff(_crossings(ref, model, lines))
    error = run.carrier_ias - exact
    rms = np.sqrt(np.mean(error**2))
    assert rms < 5e-4
    assert rms < 0.01 * np.std(exact)  # the fluctuation is 0.043 rad/s
    assert np.max(np.abs(error[[0, -1]])) < 0.03 * np.std(exact)  # the ends are not guessed
    pulses = _crossings(ref, model, lines[1:])
    # [s]: measured 7.4e-10, 6e-6 of a line interval
    assert np.sqrt(np.mean((run.carrier_pulse_times() - pulses) ** 2)) < 2e-9
    nominal = np.sqrt(np.mean((run.body("carrier") - exact) ** 2))
    assert nominal > 0.05 * np.std(exact)  # the distinction is real: 11 % measured
