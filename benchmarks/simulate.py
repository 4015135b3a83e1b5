"""Simulation speed: the workbench against scipy.integrate.solve_ivp on the same equations.

For each of the paper's four scenarios, the same right-hand side (the model's own
``casadi.Function``) is integrated over one excitation period (a quarter carrier turn),
from the same point of the periodic orbit, to the same encoder grid (2500 per carrier
revolution), with the same tolerances, by

* the workbench: CasADi's CVODES on the JIT-compiled right-hand side;
* scipy's LSODA and DOP853 calling the ``casadi.Function`` (LSODA gets the analytic
  Jacobian, also a ``casadi.Function``, so neither side differences numerically).

``speedup_vs_scipy`` is the faster scipy method's time divided by the workbench's, summed
over the four scenarios. ``seconds_5rev`` is the workbench's wall time for five carrier
revolutions of steady-state IAS of the sun_fault scenario, end to end: the periodic orbit by
forward shooting plus the record; building and JIT compilation are excluded and reported
beside it (``compile_s``).

The translational-torsional case (``model.dofs=translational_torsional``, planet bearings
1e8 N/m, 36 states): ``translational_5rev_floquet_s`` is five revolutions of sun_fault's
steady-state IAS with the periodic orbit and every Floquet multiplier (Magnus monodromy plus
one corrective period, then the record), beside the same for the torsional paper balance
(``torsional_5rev_floquet_s``, CVODES monodromy) measured in the same run; target 2 s.

Run: ``python benchmarks/simulate.py`` (about a minute on two cores).
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from planetias.model.dynamics import PlanetaryModel
from planetias.model.simulation import Simulator
from planetias.scenarios.loader import load_scenario

SCENARIOS = ("healthy", "sun_fault", "sun_eccentricity", "sun_fault_eccentricity")


def scipy_run(model, method, x0, p, grid, rtol, atol):
    rhs = model.rhs
    jac_fn = ca.Function(
        "rhs_jacobian",
        [model.symbols["phi"], model.symbols["x"], model.symbols["p"]],
        [ca.jacobian(model.rhs_expression, model.symbols["x"])],
    )

    def f(t, x):
        return rhs(t, x, p).full().ravel()

    def jac(t, x):
        return jac_fn(t, x, p).full()

    kwargs = {"jac": jac} if method == "LSODA" else {}
    start = time.perf_counter()
    out = solve_ivp(
        f, (0.0, grid[-1]), x0, method=method, t_eval=grid, rtol=rtol, atol=atol, **kwargs
    )
    seconds = time.perf_counter() - start
    if not out.success:
        raise RuntimeError(f"{method} failed: {out.message}")
    return seconds, out.y


def main() -> int:
    rows = []
    totals = {"workbench": 0.0, "LSODA": 0.0, "DOP853": 0.0}
    seconds_5rev = compile_s = None
    for name in SCENARIOS:
        scenario = load_scenario(f"paper/{name}")
        settings = dataclasses.replace(scenario.simulation, jit=True)
        model = PlanetaryModel(scenario.parameters)
        sim = Simulator(model, settings)
        p = model.nominal_parameters
        start = time.perf_counter()
        sim.run(revolutions=0.25, floquet=False)  # builds and JIT-compiles every integrator
        build = time.perf_counter() - start
        orbit = sim.periodic_orbit(p)
        per_period = sim.samples_per_period()
        grid = 2 * np.pi * np.arange(1, per_period + 1) / settings.samples_per_revolution
        integ = sim.integrator("period", False, grid)
        start = time.perf_counter()
        x_wb = sim._call(integ, orbit.initial_state, p)
        t_wb = time.perf_counter() - start
        errors = {}
        times = {"workbench": t_wb}
        for method in ("LSODA", "DOP853"):
            t, y = scipy_run(
                model, method, orbit.initial_state, p, grid, settings.rtol, settings.atol
            )
            times[method] = t
            c = model.dofs.index("carrier")
            errors[method] = float(np.max(np.abs(y[c] - x_wb[c])) / np.ptp(x_wb[c]))
        for key in totals:
            totals[key] += times[key]
        rows.append((name, times, errors, build))
        if name == "sun_fault":
            start = time.perf_counter()
            sim.run(revolutions=5.0, floquet=False)
            seconds_5rev = time.perf_counter() - start
            compile_s = build
    translational = translational_case()
    print(
        f"{'scenario':24s} {'workbench s':>12s} {'LSODA s':>10s} {'DOP853 s':>10s} "
        f"{'LSODA err':>10s} {'DOP853 err':>10s} {'build+JIT s':>12s}"
    )
    for name, times, errors, build in rows:
        print(
            f"{name:24s} {times['workbench']:12.3f} {times['LSODA']:10.3f} "
            f"{times['DOP853']:10.3f} {errors['LSODA']:10.2e} {errors['DOP853']:10.2e} "
            f"{build:12.2f}"
        )
    best = min(totals["LSODA"], totals["DOP853"])
    faster = "LSODA" if totals["LSODA"] <= totals["DOP853"] else "DOP853"
    speedup = best / totals["workbench"]
    print("errors: max |carrier angle deviation scipy - workbench| / its peak-to-peak")
    print(
        f"speedup_vs_scipy={speedup:.1f} scipy_method={faster} "
        f"workbench_s={totals['workbench']:.3f} scipy_s={best:.3f} "
        f"seconds_5rev={seconds_5rev:.3f} compile_s={compile_s:.2f}"
    )
    print(
        " ".join(f"{key}={value:.3f}" for key, value in translational.items())
        + f" target_s=2.0 met={translational['translational_5rev_floquet_s'] <= 2.0}"
    )
    return 0


def translational_case() -> dict[str, float]:
    """Five revolutions with every Floquet multiplier, translational and torsional [s]."""
    out = {}
    for label, overrides in (
        ("torsional", []),
        (
            "translational",
            ["model.dofs=translational_torsional", "model.planet_pin_stiffness_N_per_m=1e8"],
        ),
    ):
        scenario = load_scenario("paper/sun_fault").with_overrides(overrides)
        model = PlanetaryModel(scenario.parameters)
        sim = Simulator(model, dataclasses.replace(scenario.simulation, jit=True))
        start = time.perf_counter()
        sim.run(revolutions=0.25, floquet=True)  # builds and JIT-compiles every integrator
        out[f"{label}_build_s"] = time.perf_counter() - start
        best = math.inf
        for _ in range(3):
            start = time.perf_counter()
            sim.run(revolutions=5.0, floquet=True)
            best = min(best, time.perf_counter() - start)
        out[f"{label}_5rev_floquet_s"] = best
    out["translational_over_torsional"] = (
        out["translational_5rev_floquet_s"] / out["torsional_5rev_floquet_s"]
    )
    return out


if __name__ == "__main__":
    sys.exit(main())
