"""Regenerate the golden masters: ``python tests/golden/regenerate.py``.

Writes ``paper_conditions.json``: for each shipped paper scenario at one carrier revolution
(four excitation periods of the periodic orbit; kurtosis and SER are the same as over five),
the carrier IAS indicators and the amplitudes at a few characteristic orders. Regenerate only
after a deliberate change to the model, and say why in the commit message.
"""

import json
from pathlib import Path

import numpy as np

from planetias.diagnostics import order_spectrum
from planetias.scenarios.loader import load_scenario
from planetias.scenarios.reports.simulation_report import ias_analysis, simulate_scenario

HERE = Path(__file__).resolve().parent
CONDITIONS = ("healthy", "sun_fault", "sun_eccentricity", "sun_fault_eccentricity")
ORDERS = (12, 24, 72, 84, 96, 168, 252)


def compute() -> dict:
    out = {}
    for name in CONDITIONS:
        scenario = load_scenario(f"paper/{name}", overrides=["simulation.carrier_revolutions=1"])
        run = simulate_scenario(scenario, quiet=True, floquet=False)
        analysis = ias_analysis(run)
        signal = run.solution.carrier_ias_fluctuation
        spectrum = order_spectrum(signal, 2500)
        rms = float(np.sqrt(np.mean(analysis.reconstruction.signal**2) / np.mean(signal**2)))
        out[name] = {
            "reconstructed_rms_ratio": rms,
            "kurtosis_raw": float(analysis.kurtosis_raw),
            "kurtosis_reconstructed": float(analysis.kurtosis_reconstructed),
            "ser": [float(v) for v in analysis.ser.values],
            "carrier_ias_peak_to_peak": float(np.ptp(run.solution.carrier_ias)),
            "amplitude_at_order": {str(o): float(spectrum.amplitude_at([o])[0]) for o in ORDERS},
        }
    return out


if __name__ == "__main__":
    path = HERE / "paper_conditions.json"
    path.write_text(json.dumps(compute(), indent=2) + "\n")
    print(f"wrote {path}")
