"""``planetias record`` and ``planetias ias``: outputs, the quality report, and bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from planetias.cli import main
from planetias.diagnostics import ias_from_pulse_times, order_spectrum
from planetias.scenarios.recordings.recording_io import Recording, read_recording, write_recording

CARRIER_SPEED = 900 * 2 * math.pi / 60 / 5  # [rad/s] Table 1 at 900 r/min


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(err: str) -> str:
    assert err.count("\n") == 1 and err.startswith("planetias: error: "), err
    assert "Traceback" not in err
    return err


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """Two recordings: the ideal sun fault (CSV, 2 revolutions) and one with every encoder
    artefact (HDF5, 4 revolutions), each with its truth."""
    folder = tmp_path_factory.mktemp("recordings")
    ideal = folder / "fault.csv"
    assert (
        main(
            [
                "record",
                "paper/sun_fault",
                "--set",
                "simulation.carrier_revolutions=2",
                "--out",
                str(ideal),
                "-q",
            ]
        )
        == 0
    )
    noisy = folder / "noisy.h5"
    assert (
        main(
            [
                "record",
                "paper/sun_fault",
                "--out",
                str(noisy),
                "--seed",
                "7",
                "-q",
                "--set",
                "simulation.carrier_revolutions=4",
                "--set",
                "encoder.line_error_urad_rms=2",
                "--set",
                "encoder.counter_clock_MHz=100",
                "--set",
                "encoder.timing_jitter_ns=2",
            ]
        )
        == 0
    )
    return {"ideal": ideal, "noisy": noisy, "folder": folder}


@pytest.mark.slow
def test_record_writes_the_recording_and_its_truth(recorded):
    r = read_recording(recorded["ideal"])
    assert r.ppr == 2500 and r.n_pulses == 2 * 2500 + 1  # 2 revolutions of intervals
    assert r.ticks is None
    speed = ias_from_pulse_times(r.pulse_times, 2500).speed
    assert speed.mean() == pytest.approx(CARRIER_SPEED, rel=1e-4)
    truth = json.loads(recorded["ideal"].with_name("fault.csv.truth.json").read_text())
    assert truth["scenario"] == "paper/sun_fault"
    assert truth["condition"]["label"] == "localized fault"
    assert truth["condition"]["sun_fault"] == {"tooth": 0, "kind": "uniform", "stiffness_loss": 0.3}
    assert truth["condition"]["sun_eccentricity"] is None
    assert truth["operating"]["input_speed_rpm"] == pytest.approx(900.0)
    assert truth["operating"]["load_torque_Nm"] == pytest.approx(75.0)
    assert truth["encoder"]["ppr"] == 2500 and truth["seed"] == 0
    assert truth["recording"]["pulses"] == r.n_pulses
    assert truth["orders"] == {
        "abnormal": 12.0,
        "mesh": 84.0,
        "sun_relative": 4.0,
        "planet_fault": 84 / 31,
        "ring_fault": 3.0,
    }
    assert truth["condition"]["fault_locations"] == ["sun"]
    assert truth["condition"]["planet_fault"] is None and truth["condition"]["ring_fault"] is None
    assert r.metadata["scenario"] == "paper/sun_fault"
    assert r.metadata["first_pulse_line"] == truth["recording"]["first_pulse_line"] == 2


@pytest.mark.slow
def test_record_applies_the_encoder_artefacts(recorded):
    r = read_recording(recorded["noisy"])
    assert r.clock_frequency == 1e8 and r.ticks is not None
    assert r.n_pulses == 4 * 2500 + 1
    truth = json.loads(recorded["noisy"].with_name("noisy.h5.truth.json").read_text())
    assert truth["seed"] == 7
    assert truth["encoder"]["line_error_rms_rad"] == pytest.approx(2e-6)
    assert truth["encoder"]["timing_jitter_s"] == pytest.approx(2e-9)
    assert truth["encoder"]["counter_clock_Hz"] == pytest.approx(1e8)
    # the line error shows at the carrier harmonics that carry no gear content
    speed = ias_from_pulse_times(r.ticks, 2500, clock_hz=1e8).speed
    spectrum = order_spectrum(speed[:10000], 2500)
    assert np.median(spectrum.amplitude_at(np.arange(1001, 1200, 2))) > 1e-4


def test_record_refuses_bad_outputs_before_simulating(capsys, tmp_path):
    code, _, err = run(capsys, "record", "paper/healthy", "--out", tmp_path / "r.txt")
    assert code == 2 and "unknown recording suffix '.txt'" in one_line_error(err)
    code, _, err = run(capsys, "record", "paper/healthy", "--out", tmp_path / "no" / "r.csv")
    assert code == 2 and "does not exist" in one_line_error(err)
    code, _, err = run(
        capsys, "record", "paper/healthy", "--out", tmp_path / "r.csv", "--seed", "-1"
    )
    assert code == 2 and "--seed -1" in one_line_error(err)
    assert list(tmp_path.iterdir()) == []


def _fake_simulation(monkeypatch):
    """Make ``record`` skip the simulation: a carrier at constant speed."""
    from planetias.scenarios.recordings import recorder

    def edges(scenario, quiet=True):
        count = round(scenario.simulation.carrier_revolutions * 2500) + 1
        return (2 + np.arange(count)) * (2 * math.pi / 2500) / CARRIER_SPEED

    monkeypatch.setattr(recorder, "simulated_edges", edges)


def test_record_interrupted_leaves_nothing(capsys, tmp_path, monkeypatch):
    from planetias.scenarios.recordings import recording_io

    _fake_simulation(monkeypatch)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(recording_io, "recording_bytes", interrupted)
    code, _, err = run(capsys, "record", "paper/healthy", "--out", tmp_path / "r.npz")
    assert code == 130 and "interrupted" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("failing_write", [1, 2])
def test_record_failing_write_keeps_the_old_pair(capsys, tmp_path, monkeypatch, failing_write):
    """A disk that fills while the recording (1) or its truth (2) is written leaves the
    previous recording and truth as they were, and no temporary."""
    from planetias.infrastructure import atomic

    _fake_simulation(monkeypatch)
    (tmp_path / "r.npz").write_bytes(b"old recording")
    (tmp_path / "r.npz.truth.json").write_text("old truth")
    real_fsync, calls = atomic.os.fsync, []

    def full_disk(fd):
        calls.append(fd)
        if len(calls) == failing_write:
            raise OSError(28, "No space left on device")
        real_fsync(fd)

    monkeypatch.setattr(atomic.os, "fsync", full_disk)
    code, _, err = run(capsys, "record", "paper/healthy", "--out", tmp_path / "r.npz")
    assert code == 1 and "No space left on device" in one_line_error(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.npz", "r.npz.truth.json"]
    assert (tmp_path / "r.npz").read_bytes() == b"old recording"
    assert (tmp_path / "r.npz.truth.json").read_text() == "old truth"


def test_record_refuses_artefacts_that_break_the_pulse_order(capsys, tmp_path, monkeypatch):
    _fake_simulation(monkeypatch)
    code, _, err = run(
        capsys,
        "record",
        "paper/healthy",
        "--out",
        tmp_path / "r.npz",
        "--set",
        "encoder.timing_jitter_ns=1e6",
    )
    assert code == 2
    assert "encoder: timing_jitter_s=0.001 is too large" in one_line_error(err)
    assert list(tmp_path.iterdir()) == []


# -- ias ------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_ias_writes_angle_time_speed_and_report(capsys, recorded, tmp_path, suffix):
    out = tmp_path / f"ias{suffix}"
    code, stdout, err = run(capsys, "ias", recorded["ideal"], "--out", out)
    assert code == 0, err
    assert "pulse train: 5001 pulses, ppr=2500" in err and "no defects found" in err
    assert f"wrote {out}" in stdout
    if suffix == ".npz":
        with np.load(out) as data:
            angle, speed = data["carrier_angle_rad"], data["ias_rad_per_s"]
            report = json.loads(str(data["report"]))
            assert data["time_s"].shape == speed.shape
    else:
        rows = np.loadtxt(out, delimiter=",", comments="#", skiprows=4)
        angle, speed = rows[:, 0], rows[:, 2]
        line = next(x for x in out.read_text().splitlines() if x.startswith("# report="))
        report = json.loads(line.removeprefix("# report="))
    assert speed.size == 5000
    np.testing.assert_allclose(np.diff(angle), 2 * math.pi / 2500, rtol=1e-9)
    assert speed.mean() == pytest.approx(CARRIER_SPEED, rel=1e-4)
    assert report["ok"] and report["missing_pulses_count"] == 0
    # 5001 pulses, two revolutions: tested; an ideal encoder holds no line pattern to say it
    assert report["ppr_checked"] is True and report["ppr_check"] == "unconfirmed"
    reference = read_recording(recorded["ideal"])
    np.testing.assert_allclose(
        speed, ias_from_pulse_times(reference.pulse_times, 2500).speed, rtol=1e-12
    )


@pytest.fixture(scope="module")
def defective(recorded):
    """The ideal recording with pulse 1000 missing and a spurious pulse in interval 3000."""
    r = read_recording(recorded["ideal"])
    t = r.pulse_times
    broken = np.concatenate([t[:1000], t[1001:3001], [0.5 * (t[3000] + t[3001])], t[3001:]])
    path = recorded["folder"] / "defective.csv"
    write_recording(path, Recording(broken, ppr=2500))
    return path, t


@pytest.mark.slow
def test_ias_reports_missing_and_doubled_pulses_and_repairs_only_when_asked(
    capsys, defective, tmp_path
):
    path, clean = defective
    out = tmp_path / "ias.npz"
    code, _, err = run(capsys, "ias", path, "--out", out, "--json")
    assert code == 0
    assert "warning" in err and "1 missing pulse(s)" in err and "1 doubled pulse(s)" in err
    assert "--repair fixes them" in err
    with np.load(out) as data:
        report = json.loads(str(data["report"]))
        raw = data["ias_rad_per_s"]
    assert (report["missing_pulses_count"], report["doubled_pulses_count"]) == (1, 1)
    assert report["missing_intervals"] == [999] and report["doubled_pulses"] == [3000]
    assert not report["repaired"] and not report["ok"]
    assert raw.max() > 1.5 * CARRIER_SPEED  # the spurious pulse's spike, left in place

    code, stdout, err = run(capsys, "ias", path, "--out", out, "--repair", "--json")
    assert code == 0 and "--repair fixes them" not in err
    assert json.loads(stdout)["repaired"] is True
    with np.load(out) as data:
        repaired = data["ias_rad_per_s"]
        report = json.loads(str(data["report"]))
    assert (report["inserted_pulses_count"], report["removed_pulses_count"]) == (1, 1)
    truth = ias_from_pulse_times(clean, 2500).speed
    assert repaired.size == truth.size
    deviation = np.abs(repaired - truth)
    assert deviation.max() < 0.01 * CARRIER_SPEED  # the filled interval is a mean of two
    assert np.count_nonzero(deviation > 1e-9) <= 2  # only around the filled pulse


@pytest.fixture(scope="module")
def ideal_times(recorded):
    return read_recording(recorded["ideal"]).pulse_times


def _text(times) -> str:
    return "time_s\n" + "\n".join(f"{t:.15f}" for t in times) + "\n"


@pytest.mark.slow
@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda t: "", "is empty"),
        (lambda t: _text(t)[:-12], "looks cut off"),
        (lambda t: _text(t).replace(f"{t[41]:.15f}", "0.0x1"), "line 43: '0.0x1' is not a number"),
        (lambda t: _text(t).replace(f"{t[41]:.15f}", "nan"), "line 43: 'nan' is not a finite"),
        (lambda t: _text(t).replace(f"{t[0]:.15f}", "-0.001"), "line 2: '-0.001' is negative"),
        (lambda t: _text(t).replace(f"{t[41]:.15f}", f"{t[39]:.15f}"), "line 43:"),
        (lambda t: _text(np.concatenate([t[:100], t[140:]])), "gap(s) in the pulse train"),
    ],
    ids=["empty", "truncated", "non-numeric", "nan", "negative", "decreasing", "gap"],
)
def test_ias_bad_recordings_are_one_line_exit_2_and_no_output(
    capsys, ideal_times, tmp_path, make, message
):
    path = tmp_path / "bad.csv"
    path.write_text(make(ideal_times))
    out = tmp_path / "ias.npz"
    code, stdout, err = run(capsys, "ias", path, "--ppr", "2500", "--out", out)
    assert code == 2 and stdout == ""
    assert message in one_line_error(err)
    assert str(path) in err
    assert not out.exists()


def test_ias_truncated_npz_and_missing_file(capsys, tmp_path):
    path = tmp_path / "r.npz"
    write_recording(path, Recording(np.arange(1, 100) * 1e-3, ppr=16))
    path.write_bytes(path.read_bytes()[:300])
    code, _, err = run(capsys, "ias", path, "--out", tmp_path / "i.npz")
    assert code == 2 and "truncated or corrupt NPZ" in one_line_error(err)
    code, _, err = run(capsys, "ias", tmp_path / "none.csv", "--out", tmp_path / "i.npz")
    assert code == 2 and "No such file" in one_line_error(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.npz"]


def test_ias_needs_a_ppr_and_a_known_output(capsys, tmp_path):
    path = tmp_path / "r.csv"
    write_recording(path, Recording(np.arange(1, 100) * 1e-3))  # no ppr in the file
    code, _, err = run(capsys, "ias", path, "--out", tmp_path / "i.npz")
    assert code == 2 and "give --ppr N" in one_line_error(err)
    code, _, err = run(capsys, "ias", path, "--ppr", "16", "--out", tmp_path / "i.json")
    assert code == 2 and "use .npz or .csv" in one_line_error(err)
    code, _, err = run(
        capsys, "ias", path, "--ppr", "16", "--out", tmp_path / "i.npz", "--remove-line-error"
    )
    assert code == 2 and "--remove-line-error needs the orders to keep" in one_line_error(err)
    code, _, err = run(
        capsys, "ias", path, "--ppr", "16", "--out", tmp_path / "i.npz", "--protect-orders", "4,x"
    )
    assert code == 2 and "must be comma-separated numbers" in one_line_error(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]


@pytest.mark.slow
def test_ias_ppr_that_disagrees(capsys, recorded, ideal_times, tmp_path):
    code, _, err = run(
        capsys, "ias", recorded["noisy"], "--ppr", "2000", "--out", tmp_path / "i.npz"
    )
    assert code == 2 and "the file says ppr=2500 but ppr=2000 was given" in one_line_error(err)
    # a file that does not say: the line-spacing error repeats every 2500 pulses
    r = read_recording(recorded["noisy"])
    path = tmp_path / "unsaid.npz"
    write_recording(path, Recording(r.pulse_times))
    code, _, err = run(capsys, "ias", path, "--ppr", "2000", "--out", tmp_path / "i.npz")
    assert code == 2
    assert "repeat every 2500 pulses, not every ppr=2000" in one_line_error(err)
    assert not (tmp_path / "i.npz").exists()


@pytest.mark.slow
def test_ias_shorter_than_an_abnormal_period(capsys, ideal_times, tmp_path):
    path = tmp_path / "short.csv"
    write_recording(path, Recording(ideal_times[:150], ppr=2500))
    code, _, err = run(
        capsys, "ias", path, "--out", tmp_path / "i.npz", "--scenario", "paper/sun_fault"
    )
    assert code == 2
    assert "holds 150 pulses, fewer than the 626 needed" in one_line_error(err)


@pytest.mark.slow
def test_ias_removes_the_line_error_and_keeps_the_gear_orders(capsys, recorded, tmp_path):
    out = tmp_path / "i.npz"
    code, stdout, err = run(
        capsys,
        "ias",
        recorded["noisy"],
        "--out",
        out,
        "--scenario",
        "paper/sun_fault",
        "--remove-line-error",
        "--json",
    )
    assert code == 0, err
    assert "line-spacing error removed" in err
    report = json.loads(stdout)
    assert report["line_spacing_error"]["removed"] is True
    assert report["line_spacing_error"]["revolutions_averaged"] == 3
    assert report["line_spacing_error"]["protected_orders_count"] == 312  # 4, 8, ..., 1248
    r = read_recording(recorded["noisy"])
    before = order_spectrum(ias_from_pulse_times(r.ticks, 2500, clock_hz=1e8).speed, 2500)
    with np.load(out) as data:
        after = order_spectrum(data["ias_rad_per_s"], 2500)
    odd = np.arange(1001, 1200, 2)  # carrier harmonics without gear content
    assert np.median(after.amplitude_at(odd)) < 0.2 * np.median(before.amplitude_at(odd))
    # the mesh lines stay, to the estimate's own noise (jitter and quantization enter the
    # corrected increments at every order): 0.13 % measured at order 84
    gear = np.array([84.0, 168.0, 252.0])
    np.testing.assert_allclose(after.amplitude_at(gear), before.amplitude_at(gear), rtol=1e-2)


def test_the_truth_names_a_planet_s_and_a_ring_s_fault(tmp_path):
    """FILE.truth.json of a planet and a ring fault at once (issue 22): where, what kind, the
    loss as given or as its geometry implies (no simulation needed to say it)."""
    from types import SimpleNamespace

    from planetias.scenarios.loader import load_scenario
    from planetias.scenarios.recordings.recorder import truth_document

    scenario = load_scenario(
        "paper/healthy",
        [
            "condition.planet_fault.planet=2",
            "condition.planet_fault.tooth=7",
            "condition.planet_fault.stiffness_loss=0.2",
            "condition.ring_fault.tooth=40",
            "condition.ring_fault.kind=thickness",
            "condition.ring_fault.thickness_reduction_mm=0.02",
        ],
    )
    recording = SimpleNamespace(n_pulses=10, ticks=None)
    truth = truth_document(scenario, 0, recording, tmp_path / "r.csv", 1.0)
    condition = truth["condition"]
    assert condition["label"] == "localized fault"
    assert condition["fault_locations"] == ["planet", "ring"]
    assert condition["sun_fault"] is None
    assert condition["planet_fault"] == {
        "tooth": 7,
        "planet": 2,
        "kind": "uniform",
        "stiffness_loss": 0.2,
    }
    ring = condition["ring_fault"]
    assert ring["tooth"] == 40 and ring["kind"] == "thickness" and ring["stiffness_loss"] is None
    assert ring["thickness_reduction_mm"] == pytest.approx(0.02)
    assert ring["implied_stiffness_loss"] == 1.0  # contact lost in the double-contact parts
    assert truth["orders"]["planet_fault"] == pytest.approx(84 / 31)
