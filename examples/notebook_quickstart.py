"""From a scenario name to a figure of the fit, in four lines (as in a notebook).

A recording of the paper's faulty gearbox is simulated with its encoder (``planetias.record``),
the model is fitted to it starting from the healthy gearbox (``planetias.identify``), and the
fit is drawn. In a notebook the last line is just ``fit.plot()``.

Run: ``python examples/notebook_quickstart.py [OUT_DIR]``.
"""

import sys
from pathlib import Path

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)

# -- the four lines ------------------------------------------------------------------------
import planetias  # noqa: E402

recording = planetias.record("paper/sun_fault", seed=7)
fit = planetias.identify(recording, "paper/healthy")
fit.plot().savefig(out / "fit.png")
# ----------------------------------------------------------------------------------------

loss = fit.estimates["tooth_stiffness_loss"]
print(f"verdict: {fit.verdict}; tooth stiffness loss {loss.value:.4f} ± {loss.std:.2g}")
print(f"wrote {out / 'fit.png'}")
