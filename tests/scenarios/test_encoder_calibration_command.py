"""``encoder-calibrate`` and ``--encoder``: recorded files, bad calibration files, wrong PPR."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from planetias.cli import main
from planetias.diagnostics.line_calibration import LineCalibration
from planetias.estimation import MeasuredIAS, assess_recording
from planetias.scenarios.loader import load_scenario
from planetias.scenarios.pulses.pulse_pipeline import (
    gear_protected_orders,
    noise_of,
    process_pulses,
)
from planetias.scenarios.recordings.encoder_calibration_file import (
    calibration_document,
    read_encoder_calibration,
)
from planetias.scenarios.recordings.recording_io import read_recording

ENCODER = [
    "encoder.line_error_urad_rms=20",
    "encoder.line_pattern_seed=4",
    "encoder.timing_jitter_ns=5",
    "encoder.counter_clock_MHz=80",
    "simulation.carrier_revolutions=3",
]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def record(folder, name, condition, seed, *overrides):
    path = folder / name
    sets = [x for o in (*ENCODER, *overrides) for x in ("--set", o)]
    assert (
        main(["record", f"paper/{condition}", *sets, "--seed", str(seed), "--out", str(path), "-q"])
        == 0
    )
    return path


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """A no-load recording of the healthy set, a fault at 75 N m (both ``planetias record``,
    3 revolutions, one disc), and the calibration from the first."""
    folder = tmp_path_factory.mktemp("calibration")
    no_load = record(folder, "noload.npz", "healthy", 1, "operating.load_torque_Nm=0")
    fault = record(folder, "fault.npz", "sun_fault", 2)
    calibration = folder / "cal.json"
    code = main(
        ["encoder-calibrate", str(no_load), "--scenario", "paper/healthy", "--load-torque", "0",
         "--out", str(calibration), "-q"]
    )  # fmt: skip
    assert code == 0
    return no_load, fault, calibration


@pytest.mark.slow
def test_encoder_raises_the_snr_at_order_12_of_a_recorded_fault(recorded):
    _, fault, calibration = recorded
    doc = json.loads(calibration.read_text())
    assert doc["method"] == "no-load" and doc["separated"] and doc["version"] == 1
    scenario = load_scenario("paper/sun_fault")
    protect = gear_protected_orders(scenario, 2500)
    snr = {}
    for encoder in (None, str(calibration)):
        recording = read_recording(str(fault))
        processed = process_pulses(recording, 2500, encoder=encoder, protect_orders=protect)
        noise = noise_of(processed, protect)
        speed = processed.ias.speed
        data = MeasuredIAS(speed, 3 + np.arange(speed.size), 2500, "fault", noise)
        quality = assess_recording(data, 625, 12.0, 84.0)
        snr[encoder is not None] = quality
    before, after = snr[False], snr[True]
    # the fixed pattern limits at order 12 before, the white noise after
    assert before.limiting_noise == "fixed pattern" and after.limiting_noise == "white noise"
    assert not before.identifiable and "encoder-calibrate" in before.reason
    assert after.snr_abnormal > 3 * before.snr_abnormal and after.identifiable


def test_equal_loads_left_alone_do_not_separate_the_gear_orders(recorded, tmp_path, capsys):
    _, fault, _ = recorded
    out = tmp_path / "same.json"
    code, text, _ = run(
        capsys, "encoder-calibrate", fault, fault, "--scenario", "paper/healthy", "--out", out,
        "--leave-gear-orders", "--json",
    )  # fmt: skip
    assert code == 0
    doc = json.loads(text)
    assert doc["method"] == "equal loads" and doc["separated"] is False
    assert doc["separation_gain"] is None
    # the same file twice: the two agree exactly away from the gear orders
    assert doc["residual_ratio"] == pytest.approx(0.0, abs=1e-9)
    code, _, err = run(capsys, "ias", fault, "--encoder", out, "--out", tmp_path / "i.npz")
    assert code == 0 and "did not separate the gear orders" in err


def _gear_part(errors: np.ndarray, gear) -> np.ndarray:
    """The part of line errors [rad] at the gear orders."""
    spectrum = np.fft.rfft(errors)
    keep = np.zeros(spectrum.size, dtype=bool)
    keep[np.rint(gear).astype(int)] = True
    return np.fft.irfft(np.where(keep, spectrum, 0.0), n=errors.size)


@pytest.mark.slow
def test_a_light_load_calibration_does_as_well_as_no_load(recorded, tmp_path, capsys):
    """A rig's "no load" run at a 0.5 N m drag torque, declared as such: the scenario's
    predicted gear response at 0.5 N m is subtracted, and the line errors come back as close
    to the disc's (``FILE.truth.json``, as ``record`` laid them) as a true no-load
    calibration's, and closer at the gear orders than the same recording declared as no load
    (whose gear response stays in the line errors there); the file states what it took out
    and the bias that leaves, inside the standard deviation it states."""
    no_load, _, _ = recorded
    light = record(tmp_path, "light.npz", "healthy", 3, "operating.load_torque_Nm=0.5")
    truth = np.array(json.loads((tmp_path / "light.npz.truth.json").read_text())["encoder"][
        "line_errors_rad"])  # fmt: skip
    assert truth.size == 2500 and np.sqrt(np.mean(truth**2)) == pytest.approx(20e-6, rel=0.05)
    gear = gear_protected_orders(load_scenario("paper/healthy"), 2500)
    docs, error, at_gears = {}, {}, {}
    for name, path, load in (
        ("light", light, "0.5"), ("as no load", light, "0"), ("no load", no_load, "0"),
    ):  # fmt: skip
        out = tmp_path / f"{name}.json"
        code, _, err = run(capsys, "encoder-calibrate", path, "--scenario", "paper/healthy",
                           "--load-torque", load, "--out", out, "-q")  # fmt: skip
        assert code == 0, err
        docs[name] = json.loads(out.read_text())
        off = np.array(docs[name]["line_errors_rad"]) - truth
        error[name] = np.sqrt(np.mean(off**2))
        at_gears[name] = np.sqrt(np.mean(_gear_part(off, gear) ** 2))
    doc = docs["light"]
    assert doc["method"] == "light load" and doc["separated"] is True
    response = doc["gear_response"]
    assert doc["subtracted_rms_rad"] == pytest.approx(response["subtracted_rms_rad"])
    assert 5e-9 < doc["subtracted_rms_rad"] < 1e-7  # 20 nrad at 0.5 N m on this set
    assert doc["bias_rms_rad"] > 0 and response["load_limit_Nm"] > 0.5
    # the same recording's noise in both: only the subtraction differs
    assert at_gears["light"] < at_gears["as no load"]
    assert at_gears["light"] < 1.25 * at_gears["no load"]
    assert error["light"] < 1.25 * error["no load"]
    assert error["light"] < doc["noise_rms_rad"]  # the stated std holds the bias


@pytest.mark.slow
def test_a_load_too_high_for_the_prediction_is_refused_with_the_limit(recorded, tmp_path, capsys):
    no_load, _, _ = recorded
    code, _, err = run(capsys, "encoder-calibrate", no_load, "--scenario", "paper/healthy",
                       "--load-torque", "20", "--out", tmp_path / "c.json", "-q")  # fmt: skip
    assert code == 2 and err.count("\n") == 1
    limit = float(re.search(r"calibrate below about ([0-9.]+) N m", err).group(1))
    assert 0.5 < limit < 20 and "of their response at the scenario's 75 N m" in err
    assert not (tmp_path / "c.json").exists()


def test_a_calibration_of_another_disc_is_said_not_to_match(recorded, tmp_path, capsys):
    """The fault recording says its first line, so nothing aligns it: its own pattern is still
    matched against the calibration's at that line, and a calibration of another disc (another
    pattern seed) is named as such, by ias and in identify's refusal, instead of being told to
    calibrate as if none had been applied."""
    _, fault, calibration = recorded
    other_disc = record(tmp_path, "other.npz", "healthy", 8, "operating.load_torque_Nm=0",
                        "encoder.line_pattern_seed=5")  # fmt: skip
    other = tmp_path / "other.json"
    code, _, err = run(capsys, "encoder-calibrate", other_disc, "--scenario", "paper/healthy",
                       "--load-torque", "0", "--out", other, "-q")  # fmt: skip
    assert code == 0, err
    code, _, err = run(capsys, "ias", fault, "--encoder", other, "--out", tmp_path / "i.npz")
    assert code == 0 and "does not match the calibration's" in err
    code, _, err = run(capsys, "ias", fault, "--encoder", calibration, "--out", tmp_path / "j.npz")
    assert code == 0 and "match" not in err
    code, _, err = run(capsys, "identify", fault, "--scenario", "paper/healthy", "--encoder",
                       other, "-q")  # fmt: skip
    assert code == 2
    refusal = err.strip().splitlines()[-1]
    assert "the calibration does not match this encoder" in refusal
    assert "correlates at" in refusal and "calibrate the encoder" not in refusal


def _document(ppr: int) -> dict:
    calibration = LineCalibration(
        line_errors=np.zeros(ppr),
        line_errors_std=np.full(ppr, 1e-8),
        ppr=ppr,
        method="no-load",
        separated=True,
        gear_orders=np.array([4, 8]),
        separation_gain=1.0,
        residual_ratio=None,
    )
    return calibration_document(calibration, recordings=[])


def test_a_calibration_of_another_ppr_is_refused_naming_both(recorded, tmp_path, capsys):
    _, fault, _ = recorded
    path = tmp_path / "other.json"
    path.write_text(json.dumps(_document(1000)))
    code, _, err = run(capsys, "ias", fault, "--encoder", path, "--out", tmp_path / "i.npz")
    assert code == 2 and err.count("\n") == 1
    assert "ppr=1000 encoder" in err and "has ppr=2500" in err and str(path) in err


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: "{not json", "not JSON (line 1"),
        (lambda d: {**d, "format": "other"}, "field 'format' must be"),
        (lambda d: {**d, "version": 2}, "field 'version' is 2; this planetias reads 1"),
        (lambda d: {**d, "line_errors_rad": [0.0] * 15}, "a list of ppr=16 numbers, got 15"),
        (lambda d: {**d, "line_errors_std_rad": [-1] * 16}, "[0]=-1 must be finite and >= 0"),
        (lambda d: {**d, "line_errors_rad": ["x"] * 16}, "rad'[0]='x' is not a number"),
        (lambda d: {**d, "method": "guess"}, "field 'method'='guess' is not one of"),
        (lambda d: {**d, "separated": "yes"}, "field 'separated'='yes' must be true or false"),
    ],
)  # fmt: skip
def test_a_bad_calibration_file_is_one_line_naming_file_and_field(tmp_path, edit, message):
    path = tmp_path / "cal.json"
    changed = edit(_document(16))
    path.write_text(changed if isinstance(changed, str) else json.dumps(changed))
    with pytest.raises(ValueError, match=re.escape(message)) as error:
        read_encoder_calibration(str(path))
    assert "\n" not in str(error.value) and str(path) in str(error.value)


def test_a_bad_calibration_file_exits_2(recorded, tmp_path, capsys):
    _, fault, _ = recorded
    path = tmp_path / "bad.json"
    path.write_text('{"format": "planetias encoder calibration", "version": 1, "ppr": 2500}')
    code, _, err = run(
        capsys, "identify", fault, "--scenario", "paper/healthy", "--encoder", path, "-q"
    )
    assert code == 2 and err.count("\n") == 1 and "field 'line_errors_rad'" in err


def test_a_white_noise_refusal_says_how_much_longer_and_a_counter_refusal_says_clock():
    """A train with an order-12 line of 1e-4 of the speed under jitter alone: white noise
    limits; under a slow counter too, and then the counter's clock is named."""
    from planetias.diagnostics import add_encoder_artefacts, ias_from_pulse_times, noise_by_kind

    ppr, speed = 2500, 18.85
    theta = 2 * np.pi * np.arange(4 * ppr + 1) / ppr
    times = 0.01 + (theta + 1e-4 / 12 * np.sin(12 * theta)) / speed
    cases = {"jitter": (add_encoder_artefacts(times, ppr, timing_jitter_s=1e-6, seed=1), None)}
    clock = 1e6
    cases["counter"] = (np.floor(times * clock).astype(np.int64), clock)
    for name, (train, hz) in cases.items():
        noise = noise_by_kind(train, ppr, clock_hz=hz, protect_orders=4.0 * np.arange(1, 313))
        ias = ias_from_pulse_times(train, ppr, clock_hz=hz)
        data = MeasuredIAS(ias.speed, 1 + np.arange(ias.speed.size), ppr, name, noise)
        quality = assess_recording(data, 625, 12.0, 84.0)
        assert not quality.identifiable and quality.limiting_noise == "white noise"
        assert "white timing noise" in quality.reason and "carrier revolutions" in quality.reason
        assert ("faster counter clock" in quality.reason) == (name == "counter")
