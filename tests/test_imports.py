"""The rooms import one way, and matplotlib only loads when a figure is drawn."""

import subprocess
import sys


def test_model_diagnostics_estimation_leave_matplotlib_unloaded():
    code = (
        "import sys\n"
        "import planetias.model, planetias.model.dynamics, planetias.model.simulation\n"
        "import planetias.diagnostics, planetias.estimation\n"
        "import planetias.scenarios.loader, planetias.cli\n"
        "print('matplotlib' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_diagnostics_do_not_import_the_model():
    code = "import sys, planetias.diagnostics\nprint('planetias.model' in sys.modules)\n"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_no_room_imports_the_public_face():
    """The rooms are below the API and the CLI: importing all of them leaves planetias.api,
    planetias.cli and planetias.commands unloaded."""
    code = (
        "import sys, pkgutil, importlib\n"
        "import planetias.model, planetias.diagnostics, planetias.estimation, planetias.scenarios\n"
        "for room in ('infrastructure', 'model', 'diagnostics', 'estimation', 'scenarios'):\n"
        "    package = importlib.import_module('planetias.' + room)\n"
        "    for info in pkgutil.walk_packages(package.__path__, package.__name__ + '.'):\n"
        "        importlib.import_module(info.name)\n"
        "face = ('planetias.api', 'planetias.results', 'planetias.cli', 'planetias.commands')\n"
        "print(sorted(m for m in sys.modules if m.startswith(face)))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_no_import_cycles_within_or_between_modules():
    """No module imports, even lazily inside a function, one that imports it back (directly
    or around a loop): each concept is built on the ones below it."""
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    rooms = {"model": "model", "diagnostics": "diagnostics", "estimation": "estimation"}
    rooms.update(scenarios="scenarios", infrastructure="infrastructure", planetias="planetias")
    graph: dict[str, set[str]] = {}
    for room, folder in rooms.items():
        package = "planetias" if room == "planetias" else f"planetias.{room}"
        for path in (root / folder).rglob("*.py"):
            relative = path.relative_to(root / folder).with_suffix("")
            parts = [p for p in relative.parts if p != "__init__"]
            name = ".".join([package, *parts])
            here = name if path.name == "__init__.py" else name.rpartition(".")[0]
            edges = graph.setdefault(name, set())
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if isinstance(node, ast.ImportFrom):
                    if node.level:
                        base = here.rsplit(".", node.level - 1)[0] if node.level > 1 else here
                        target = f"{base}.{node.module}" if node.module else base
                    else:
                        target = node.module or ""
                    if target.startswith("planetias"):
                        edges.add(target)
    graph = {k: {t for t in v if t in graph and t != k} for k, v in graph.items()}
    state: dict[str, int] = {}
    cycles = []

    def visit(node, trail):
        state[node] = 1
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycles.append([*trail[trail.index(nxt) :], nxt])
            elif nxt not in state:
                visit(nxt, [*trail, nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    packages = {n for n in graph if (root / n.replace("planetias.", "").replace(".", "/")).is_dir()}
    real = [c for c in cycles if not set(c) & packages]  # a package's __init__ re-exports
    assert not real, "\n".join(" -> ".join(c) for c in real)


#: The rooms each room may import (itself always): the direction of docs/architecture.md.
ALLOWED = {
    "infrastructure": set(),
    "model": {"infrastructure"},
    "diagnostics": {"infrastructure"},
    "estimation": {"infrastructure", "model", "diagnostics"},
    "scenarios": {"infrastructure", "model", "diagnostics"},
}


def _imported_rooms(folder):
    """(module path, room) for every import of a planetias room in the files of ``folder``,
    relative imports resolved, lazy ones inside functions included."""
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    for path in (root / folder).rglob("*.py"):
        parts = path.relative_to(root).with_suffix("").parts
        package = ["planetias", *parts[:-1]]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = package[: len(package) - node.level + 1]
                target = [*base, *(node.module.split(".") if node.module else [])]
            elif isinstance(node, ast.ImportFrom):
                target = (node.module or "").split(".")
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.startswith("planetias."):
                        yield path.name, alias.name.split(".")[1]
                continue
            else:
                continue
            if target[0] == "planetias" and len(target) > 1:
                yield path.name, target[1]


def test_each_room_imports_only_the_rooms_below_it():
    """model and diagnostics import no other room but the infrastructure; estimation and
    scenarios import model and diagnostics, never each other; nothing imports the face."""
    wrong = [
        f"{folder}/{name} imports planetias.{room}"
        for folder, allowed in ALLOWED.items()
        for name, room in _imported_rooms(folder)
        if room != folder and room not in allowed
    ]
    assert not wrong, "\n".join(wrong)
