"""The same scenario under each torque balance, side by side (the teaching case, DESIGN 4)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "VariantResult",
    "compare_variants",
    "pin_stiffness_sweep",
    "static_torque_balance",
]


def static_torque_balance(model) -> dict:
    """Input, output and ring torques of the static state at the mean stiffness [N m].

    ``input`` is what the motor delivers (``T_load/n``: it holds the speed, not an angle),
    ``output`` what the brake takes (``T_load``), ``ring`` what the housing takes through the
    ring meshes. A consistent torque balance closes:
    ``input + ring - output = 0``; ``carrier_tangential_force_N`` is the force each planet's
    pin or shaft puts on the carrier, tangential at the carrier radius.
    """
    g = model.params.gearset
    static = model.static_state()
    torques = static.shaft_torques
    motor, output = torques["sun"], torques["carrier"]
    ring = float(np.sum(static.ring_mesh_force) * g.ring.base_radius)
    b = model.balance
    if b.name == "paper":
        tangential = static.sun_mesh_force + static.ring_mesh_force
    elif b.name == "classical":
        tangential = static.sun_mesh_force * math.cos(
            g.sun_planet_operating_pressure_angle
        ) + static.ring_mesh_force * math.cos(g.ring_planet_operating_pressure_angle)
    elif b.name == "translational_torsional":  # the planet bearings' tangential forces
        q = dict(zip(b.dofs, static.deflection, strict=True))
        tangential = [
            model.params.shafts.pin_stiffness(i)
            * (
                q[f"planet{i + 1}_tangential"]
                + q.get("carrier_x", 0.0) * math.sin(psi)
                - q.get("carrier_y", 0.0) * math.cos(psi)
                - g.center_distance * q["carrier"]
            )
            for i, psi in enumerate(g.planet_angles)
        ]
    else:
        pins = [b.index(f"pin{i + 1}") for i in range(g.planets)]
        tangential = [
            model.params.shafts.pin_stiffness(i) * static.deflection[pin]
            for i, pin in enumerate(pins)
        ]
    return {
        "input_Nm": float(motor),
        "output_Nm": float(output),
        "ring_Nm": ring,
        "residual_Nm": float(motor + ring - output),
        "ratio_output_over_input": float(output / motor),
        "sun_mesh_force_N": static.sun_mesh_force.tolist(),
        "ring_mesh_force_N": static.ring_mesh_force.tolist(),
        "carrier_tangential_force_N": np.asarray(tangential).tolist(),
    }


@dataclass(frozen=True)
class VariantResult:
    """One torque balance's modes, stability, statics and simulated IAS."""

    variant: str
    natural_frequencies_hz: np.ndarray
    flutter: bool
    damped_growth_rate: float
    floquet_max_abs: float | None
    stable: bool
    statics: dict
    mean_mesh_forces: dict | None
    carrier_angle: np.ndarray | None
    carrier_ias: np.ndarray | None
    indicators: dict | None
    error: str | None

    def as_dict(self) -> dict:
        """JSON-ready summary (no arrays of the record)."""
        return {
            "variant": self.variant,
            "natural_frequencies_hz": [float(f) for f in self.natural_frequencies_hz],
            "flutter": self.flutter,
            "damped_growth_rate_per_s": self.damped_growth_rate,
            "floquet_max_abs": self.floquet_max_abs,
            "stable": self.stable,
            "static_torque_balance": self.statics,
            "mean_mesh_force_N": self.mean_mesh_forces,
            "indicators": self.indicators,
            "error": self.error,
        }


def _variant(scenario, variant: str, quiet: bool) -> VariantResult:
    from planetias.model.modes import modal_analysis
    from planetias.model.simulation import SimulationError

    from .simulation_report import build_model, ias_analysis, simulate_scenario

    if variant == "translational_torsional":
        chosen = scenario.with_overrides(["model.dofs=translational_torsional"])
    else:
        chosen = scenario.with_overrides(
            [f"model.torque_balance={variant}", "model.dofs=torsional"]
        )
    model, _ = build_model(chosen)
    modes = modal_analysis(model)
    statics = static_torque_balance(model)
    try:
        run = simulate_scenario(chosen, quiet=quiet)
    except SimulationError as error:
        multipliers = getattr(error, "multipliers", None)
        worst = None if multipliers is None else float(np.max(np.abs(multipliers)))
        return VariantResult(
            variant,
            modes.natural_frequencies_hz,
            modes.flutter,
            modes.damped_growth_rate,
            worst,
            False,
            statics,
            None,
            None,
            None,
            None,
            str(error),
        )
    sol = run.solution
    analysis = ias_analysis(run)
    indicators = {
        "kurtosis_raw": float(analysis.kurtosis_raw),
        "kurtosis_reconstructed": float(analysis.kurtosis_reconstructed),
        "ser": [None if math.isnan(v) else float(v) for v in analysis.ser.values],
        "carrier_ias_peak_to_peak_rad_per_s": float(np.ptp(sol.carrier_ias)),
    }
    forces = {
        "sun_planet": sol.sun_mesh_force.mean(axis=1).tolist(),
        "ring_planet": sol.ring_mesh_force.mean(axis=1).tolist(),
    }
    return VariantResult(
        variant,
        modes.natural_frequencies_hz,
        modes.flutter,
        modes.damped_growth_rate,
        sol.orbit.max_multiplier,
        sol.orbit.stable,
        statics,
        forces,
        sol.carrier_angle,
        sol.carrier_ias_fluctuation,
        indicators,
        None,
    )


def compare_variants(scenario, variants, quiet: bool = False) -> list[VariantResult]:
    """Run ``scenario`` under each torque balance in ``variants``.

    ``'translational_torsional'`` runs Lin and Parker's model instead (``model.dofs``), with
    the scenario's bearings and its planet pin stiffnesses as the planet bearings; the
    torque balances run torsional whatever the scenario's ``model.dofs``.
    """
    return [_variant(scenario, v, quiet) for v in variants]


def pin_stiffness_sweep(scenario, key: str, values) -> dict:
    """Natural frequencies of ``pin_compliant`` for each value of ``key``, and ``classical``'s.

    The pin-compliant balance's modes that are not pin modes approach the classical ones as
    the pin stiffness grows; the largest relative difference is reported for each value.
    """
    from planetias.model.dynamics import PlanetaryModel
    from planetias.model.modes import modal_analysis

    classical = modal_analysis(
        PlanetaryModel(scenario.with_overrides(["model.torque_balance=classical"]).parameters)
    ).natural_frequencies_hz
    rows = []
    for value in values:
        chosen = scenario.with_overrides(["model.torque_balance=pin_compliant", f"{key}={value!r}"])
        freqs = modal_analysis(PlanetaryModel(chosen.parameters)).natural_frequencies_hz
        low = freqs[: classical.size]
        nonzero = classical > 0
        error = float(np.max(np.abs(low[nonzero] / classical[nonzero] - 1.0)))
        rows.append(
            {"value": float(value), "natural_frequencies_hz": freqs.tolist(), "max_rel_diff": error}
        )
    return {"key": key, "classical_hz": classical.tolist(), "rows": rows}


def comparison_figure(results, orders, samples_per_rev, periods: float = 1.0):
    """Carrier IAS over one excitation period and its order spectrum, one row per variant.

    Returns a :class:`matplotlib.figure.Figure` (write it with ``figure_io.save_figure``).
    """
    from planetias.diagnostics import order_spectrum

    from .figure_io import new_figure

    rows = len(results)
    fig = new_figure(11.0, 2.6 * rows, dpi=120)
    axes = fig.subplots(rows, 2, squeeze=False)
    for (left, right), result in zip(axes, results, strict=True):
        if result.carrier_ias is None:
            for ax in (left, right):
                ax.text(
                    0.5,
                    0.5,
                    f"{result.variant}: unstable\n(no steady state)",
                    ha="center",
                    va="center",
                    transform=ax.transAxes,
                )
                ax.set_axis_off()
            continue
        count = round(periods * samples_per_rev * orders.sun_relative**-1)
        left.plot(result.carrier_angle[:count], result.carrier_ias[:count], lw=0.8)
        left.set_title(f"{result.variant}: carrier IAS - mean")
        left.set_xlabel("carrier angle [rad]")
        left.set_ylabel("[rad/s]")
        spectrum = order_spectrum(result.carrier_ias, samples_per_rev)
        keep = spectrum.orders <= 3.5 * orders.mesh
        right.plot(spectrum.orders[keep], spectrum.amplitude[keep], lw=0.7)
        for h in (1, 2, 3):
            right.axvline(h * orders.mesh, color="0.75", lw=0.6, zorder=0)
        right.set_yscale("log")
        right.set_title(f"{result.variant}: order spectrum (mesh harmonics grey)")
        right.set_xlabel("order [per carrier revolution]")
        right.set_ylabel("[rad/s]")
    return fig


def sweep_figure(sweep: dict, *, ax=None):
    """Natural frequencies of pin_compliant versus pin stiffness, classical's as lines.

    Returns the :class:`matplotlib.figure.Figure` (that of ``ax`` when given).
    """
    from .figure_io import new_figure

    if ax is None:
        fig = new_figure(7.0, 4.2, dpi=120)
        ax = fig.subplots()
    else:
        fig = ax.get_figure()
    values = [row["value"] for row in sweep["rows"]]
    freqs = np.array([row["natural_frequencies_hz"] for row in sweep["rows"]])
    for column in freqs.T:
        ax.loglog(values, np.maximum(column, 1e-3), "o-", ms=3, lw=0.8)
    for f in sweep["classical_hz"]:
        if f > 0:
            ax.axhline(f, color="k", lw=0.6, ls="--")
    ax.set_xlabel(f"{sweep['key']} [N/m]")
    ax.set_ylabel("natural frequency [Hz]")
    ax.set_title("pin_compliant (markers) approaches classical (dashed) as the pin stiffens")
    return fig
