"""Figure functions return figures, select no backend, and show what a reader needs."""

import math
import os
import subprocess
import sys
import types

import numpy as np
import pytest

from planetias.scenarios.reports.figure_io import save_figure


def _spectrum(top: float, step: float = 0.25):
    orders = np.arange(0.0, top, step)
    return types.SimpleNamespace(orders=orders, amplitude=np.exp(-orders / 100.0))


ORDERS = types.SimpleNamespace(mesh=84.0, sun_fault=12.0)


def test_drawing_and_saving_never_load_pyplot_or_choose_a_backend(tmp_path):
    """Nothing in the figure modules goes through pyplot: a notebook's backend is left."""
    code = f"""
import sys, types
import numpy as np
from planetias.scenarios.reports import diagnostics_figures as d, stiffness_figures as s
from planetias.scenarios.reports.figure_io import save_figure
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
    from planetias.scenarios.reports.diagnostics_figures import ias_waveform_figure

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
    from planetias.scenarios.reports.diagnostics_figures import order_spectrum_figure

    fig = order_spectrum_figure([("a", _spectrum(600.0))], ORDERS, n_sidebands=3)
    right = fig.axes[0].get_xlim()[1]
    assert right > 4 * 84 + 3 * 12  # the 4x line and its third upper sideband inside


def test_the_per_planet_stiffness_legend_sits_outside_the_panels():
    from planetias.scenarios.reports.stiffness_figures import figure_7_eccentric_sun

    angle = np.linspace(0.0, 1.5, 300)
    stiffness = 1e9 + 1e8 * np.sin(np.arange(3)[:, None] + 20 * angle[None, :])
    fig = figure_7_eccentric_sun(angle, stiffness, healthy=np.full_like(stiffness, 1e9))
    assert len(fig.legends) == 1
    assert all(ax.get_legend() is None for ax in fig.axes)


def test_single_panel_figures_draw_into_given_axes():
    from matplotlib.figure import Figure

    from planetias.scenarios.reports.stiffness_figures import figure_2_sun_planet

    host = Figure()
    left, right = host.subplots(1, 2)
    assert figure_2_sun_planet(np.linspace(0, 1, 50), np.ones(50), ax=right) is host
    assert right.lines and not left.lines
    from planetias.scenarios.reports.diagnostics_figures import (
        ias_waveform_figure,
        order_spectrum_figure,
    )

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


def _batch_row(name, gearbox, verdict, loss=None, depth=None, offset=None, status="ok"):
    from planetias.scenarios.batch.table import COLUMNS

    row = dict.fromkeys(COLUMNS)
    row.update(name=name, gearbox=gearbox, status=status, verdict=verdict)
    for key, value in (
        ("tooth_stiffness_loss", loss),
        ("eccentricity_depth", depth),
        ("eccentricity_offset_um", offset),
    ):
        if value is not None:
            row.update({key: value, f"{key}_lo": 0.9 * value, f"{key}_hi": 1.1 * value + 0.01})
    return row


def test_the_batch_summary_draws_only_what_the_rows_hold_on_integer_counts():
    """A batch identified with a paper scenario holds the loss and Eq. 14's depth, not the
    sun's offset: no offset panel (and no '--diagnose-only?' for a batch that identified);
    three recordings counted on ticks 0, 1, 2, 3, never 0.5; the legend beside the axes."""
    from planetias.scenarios.reports.batch_figures import batch_figure

    rows = [
        _batch_row("r1", "WT01", "localized fault", loss=0.3, depth=0.01),
        _batch_row("r2", "WT01", "healthy", loss=0.001, depth=0.02),
        _batch_row("r3", "WT02", None, status="error"),
    ]
    figure = batch_figure(rows)
    titles = [ax.get_title() for ax in figure.axes]
    assert titles == [
        "verdicts per gearbox",
        "tooth stiffness loss, 95 % intervals",
        "eccentricity depth, 95 % intervals",
    ]
    assert not any("not identified" in t.get_text() for ax in figure.axes for t in ax.texts)
    counts = figure.axes[0]
    ticks = [t for t in counts.get_yticks() if counts.get_ylim()[0] <= t <= counts.get_ylim()[1]]
    assert ticks and all(float(t).is_integer() for t in ticks), ticks
    legend = counts.get_legend()
    assert legend is not None and legend.get_bbox_to_anchor().x0 >= counts.bbox.x1 - 1e-6
    # a realistic batch holds the offset instead; a diagnosis-only one no estimate at all
    realistic = batch_figure([_batch_row("r4", "WT03", "eccentricity", loss=0.0, offset=20.0)])
    assert [ax.get_title() for ax in realistic.axes][1:] == [
        "tooth stiffness loss, 95 % intervals",
        "sun offset, 95 % intervals",
    ]
    diagnosed = batch_figure([_batch_row("r5", "WT03", "healthy")])
    assert [ax.get_title() for ax in diagnosed.axes] == ["verdicts per gearbox"]


def test_the_trend_figure_draws_only_what_the_rows_hold():
    from planetias.scenarios.reports.batch_figures import trend_figure

    rows = [_batch_row(f"a{i}", "WT01", "healthy", loss=0.01 * i, depth=0.02) for i in (1, 2)]
    for i, row in enumerate(rows):
        row.update(_t=float(i), _flags=())
    figure = trend_figure({"WT01": rows})
    assert [ax.get_ylabel() for ax in figure.axes] == [
        "tooth stiffness loss [-]",
        "eccentricity depth [-]",
    ]
    legend = figure.axes[0].get_legend()
    assert legend is not None and legend.get_bbox_to_anchor().x0 >= figure.axes[0].bbox.x1 - 1e-6
    empty = [_batch_row("a1", "WT01", "healthy")]
    empty[0].update(_t=0.0, _flags=())
    texts = [t.get_text() for ax in trend_figure({"WT01": empty}).axes for t in ax.texts]
    assert texts == ["no estimates (--diagnose-only?)"]
