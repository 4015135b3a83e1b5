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
        "for room in ('model', 'diagnostics', 'estimation', 'scenarios'):\n"
        "    package = importlib.import_module('planetias.' + room)\n"
        "    for info in pkgutil.iter_modules(package.__path__):\n"
        "        importlib.import_module(f'planetias.{room}.{info.name}')\n"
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
    rooms.update(scenarios="scenarios", planetias="planetias")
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
