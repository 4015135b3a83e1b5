"""Atomic outputs leave no half-written file; the progress indicator is silent off a TTY."""

from __future__ import annotations

import io
import json
import os
import time

import pytest

from planetias.infrastructure.atomic import (
    atomic_open,
    atomic_output_dir,
    atomic_write_json,
    atomic_write_text,
)
from planetias.infrastructure.progress import Progress, step


def leftovers(folder) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(".planetias-tmp-"))


def test_atomic_write_replaces_whole_files(tmp_path):
    target = tmp_path / "a.txt"
    atomic_write_text(target, "old")
    atomic_write_text(target, "new")
    assert target.read_text() == "new"
    assert leftovers(tmp_path) == []
    mask = os.umask(0)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask
    atomic_write_json(tmp_path / "b.json", {"x": [1, 2]})
    assert json.loads((tmp_path / "b.json").read_text()) == {"x": [1, 2]}


@pytest.mark.parametrize("error", [RuntimeError("disk on fire"), KeyboardInterrupt()])
def test_interrupted_write_keeps_the_old_file(tmp_path, error):
    target = tmp_path / "a.txt"
    target.write_text("old")
    with pytest.raises(type(error)), atomic_open(target) as handle:
        handle.write("half of the new")
        raise error
    assert target.read_text() == "old"
    assert leftovers(tmp_path) == []


def test_strict_json_refuses_nan(tmp_path):
    with pytest.raises(ValueError):
        atomic_write_json(tmp_path / "nan.json", {"x": float("nan")})
    assert list(tmp_path.iterdir()) == []


def test_output_dir_moves_everything_in_on_success(tmp_path):
    out_dir = tmp_path / "run" / "out"
    with atomic_output_dir(out_dir) as out:
        out.write_text("summary.txt", "ok")
        out.write_json("sub/data.json", {"a": 1})
        out.path("raw.bin").write_bytes(b"\x00\x01")
        assert not (out_dir / "summary.txt").exists()  # nothing appears before the end
    assert sorted(p.name for p in out.written) == ["data.json", "raw.bin", "summary.txt"]
    assert (out_dir / "summary.txt").read_text() == "ok"
    assert json.loads((out_dir / "sub" / "data.json").read_text()) == {"a": 1}
    assert leftovers(out_dir) == []


@pytest.mark.parametrize("error", [ValueError("bad value"), KeyboardInterrupt()])
def test_output_dir_leaves_the_folder_as_it_was_on_failure(tmp_path, error):
    (tmp_path / "summary.txt").write_text("previous run")
    with pytest.raises(type(error)), atomic_output_dir(tmp_path) as out:
        out.write_text("summary.txt", "new")
        out.write_text("other.txt", "new")
        raise error
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.txt"]
    assert (tmp_path / "summary.txt").read_text() == "previous run"


def test_output_dir_refuses_paths_outside(tmp_path):
    with pytest.raises(ValueError, match="relative path"), atomic_output_dir(tmp_path) as out:
        out.path("../escape.txt")
    assert leftovers(tmp_path) == []


class FakeTTY(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_is_silent_when_quiet_or_quick():
    for stream, quiet, delay in (
        (FakeTTY(), True, 0.0),
        (io.StringIO(), True, 0.0),
        (io.StringIO(), False, 60.0),
    ):
        with Progress(3, "work", stream=stream, quiet=quiet, delay=delay) as bar:
            for _ in range(3):
                bar.update()
        with step("blocking", stream=stream, quiet=quiet, delay=delay):
            pass
        assert stream.getvalue() == ""


def test_progress_off_a_tty_is_a_line_per_step():
    """A log (CI, a pipe) gets plain lines: no carriage returns, no escape codes."""
    stream = io.StringIO()
    with Progress(4, "identifying", stream=stream, delay=0.0) as bar:
        bar.update()
        bar.update(0)  # the same step: no new line
        bar.label = "identifying: eccentricity"
        bar.update(2)
    lines = stream.getvalue().splitlines()
    assert [line.rsplit(" ", 1)[0] for line in lines[:2]] == [
        "identifying 1/4",
        "identifying: eccentricity 3/4",
    ]
    assert lines[-1].startswith("identifying: eccentricity 3/4 ") and lines[-1].endswith("done")
    stream = io.StringIO()
    with step("simulating", stream=stream, delay=0.0):
        _wait_for(stream, "simulating ...")
    first, last = stream.getvalue().splitlines()
    assert first == "simulating ..." and last.startswith("simulating ... 0:0")
    assert last.endswith(" done") and "\r" not in stream.getvalue()
    assert "\x1b" not in stream.getvalue()


def test_progress_draws_on_a_tty_after_the_delay():
    stream = FakeTTY()
    with Progress(4, "simulating", stream=stream, delay=0.0) as bar:
        bar.update(4)
    text = stream.getvalue()
    assert "simulating [" in text and "4/4" in text and text.endswith(" done\n")
    quick = FakeTTY()
    with Progress(4, "quick", stream=quick, delay=10.0) as bar:
        bar.update(4)
    assert quick.getvalue() == ""


def _wait_for(stream, text: str) -> None:
    """Poll until ``text`` is on ``stream``: no bet on when a thread is scheduled."""
    deadline = time.monotonic() + 60.0
    while text not in stream.getvalue():
        assert time.monotonic() < deadline, f"{text!r} never drawn"
        time.sleep(0.01)


def test_step_draws_elapsed_time_on_a_tty():
    stream = FakeTTY()
    with step("computing", stream=stream, delay=0.0):
        _wait_for(stream, "computing ...")  # the drawing thread's first line, however late
    text = stream.getvalue()
    assert "computing ... 0:00" in text and text.endswith("done\x1b[K\n")
    stream = FakeTTY()
    with pytest.raises(KeyboardInterrupt), step("computing", stream=stream, delay=0.0):
        time.sleep(0.05)
        raise KeyboardInterrupt
    assert "interrupted" in stream.getvalue()
