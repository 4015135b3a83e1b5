"""From a scenario to a simulated record and what ``planetias run`` writes about it."""

from __future__ import annotations

import io
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["SimulationRun", "ias_arrays", "simulate_scenario", "summary"]


@dataclass(frozen=True)
class SimulationRun:
    """A scenario's model, simulator and record."""

    scenario: Any
    model: Any
    simulator: Any
    solution: Any
    build_seconds: float


def build_model(scenario, fault_locations=None):
    """The symbolic model and its simulator for a scenario (no integration yet);
    ``fault_locations`` as :class:`~planetias.model.dynamics.PlanetaryModel`'s."""
    from planetias.model.dynamics import PlanetaryModel
    from planetias.model.simulation import Simulator

    model = PlanetaryModel(scenario.parameters, fault_locations=fault_locations)
    return model, Simulator(model, scenario.simulation)


def simulate_scenario(
    scenario, quiet: bool = False, floquet: bool = True, label: str | None = None
) -> SimulationRun:
    """Build the model and simulate the scenario's record from its periodic orbit.

    ``label`` (default the scenario's name) starts each progress line, e.g. ``condition 2/4,
    paper/sun_fault``.
    """
    from ...infrastructure.progress import step

    label = scenario.name if label is None else label
    start = time.perf_counter()
    with step(f"{label}: building the model", quiet=quiet):
        model, simulator = build_model(scenario)
    built = time.perf_counter() - start
    revolutions = scenario.simulation.carrier_revolutions
    with step(f"{label}: simulating {revolutions:g} carrier revolutions", quiet=quiet):
        solution = simulator.run(floquet=floquet)
    return SimulationRun(scenario, model, simulator, solution, built)


def ias_analysis(run: SimulationRun):
    """The paper's Sections 4.2 and 5 on the carrier IAS (``AbnormalAnalysis``)."""
    from planetias.diagnostics import analyze_abnormal
    from planetias.model.orders import characteristic_orders

    g = run.scenario.parameters.gearset
    orders = characteristic_orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)
    return analyze_abnormal(
        run.solution.carrier_ias_fluctuation,
        run.scenario.simulation.samples_per_revolution,
        orders.sun_fault,
        orders.mesh,
    )


def _ias_diagnostics(run: SimulationRun) -> dict:
    analysis = ias_analysis(run)
    g = run.scenario.parameters.gearset
    return {
        "abnormal_order": g.planets * g.ring_teeth / g.sun_teeth,
        "kurtosis_raw": float(analysis.kurtosis_raw),
        "kurtosis_reconstructed": float(analysis.kurtosis_reconstructed),
        "ser": [None if np.isnan(v) else float(v) for v in analysis.ser.values],
        "ser_harmonics": list(analysis.ser.harmonics),
        "ser_sidebands_per_side": analysis.ser.n_sidebands,
    }


def summary(run: SimulationRun) -> dict:
    """The contents of ``summary.json`` (plain JSON data)."""
    s, model, sol = run.scenario, run.model, run.solution
    static = model.static_state()
    orbit = sol.orbit
    mean_speeds = {dof: float(sol.ias[i].mean()) for i, dof in enumerate(sol.dofs)}
    expected = s.parameters.operating.input_speed / model.ratio
    out = {
        "scenario": s.name,
        "source": s.source,
        "condition": s.parameters.condition.label,
        "torque_balance": model.balance.name,
        "integrator": s.simulation.integrator,
        "carrier_revolutions": s.simulation.carrier_revolutions,
        "samples_per_revolution": s.simulation.samples_per_revolution,
        "mean_speeds_rad_per_s": mean_speeds,
        "expected_carrier_speed_rad_per_s": expected,
        "carrier_speed_relative_error": (mean_speeds["carrier"] - expected) / expected,
        "carrier_ias_peak_to_peak_rad_per_s": float(np.ptp(sol.carrier_ias)),
        "floquet_max_abs": None if orbit is None else orbit.max_multiplier,
        "floquet_method": None if orbit is None else orbit.method,
        "static_torque_balance": {
            "sun_mesh_force_N": static.sun_mesh_force.tolist(),
            "ring_mesh_force_N": static.ring_mesh_force.tolist(),
            "shaft_torques_Nm": static.shaft_torques,
        },
        "mean_mesh_force_N": {
            "sun_planet": sol.sun_mesh_force.mean(axis=1).tolist(),
            "ring_planet": sol.ring_mesh_force.mean(axis=1).tolist(),
        },
        "contact_loss": sol.contact_loss(),
        "timings_s": {"build_model": run.build_seconds, **sol.timings},
    }
    out.update(_ias_diagnostics(run))
    return out


def ias_arrays(run: SimulationRun) -> bytes:
    """``ias.npz`` as bytes: carrier angle, time, every body's IAS, carrier IAS fluctuation."""
    sol = run.solution
    buffer = io.BytesIO()
    arrays = {
        "carrier_angle_rad": sol.carrier_angle,
        "time_s": sol.time,
        "carrier_ias_fluctuation_rad_per_s": sol.carrier_ias_fluctuation,
        "dofs": np.array(sol.dofs),
    }
    for i, dof in enumerate(sol.dofs):
        unit = "m_per_s" if dof.startswith("pin") else "rad_per_s"
        arrays[f"ias_{dof}_{unit}"] = sol.ias[i]
    np.savez_compressed(buffer, **arrays)
    return buffer.getvalue()


def carrier_ias_figure(run: SimulationRun, revolutions: float = 5.0, *, ax=None):
    """Carrier IAS fluctuation over ``revolutions`` carrier turns, like Fig. 9.

    Returns the :class:`matplotlib.figure.Figure` (that of ``ax`` when given); nothing is
    saved (``figure_io.save_figure`` writes it).
    """
    from .figure_io import new_figure

    sol = run.solution
    count = min(
        sol.carrier_angle.size,
        round(revolutions * run.scenario.simulation.samples_per_revolution),
    )
    if ax is None:
        fig = new_figure(9.0, 3.2, dpi=130)
        ax = fig.subplots()
    else:
        fig = ax.get_figure()
    ax.plot(sol.carrier_angle[:count], sol.carrier_ias_fluctuation[:count], lw=0.7)
    ax.set_xlabel("carrier angle [rad]")
    ax.set_ylabel("carrier IAS − mean [rad/s]")
    ax.set_title(
        f"{run.scenario.name}: {run.scenario.parameters.condition.label}, "
        f"{run.model.balance.name} torque balance"
    )
    ax.set_xlim(0, sol.carrier_angle[count - 1])
    for k in range(1, math.floor(sol.carrier_angle[count - 1] / (2 * math.pi)) + 1):
        ax.axvline(2 * math.pi * k, color="0.8", lw=0.5, zorder=0)
    return fig
