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
