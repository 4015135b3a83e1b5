"""``planetias batch``: manifests, error rows, the resume, a scheduler the test starts."""

from __future__ import annotations

import io
import json
import os
import shutil
import subprocess
import sys
import textwrap

import pytest

from planetias.batch_task import recording_tasks
from planetias.cli import main
from planetias.scenarios.batch.engine import run_tasks
from planetias.scenarios.batch.manifest import ManifestError, items_from_recordings, read_manifest
from planetias.scenarios.batch.table import read_table


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    """``planetias record`` of a faulty and a healthy gearbox (2 revolutions), a bad file."""
    folder = tmp_path_factory.mktemp("batch_recordings")
    paths = {}
    for name in ("sun_fault", "healthy"):
        (folder / "WT01").mkdir(exist_ok=True)
        paths[name] = folder / "WT01" / f"{name}.npz"
        argv = ["record", f"paper/{name}", "--out", str(paths[name]), "-q",
                "--set", "simulation.carrier_revolutions=2"]  # fmt: skip
        assert main(argv) == 0
    paths["bad"] = folder / "bad.csv"
    paths["bad"].write_text("time_s\n0.0\n0.1\n")  # three pulses short of anything
    return paths


def _manifest(tmp_path, text: str):
    path = tmp_path / "manifest.csv"
    path.write_text(textwrap.dedent(text).lstrip())
    return str(path)


def test_manifest_rows_resolve_paths_overrides_and_labels(tmp_path, recordings):
    shutil.copy(recordings["sun_fault"], tmp_path / "a.npz")
    path = _manifest(
        tmp_path,
        """
        recording,set,gearbox,time
        a.npz,operating.load_torque_Nm=60;encoder.ppr=2500,WT07,2026-12-01T10:00
        a.npz,,,7.5
        """,
    )
    first, second = read_manifest(path, "paper/healthy", ["simulation.jit=false"])
    assert first.recording == str((tmp_path / "a.npz").resolve())
    assert first.overrides == (
        "simulation.jit=false",
        "operating.load_torque_Nm=60",
        "encoder.ppr=2500",
    )
    assert (first.gearbox, first.time, first.row) == ("WT07", "2026-12-01T10:00", 2)
    assert (second.gearbox, second.time, second.scenario) == (tmp_path.name, "7.5", "paper/healthy")


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("recording,speed\na.npz,3\n", "row 1, column 2: unknown column 'speed'"),
        ("scenario\npaper/healthy\n", "row 1: no 'recording' column"),
        ("recording\nmissing.npz\n", "row 2, column 1 (recording): no such recording"),
        ("recording,time\na.npz,yesterday\n", "row 2, column 2 (time): 'yesterday'"),
        ("recording,set\na.npz,operating.lode=3\n", "row 2, column 2 (set): "),
        ("recording,scenario\na.npz,\n", "row 2, column 2 (scenario): empty and no --scenario"),
        ("recording\na.npz,extra\n", "row 2: 2 cells for 1 columns"),
        ("recording\n", "no rows after the header"),
    ],
)
def test_manifest_bad_input_is_one_line_naming_file_row_column(tmp_path, recordings, text, where):
    shutil.copy(recordings["healthy"], tmp_path / "a.npz")
    path = _manifest(tmp_path, text)
    with pytest.raises(ManifestError) as info:
        read_manifest(path, None if "scenario" in text else "paper/healthy")
    message = str(info.value)
    assert message.startswith(f"{path}: ") and where in message and "\n" not in message


def test_bad_manifest_through_the_command_is_exit_2(tmp_path, recordings, capsys):
    path = _manifest(tmp_path, "recording,time\n" + f"{recordings['healthy']},soon\n")
    code = main(["batch", "--manifest", path, "--scenario", "paper/healthy", "--out",
                 str(tmp_path / "out"), "--workers", "0"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "row 2, column 2 (time)" in err


def _run(items, out, **options):
    stream = io.StringIO()
    docs = run_tasks(recording_tasks(items, True), out, stream=stream, **options)
    return docs, stream.getvalue()


def test_error_rows_the_resume_and_a_changed_file(tmp_path, recordings):
    folder = tmp_path / "recs"
    folder.mkdir()
    for name in ("sun_fault", "healthy"):
        shutil.copy(recordings[name], folder / f"{name}.npz")
    shutil.copy(recordings["bad"], folder / "bad.csv")
    files = [folder / "sun_fault.npz", folder / "healthy.npz", folder / "bad.csv"]
    items = items_from_recordings([str(f) for f in files], "paper/healthy")
    out = tmp_path / "out"
    docs, log = _run(items, out, workers=1, processes=False)
    assert [d["status"] for d in docs] == ["ok", "ok", "error"]
    assert [d["diagnosis"]["verdict"] for d in docs[:2]] == ["localized fault", "healthy"]
    assert "bad.csv" in docs[2]["error"] and "\n" not in docs[2]["error"]
    assert "3/3 done, 1 failed" in log
    rows = read_table(out / "results.csv")
    assert [r["status"] for r in rows] == ["ok", "ok", "error"]
    import pyarrow.parquet as pq

    table = pq.read_table(out / "results.parquet").to_pylist()
    assert [r["verdict"] for r in table] == ["localized fault", "healthy", None]
    assert table[2]["error"] == docs[2]["error"]

    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "results").iterdir()}
    again, log = _run(items, out, workers=0)
    assert "3 already done, skipped" in log and again == docs
    assert {p.name: p.stat().st_mtime_ns for p in (out / "results").iterdir()} == stamps

    shutil.copy(recordings["sun_fault"], folder / "healthy.npz")  # another content, same name
    redone, log = _run(items, out, workers=0)
    assert "2 already done" in log and "1/1" not in log
    assert redone[1]["diagnosis"]["verdict"] == "localized fault"
    assert redone[1]["content_hash"] == redone[0]["content_hash"] != docs[1]["content_hash"]
    changed = {
        p.name for p in (out / "results").iterdir() if stamps[p.name] != p.stat().st_mtime_ns
    }
    assert changed == {f"{docs[1]['name']}.json"}
    assert read_table(out / "results.csv")[1]["verdict"] == "localized fault"


def test_batch_command_on_a_scheduler_the_test_starts(tmp_path, recordings, capsys):
    from dask.distributed import LocalCluster

    manifest = _manifest(
        tmp_path,
        f"""
        recording,scenario,gearbox,time
        {recordings["sun_fault"]},paper/healthy,WT01,2026-12-01
        {recordings["healthy"]},paper/healthy,WT02,2026-12-02
        """,
    )
    out = tmp_path / "out"
    with LocalCluster(
        n_workers=1, processes=False, protocol="tcp", host="127.0.0.1", dashboard_address=":0"
    ) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        code = main(["batch", "--manifest", manifest, "--out", str(out), "--diagnose-only",
                     "--scheduler", cluster.scheduler_address, "--json"])  # fmt: skip
    captured = capsys.readouterr()
    assert code == 0, captured.err
    doc = json.loads(captured.out)
    assert [(r["gearbox"], r["verdict"]) for r in doc["results"]] == [
        ("WT01", "localized fault"),
        ("WT02", "healthy"),
    ]
    assert (out / "summary.png").read_bytes()[:4] == b"\x89PNG"
    assert "2/2 done, 0 failed" in captured.err


def test_batch_without_the_fleet_extra_says_what_to_install(tmp_path, recordings):
    code = textwrap.dedent(
        f"""
        import sys
        for name in ("dask", "distributed", "pyarrow"):
            sys.modules[name] = None  # not installed
        from planetias.cli import main
        assert main(["scenario", "paper/healthy", "-q"]) == 0  # the core commands still work
        sys.exit(main(["batch", {str(recordings["healthy"])!r}, "--scenario",
                       "paper/healthy", "--out", {str(tmp_path / "out")!r}]))
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=dict(os.environ)
    )
    assert done.returncode == 2
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith("planetias: error: batch needs pyarrow, dask, distributed")
    assert "pip install 'planetias[fleet]'" in last
    assert not (tmp_path / "out").exists()


def test_a_row_holds_each_estimate_with_its_interval_and_the_adequacy():
    from planetias.scenarios.batch.table import row_from_document

    loss = {"value": 0.3, "std": 0.001, "ci95": [0.298, 0.302], "unit": "-"}
    none = {"value": None, "std": None, "ci95": None, "unit": "deg"}
    doc = {
        "name": "r",
        "status": "ok",
        "error": None,
        "seconds": 12.5,
        "diagnosis": {"verdict": "healthy", "kurtosis_reconstructed": "nan"},
        "identification": {
            "verdict": "localized fault",
            "tooth_stiffness_loss": loss,
            "eccentricity_phase_deg": none,
            "fault_tooth": 7.0,
            "adequacy": {"residual_over_noise": 1.02, "adequate": True},
        },
    }
    row = row_from_document(doc)
    assert (row["verdict"], row["diagnosis_verdict"]) == ("localized fault", "healthy")
    assert [row[f"tooth_stiffness_loss{s}"] for s in ("", "_std", "_lo", "_hi")] == [
        0.3,
        0.001,
        0.298,
        0.302,
    ]
    assert row["eccentricity_phase_deg"] is None and row["eccentricity_phase_deg_lo"] is None
    assert row["kurtosis_reconstructed"] is None  # "nan" from jsonable
    assert (row["fault_tooth"], row["residual_over_noise"], row["adequate"]) == (7, 1.02, True)
