"""Figure functions return figures, select no backend, and show what a reader needs."""

import math
import os
import subprocess
import sys
import types

import numpy as np
import pytest

from planetias.scenarios.figure_io import save_figure


def _spectrum(top: float, step: float = 0.25):
    orders = np.arange(0.0, top, step)
    return types.SimpleNamespace(orders=orders, amplitude=np.exp(-orders / 100.0))


ORDERS = types.SimpleNamespace(mesh=84.0, sun_fault=12.0)


def test_drawing_and_saving_never_load_pyplot_or_choose_a_backend(tmp_path):
    """Nothing in the figure modules goes through pyplot: a notebook's backend is left."""
    code = f"""
import sys, types
import numpy as np
from planetias.scenarios import diagnostics_figures as d, stiffness_figures as s
from planetias.scenarios.figure_io import save_figure
angle = np.linspace(0.1, 12.0, 600)
fig = d.ias_waveform_figure([("x", angle, np.sin(9 * angle))], abnormal_period=0.5)
save_figure(fig, {str(tmp_path / "w.png")!r})
save_figure(s.figure_2_sun_planet(angle, 1e8 + angle), {str(tmp_path / "s.png")!r})
print("matplotlib.pyplot" in sys.modules)
"""
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
    assert (tmp_path / "w.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_save_figure_writes_atomically_and_returns_the_path(tmp_path):
    from matplotlib.figure import Figure

    figure = Figure(figsize=(2, 1))
    figure.subplots().plot([0, 1], [1, 0])
    path = save_figure(figure, tmp_path / "a.png")
    assert path == tmp_path / "a.png"
    assert path.read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png"]  # no temporary left


def test_the_ias_figure_zooms_on_one_abnormal_period():
    from planetias.scenarios.diagnostics_figures import ias_waveform_figure

    angle = 2 * math.pi * np.arange(1, 5 * 500 + 1) / 500
    period = 2 * math.pi / 12
    fig = ias_waveform_figure(
        [("a", angle, np.sin(84 * angle)), ("b", angle, np.cos(84 * angle))],
        abnormal_period=period,
    )
    assert len(fig.axes) == 4  # a full trace and a zoom for each panel
    zoom = fig.axes[1]
    low, high = zoom.get_xlim()
    assert high - low == pytest.approx(period)
    assert fig.axes[0].get_xlim()[1] == pytest.approx(angle[-1])
    without = ias_waveform_figure([("a", angle, np.sin(84 * angle))])
    assert len(without.axes) == 1


def test_the_order_spectrum_shows_the_fourth_mesh_line_and_its_sidebands():
    from planetias.scenarios.diagnostics_figures import order_spectrum_figure

    fig = order_spectrum_figure([("a", _spectrum(600.0))], ORDERS, n_sidebands=3)
    right = fig.axes[0].get_xlim()[1]
    assert right > 4 * 84 + 3 * 12  # the 4x line and its third upper sideband inside


def test_the_per_planet_stiffness_legend_sits_outside_the_panels():
    from planetias.scenarios.stiffness_figures import figure_7_eccentric_sun

    angle = np.linspace(0.0, 1.5, 300)
    stiffness = 1e9 + 1e8 * np.sin(np.arange(3)[:, None] + 20 * angle[None, :])
    fig = figure_7_eccentric_sun(angle, stiffness, healthy=np.full_like(stiffness, 1e9))
    assert len(fig.legends) == 1
    assert all(ax.get_legend() is None for ax in fig.axes)


def test_single_panel_figures_draw_into_given_axes():
    from matplotlib.figure import Figure

    from planetias.scenarios.stiffness_figures import figure_2_sun_planet

    host = Figure()
    left, right = host.subplots(1, 2)
    assert figure_2_sun_planet(np.linspace(0, 1, 50), np.ones(50), ax=right) is host
    assert right.lines and not left.lines
    from planetias.scenarios.diagnostics_figures import ias_waveform_figure, order_spectrum_figure

    assert order_spectrum_figure([("a", _spectrum(400.0))], ORDERS, ax=left) is host
    assert left.lines and len(host.axes) == 2
    angle = np.linspace(0.01, 6.0, 300)
    with pytest.raises(ValueError, match="one panel without a zoom"):
        ias_waveform_figure([("a", angle, angle)], abnormal_period=0.5, ax=left)
    with pytest.raises(ValueError, match="one panel"):
        ias_waveform_figure([("a", angle, angle), ("b", angle, angle)], ax=left)


def test_stiffness_text_gives_every_number_its_unit():
    from planetias.commands.stiffness import _with_units

    shown = _with_units(
        {
            "method": "potential_energy",
            "sun_planet": {"min": 5.9e8, "contact_ratio": 1.6, "fourier_harmonics": 15},
            "fit": {"fourier_fit_error": {"max": 0.4}},
            "eccentricity": {"eccentricity": 1e-5, "phase": 0.0},
        }
    )
    assert shown["sun_planet"]["min"] == "5.9e+08 N/m"
    assert shown["sun_planet"]["contact_ratio"].startswith("1.6 pairs")
    assert shown["sun_planet"]["fourier_harmonics"] == 15  # a count, no unit
    assert shown["fit"]["fourier_fit_error"]["max"] == "0.4 of the peak-to-peak"
    assert shown["eccentricity"] == {"eccentricity": "1e-05 m", "phase": "0 rad"}


def test_the_command_line_chooses_a_display_free_backend(monkeypatch, capsys):
    from planetias.cli import main

    monkeypatch.delenv("MPLBACKEND", raising=False)
    assert main(["--version"]) == 0
    assert os.environ["MPLBACKEND"] == "Agg"
    monkeypatch.setenv("MPLBACKEND", "svg")
    main(["--version"])
    assert os.environ["MPLBACKEND"] == "svg"  # the user's choice is kept
