"""Files as they come (issue 23): what is not a file, too large, unreadable, too deep, or one
of the command's own inputs named as its output. Each is refused with one line and exit 2
before any work, within 2 s of CPU, and nothing but the command's own outputs changes."""

from __future__ import annotations

import json
import math
import os
import time

import numpy as np
import pytest

import planetias
from planetias.cli import main
from planetias.scenarios.recordings.input_files import parse_json, read_input_bytes, shown_path
from planetias.scenarios.recordings.recording_io import Recording, read_recording, write_recording

PPR = 2500
SPEED = 900 * 2 * math.pi / 60 / 5


def edges(revolutions=3):
    theta = np.arange(revolutions * PPR + 1) * (2 * math.pi / PPR)
    return 0.01 + (theta + 0.002 * np.sin(12 * theta) / 12) / SPEED


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_recording(tmp_path / "rec.csv", Recording(edges(), ppr=PPR))
    calibration = {
        "format": "planetias encoder calibration",
        "version": 1,
        "ppr": PPR,
        "method": "no-load",
        "separated": True,
        "gear_orders": [4, 8],
        "separation_gain": 1.0,
        "residual_ratio": None,
        "line_errors_rad": [0.0] * PPR,
        "line_errors_std_rad": [0.0] * PPR,
    }
    (tmp_path / "cal.json").write_text(json.dumps(calibration))
    return tmp_path


def snapshot(path):
    """Every file under ``path`` with its bytes."""
    return {
        p.relative_to(path): p.read_bytes()
        for p in sorted(path.rglob("*"))
        if p.is_file() and not p.is_symlink()
    }


def refused(capsys, *argv, expect=None):
    """Run a command that must be refused: exit 2, one line, under 2 s of CPU."""
    start = time.process_time()
    code = main([str(a) for a in argv])
    cpu = time.process_time() - start
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("planetias: error: "), err
    assert len(err) < 400, err  # one short line, whatever the input held
    assert cpu < 2.0, (argv, cpu)
    if expect is not None:
        assert expect in err, err
    return err


# -- not a file, too large, unreadable --------------------------------------------------------
@pytest.fixture
def specials(folder):
    (folder / "zero.csv").symlink_to("/dev/zero")
    os.mkfifo(folder / "fifo.csv")
    (folder / "dir.csv").mkdir()
    return folder


@pytest.mark.parametrize(
    ("name", "kind"),
    [
        ("zero.csv", "a character device"),
        ("fifo.csv", "a FIFO"),
        ("dir.csv", "a directory"),
    ],
)
def test_a_recording_that_is_not_a_file_is_refused_before_it_is_opened(
    specials, capsys, name, kind
):
    before = snapshot(specials)
    refused(capsys, "ias", name, "--out", "o.npz", expect=kind)
    refused(capsys, "diagnose", name, "--scenario", "paper/healthy", expect=kind)
    refused(capsys, "identify", name, "--scenario", "paper/healthy", expect=kind)
    refused(capsys, "ias", "rec.csv", "--encoder", name, "--out", "o.npz", expect=kind)
    refused(capsys, "run", name, "--out", "out", expect=kind)
    refused(
        capsys,
        "record",
        "paper/healthy",
        "--set",
        f"encoder.line_error_file={name}",
        "--out",
        "r.csv",
        expect=kind,
    )
    assert snapshot(specials) == before


def test_the_api_refuses_them_too(specials):
    for name in ("zero.csv", "fifo.csv"):
        with pytest.raises(ValueError, match="not a file"):
            planetias.read_recording(name)
        with pytest.raises(ValueError, match="not a file"):
            planetias.load_scenario(name)


def test_an_unreadable_file_is_bad_input(folder, capsys, monkeypatch):
    from planetias.scenarios.recordings import input_files

    def denied(path, flags):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(input_files, "_open", denied)  # chmod 0 does not stop root
    refused(capsys, "ias", "rec.csv", "--out", "o.npz", expect="rec.csv: permission denied")
    (folder / "s.yaml").write_text("schema_version: 1\n")
    refused(capsys, "run", "s.yaml", "--out", "out", expect="s.yaml: permission denied")


def test_read_input_bytes_reads_at_most_its_limit(folder):
    (folder / "big.bin").write_bytes(b"1" * 1000)
    assert read_input_bytes(folder / "big.bin", "test", 1000) == b"1" * 1000
    with pytest.raises(ValueError, match="is 1000 bytes, more than the 999"):
        read_input_bytes(folder / "big.bin", "test", 999)


def test_a_file_name_with_undecodable_bytes_is_refused_first(folder, capsys):
    name = os.fsdecode(b"rec-\xff.csv")
    os.replace(folder / "rec.csv", folder / name)
    err = refused(capsys, "ias", name, "--out", "o.npz", expect="not valid UTF-8")
    assert "\\xff" in err
    assert shown_path(name) == "rec-\\xff.csv"
    assert planetias.read_recording(name).data.n_pulses == 3 * PPR + 1  # the API reads it


# -- bounded memory, short messages --------------------------------------------------------------
def test_a_csv_with_one_long_line_is_read_in_bounded_memory(folder, capsys):
    # 7500 values of 12 characters and one of 100 000: a text array of lines x longest line
    # took 1.6 GB (issue 23)
    lines = (folder / "rec.csv").read_text().splitlines()
    lines[3000] = "1" * 100_000
    (folder / "long.csv").write_text("\n".join(lines) + "\n")
    err = refused(capsys, "ias", "long.csv", "--out", "o.npz", expect="(100000 characters)")
    assert "line 3001" in err
    (folder / "huge.csv").write_text("0.1\n" + "9" * 2_000_000 + "\n0.3\n")
    refused(capsys, "ias", "huge.csv", "--out", "o.npz", expect="line 2 is 2000000 characters")


def test_deep_json_is_refused(folder, capsys):
    deep = "[" * 100_000 + "]" * 100_000
    body = (folder / "rec.csv").read_text().splitlines()[1:]
    (folder / "deep.csv").write_text(
        "\n".join([f'# metadata={{"a": {deep}}}', "# ppr=2500", *body]) + "\n"
    )
    (folder / "deep.json").write_text(deep)
    refused(capsys, "ias", "deep.csv", "--out", "o.npz", expect="nested more than 32 levels")
    refused(capsys, "ias", "rec.csv", "--encoder", "deep.json", "--out", "o.npz", expect="nested")
    with pytest.raises(ValueError, match="nested more than 32 levels"):
        planetias.read_recording("deep.csv")
    with pytest.raises(ValueError, match="nested more than 3 levels"):
        parse_json('{"a": [[[1]]]}', "x", max_depth=3)
    assert parse_json('{"a": [[1]]}', "x", max_depth=3) == {"a": [[1]]}


@pytest.mark.parametrize(
    ("field", "value", "expect"),
    [
        ("line_errors_rad", "1e400", "1e400 is not a finite number"),
        ("line_errors_rad", "1e300", "not less than half the line pitch"),
        ("gear_orders", "[1000000000000000000000000000000]", "integer orders in 1..1250"),
        ("ppr", "true", "field 'ppr'=True"),
        ("line_errors_std_rad", "NaN", "NaN is not a finite number"),
    ],
)
def test_a_calibration_with_values_out_of_range_is_refused(folder, capsys, field, value, expect):
    doc = json.loads((folder / "cal.json").read_text())
    placeholder = "PLACEHOLDER"
    if field.startswith("line_errors"):
        doc[field][5] = placeholder
    else:
        doc[field] = placeholder
    (folder / "bad.json").write_text(json.dumps(doc).replace(f'"{placeholder}"', value))
    refused(capsys, "ias", "rec.csv", "--encoder", "bad.json", "--out", "o.npz", expect=expect)


def test_a_line_error_file_with_values_out_of_range_is_refused(folder, capsys):
    (folder / "lines.json").write_text('{"line_errors_rad": [' + ", ".join(["1e400"] * PPR) + "]}")
    refused(
        capsys,
        "record",
        "paper/healthy",
        "--set",
        "encoder.line_error_file=lines.json",
        "--out",
        "r.csv",
        expect="1e400 is not a finite number",
    )


# -- no command writes over a file it reads -------------------------------------------------
def test_the_calibration_is_never_the_output(folder, capsys):
    (folder / "cal.csv").write_bytes((folder / "cal.json").read_bytes())
    before = snapshot(folder)
    refused(
        capsys, "ias", "rec.csv", "--encoder", "cal.csv", "--out", "cal.csv", expect="the input"
    )
    refused(
        capsys,
        "record",
        "paper/healthy",
        "--set",
        "encoder.line_error_file=cal.json",
        "--out",
        "cal.json",
        expect="never writes over its own input",
    )
    assert snapshot(folder) == before


def test_an_output_folder_never_replaces_an_input_its_last_run_wrote(folder, capsys):
    from planetias.infrastructure.atomic import (
        InputOverwriteError,
        atomic_output_dir,
        protect_input,
        protected_inputs,
    )

    out = folder / "out"
    with atomic_output_dir(out) as staged:
        staged.write_text("rec.csv", "an earlier run's file")
        staged.write_text("summary.json", "{}")
    os.replace(folder / "rec.csv", out / "rec.csv")  # the user keeps a recording there now
    before = snapshot(folder)
    refused(
        capsys,
        "diagnose",
        out / "rec.csv",
        "--scenario",
        "paper/healthy",
        "--out",
        out,
        expect="would replace or remove",
    )
    assert snapshot(folder) == before
    with protected_inputs():
        protect_input(out / "rec.csv")
        with pytest.raises(InputOverwriteError, match="never writes over its own input"):
            with atomic_output_dir(out) as staged:
                staged.write_text("rec.csv", "new")
        with atomic_output_dir(out) as staged:  # a new set without it: removes nothing of it
            staged.write_text("summary.json", "{}")
    assert (out / "rec.csv").read_bytes() == before[out.relative_to(folder) / "rec.csv"]


# -- the API's arguments ---------------------------------------------------------------------
def test_api_arguments_are_checked(folder):
    path = folder / "rec.npz"
    write_recording(path, Recording(edges(), ppr=PPR))
    assert planetias.read_recording(path, channel=0).data.n_pulses == 3 * PPR + 1  # an index
    with pytest.raises(ValueError, match="no channel 5; the file holds 1 "):
        planetias.read_recording(path, channel=5)
    with pytest.raises(TypeError, match=r"channel=1\.5 must be a name, an index"):
        planetias.read_recording(path, channel=1.5)
    with pytest.raises(ValueError, match="ppr=True is not a whole number"):
        planetias.read_recording(folder / "rec.csv", ppr=True)
    with pytest.raises(ValueError, match="give a scenario file or a shipped name"):
        planetias.load_scenario("")


def test_one_channel_twice_is_not_quadrature(folder):
    from planetias.scenarios.recordings.write_formats import recording_bytes, sampled_form

    original = Recording(edges(1), ppr=PPR)
    path = folder / "s.npz"
    path.write_bytes(recording_bytes(original, "npz", sampled_form(original, 2e6, kind="ttl")))
    for selection in ("A,A", "a,A", "A,B,B", "0,A"):
        with pytest.raises(ValueError, match="names one channel twice"):
            read_recording(path, channel=selection)
    assert read_recording(path, channel="a,b").n_pulses == original.n_pulses


# -- containers that point elsewhere, files cut short, large compressed files ------------------
def test_hdf5_data_kept_in_another_file_is_never_read(folder, capsys):
    import h5py

    secret = folder / "secret.txt"
    secret.write_text("root:x:0:0:root:/root:/bin/bash\n" * 30)
    with h5py.File(folder / "other.h5", "w") as other:
        other["pulse_times_s"] = edges(1)
    with h5py.File(folder / "external.h5", "w") as f:
        f.create_dataset(
            "pulse_times_s", shape=(100,), dtype="f8", external=[(str(secret), 0, 800)]
        )
    with h5py.File(folder / "linked.h5", "w") as f:
        f["pulse_times_s"] = h5py.ExternalLink(str(folder / "other.h5"), "pulse_times_s")
    layout = h5py.VirtualLayout(shape=(PPR + 1,), dtype="f8")
    layout[:] = h5py.VirtualSource(str(folder / "other.h5"), "pulse_times_s", shape=(PPR + 1,))
    with h5py.File(folder / "virtual.h5", "w") as f:
        f.create_virtual_dataset("pulse_times_s", layout)
    for name, expect in (
        ("external.h5", "keeps its values in another file"),
        ("linked.h5", "links to another file"),
        ("virtual.h5", "is a virtual dataset"),
    ):
        err = refused(capsys, "ias", name, "--ppr", 16, "--out", "o.npz", expect=expect)
        assert "root" not in err
    with pytest.raises(ValueError, match="another file"):
        planetias.read_recording(folder / "external.h5")


def test_a_tdms_file_cut_in_half_is_refused(folder, capsys):
    from planetias.scenarios.recordings.write_formats import recording_bytes

    data = recording_bytes(Recording(edges(), ppr=PPR), "tdms")
    (folder / "whole.tdms").write_bytes(data)
    (folder / "half.tdms").write_bytes(data[: len(data) // 2])
    assert read_recording(folder / "whole.tdms").n_pulses == 3 * PPR + 1
    refused(capsys, "ias", "half.tdms", "--out", "o.npz", expect="truncated or corrupt TDMS file")


@pytest.mark.slow
def test_a_small_compressed_file_of_many_samples_is_read(folder):
    import h5py
    import scipy.io

    samples = ((np.arange(30_000_000) // 100) % 2).astype(np.uint8)  # 240 MB as float64
    scipy.io.savemat(folder / "big.mat", {"A": samples, "sample_rate_hz": 2e6}, do_compression=True)
    with h5py.File(folder / "big.h5", "w") as f:
        f.create_dataset("A", data=samples, compression="gzip", compression_opts=9)
        f.attrs["sample_rate_hz"] = 2e6
    for name in ("big.mat", "big.h5"):
        assert (folder / name).stat().st_size < 300_000
        assert read_recording(folder / name).n_pulses == 150_000


# -- issue 25's reader part: the clock of ticks that do not say it, names in any case ----------
def test_ticks_without_their_clock_take_clock_hz(folder, capsys):
    ticks = np.floor(edges() * 8e7).astype(np.int64)
    (folder / "ticks.csv").write_text("ticks\n" + "\n".join(map(str, ticks)) + "\n")
    with pytest.raises(ValueError, match="holds counter ticks but no clock_hz"):
        read_recording(folder / "ticks.csv")
    back = read_recording(folder / "ticks.csv", clock_hz=8e7)
    assert back.clock_frequency == 8e7 and np.array_equal(back.ticks, ticks)
    np.savez(folder / "ticks.npz", ticks=ticks, CLOCK_HZ=8e7, Ppr=PPR)  # names in any case
    said = read_recording(folder / "ticks.npz")
    assert (said.clock_frequency, said.ppr) == (8e7, PPR)
    with pytest.raises(ValueError, match=r"the file says clock_hz=80000000\.0 but --clock-hz"):
        read_recording(folder / "ticks.npz", clock_hz=1e8)
    argv = ["ias", "ticks.csv", "--ppr", PPR, "--clock-hz", "8e7", "--out", "o.npz", "-q"]
    assert main([str(a) for a in argv]) == 0, capsys.readouterr().err
    refused(capsys, "ias", "ticks.csv", "--clock-hz", "-1", "--out", "o.npz", expect="--clock-hz")
    assert planetias.read_recording(folder / "ticks.csv", clock_hz=8e7).data.ppr is None


def test_property_names_in_any_case_and_twice(folder):
    import h5py

    with h5py.File(folder / "r.h5", "w") as f:
        f["pulse_times_s"] = edges(1)
        f.attrs["PPR"] = PPR
    assert read_recording(folder / "r.h5").ppr == PPR
    np.savez(folder / "twice.npz", pulse_times_s=edges(1), ppr=PPR, PPR=PPR)
    with pytest.raises(ValueError, match="ppr is given twice"):
        read_recording(folder / "twice.npz")
