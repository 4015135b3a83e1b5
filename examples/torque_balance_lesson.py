"""The torque-balance lesson from Python: one scenario, three balances, one figure.

Run: ``python examples/torque_balance_lesson.py [OUT_DIR]`` (writes OUT_DIR/lesson.png).
"""

import sys
from pathlib import Path

import numpy as np

from planetias.model.dynamics import PlanetaryModel
from planetias.model.modes import modal_analysis
from planetias.model.simulation import Simulator
from planetias.scenarios.loader import load_scenario
from planetias.scenarios.reports.torque_balance_comparison import static_torque_balance


def main(out_dir: Path) -> None:
    base = load_scenario("paper/sun_fault", overrides=["simulation.carrier_revolutions=1"])
    curves = {}
    for variant in ("paper", "classical", "pin_compliant"):
        scenario = base.with_overrides([f"model.torque_balance={variant}"])
        model = PlanetaryModel(scenario.parameters)
        statics = static_torque_balance(model)
        modes = modal_analysis(model).natural_frequencies_hz
        solution = Simulator(model, scenario.simulation).run(floquet=False)
        curves[variant] = (solution.carrier_angle, solution.carrier_ias_fluctuation)
        print(
            f"{variant:14s} lowest mode {modes[0]:7.1f} Hz  input {statics['input_Nm']:.2f} "
            f"+ ring {statics['ring_Nm']:.2f} - output {statics['output_Nm']:.2f} = "
            f"{statics['residual_Nm']:+.3f} N m  IAS p-p {np.ptp(solution.carrier_ias):.4f} rad/s"
        )
    from matplotlib.figure import Figure  # no pyplot, so no backend to choose

    fig = Figure(figsize=(8, 3.5), layout="constrained")
    ax = fig.subplots()
    for variant, (angle, ias) in curves.items():
        keep = angle <= np.pi / 2
        ax.plot(angle[keep], ias[keep], lw=0.8, label=variant)
    ax.set_xlabel("carrier angle [rad]")
    ax.set_ylabel("carrier IAS - mean [rad/s]")
    ax.legend()
    out_dir.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_dir / "lesson.png", dpi=120)
    print(f"wrote {out_dir / 'lesson.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out/lesson"))
