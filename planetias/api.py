"""The public API: from a scenario to a simulation, a recording, a diagnosis and a fit.

Every function takes a scenario as a :class:`~planetias.scenarios.loader.Scenario` or as what
:func:`load_scenario` takes (a shipped name such as ``"paper/sun_fault"`` or a YAML path), and
returns a result of :mod:`planetias.results` with ``.to_dict()`` (the document the command
line's ``--json`` prints) and ``.plot(ax=None)`` (a matplotlib Figure). Nothing here prints
unless ``quiet=False``; nothing imports matplotlib until a figure is drawn.

Examples
--------
>>> import planetias
>>> recording = planetias.record("paper/sun_fault", seed=1)          # doctest: +SKIP
>>> fit = planetias.identify(recording, "paper/healthy")            # doctest: +SKIP
>>> fit.verdict, fit.estimates["tooth_stiffness_loss"].value        # doctest: +SKIP
>>> fit.plot()                                                      # doctest: +SKIP
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import numpy as np

from .diagnosis import diagnose
from .identification import (
    PreparedIdentification,
    fit_prepared,
    identification_settings,
    identify,
    prepare_identification,
)
from .inputs import characteristic_orders, load_scenario, read_recording
from .results import Comparison, MeshStiffness, Recording, Simulation
from .tuning import baseline

__all__ = [
    "VARIANTS",
    "PreparedIdentification",
    "baseline",
    "characteristic_orders",
    "compare",
    "diagnose",
    "fit_prepared",
    "identification_settings",
    "identify",
    "load_scenario",
    "mesh_stiffness",
    "prepare_identification",
    "read_recording",
    "record",
    "simulate",
]

log = logging.getLogger(__name__)

#: The model variants :func:`compare` runs by default: the three torque balances, and Lin and
#: Parker's translational-torsional model.
VARIANTS = ("paper", "classical", "pin_compliant", "translational_torsional")


def mesh_stiffness(scenario, samples: int = 2048) -> MeshStiffness:
    """Each planet's sun-planet and ring-planet mesh stiffness over one carrier revolution.

    The scenario's condition is included (the fault's tooth, Eq. 14's eccentricity).

    Parameters
    ----------
    scenario : Scenario, str or path
    samples : int
        Points over the revolution.
    """
    from planetias.model.dynamics import PlanetaryModel

    if isinstance(samples, bool) or int(samples) != samples or samples < 8:
        raise ValueError(f"samples={samples!r} must be an integer >= 8")
    scenario = load_scenario(scenario)
    model = PlanetaryModel(scenario.parameters)
    angle = np.linspace(0.0, 2 * np.pi, int(samples), endpoint=False)
    sun, ring = model.mesh_stiffness.map(int(samples))(angle, model.nominal_parameters)
    return MeshStiffness(scenario, angle, np.asarray(sun), np.asarray(ring))


# -- simulation -------------------------------------------------------------------------------
def simulate(scenario, *, floquet: bool = True, quiet: bool = True) -> Simulation:
    """Simulate a scenario from its periodic steady state (or its transient, as it says).

    Parameters
    ----------
    scenario : Scenario, str or path
    floquet : bool
        Compute every Floquet multiplier of the orbit (one more integration).
    quiet : bool
        No progress on stderr.

    Raises
    ------
    SimulationError
        The integration failed; ``UnstableOrbitError`` for an unstable orbit.
    """
    from planetias.scenarios.reports.simulation_report import simulate_scenario

    scenario = load_scenario(scenario)
    run = simulate_scenario(scenario, quiet=quiet, floquet=floquet)
    return Simulation(scenario, run.solution, run)


def record(
    scenario,
    seed: int | None = None,
    *,
    sample_rate: float | None = None,
    signal: str = "ttl",
    noise: float = 0.0,
    rise_time: float = 0.0,
    quiet: bool = True,
) -> Recording:
    """What the carrier encoder would record: ``planetias record`` without the file.

    The scenario is simulated and its edges get the encoder's artefacts (its own line
    pattern, then the seeded jitter, IAS noise and counter quantization). ``.save(path)``
    writes it and its truth.

    Parameters
    ----------
    scenario : Scenario, str or path
    seed : int, optional
        Seed of the noise, jitter and quantization (default ``encoder.seed``).
    sample_rate : float, optional
        Also form the A/B/Z channels a DAQ at this rate [Hz] would hold (saved instead of
        the edge times).
    signal, noise, rise_time
        The sampled channels' form: ``'ttl'`` or ``'sine'``, rms noise [fraction of the
        amplitude], TTL edge ramp [s].
    quiet : bool
        No progress on stderr.
    """
    from planetias.scenarios.recordings.recorder import record_scenario

    recorded = record_scenario(
        load_scenario(scenario),
        seed,
        sample_rate=sample_rate,
        signal=signal,
        noise=noise,
        rise_time=rise_time,
        quiet=quiet,
    )
    truth = recorded.truth("", "")
    return Recording(recorded.recording, truth, recorded)


def compare(scenario, variants: Sequence[str] | None = None, *, quiet: bool = True) -> Comparison:
    """One scenario under each torque balance (and the translational model), side by side.

    Parameters
    ----------
    scenario : Scenario, str or path
    variants : sequence of str, optional
        From :data:`VARIANTS` (default all of them).
    quiet : bool
        No progress on stderr.
    """
    from planetias.scenarios.reports.torque_balance_comparison import compare_variants

    chosen = list(VARIANTS if variants is None else variants)
    unknown = [v for v in chosen if v not in VARIANTS]
    if unknown or not chosen:
        raise ValueError(f"variants={chosen!r}: choose from {', '.join(VARIANTS)}")
    scenario = load_scenario(scenario)
    return Comparison(scenario, compare_variants(scenario, chosen, quiet=quiet))
