"""The public API: what a notebook user calls, checked against other paths than its own."""

import json
import subprocess
import sys

import numpy as np
import pytest

import planetias
from planetias.cli import main

SHORT = ["simulation.carrier_revolutions=3"]


def test_import_planetias_loads_neither_casadi_nor_matplotlib():
    code = (
        "import sys, planetias\n"
        "names = planetias.__all__\n"
        "print('casadi' in sys.modules, 'matplotlib' in sys.modules, len(names))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    casadi, matplotlib, count = out.stdout.split()
    assert (casadi, matplotlib) == ("False", "False")
    assert int(count) >= 15


def test_every_exported_name_resolves_and_unknown_names_fail():
    for name in planetias.__all__:
        assert getattr(planetias, name) is not None, name
    with pytest.raises(AttributeError, match="no_such_function"):
        planetias.no_such_function  # noqa: B018


def test_load_scenario_applies_overrides_and_rejects_bad_ones():
    s = planetias.load_scenario("paper/sun_fault", ["condition.sun_fault.stiffness_loss=0.2"])
    assert s.parameters.condition.sun_fault.stiffness_loss == 0.2
    again = planetias.load_scenario(s, ["operating.load_torque_Nm=50"])
    assert again.parameters.operating.load_torque == 50.0
    assert again.parameters.condition.sun_fault.stiffness_loss == 0.2
    with pytest.raises(ValueError, match="stiffness_loss"):
        planetias.load_scenario("paper/sun_fault", ["condition.sun_fault.stiffness_loss=7"])
    with pytest.raises(TypeError, match="KEY=VALUE"):
        planetias.load_scenario("paper/sun_fault", "operating.load_torque_Nm=50")
    with pytest.raises(TypeError, match="Scenario"):
        planetias.load_scenario(42)


def test_characteristic_orders_are_table_2s():
    o = planetias.characteristic_orders("paper/healthy")
    # Table 2 (Zs = 21, Zp = 31, Zr = 84, three planets), per carrier revolution
    assert o.mesh == pytest.approx(84.0)
    assert o.sun_fault == pytest.approx(3 * 84 / 21)
    assert o.sun_relative == pytest.approx(84 / 21)


def test_mesh_stiffness_of_equally_spaced_identical_planets_is_one_curve_shifted():
    """Identical, equally spaced planets mesh alike, each some carrier angle after the other:
    every planet's curve is a circular shift of the first's (checked over all shifts)."""
    stiffness = planetias.mesh_stiffness("paper/healthy", samples=840)
    sun = stiffness.sun_planet
    assert sun.shape == (3, 840)
    for k in sun[1:]:
        errors = [np.max(np.abs(np.roll(sun[0], shift) - k)) for shift in range(840)]
        assert min(errors) < 1e-6 * sun.max()
    faulty = planetias.mesh_stiffness("paper/sun_fault", samples=840).sun_planet
    assert faulty.min() < sun.min()  # the cracked tooth is softer somewhere, never stiffer
    # the curves are truncated Fourier series: the fault's sharp dip rings beside it by up to
    # 0.24 % of the peak stiffness (measured), far below the 19 % of the loss itself
    assert np.all(faulty - sun <= 0.01 * sun.max())
    assert (sun - faulty).max() > 0.1 * sun.max()
    doc = stiffness.to_dict()
    assert doc["unit"] == "N/m" and len(doc["sun_planet"]) == 3


@pytest.fixture(scope="module")
def faulty_recording():
    return planetias.record(planetias.load_scenario("paper/sun_fault", SHORT), seed=5)


def test_record_saves_what_read_recording_reads_back_with_its_truth(faulty_recording, tmp_path):
    assert faulty_recording.ppr == 2500
    assert faulty_recording.pulse_times.size == 3 * 2500 + 1
    written = faulty_recording.save(tmp_path / "rec.h5")
    assert [p.name for p in written] == ["rec.h5", "rec.h5.truth.json"]
    again = planetias.read_recording(tmp_path / "rec.h5")
    np.testing.assert_array_equal(again.pulse_times, faulty_recording.pulse_times)
    assert again.truth["condition"]["label"] == "localized fault"
    assert again.truth["recording"]["file"] == "rec.h5"
    assert again.to_dict()["pulses"] == 7501


def test_diagnose_the_api_and_the_cli_report_the_same(faulty_recording, tmp_path, capsys):
    faulty_recording.save(tmp_path / "rec.npz")
    diagnosis = planetias.diagnose(tmp_path / "rec.npz", "paper/healthy")
    assert diagnosis.verdict == "localized fault"
    code = main(["diagnose", str(tmp_path / "rec.npz"), "--scenario", "paper/healthy", "--json"])
    assert code == 0
    cli = json.loads(capsys.readouterr().out)
    ours = json.loads(json.dumps(diagnosis.to_dict()))
    for key in ("verdict", "kurtosis_raw", "kurtosis_reconstructed", "ser", "samples_used"):
        assert ours[key] == cli[key], key


def test_diagnose_takes_ias_samples_and_refuses_too_few(faulty_recording):
    from planetias.diagnostics import ias_from_pulse_times

    ias = ias_from_pulse_times(faulty_recording.pulse_times, 2500).speed
    from_samples = planetias.diagnose(ias, "paper/healthy")
    from_pulses = planetias.diagnose(faulty_recording, "paper/healthy")
    assert from_samples.verdict == from_pulses.verdict == "localized fault"
    assert from_samples.document["kurtosis_reconstructed"] == pytest.approx(
        from_pulses.document["kurtosis_reconstructed"], rel=1e-9
    )
    with pytest.raises(ValueError, match="one revolution"):
        planetias.diagnose(ias[:100], "paper/healthy")


def test_plot_returns_a_figure_without_choosing_a_backend(faulty_recording):
    code = (
        "import sys, matplotlib\n"
        "before = matplotlib.rcParams['backend']\n"
        "import planetias\n"
        "from matplotlib.figure import Figure\n"
        "s = planetias.load_scenario('paper/healthy', ['simulation.carrier_revolutions=1'])\n"
        "fig = planetias.mesh_stiffness(s, samples=64).plot()\n"
        "print(isinstance(fig, Figure), matplotlib.rcParams['backend'] == before,\n"
        "      'matplotlib.pyplot' in sys.modules)\n"
    )
    env = {"MPLBACKEND": "svg", "PATH": ""}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    )
    assert out.stdout.split() == ["True", "True", "False"]
    figure = faulty_recording.plot()
    assert figure.axes and figure.axes[0].get_xlabel() == "carrier angle [rad]"


def test_plot_draws_into_given_axes(faulty_recording):
    from matplotlib.figure import Figure

    figure = Figure()
    left, right = figure.subplots(1, 2)
    assert faulty_recording.plot(ax=left) is figure
    assert planetias.diagnose(faulty_recording, "paper/healthy").plot(ax=right) is figure
    assert len(left.lines) == 1 and len(right.lines) == 2


def test_a_source_checkout_imports_its_rooms_without_installing():
    """From the checkout with nothing installed (no site, no editable finder: only the
    checkout and the dependencies on the path), ``planetias.model`` and the other rooms are
    the checkout's top-level folders, and importing them loads no matplotlib."""
    import os
    import site
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    deps = [p for p in site.getsitepackages() if os.path.isdir(p)]
    code = (
        "import sys, planetias.model, planetias.estimation, planetias.diagnostics, "
        "planetias.scenarios; print(planetias.model.__file__); "
        "print('matplotlib' in sys.modules)"
    )
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(root), *deps]))
    out = subprocess.run(
        [sys.executable, "-S", "-c", code], cwd=root, env=env, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    first, second = out.stdout.split()
    assert Path(first) == root / "model" / "__init__.py"
    assert second == "False"
