"""Every format reads back what ``planetias record`` wrote: exactly for edge times and ticks,
within the edge-detection bounds for the sampled forms; and the line pattern is the encoder's."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from planetias.cli import main
from planetias.diagnostics import estimate_line_spacing_error
from planetias.scenarios.recordings.recording import Recording
from planetias.scenarios.recordings.recording_io import read_recording
from planetias.scenarios.recordings.write_formats import recording_bytes, sampled_form
from planetias.scenarios.shipped import shipped_scenarios

PPR = 2500
FS = 2e6
T_S = 1 / FS
CARRIER_SPEED = 900 * 2 * math.pi / 60 / 5  # [rad/s] Table 1 at 900 r/min: 3 rev/s
EDGE_FORMATS = ["csv", "npz", "hdf5", "mat", "mat73", "tdms"]
SAMPLED_FORMATS = ["wav", "csv", "npz", "hdf5", "mat", "mat73", "tdms"]


def ripple_train(count: int, first_line: int = 2) -> np.ndarray:
    """Edges [s] of a carrier at CARRIER_SPEED with a 1 % speed ripple at order 12."""
    theta = (first_line + np.arange(count)) * (2 * math.pi / PPR)
    return (theta + 0.01 * np.sin(12 * theta) / 12) / CARRIER_SPEED


def seconds(count: int = 400) -> Recording:
    meta = {"first_pulse_line": 2400, "run": 7, "note": "a, b"}  # the index 100 edges in
    return Recording(ripple_train(count, 2400), ppr=PPR, source="test", metadata=meta)


def ticks() -> Recording:
    clock = 8e7
    counts = np.floor(ripple_train(400) * clock).astype(np.int64) + 2**40  # a long-running counter
    return Recording(counts / clock, ppr=PPR, clock_frequency=clock, ticks=counts, metadata={})


@pytest.mark.parametrize("fmt", EDGE_FORMATS)
@pytest.mark.parametrize("make", [seconds, ticks])
def test_every_format_reads_back_edges_and_ticks_exactly(tmp_path, fmt, make):
    original = make()
    path = tmp_path / f"r.{fmt}"
    path.write_bytes(recording_bytes(original, fmt))
    back = read_recording(path)
    assert back.ppr == PPR and back.metadata == original.metadata
    np.testing.assert_array_equal(back.pulse_times, original.pulse_times)
    if original.ticks is None:
        assert back.ticks is None
    else:
        assert back.clock_frequency == original.clock_frequency
        assert back.ticks.dtype == np.int64
        np.testing.assert_array_equal(back.ticks, original.ticks)


@pytest.mark.parametrize("fmt", SAMPLED_FORMATS)
@pytest.mark.parametrize(
    ("kind", "bound"),
    [("ttl", 1.1 * T_S / math.sqrt(12)), ("sine", T_S / 20)],  # issue 15's floors
)
def test_every_format_reads_back_sampled_channels_within_the_edge_bounds(
    tmp_path, fmt, kind, bound
):
    original = seconds()
    form = sampled_form(original, FS, kind=kind, noise=0.01, seed=3)
    path = tmp_path / f"r.{fmt}"
    path.write_bytes(recording_bytes(original, fmt, form))
    back = read_recording(path)
    assert back.n_pulses == original.n_pulses and back.ppr == PPR
    rms = np.sqrt(np.mean((back.pulse_times - original.pulse_times) ** 2))
    assert rms <= bound, (fmt, kind, rms / T_S)
    # the index channel gives the line of the first pulse back
    assert back.metadata["first_pulse_line"] == 2400
    assert back.metadata["sampled"]["channels"] == ["A", "B", "Z"]
    assert back.metadata["run"] == 7


def test_a_single_sampled_channel_and_channel_choice(tmp_path):
    original = seconds()
    form = sampled_form(original, FS, kind="ttl", noise=0.01, seed=3)
    path = tmp_path / "r.npz"
    path.write_bytes(recording_bytes(original, "npz", form))
    for choice in ("A", "0", "a", "A,,Z", "A,B"):
        back = read_recording(path, channel=choice)
        assert np.abs(back.pulse_times - original.pulse_times).max() < T_S
    assert "first_pulse_line" not in read_recording(path, channel="A").metadata.get("sampled", {})
    with pytest.raises(ValueError, match=r"--channel 'Q': no such channel; the file holds 0: A"):
        read_recording(path, channel="Q")
    with pytest.raises(ValueError, match=r"--channel 7: no channel 7; the file holds 3"):
        read_recording(path, channel="7")


# -- through the command line -------------------------------------------------------------
@pytest.fixture
def fake_simulation(monkeypatch):
    """``record`` without the simulation: the ripple train, R * PPR + 1 edges from line 2."""
    from planetias.scenarios.recordings import recorder

    def edges(scenario, quiet=True):
        ppr = scenario.encoder.ppr
        count = round(scenario.simulation.carrier_revolutions * ppr) + 1
        theta = (2 + np.arange(count)) * (2 * math.pi / ppr)
        return (theta + 0.01 * np.sin(12 * theta) / 12) / CARRIER_SPEED

    monkeypatch.setattr(recorder, "simulated_edges", edges)


def record(tmp_path, name, *extra):
    out = tmp_path / name
    args = ["record", "paper/healthy", "--out", str(out), "-q", *map(str, extra)]
    assert main(args) == 0
    return out


@pytest.mark.parametrize("fmt", ["csv", "npz", "h5", "mat", "mat73", "tdms"])
def test_record_format_reads_back_what_it_wrote(tmp_path, fake_simulation, fmt):
    artefacts = ["--set", "encoder.line_error_urad_rms=20", "--set", "encoder.timing_jitter_ns=5"]
    reference = read_recording(record(tmp_path, "ref.npz", "--seed", 4, *artefacts))
    path = record(tmp_path, "r.rec", "--format", fmt, "--seed", 4, *artefacts)
    back = read_recording(path)
    np.testing.assert_array_equal(back.pulse_times, reference.pulse_times)
    assert back.metadata == {**reference.metadata, "truth": "r.rec.truth.json"}
    assert back.ppr == PPR
    truth = json.loads(path.with_name("r.rec.truth.json").read_text())
    assert truth["recording"]["format"] == {"h5": "hdf5"}.get(fmt, fmt)
    clocked = record(tmp_path, "t.rec", "--format", fmt, "--set", "encoder.counter_clock_MHz=80")
    assert read_recording(clocked).ticks.dtype == np.int64


@pytest.mark.parametrize(
    ("extra", "kind"),
    [(["--format", "wav"], "ttl"), (["--sample-rate", 2e6, "--signal", "sine"], "sine")],
)
def test_record_sampled_forms_read_back_within_the_bounds(tmp_path, fake_simulation, extra, kind):
    edges = read_recording(
        record(tmp_path, "ref.npz", "--set", "simulation.carrier_revolutions=1.1")
    )
    path = record(
        tmp_path,
        "s.tdms" if kind == "sine" else "s.wav",
        "--set",
        "simulation.carrier_revolutions=1.1",
        "--noise",
        0.01,
        *extra,
    )
    back = read_recording(path)
    bound = 1.1 * T_S / math.sqrt(12) if kind == "ttl" else T_S / 20
    rms = np.sqrt(np.mean((back.pulse_times - edges.pulse_times) ** 2))
    assert back.n_pulses == edges.n_pulses and rms <= bound, rms / T_S
    assert back.metadata["first_pulse_line"] == 2  # found from the index channel
    truth = json.loads(path.with_name(path.name + ".truth.json").read_text())
    assert truth["recording"]["sampled"]["signal"] == kind
    code = main(["ias", str(path), "--out", str(tmp_path / "ias.npz"), "-q"])
    assert code == 0


def test_record_sampled_options_are_checked(tmp_path, capsys):
    for option, value in (("--sample-rate", "-1"), ("--noise", "nan"), ("--rise-time", "-1e-9")):
        code = main(["record", "paper/healthy", "--out", str(tmp_path / "r.wav"), option, value])
        err = capsys.readouterr().err
        assert code == 2 and option in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def _pattern(path) -> np.ndarray:
    """The line pattern measured from a recording [rad], zero mean (the fake simulation's
    speed ripple at order 12 repeats every revolution too: kept out)."""
    r = read_recording(path)
    estimate = estimate_line_spacing_error(r.pulse_times, PPR, protect_orders=[12])
    return estimate.angle_error - estimate.angle_error.mean()


def test_the_line_pattern_belongs_to_the_encoder_not_to_the_seed(tmp_path, fake_simulation):
    settings = [
        "--set", "simulation.carrier_revolutions=6",
        "--set", "encoder.line_error_urad_rms=20",
        "--set", "encoder.timing_jitter_ns=5",
    ]  # fmt: skip
    one = _pattern(record(tmp_path, "s1.npz", "--seed", 1, *settings))
    two = _pattern(record(tmp_path, "s2.npz", "--seed", 2, *settings))
    other = _pattern(
        record(tmp_path, "p7.npz", "--seed", 1, *settings, "--set", "encoder.line_pattern_seed=7")
    )
    rms = np.sqrt(np.mean(one**2))
    assert rms == pytest.approx(20e-6, rel=0.1)
    # jitter of 5 ns at 3 rev/s is 0.1 urad of angle: the two seeds' patterns agree to that
    assert np.sqrt(np.mean((one - two) ** 2)) < 0.05 * rms
    assert np.corrcoef(one, two)[0, 1] > 0.99
    assert abs(np.corrcoef(one, other)[0, 1]) < 0.1  # another disc


def test_the_line_pattern_from_a_file(tmp_path, fake_simulation):
    offsets = 20e-6 * np.sin(2 * np.pi * 300 * np.arange(PPR) / PPR)  # 2 lines: 1.5 rad
    (tmp_path / "lines.json").write_text(json.dumps({"line_errors_rad": offsets.tolist()}))
    scenario = tmp_path / "s.yaml"
    from planetias.scenarios.loader import load_scenario

    document = load_scenario("paper/healthy").document
    document["encoder"]["line_error_file"] = "lines.json"
    document["simulation"]["carrier_revolutions"] = 4
    import yaml

    scenario.write_text(yaml.safe_dump(document))
    out = tmp_path / "r.npz"
    assert main(["record", str(scenario), "--out", str(out), "-q"]) == 0
    measured = _pattern(out)
    truth = np.roll(offsets, -2)  # the record's first pulse is line 2
    np.testing.assert_allclose(measured, truth - truth.mean(), atol=0.02 * 20e-6)
    document["encoder"]["line_error_urad_rms"] = 5
    scenario.write_text(yaml.safe_dump(document))
    assert main(["record", str(scenario), "--out", str(out), "-q"]) == 2


def test_ias_reports_the_noise_by_kind(tmp_path, fake_simulation, capsys):
    settings = [
        "--set", "simulation.carrier_revolutions=3",
        "--set", "encoder.line_error_urad_rms=20",
        "--set", "encoder.timing_jitter_ns=5",
    ]  # fmt: skip
    path = record(tmp_path, "r.npz", *settings)
    out = tmp_path / "ias.npz"
    assert main(["ias", str(path), "--out", str(out), "--protect-orders", "12", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)["noise_by_kind"]
    # an interval spans the difference of two line errors: sqrt(2) 20 urad of its 2.5 mrad,
    # 0.21 rad/s of IAS at 3 rev/s; 5 ns of jitter (twice, too) 1e-3 rad/s
    expected = CARRIER_SPEED * math.sqrt(2) * 20e-6 / (2 * math.pi / PPR)
    assert report["pattern_rms_rad_per_s"] == pytest.approx(expected, rel=0.05)
    assert report["white_rms_rad_per_s"] == pytest.approx(1e-3, rel=0.1)
    assert report["revolutions"] == 3


@pytest.fixture
def gear_simulation(monkeypatch):
    """``record`` without the simulation: edges under a speed ripple at the paper's gear orders
    (4, 12, 84 per revolution: the excitation repeats every quarter turn), from line 0."""
    from planetias.scenarios.recordings import recorder

    def edges(scenario, quiet=True):
        ppr = scenario.encoder.ppr
        count = round(scenario.simulation.carrier_revolutions * ppr) + 1
        theta = np.arange(count) * (2 * math.pi / ppr)
        ripple = sum(2e-3 / o * np.sin(o * theta + o) for o in (4.0, 12.0, 84.0))
        return 0.01 + (theta + ripple) / CARRIER_SPEED

    monkeypatch.setattr(recorder, "simulated_edges", edges)


@pytest.mark.parametrize("name", sorted(shipped_scenarios()))
def test_the_sampled_round_trip_of_every_shipped_scenario_reads_back(
    tmp_path, gear_simulation, capsys, name
):
    # five revolutions: the pulse check runs (issue 23: it refused these, "the pulse intervals
    # repeat every 3750 pulses, not every ppr=2500", timestamp quantization mixed with the
    # gears' quarter-turn period)
    path = record_scenario_as(tmp_path, name, "r.wav", "simulation.carrier_revolutions=5")
    out = tmp_path / "ias.csv"
    code = main(["ias", str(path), "--out", str(out), "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    report = json.loads(captured.out)
    assert report["ppr_checked"] and report["ppr_check"] in ("unconfirmed", "confirmed")
    assert report["samples"] == 5 * PPR
    assert read_recording(path).n_pulses == 5 * PPR + 1


def record_scenario_as(tmp_path, name, file, *settings):
    out = tmp_path / file
    args = ["record", name, "--out", str(out), "-q"]
    for setting in settings:
        args += ["--set", setting]
    assert main(args) == 0
    return out


@pytest.mark.slow
def test_a_recorded_wav_of_the_paper_passes_the_pulse_check(tmp_path, capsys):
    """The issue's command line, with the real simulation."""
    path = tmp_path / "h.wav"
    assert main(["record", "paper/healthy", "--out", str(path), "-q"]) == 0
    assert main(["ias", str(path), "--out", str(tmp_path / "o.csv")]) == 0
    err = capsys.readouterr().err
    assert "ppr=2500 cannot be confirmed from the data" in err
    assert "planetias: error" not in err and "warning" not in err
