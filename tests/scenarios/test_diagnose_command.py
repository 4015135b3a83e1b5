"""``planetias diagnose``: the four paper conditions end to end, outputs, and bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from planetias.cli import main
from planetias.diagnostics import analysis_length
from planetias.model.orders import characteristic_orders
from planetias.scenarios.pulses.pulse_pipeline import minimum_pulses
from planetias.scenarios.recordings.recording_io import Recording, read_recording, write_recording

PAPER = ("healthy", "sun_fault", "sun_eccentricity", "sun_fault_eccentricity")
PNG = b"\x89PNG\r\n\x1a\n"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(err: str) -> str:
    assert err.count("\n") == 1 and err.startswith("planetias: error: "), err
    assert "Traceback" not in err
    return err


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    """``planetias record`` of the four paper scenarios, 2 carrier revolutions each."""
    folder = tmp_path_factory.mktemp("paper_recordings")
    paths = {}
    for name in PAPER:
        paths[name] = folder / f"{name}.npz"
        argv = ["record", f"paper/{name}", "--out", str(paths[name]), "-q",
                "--set", "simulation.carrier_revolutions=2"]  # fmt: skip
        assert main(argv) == 0
    return paths


@pytest.fixture(scope="module")
def diagnoses(recordings):
    """``diagnose --json`` of each recording with its own scenario."""
    results = {}
    for name, path in recordings.items():
        import contextlib
        import io

        buffer = io.StringIO()
        with contextlib.redirect_stdout(buffer):
            assert main(["diagnose", str(path), "--scenario", f"paper/{name}", "--json", "-q"]) == 0
        results[name] = json.loads(buffer.getvalue())
    return results


@pytest.mark.slow
def test_the_verdicts_of_the_paper_conditions(diagnoses):
    labels = {name: d["verdict"] for name, d in diagnoses.items()}
    # the fault with eccentricity reads as a localized fault: the paper's claim (Sections 5.2
    # and 6: the jitters and kurtosis find the fault whatever the eccentricity), and the
    # documented limit of the first-harmonic heuristic, which does not add "both"
    assert labels == {
        "healthy": "healthy",
        "sun_fault": "localized fault",
        "sun_eccentricity": "eccentricity",
        "sun_fault_eccentricity": "localized fault",
    }
    k = {name: d["kurtosis_reconstructed"] for name, d in diagnoses.items()}
    assert k["sun_fault"] > 7 and k["sun_fault_eccentricity"] > 7 and k["sun_eccentricity"] < 4
    ser = {name: d["ser"] for name, d in diagnoses.items()}
    assert all(s < 1e-3 for s in ser["healthy"])  # Table 4: zero
    assert ser["sun_fault"][0] > 5 * ser["sun_eccentricity"][0] > 0  # Table 4's ordering


@pytest.mark.slow
def test_the_json_has_the_documented_keys(diagnoses):
    d = diagnoses["sun_fault"]
    keys = ["kurtosis_raw", "kurtosis_reconstructed", "ser", "abnormal_order", "indicators"]
    keys += ["verdict", "verdict_reason", "pulse_report", "verdict_evidence", "caveats"]
    assert set(keys) <= set(d)
    assert d["abnormal_order"] == 12.0 and d["mesh_order"] == 84.0
    assert len(d["ser"]) == 3 and d["ser_harmonics"] == [1, 2, 3]
    assert d["samples_used"] == 5000 and d["revolutions_used"] == 2.0
    ind = d["indicators"]
    assert ind["tsa_order"] == 4.0 and ind["tsa_periods"] == 8
    assert all(isinstance(ind[k], float) for k in ("fm0", "fm4", "na4", "m6a", "m8a"))
    assert ind["m6a"] > ind["fm4"] > 1  # sixth moment above the fourth for any signal
    assert d["pulse_report"]["ok"] and d["caveats"] == []
    assert "kurtosis" in d["verdict_reason"]
    assert d["verdict_evidence"]["impulsive"] is True


@pytest.mark.slow
def test_out_writes_the_summary_and_the_figures(capsys, recordings, diagnoses, tmp_path):
    out = tmp_path / "diag"
    code, stdout, err = run(capsys, "diagnose", recordings["sun_eccentricity"], "--scenario",
                            "paper/sun_eccentricity", "--out", out)  # fmt: skip
    assert code == 0, err
    assert stdout.startswith("verdict: eccentricity\n")
    assert "TSA indicators: FM0" in stdout
    names = sorted(p.name for p in out.iterdir() if p.name != ".planetias-manifest.json")
    assert names == ["envelope_spectrum.png", "ias_waveform.png", "order_spectrum.png",
                     "reconstruction.png", "summary.json"]  # fmt: skip
    for name in names[:-1]:
        assert (out / name).read_bytes()[:8] == PNG
    summary = json.loads((out / "summary.json").read_text())
    assert summary["verdict"] == diagnoses["sun_eccentricity"]["verdict"]
    assert summary["kurtosis_reconstructed"] == pytest.approx(
        diagnoses["sun_eccentricity"]["kurtosis_reconstructed"]
    )


@pytest.mark.slow
def test_defects_are_caveats_and_repair_removes_them(capsys, recordings, tmp_path):
    t = read_recording(recordings["sun_fault"]).pulse_times
    path = tmp_path / "missing.csv"
    write_recording(path, Recording(np.delete(t, [700, 2900]), ppr=2500))
    code, stdout, err = run(capsys, "diagnose", path, "--scenario", "paper/sun_fault", "--json",
                            "-q")  # fmt: skip
    assert code == 0
    result = json.loads(stdout)
    assert any("2 missing pulse(s)" in c for c in result["caveats"])
    assert "warning" in err and "2 missing pulse(s)" in err
    code, stdout, _ = run(capsys, "diagnose", path, "--scenario", "paper/sun_fault", "--json",
                          "-q", "--repair")  # fmt: skip
    repaired = json.loads(stdout)
    assert code == 0 and repaired["caveats"] == [] and repaired["pulse_report"]["repaired"]
    assert repaired["verdict"] == "localized fault"


@pytest.mark.slow
def test_a_speed_that_does_not_fit_the_scenario_is_a_caveat(capsys, recordings):
    code, stdout, err = run(capsys, "diagnose", recordings["healthy"], "--scenario",
                            "paper/healthy", "--set", "operating.input_speed_rpm=1200", "--json",
                            "-q")  # fmt: skip
    assert code == 0
    assert "-25.0 % off the scenario's" in json.loads(stdout)["caveats"][0]
    assert "ppr=1875 would match" in err


@pytest.mark.slow
def test_a_recording_shorter_than_an_abnormal_period(capsys, recordings, tmp_path):
    t = read_recording(recordings["sun_fault"]).pulse_times
    path = tmp_path / "short.csv"
    write_recording(path, Recording(t[:300], ppr=2500))
    out = tmp_path / "diag"
    code, stdout, err = run(capsys, "diagnose", path, "--scenario", "paper/sun_fault", "--out",
                            out)  # fmt: skip
    assert code == 2 and stdout == ""
    assert "holds 300 pulses, fewer than the 626 needed" in one_line_error(err)
    assert "625 intervals = 3 abnormal period(s)" in err
    assert not out.exists()
    # one common period exactly is enough (the noise floor is then not measurable)
    write_recording(path, Recording(t[:626], ppr=2500))
    code, stdout, err = run(capsys, "diagnose", path, "--scenario", "paper/sun_fault", "--json")
    assert code == 0, err
    result = json.loads(stdout)
    assert result["verdict"] == "localized fault" and result["samples_used"] == 625
    assert result["indicators"]["tsa_periods"] == 1


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("", "is empty"),
        ("0.1\n0.2\nzero\n", "line 3: 'zero' is not a number"),
        ("0.1\nnan\n", "line 2: 'nan' is not a finite timestamp"),
        ("0.2\n0.1\n", "line 2: '0.1' is not greater than the pulse before it"),
        ("-1\n0.1\n", "line 1: '-1' is negative"),
        ("0.100\n0.200\n0.3", "line 3: '0.3' looks cut off"),
        ("# ppr=2000\n0.1\n0.2\n", "the file says ppr=2000 but ppr=2500 was given"),
    ],
)
def test_bad_recordings(capsys, tmp_path, content, message):
    path = tmp_path / "r.csv"
    path.write_text(content)
    out = tmp_path / "diag"
    argv = ["diagnose", path, "--scenario", "paper/healthy", "--out", out]
    if "ppr=2000" in content:
        argv += ["--ppr", "2500"]
    code, stdout, err = run(capsys, *argv)
    assert code == 2 and stdout == ""
    assert message in one_line_error(err)
    assert not out.exists()


def test_bad_command_lines(capsys, tmp_path):
    path = tmp_path / "r.csv"
    path.write_text("0.1\n0.2\n")
    code, _, err = run(capsys, "diagnose", path)
    assert code == 2 and "--scenario" in one_line_error(err)
    code, _, err = run(capsys, "diagnose", path, "--scenario", "paper/helthy")
    assert code == 2 and "did you mean paper/healthy" in one_line_error(err)


def test_lengths_for_the_paper_orders():
    orders = characteristic_orders(21, 31, 84, 3)
    need, why = minimum_pulses(orders, 2500)
    assert need == 626 and "3 abnormal period(s)" in why
    assert analysis_length(5000, 2500, 12.0, 84.0) == 5000  # whole revolutions
    assert analysis_length(4999, 2500, 12.0, 84.0) == 2500  # one revolution keeps half
    assert analysis_length(2400, 2500, 12.0, 84.0) == 1875  # under a revolution: quarter turns
    assert analysis_length(7000, 2500, 12.0, 84.0) == 5000
    assert analysis_length(700, 2500, 12.0, 84.0) == 625
    assert analysis_length(600, 2500, 12.0, 84.0) == 600  # shorter than a period: all of it
    # Zr = 84, Zs = 19: the abnormal order 252/19 has a period of 2500*19/252 samples
    odd = characteristic_orders(19, 31, 84, 3)
    need, _ = minimum_pulses(odd, 2500)
    assert need == 11876  # 11875 = 19 * 625 samples: 63 abnormal periods
