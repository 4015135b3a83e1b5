"""How fast bad input is refused (issue 10), as ratios against loading a valid scenario.

Each case runs ``planetias.cli.main`` in this process (the start of Python and the
import of the package are left out: they are the same for every command) and must exit 2;
the baseline is ``planetias scenario paper/healthy`` (exit 0) in the same run. Each figure is
the best of ``REPEATS`` runs. The target: every refusal well under a second. Those after the
YAML is read cost about one valid load; the hostile files cost PyYAML's parse of up to the
32 kB a file may have (a line of 16,000 brackets is scanned whole before the depth limit
stops the composer).

Run: ``python benchmarks/refusals.py`` (a few seconds). The last line holds key=value pairs
for CI.
"""

from __future__ import annotations

import contextlib
import io
import sys
import tempfile
import time
from pathlib import Path

from planetias import cli

REPEATS = 3


def _alias_bomb() -> str:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 9)]
    return "\n".join(lines) + "\n"


FILES = {
    "alias_bomb": _alias_bomb(),
    "deep_flow": "a: " + "[" * 16000 + "]" * 16000 + "\n",  # at the size limit
    "deep_block": "".join(" " * i + f"k{i}:\n" for i in range(60)) + " " * 60 + "v\n",
    "unknown_keys": "".join(f"k{i}: 1\n" for i in range(3000)),
}
OVERRIDES = {
    "sun_24": "gearset.teeth.sun=24",
    "planet_32": "gearset.teeth.planet=32",
    "speed_1e300": "operating.input_speed_rpm=1e300",
    "mass_1e-300": "gearset.masses_kg.sun=1e-300",
    "revolutions_1e7": "simulation.carrier_revolutions=1e7",
    "ppr_1e9": "encoder.ppr=1e9",
    "memory": "simulation.carrier_revolutions=1e5",
}


def seconds(argv: list[str], expected: int) -> float:
    """Best wall time of ``cli.main(argv)`` [s]; its exit code must be ``expected``."""
    best = float("inf")
    for _ in range(REPEATS):
        start = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            code = cli.main(argv)
        best = min(best, time.perf_counter() - start)
        if code != expected:
            raise SystemExit(f"{argv}: exit {code}, expected {expected}")
    return best


def main() -> int:
    baseline = seconds(["scenario", "paper/healthy"], 0)
    times = {}
    with tempfile.TemporaryDirectory() as folder:
        for name, text in FILES.items():
            path = Path(folder) / f"{name}.yaml"
            path.write_text(text, encoding="utf-8")
            times[name] = seconds(["scenario", str(path)], 2)
        for name, override in OVERRIDES.items():
            times[name] = seconds(["scenario", "paper/healthy", "--set", override], 2)
        times["sweep_key"] = seconds(
            ["compare", "paper/healthy", "--out", f"{folder}/c", "--sweep", "model.pin=1,2"], 2
        )
        times["out_is_a_file"] = seconds(["paper", "--out", str(path)], 2)
    print(f"baseline (valid scenario): {baseline * 1e3:.1f} ms")
    for name, value in times.items():
        print(f"{name:16s} {value * 1e3:8.1f} ms  {value / baseline:6.2f}x baseline")
    worst = max(times, key=times.get)
    print(
        f"baseline_ms={baseline * 1e3:.1f} worst={worst} worst_ms={times[worst] * 1e3:.1f} "
        f"worst_ratio={times[worst] / baseline:.2f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
