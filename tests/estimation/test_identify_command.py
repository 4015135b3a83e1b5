"""``planetias identify``: exit codes, JSON, figures; the 'both' twin experiment end to end.

The 'both' recording is made by ``planetias record``. The others are written with
``planetias.scenarios.recordings.recording_io`` from the fit's own encoder model
(:func:`planetias.estimation.ideal_pulse_times`) with the artefacts of ``simulated_recording``,
and say their first line in their metadata.
"""

from __future__ import annotations

import json
import math

import pytest

from planetias import cli
from planetias.model.dynamics import PlanetaryModel
from planetias.model.encoder_edges import ideal_edge_times
from planetias.scenarios.loader import load_scenario
from planetias.scenarios.recordings.recording_io import simulated_recording, write_recording


def run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def record(identifier, path, name, intervals, noise=0.002, jitter_s=10e-9, seed=7):
    """A recording file made as ``planetias record`` makes it (the simulator's edges)."""
    scenario = load_scenario(
        f"paper/{name}", [f"simulation.carrier_revolutions={intervals / 2500}"]
    )
    times = ideal_edge_times(PlanetaryModel(scenario.parameters), scenario.simulation, 2500)
    recording = simulated_recording(
        times,
        2500,
        ias_noise_rad_per_s=noise,
        timing_jitter_s=jitter_s,
        seed=seed,
        metadata={"first_pulse_line": 2},
    )
    write_recording(path, recording)
    return path


def test_a_short_recording_exits_2_with_its_figures(identifier, tmp_path, capsys):
    path = record(identifier, tmp_path / "short.npz", "sun_fault", 300)
    out_dir = tmp_path / "out"
    code, out, err = run(
        capsys,
        "identify",
        str(path),
        "--scenario",
        "paper/sun_fault",
        "--json",
        "--out",
        str(out_dir),
        "-q",
    )
    assert code == 2
    assert "fewer than one excitation period (625 lines)" in err
    doc = json.loads(out)
    assert doc["identified"] is False and doc["recording"]["identifiable"] is False
    assert (out_dir / "identification.json").exists() and (out_dir / "quality.png").exists()


def test_a_noisy_recording_exits_2_with_the_snr_at_the_abnormal_order(identifier, tmp_path, capsys):
    path = record(identifier, tmp_path / "noisy.csv", "sun_fault", 1300, noise=1.5, jitter_s=0.0)
    code, _, err = run(capsys, "identify", str(path), "--scenario", "paper/sun_fault", "-q")
    assert code == 2
    assert "too noisy" in err and "abnormal order 12 at SNR" in err and "\n" not in err.strip()


def test_a_fit_that_does_not_converge_exits_1_with_its_last_iterate(identifier, tmp_path, capsys):
    path = record(identifier, tmp_path / "fault.npz", "sun_fault", 2500)
    code, out, err = run(
        capsys,
        "identify",
        str(path),
        "--scenario",
        "paper/sun_fault",
        "--max-iterations",
        "1",
        "--json",
        "-q",
    )
    assert code == 1
    doc = json.loads(out)
    assert doc["converged"] is False and "last_iterate" in doc
    assert "not an estimate" in err
    assert "tooth_stiffness_loss" not in doc


def test_bad_options_exit_2(identifier, tmp_path, capsys):
    path = record(identifier, tmp_path / "fault.npz", "sun_fault", 700)
    code, _, err = run(
        capsys, "identify", str(path), "--scenario", "paper/sun_fault", "--nuisance", "speed"
    )
    assert code == 2 and "nuisance ['speed']" in err
    code, _, err = run(
        capsys, "identify", str(tmp_path / "missing.npz"), "--scenario", "paper/sun_fault"
    )
    assert code == 2


@pytest.mark.slow
def test_both_conditions_end_to_end(identifier, tmp_path, capsys):
    """The fourth twin experiment: a fault beside an eccentricity, recorded by
    ``planetias record`` (its simulator's edges and encoder artefacts) and identified."""
    path = tmp_path / "both.h5"
    code, _, err = run(
        capsys,
        "record",
        "paper/sun_fault_eccentricity",
        "--out",
        str(path),
        "--seed",
        "7",
        "--quiet",
        "--set",
        "simulation.carrier_revolutions=10",
        "--set",
        "encoder.ias_noise_rad_per_s=0.002",
        "--set",
        "encoder.timing_jitter_ns=10",
    )
    assert code == 0, err
    out_dir = tmp_path / "result"
    # the scenario's condition is ignored: a healthy scenario gives the gear set
    code, out, err = run(
        capsys,
        "identify",
        str(path),
        "--scenario",
        "paper/healthy",
        "--json",
        "--out",
        str(out_dir),
    )
    assert code == 0, err
    doc = json.loads(out)
    assert doc["verdict"] == "both"
    assert doc["fault_location"] == "sun" and "fit_verdict" not in doc  # the fit's own gear
    loss = doc["tooth_stiffness_loss"]
    assert (
        abs(loss["value"] - 0.3) <= 3 * loss["std"]
        and loss["ci95"][0] < 0.3 < loss["ci95"][1] + 3 * loss["std"]
    )
    depth = doc["eccentricity_depth"]
    assert abs(depth["value"] - 0.5) <= 3 * depth["std"]
    phase = doc["eccentricity_phase_deg"]
    error = (phase["value"] - 0.0 + 60.0) % 120.0 - 60.0
    assert abs(error) <= 3 * phase["std"] and abs(error) < 5.0
    assert 0.0 <= phase["value"] < 120.0 and "modulo 120" in phase["note"]
    assert doc["fault_tooth"] in (0, 7, 14)
    # the recorder's edges are exact enough not to bias the nuisance unknowns
    # (one sample a line: the load 0.1 N m low and the encoder offset 6 deviations off)
    load, offset = doc["load_torque"], doc["encoder_offset"]
    assert abs(load["value"] - 75.0) <= 3 * load["std"], load
    assert abs(offset["value"]) <= 3 * offset["std"], offset
    assert doc["fault_tooth_detail"]["identifiable"] is True
    for key in ("residual_rms", "iterations", "seconds", "evidence", "correlation"):
        assert key in doc
    assert math.isclose(doc["residual_rms"], doc["noise_rms"], rel_tol=0.05)
    names = doc["correlation"]["names"]
    assert names[:3] == ["stiffness_loss", "eccentricity_a", "eccentricity_b"]
    for figure in ("fit.png", "residual.png", "estimates.png", "identification.json"):
        assert (out_dir / figure).stat().st_size > 0
    saved = json.loads((out_dir / "identification.json").read_text())
    assert saved["verdict"] == "both"


def test_a_figure_that_cannot_be_drawn_does_not_take_the_identification_with_it(
    identifier, tmp_path, capsys, monkeypatch
):
    """A depth past its bound once made the estimates figure raise, and the output folder,
    written as a set, kept nothing of a minute's identification."""
    from planetias.scenarios.reports import identify_figures

    def broken(result):
        raise RuntimeError("cannot draw")

    monkeypatch.setattr(identify_figures, "estimates_figure", broken)
    path = record(identifier, tmp_path / "healthy.npz", "healthy", 2500)
    out_dir = tmp_path / "out"
    code, out, err = run(
        capsys, "identify", str(path), "--scenario", "paper/healthy", "--json", "-q",
        "--out", str(out_dir),
    )  # fmt: skip
    assert code == 1
    assert "estimates.png: RuntimeError: cannot draw" in err and "please report it" in err
    doc = json.loads(out)
    saved = json.loads((out_dir / "identification.json").read_text())
    assert saved["verdict"] == doc["verdict"]
    assert (out_dir / "fit.png").stat().st_size > 0 and not (out_dir / "estimates.png").exists()
