"""Where the paper's discriminant holds: a map over sun offset x fault size.

The paper tells a localized sun-tooth fault from sun eccentricity by the kurtosis of the
reconstructed carrier IAS (Eqs. 18-20, Table 3): it rises for a fault, not for an
eccentricity. :func:`discriminant_map` puts that rule to the test over a grid of sun offsets
e [um] and fault sizes (the stiffness loss of a uniform fault on sun tooth 0, or with
``fault`` on tooth 0 of planet 0 or of the ring, read at that gear's abnormal order), for
each torque balance and each eccentricity model:

* ``transmission_error``: the offset projected on every sun-planet line of action
  (:meth:`planetias.model.dynamics.PlanetaryModel._sun_transmission_error`);
* ``modulation``: Eq. 14's stiffness modulation at the depth the offset gives through the
  potential-energy stiffness' sensitivity to the centre distance,
  ``depth = e |mean dk/da| / mean k`` (:func:`equivalent_depth_per_um`);
* ``both``: the two at the same phase.

Each cell is one periodic simulation of the scenario's record (one symbolic model per balance,
the condition set through its parameter vector), analysed as ``planetias simulate`` does:
raw and reconstructed kurtosis and the SER at 1x-3x the meshing order. The rule's verdict is
"fault" when the reconstructed kurtosis exceeds
:data:`planetias.diagnostics.verdict.IMPULSIVE_KURTOSIS` (4.5, the threshold of
``planetias diagnose``); it is right when that matches whether the cell has a fault. No
identification is run (``identify`` takes minutes a record; the map is diagnose-only).
"""

from __future__ import annotations

import math
import time

import numpy as np

__all__ = [
    "BALANCES",
    "MAX_CELLS",
    "MODELS",
    "TRANSLATIONAL",
    "check_map_axes",
    "discriminant_map",
    "equivalent_depth_per_um",
    "first_order_reach",
    "map_table",
]

BALANCES = ("paper", "classical", "pin_compliant")
TRANSLATIONAL = "translational_torsional"
"""Also accepted as a balance: Lin and Parker's model (``model.dofs``), the sun on its bearing."""
MODELS = ("transmission_error", "modulation", "both")


def equivalent_depth_per_um(scenario) -> float:
    """Eq. 14 depth per micrometre of sun offset from the mean ``dk/da`` [1/um]."""
    from planetias.model.eccentricity import sun_planet_stiffness_derivative
    from planetias.model.excitation import build_excitation

    p = scenario.parameters
    slope = sun_planet_stiffness_derivative(
        p.gearset, fillet_foundation=p.stiffness.fillet_foundation
    ).series.mean
    mean = build_excitation(p.gearset, p.stiffness).mean_sun_planet
    return abs(slope) / mean * 1e-6


def _balance_overrides(balance: str) -> list[str]:
    if balance == TRANSLATIONAL:
        return [f"model.dofs={TRANSLATIONAL}"]
    return [f"model.torque_balance={balance}", "model.dofs=torsional"]


#: The parameters of a uniform fault of tooth 0 (of planet 0) at each location.
FAULT_PARAMETERS = {
    "sun": ("stiffness_loss", {"fault_tooth": 0.0}),
    "planet": ("planet_fault_loss", {"planet_fault_tooth": 0.0, "planet_fault_planet": 0.0}),
    "ring": ("ring_fault_loss", {"ring_fault_tooth": 0.0}),
}


def _cell_parameters(model, model_name, offset_um, loss, phase, depth_per_um, fault="sun"):
    name, tooth = FAULT_PARAMETERS[fault]
    values = {name: loss, **tooth}
    depth = offset_um * depth_per_um if model_name in ("modulation", "both") else 0.0
    offset = 1e-6 * offset_um if model_name in ("transmission_error", "both") else 0.0
    values.update(
        eccentricity_a=depth * math.cos(phase),
        eccentricity_b=depth * math.sin(phase),
        eccentricity_offset_a=offset * math.cos(phase),
        eccentricity_offset_b=offset * math.sin(phase),
    )
    return model.parameter_vector(**values)


#: Most cells (balances x models x offsets x faults) of one map: each is a simulation of about
#: a second, so the default grid (3 x 1 x 6 x 6 = 108) takes minutes and this about an hour.
MAX_CELLS = 2000

#: The schema's keys that bound the axes (the same ranges as a scenario file).
_AXIS_KEYS = {
    "offsets": "condition.sun_eccentricity.eccentricity_um",
    "faults": "condition.sun_fault.stiffness_loss",
    "phase": "condition.sun_eccentricity.phase_deg",
}


def _within(value: float, key) -> bool:
    """Whether ``value`` is finite and inside ``key``'s bounds (the schema's)."""
    return math.isfinite(value) and all(
        ok
        for bound, ok in (
            (key.gt, key.gt is None or value > key.gt),
            (key.ge, key.ge is None or value >= key.ge),
            (key.lt, key.lt is None or value < key.lt),
            (key.le, key.le is None or value <= key.le),
        )
    )


def check_map_axes(offsets_um, faults, balances, models, phase_deg) -> None:
    """Refuse a map whose axes are empty, out of range, repeated or too many cells, before
    any work.

    Raises
    ------
    ValueError
        One line naming the axis and the first bad value, with its range (the scenario
        schema's), or the number of cells and :data:`MAX_CELLS`.
    """
    from ..schema import KEYS, expectation

    axes = {"offsets": offsets_um, "faults": faults}
    for axis, values in axes.items():
        values = list(values)
        if not values:
            raise ValueError(f"--{axis}: no values; give comma-separated numbers")
        key = KEYS[_AXIS_KEYS[axis]]
        for value in values:
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"--{axis}: {value!r} is not a number")
            if not _within(float(value), key):
                raise ValueError(f"--{axis}: {value!r} must be {expectation(key)} (as {key.path})")
        if len(set(values)) != len(values):
            raise ValueError(f"--{axis}: a value given twice in {values}")
    phase_key = KEYS[_AXIS_KEYS["phase"]]
    if isinstance(phase_deg, bool) or not _within(float(phase_deg), phase_key):
        raise ValueError(f"--phase-deg {phase_deg!r} must be {expectation(phase_key)}")
    for option, names, allowed in (
        ("--balances", balances, (*BALANCES, TRANSLATIONAL)),
        ("--models", models, MODELS),
    ):
        if not list(names):
            raise ValueError(f"{option}: no values; give one or more of {', '.join(allowed)}")
        for name in names:
            if name not in allowed:
                raise ValueError(f"{option}: {name!r} is not one of {', '.join(allowed)}")
    cells = len(list(balances)) * len(list(models)) * len(list(offsets_um)) * len(list(faults))
    if cells > MAX_CELLS:
        raise ValueError(
            f"the map has {cells} cells (balances x models x offsets x faults), more than the "
            f"{MAX_CELLS} one run may simulate (each takes about a second)"
        )


def discriminant_map(
    scenario,
    offsets_um=(0.0, 5.0, 10.0, 20.0, 35.0, 50.0),
    faults=(0.0, 0.05, 0.1, 0.2, 0.3, 0.5),
    balances=BALANCES,
    models=("transmission_error",),
    phase_deg: float = 0.0,
    progress=None,
    fault: str = "sun",
) -> dict:
    """Kurtosis, SER and the paper rule's verdict over offset x fault, per balance and model.

    Parameters
    ----------
    scenario : Scenario
        The gear set, shafts, operating point, carrier asymmetries and record length; its own
        condition is replaced cell by cell.
    offsets_um : sequence of float
        Sun offsets e [um].
    faults : sequence of float
        Stiffness losses of a uniform fault on tooth 0 of the ``fault``'s gear [-].
    balances, models : sequence of str
        Torque balances (:data:`BALANCES`, or :data:`TRANSLATIONAL`) and eccentricity models
        (:data:`MODELS`).
    phase_deg : float
        Offset phase [deg].
    progress : callable, optional
        ``progress(done, total)`` after each cell.
    fault : {'sun', 'planet', 'ring'}
        Where the uniform fault is (tooth 0 of the sun, of planet 0 or of the ring); the
        rule is read at that location's abnormal order (a planet's and the ring's through
        :func:`planetias.diagnostics.fault_location.locate_fault`'s chains).

    Returns
    -------
    dict
        Plain JSON data: the grid, ``depth_per_um`` (None without a stiffness model), and
        under ``maps[balance][model]`` the arrays (offset x fault) ``kurtosis_raw``,
        ``kurtosis_reconstructed``, ``ser`` (with a last axis of three harmonics),
        ``rule_says_fault``, ``rule_right``,
        ``min_sun_mesh_force_N`` (negative: the linear model's mesh is in tension, a real one
        would lose contact), and the seconds spent.
    """
    from planetias.diagnostics.verdict import IMPULSIVE_KURTOSIS
    from planetias.model.simulation import SimulationError

    from .simulation_report import SimulationRun, build_model

    balances, models = list(balances), list(models)
    check_map_axes(offsets_um, faults, balances, models, phase_deg)
    if fault not in FAULT_PARAMETERS:
        raise ValueError(f"fault={fault!r} is not one of {tuple(FAULT_PARAMETERS)}")
    offsets = [float(v) for v in offsets_um]
    losses = [float(v) for v in faults]
    phase = math.radians(phase_deg)
    stiffness_models = {"modulation", "both"} & set(models)
    depth_per_um = equivalent_depth_per_um(scenario) if stiffness_models else None
    total = len(balances) * len(models) * len(offsets) * len(losses)
    done = 0
    maps: dict = {}
    start = time.perf_counter()
    for balance in balances:
        chosen = scenario.with_overrides([*_balance_overrides(balance), "condition={}"])
        model, simulator = build_model(chosen, fault_locations=(fault,))
        maps[balance] = {}
        for model_name in models:
            shape = (len(offsets), len(losses))
            raw, rec = np.full(shape, np.nan), np.full(shape, np.nan)
            ser = np.full((*shape, 3), np.nan)
            least_force = np.full(shape, np.nan)
            errors = []
            for i, e in enumerate(offsets):
                for j, loss in enumerate(losses):
                    p = _cell_parameters(model, model_name, e, loss, phase, depth_per_um, fault)
                    try:
                        solution = simulator.run(parameters=p, floquet=False)
                    except SimulationError as error:
                        errors.append(f"offset {e:g} um, fault {loss:g}: {error}")
                    else:
                        run = SimulationRun(chosen, model, simulator, solution, 0.0)
                        raw[i, j], rec[i, j], ser[i, j] = _cell_analysis(run, fault)
                        least_force[i, j] = solution.sun_mesh_force.min()
                    done += 1
                    if progress is not None:
                        progress(done, total)
            says_fault = rec > IMPULSIVE_KURTOSIS
            has_fault = np.array(losses)[None, :] > 0
            maps[balance][model_name] = {
                "kurtosis_raw": raw.tolist(),
                "kurtosis_reconstructed": rec.tolist(),
                "ser": ser.tolist(),
                "rule_says_fault": says_fault.tolist(),
                "rule_right": (says_fault == has_fault).tolist(),
                "min_sun_mesh_force_N": least_force.tolist(),
                "errors": errors,
            }
    return {
        "scenario": scenario.name,
        "overrides": list(scenario.overrides),
        "fault": fault,
        "offsets_um": offsets,
        "faults": losses,
        "phase_deg": float(phase_deg),
        "depth_per_um": depth_per_um,
        "kurtosis_threshold": IMPULSIVE_KURTOSIS,
        "rule": "fault when the reconstructed kurtosis exceeds the threshold",
        "maps": maps,
        "seconds": time.perf_counter() - start,
    }


def _cell_analysis(run, fault: str):
    """Raw and reconstructed kurtosis and SER at 1x-3x mesh, at the fault's abnormal order."""
    from .simulation_report import ias_analysis

    if fault == "sun":
        analysis = ias_analysis(run)
        ser = np.asarray(analysis.ser.values, dtype=float)[:3]
        return analysis.kurtosis_raw, analysis.kurtosis_reconstructed, ser
    from planetias.diagnostics import pearson_kurtosis
    from planetias.diagnostics.fault_location import locate_fault
    from planetias.model.orders import characteristic_orders

    g = run.scenario.parameters.gearset
    o = characteristic_orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)
    x = run.solution.carrier_ias_fluctuation
    orders = {"sun": o.sun_fault, fault: getattr(o, f"{fault}_fault")}
    spr = run.scenario.simulation.samples_per_revolution
    found = locate_fault(x, spr, orders, o.mesh, o.sun_relative).evidence[fault]
    return pearson_kurtosis(x), found.verdict.evidence["kurtosis_reconstructed"], found.ser


def map_table(result: dict) -> str:
    """A markdown table per balance and model: reconstructed kurtosis, SER 1x, right/wrong."""
    lines = []
    faults = result["faults"]
    for balance, by_model in result["maps"].items():
        for model_name, cells in by_model.items():
            right = np.array(cells["rule_right"])
            where = result.get("fault", "sun")
            lines.append(
                f"### {balance}, {model_name}, {where} fault: rule right in "
                f"{int(right.sum())}/{right.size}"
            )
            lines.append("")
            lines.append("| offset [um] \\ fault | " + " | ".join(f"{f:g}" for f in faults) + " |")
            lines.append("|---" * (len(faults) + 1) + "|")
            for i, e in enumerate(result["offsets_um"]):
                row = []
                for j in range(len(faults)):
                    k = cells["kurtosis_reconstructed"][i][j]
                    s1 = cells["ser"][i][j][0]
                    mark = "ok" if cells["rule_right"][i][j] else "WRONG"
                    row.append(f"{k:.2f} / {s1:.3g} {mark}")
                lines.append(f"| {e:g} | " + " | ".join(row) + " |")
            lines.append("")
    lines.append("Cells: reconstructed kurtosis / SER at 1x mesh, and the paper rule's verdict.")
    return "\n".join(lines) + "\n"


def first_order_reach(
    scenario,
    position_errors_deg=(0.0, 0.003, 0.01, 0.03, 0.1),
    offset_um: float = 20.0,
    balances=BALANCES,
    phase_deg: float = 30.0,
) -> dict:
    """How far an offset sun's transmission error reaches the carrier on an asymmetric carrier.

    Three identical, equally spaced planets cancel the transmission error in the carrier's
    torque to first order; a position error ``d`` of planet 2 (``[0, d, 0]`` deg) breaks that.
    For each balance and ``d``: the SER at 1x-3x mesh and the raw and reconstructed kurtosis
    of a ``transmission_error`` eccentricity of ``offset_um`` alone, plus the healthy set's
    reconstructed kurtosis at the same ``d`` (what the position error does by itself).

    Returns
    -------
    dict
        ``{balance: [{position_error_deg, ser, kurtosis_raw, kurtosis_reconstructed,
        healthy_kurtosis_reconstructed, ias_peak_to_peak_rad_per_s}, ...]}``.
    """
    from .simulation_report import SimulationRun, build_model, ias_analysis

    phase = math.radians(phase_deg)
    out: dict = {}
    for balance in balances:
        out[balance] = []
        for d in position_errors_deg:
            chosen = scenario.with_overrides(
                [
                    *_balance_overrides(balance),
                    "condition={}",
                    f"gearset.planet_position_error_deg=[0, {float(d)!r}, 0]",
                ]
            )
            model, simulator = build_model(chosen)
            row = {"position_error_deg": float(d)}
            for key, offset in (("healthy", 0.0), ("eccentric", offset_um)):
                p = model.parameter_vector(
                    eccentricity_offset_a=1e-6 * offset * math.cos(phase),
                    eccentricity_offset_b=1e-6 * offset * math.sin(phase),
                )
                solution = simulator.run(parameters=p, floquet=False)
                analysis = ias_analysis(SimulationRun(chosen, model, simulator, solution, 0.0))
                if key == "healthy":
                    row["healthy_kurtosis_reconstructed"] = float(analysis.kurtosis_reconstructed)
                    continue
                row["ser"] = [float(v) for v in np.asarray(analysis.ser.values)[:3]]
                row["kurtosis_raw"] = float(analysis.kurtosis_raw)
                row["kurtosis_reconstructed"] = float(analysis.kurtosis_reconstructed)
                row["ias_peak_to_peak_rad_per_s"] = float(np.ptp(solution.carrier_ias))
                row["min_sun_mesh_force_N"] = float(solution.sun_mesh_force.min())
            out[balance].append(row)
    return out
