"""A custom gear set from Python: four planets, a sun that does not divide the ring.

Starts from a shipped scenario and changes the tooth counts (derived quantities such as the
centre distance and profile shifts follow), then prints the characteristic orders, the lowest
natural frequencies and the carrier IAS of a one-revolution simulation.

Run: ``python examples/custom_gear_set.py``.
"""

import numpy as np

import planetias
from planetias.model.modes import modal_analysis

# 20 + 2*32 = 84 (a standard set); (20 + 84)/4 = 26, so four planets can be equally spaced.
OVERRIDES = [
    "gearset.planets=4",
    "gearset.teeth.sun=20",
    "gearset.teeth.planet=32",
    "gearset.teeth.ring=84",
    "gearset.center_distance_mm=null",
    "simulation.carrier_revolutions=1",
]


def main() -> None:
    scenario = planetias.load_scenario("paper/sun_fault", OVERRIDES)
    g = scenario.parameters.gearset
    orders = planetias.characteristic_orders(scenario)
    print("orders per carrier revolution:", {k: round(v, 4) for k, v in orders.to_dict().items()})
    print(
        f"contact ratios: sun-planet {g.sun_planet_contact_ratio:.3f}, "
        f"ring-planet {g.ring_planet_contact_ratio:.3f}"
    )
    simulation = planetias.simulate(scenario, floquet=False)
    model, solution = simulation.run.model, simulation.solution
    print(
        "lowest natural frequencies [Hz]:",
        np.round(modal_analysis(model).natural_frequencies_hz[:4], 1),
    )
    print(
        f"mean carrier speed {solution.carrier_ias.mean():.6f} rad/s "
        f"(expected {model.carrier_speed:.6f}); IAS p-p {np.ptp(solution.carrier_ias):.4f} rad/s"
    )


if __name__ == "__main__":
    main()
