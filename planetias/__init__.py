"""planetias: a CasADi model and estimation workbench for planetary gearboxes.

The public API (each documented in ``docs/api.md``)::

    import planetias
    scenario = planetias.load_scenario("paper/sun_fault")
    recording = planetias.record(scenario, seed=1)
    fit = planetias.identify(recording, "paper/healthy")
    fit.plot()                      # a matplotlib Figure

``load_scenario``, ``simulate``, ``record``, ``read_recording``, ``diagnose``, ``identify``,
``baseline``, ``compare``, ``characteristic_orders`` and ``mesh_stiffness`` are loaded on
first use (``Baseline``, the result of ``baseline``, with the other results), so
``import planetias`` is quick and imports neither CasADi nor matplotlib.

The four rooms are subpackages: :mod:`planetias.model` (what the gearbox is),
:mod:`planetias.diagnostics` (what a signal says), :mod:`planetias.estimation` (what the
gearbox must have been) and :mod:`planetias.scenarios` (scenario files, recording formats,
figures); this package is their public face and holds the command line.
"""

from __future__ import annotations

import importlib
import os
import sys
from typing import Any

__version__ = "0.1.0"

_API = (
    "baseline",
    "characteristic_orders",
    "compare",
    "diagnose",
    "identify",
    "load_scenario",
    "mesh_stiffness",
    "read_recording",
    "record",
    "simulate",
)
_RESULTS = ("Comparison", "Diagnosis", "Identification", "MeshStiffness", "Recording", "Simulation")
_BASELINE = ("Baseline",)

__all__ = [*_API, *_RESULTS, *_BASELINE, "__version__"]


_ROOMS = ("model", "diagnostics", "estimation", "scenarios", "infrastructure")


def _map_rooms_of_a_source_checkout() -> None:
    """Run from a source checkout that is not installed, import the rooms (the checkout's
    top-level ``model/``, ``estimation/``, ...) as ``planetias.model``, ... the way
    pyproject.toml's package-dir maps them on installing. Installed, this is never reached
    (the rooms are found first)."""
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    if os.path.isdir(os.path.join(here, "model")):
        return  # installed as a wheel: the rooms are inside
    try:
        with open(os.path.join(root, "pyproject.toml"), encoding="utf-8") as file:
            if 'name = "planetias"' not in file.read():
                return
    except OSError:
        return
    rooms = {r: os.path.join(root, r) for r in _ROOMS}
    if not all(os.path.isfile(os.path.join(d, "__init__.py")) for d in rooms.values()):
        return
    import importlib.abc
    import importlib.util

    class _Rooms(importlib.abc.MetaPathFinder):
        def find_spec(self, fullname, path=None, target=None):
            parent, _, room = fullname.partition(".")
            if parent != __name__ or room not in rooms:
                return None
            return importlib.util.spec_from_file_location(
                fullname,
                os.path.join(rooms[room], "__init__.py"),
                submodule_search_locations=[rooms[room]],
            )

    sys.meta_path.append(_Rooms())


_map_rooms_of_a_source_checkout()


def __getattr__(name: str) -> Any:
    if name in _API:
        return getattr(importlib.import_module(".api", __name__), name)
    if name in _RESULTS:
        return getattr(importlib.import_module(".results", __name__), name)
    if name in _BASELINE:
        return getattr(importlib.import_module(".tuning", __name__), name)
    raise AttributeError(f"module 'planetias' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_API, *_RESULTS, *_BASELINE])
