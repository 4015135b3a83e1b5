"""The compiled-integrator cache: hits across processes, concurrent writers, corrupt entries."""

import logging
import os
import subprocess
import sys
import textwrap
import time

import casadi as ca
import numpy as np
import pytest

from planetias.infrastructure import compiled_cache, jit_folder
from planetias.infrastructure.compiled_cache import CACHE_ENV, cached_integrator

LOGGER = "planetias.infrastructure.compiled_cache"
JIT = {
    "reltol": 1e-10,
    "abstol": 1e-10,
    "jit": True,
    "compiler": "shell",
    "jit_options": {"flags": ["-O1"], "verbose": False},
}
GRID = np.linspace(0.0, 2.0, 9)


def _oscillator(stiffness: float = 4.0) -> dict:
    x, p, t = ca.SX.sym("x", 2), ca.SX.sym("p"), ca.SX.sym("t")
    ode = ca.vertcat(x[1], -stiffness * x[0] - p * x[1] + ca.cos(t))
    return {"t": t, "x": x, "p": p, "ode": ode}


def _interpreted(dae):
    options = {k: v for k, v in JIT.items() if k in ("reltol", "abstol")}
    f = ca.integrator("reference", "cvodes", dae, 0.0, GRID, options)
    return f(x0=[1.0, 0.0], p=0.3)["xf"].full()


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache" / "compiled"


def _build(caplog, dae, name="osc"):
    caplog.clear()
    with caplog.at_level(logging.INFO, logger=LOGGER):
        f = cached_integrator(name, "cvodes", dae, 0.0, GRID, JIT).function
    messages = [r.getMessage() for r in caplog.records if r.name == LOGGER]
    return f(x0=[1.0, 0.0], p=0.3)["xf"].full(), messages


def test_second_build_is_a_hit_and_agrees_with_the_interpreter(cache, caplog):
    first, log1 = _build(caplog, _oscillator())
    second, log2 = _build(caplog, _oscillator())
    assert log1[0].startswith("miss") and log2[0].startswith("hit")
    assert len(list(cache.glob("osc-*.casadi"))) == 1
    np.testing.assert_allclose(second, _interpreted(_oscillator()), rtol=1e-7, atol=1e-9)
    np.testing.assert_array_equal(first, second)


def test_another_expression_is_another_entry(cache, caplog):
    _build(caplog, _oscillator(4.0))
    other, log = _build(caplog, _oscillator(9.0))
    assert log[0].startswith("miss")
    assert len(list(cache.glob("osc-*.casadi"))) == 2
    np.testing.assert_allclose(other, _interpreted(_oscillator(9.0)), rtol=1e-7, atol=1e-9)


def test_a_corrupt_entry_is_rebuilt(cache, caplog):
    _build(caplog, _oscillator())
    (entry,) = cache.glob("osc-*.casadi")
    blob = bytearray(entry.read_bytes())
    blob[len(blob) // 2] ^= 0x55  # one flipped byte in the embedded binary
    entry.write_bytes(bytes(blob))
    rebuilt, log = _build(caplog, _oscillator())
    assert any("corrupt" in m for m in log) and log[-1].startswith("miss")
    np.testing.assert_allclose(rebuilt, _interpreted(_oscillator()), rtol=1e-7, atol=1e-9)
    assert _build(caplog, _oscillator())[1][0].startswith("hit")  # and written again whole


def test_unusable_cache_folder_falls_back_to_compiling(tmp_path, monkeypatch, caplog):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(CACHE_ENV, str(blocker))
    result, log = _build(caplog, _oscillator())
    assert any(m.startswith("fallback") for m in log)
    np.testing.assert_allclose(result, _interpreted(_oscillator()), rtol=1e-7, atol=1e-9)


_CHILD = textwrap.dedent(
    """
    import logging, sys
    import casadi as ca, numpy as np
    logging.basicConfig(level=logging.INFO, stream=sys.stdout, format="%(message)s")
    from planetias.infrastructure.compiled_cache import cached_integrator
    x, p, t = ca.SX.sym("x", 2), ca.SX.sym("p"), ca.SX.sym("t")
    dae = {"t": t, "x": x, "p": p, "ode": ca.vertcat(x[1], -4.0 * x[0] - p * x[1] + ca.cos(t))}
    f = cached_integrator("osc", "cvodes", dae, 0.0, np.linspace(0.0, 2.0, 9), JIT).function
    print(repr(f(x0=[1.0, 0.0], p=0.3)["xf"].full()[0, -1]))
    """
)


def _child(cache_root, cwd=None, abrupt=False):
    code = f"JIT = {JIT!r}\n" + _CHILD
    if abrupt:  # ends without destroying the integrator, as a kill or a crash would
        code += "sys.stdout.flush()\nimport os\nos._exit(0)\n"
    env = {**os.environ, CACHE_ENV: str(cache_root)}
    return subprocess.Popen(
        [sys.executable, "-c", code], env=env, stdout=subprocess.PIPE, text=True, cwd=cwd
    )


def test_builds_and_loads_leave_nothing_in_the_working_directory(tmp_path, monkeypatch):
    """CasADi writes a JIT build's C, object and library files into the working directory,
    and an entry rewrites its library where it was built on every load; a process that ends
    without destroying its integrator leaves them there. A build and a later load, each in
    a folder of its own and each ending abruptly, leave both folders empty; what they leave
    in the cache's ``jit/`` folder, ``clear`` deletes."""
    root = tmp_path / "cache"
    for step, expected in (("builder", "miss"), ("loader", "hit")):
        work = tmp_path / step
        work.mkdir()
        child = _child(root, cwd=work, abrupt=True)
        out = child.communicate(timeout=120)[0].splitlines()
        assert child.returncode == 0 and out[0].startswith(expected), out
        assert sorted(os.listdir(work)) == []
    left = [n for n in os.listdir(root / "jit") if jit_folder.JIT_FILE.fullmatch(n)]
    assert left  # the abrupt ends left their files, here and only here
    monkeypatch.setenv(CACHE_ENV, str(root))
    compiled_cache.clear_cache()
    assert not [n for n in os.listdir(root / "jit") if jit_folder.JIT_FILE.fullmatch(n)]
    assert os.listdir(root / "compiled") == []


def test_fresh_process_hits_and_concurrent_writers_leave_one_whole_entry(tmp_path):
    root = tmp_path / "cache"
    writers = [_child(root) for _ in range(3)]  # all start before any entry exists
    outputs = [w.communicate(timeout=120)[0].splitlines() for w in writers]
    assert all(w.returncode == 0 for w in writers)
    assert {out[-1] for out in outputs} == {outputs[0][-1]}
    entries = os.listdir(root / "compiled")
    assert len(entries) == 1 and entries[0].startswith("osc-")  # no temporary left behind
    later = _child(root)
    out = later.communicate(timeout=120)[0].splitlines()
    assert later.returncode == 0 and out[0].startswith("hit") and out[-1] == outputs[0][-1]


def test_the_simulator_compiles_through_the_cache(cache, caplog):
    from builders import table1_parameters

    from planetias.model.dynamics import PlanetaryModel
    from planetias.model.parameters import SimulationSettings
    from planetias.model.simulation import Simulator

    model = PlanetaryModel(table1_parameters())
    settings = SimulationSettings(jit=True)
    grid = np.linspace(0.0, 0.01, 5)
    with caplog.at_level(logging.INFO, logger=LOGGER):
        Simulator(model, settings).integrator("piece", False, grid, shifted=True)
        Simulator(model, settings).integrator("piece", False, grid, shifted=True)
    messages = [r.getMessage() for r in caplog.records if r.name == LOGGER]
    assert [m.split()[0] for m in messages] == ["miss", "hit"]
    assert compiled_cache.cache_folder() == cache


def test_a_large_integrator_is_interpreted_now_and_compiled_in_the_background(
    cache, caplog, monkeypatch
):
    import time

    monkeypatch.setattr(compiled_cache, "BACKGROUND_STATES", 2)  # the oscillator counts
    first, log = _build(caplog, _oscillator())
    assert log == [log[0]] and "compiling in the background" in log[0]
    np.testing.assert_allclose(first, _interpreted(_oscillator()), rtol=1e-7, atol=1e-9)
    _, again = _build(caplog, _oscillator())  # while it compiles: no second compiler
    assert "already compiling elsewhere" in again[0] or again[0].startswith("hit")
    deadline = time.monotonic() + 60
    while not list(cache.glob("osc-*.casadi")) and time.monotonic() < deadline:
        time.sleep(0.1)
    while list(cache.glob("*.building")) and time.monotonic() < deadline:
        time.sleep(0.1)
    later, log = _build(caplog, _oscillator())
    assert log[0].startswith("hit")
    np.testing.assert_allclose(later, first, rtol=1e-7, atol=1e-9)
    assert sorted(p.suffix for p in cache.iterdir()) == [".casadi"]  # spec and marker gone


def test_the_process_that_interpreted_picks_up_the_background_build(cache, caplog, monkeypatch):
    import time

    monkeypatch.setattr(compiled_cache, "BACKGROUND_STATES", 2)
    entry = compiled_cache.cached_integrator("osc", "cvodes", _oscillator(), 0.0, GRID, JIT)
    assert entry.pending is not None and entry.pending.parent == cache
    deadline = time.monotonic() + 60
    while not entry.pending.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    with caplog.at_level(logging.INFO, logger=LOGGER):
        taken = entry.refreshed()
    assert taken.pending is None and taken.function is not entry.function
    assert any("picked up" in r.getMessage() for r in caplog.records)
    np.testing.assert_allclose(
        taken.function(x0=[1.0, 0.0], p=0.3)["xf"].full(),
        _interpreted(_oscillator()),
        rtol=1e-7,
        atol=1e-9,
    )
    while list(cache.glob("*.building")) and time.monotonic() < deadline:
        time.sleep(0.1)


def test_the_simulator_swaps_in_a_background_build_only_between_fits(cache, monkeypatch):
    import time

    from builders import table1_parameters

    from planetias.model.dynamics import PlanetaryModel
    from planetias.model.parameters import SimulationSettings
    from planetias.model.simulation import Simulator

    monkeypatch.setattr(compiled_cache, "BACKGROUND_STATES", 2)  # the 12 states count
    simulator = Simulator(PlanetaryModel(table1_parameters()), SimulationSettings(jit=True))
    grid = np.linspace(0.0, 0.01, 5)
    interpreted = simulator.integrator("piece", False, grid, shifted=True)
    deadline = time.monotonic() + 60
    while not list(cache.glob("piece-*.casadi")) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert list(cache.glob("piece-*.casadi"))
    assert simulator.integrator("piece", False, grid, shifted=True) is interpreted
    simulator.take_background_builds()
    assert simulator.integrator("piece", False, grid, shifted=True) is not interpreted
    while list(cache.glob("*.building")) and time.monotonic() < deadline:
        time.sleep(0.1)


def test_a_background_entry_that_cannot_be_read_ends_the_wait(cache, caplog, monkeypatch):
    monkeypatch.setattr(compiled_cache, "BACKGROUND_STATES", 2)
    monkeypatch.setattr(compiled_cache, "_compile_in_background", lambda *a: True)
    entry = compiled_cache.cached_integrator("osc", "cvodes", _oscillator(), 0.0, GRID, JIT)
    assert entry.refreshed() is entry  # no entry written: still waiting
    entry.pending.parent.mkdir(parents=True, exist_ok=True)
    entry.pending.write_bytes(b"not an entry\n")
    with caplog.at_level(logging.WARNING, logger=LOGGER):
        given_up = entry.refreshed()
    assert given_up.pending is None and given_up.function is entry.function
    assert any("corrupt" in r.getMessage() for r in caplog.records)


def test_the_suite_caches_in_its_own_shared_folder_and_children_inherit_it(
    tmp_path_factory,
):
    base = tmp_path_factory.getbasetemp()  # pytest-N, or pytest-N/popen-gwK under xdist
    shared = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    folder = compiled_cache.cache_folder()
    assert folder.parent.parent == shared
    assert not folder.is_relative_to(os.path.expanduser("~/.cache"))
    code = "from planetias.infrastructure.compiled_cache import cache_folder; print(cache_folder())"
    child = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert child.stdout.strip() == str(folder)


def _limit_to(monkeypatch, entries: float, size: int) -> None:
    monkeypatch.setenv(compiled_cache.LIMIT_ENV, repr(entries * size / 2**20))


def _age(path, seconds_ago: float) -> None:
    import time

    then = time.time() - seconds_ago
    os.utime(path, (then, then))


def test_least_recently_used_entries_are_evicted_and_a_hit_counts_as_a_use(
    cache, caplog, monkeypatch
):
    _build(caplog, _oscillator(4.0), name="a")
    _build(caplog, _oscillator(9.0), name="b")
    (a,), (b,) = cache.glob("a-*.casadi"), cache.glob("b-*.casadi")
    _age(a, 200)
    _age(b, 100)  # a is the older...
    assert _build(caplog, _oscillator(4.0), name="a")[1][0].startswith("hit")  # ...until used
    _limit_to(monkeypatch, 2.5, max(a.stat().st_size, b.stat().st_size))
    _, log = _build(caplog, _oscillator(16.0), name="c")
    assert log[-1].startswith("miss") and any(m.startswith("evicted 1 entries") for m in log)
    assert sorted(p.name[0] for p in cache.glob("*.casadi")) == ["a", "c"]  # b: least recent
    _limit_to(monkeypatch, 0.5, a.stat().st_size)  # smaller than any entry
    fresh, log = _build(caplog, _oscillator(25.0), name="d")
    assert [p.name[0] for p in cache.glob("*.casadi")] == ["d"]  # the one just written stays
    np.testing.assert_allclose(fresh, _interpreted(_oscillator(25.0)), rtol=1e-7, atol=1e-9)
    assert compiled_cache.cache_usage().entries == 1


@pytest.mark.parametrize("value", ["lots", "-5", "nan", "inf", "2GB"])
def test_a_bad_size_limit_is_one_warning_line_and_the_default(value, cache, caplog, monkeypatch):
    monkeypatch.setenv(compiled_cache.LIMIT_ENV, value)
    with caplog.at_level(logging.WARNING, logger=LOGGER):
        limit = compiled_cache.cache_limit()
    assert limit == 2 * 2**30
    (record,) = caplog.records
    assert value in record.getMessage() and "\n" not in record.getMessage()
    result, _ = _build(caplog, _oscillator())  # and the cache still works
    np.testing.assert_allclose(result, _interpreted(_oscillator()), rtol=1e-7, atol=1e-9)


def test_the_size_limit_in_mib(monkeypatch):
    monkeypatch.delenv(compiled_cache.LIMIT_ENV, raising=False)
    assert compiled_cache.cache_limit() == 2048 * 1024 * 1024
    monkeypatch.setenv(compiled_cache.LIMIT_ENV, " 1.5 ")
    assert compiled_cache.cache_limit() == 1536 * 1024


_EVICTING_CHILD = textwrap.dedent(
    """
    import sys
    import casadi as ca, numpy as np
    from planetias.infrastructure.compiled_cache import cached_integrator
    for round in range(3):
        for k in (int(sys.argv[1]), int(sys.argv[1]) + 1):
            x, p, t = ca.SX.sym("x", 2), ca.SX.sym("p"), ca.SX.sym("t")
            ode = ca.vertcat(x[1], -float(k) * x[0] - p * x[1] + ca.cos(t))
            dae = {"t": t, "x": x, "p": p, "ode": ode}
            f = cached_integrator("osc", "cvodes", dae, 0.0, np.linspace(0.0, 2.0, 9), JIT).function
            print(k, float(f(x0=[1.0, 0.0], p=0.3)["xf"].full()[0, -1]))
    """
)


def test_processes_evicting_each_others_entries_only_miss(tmp_path):
    root = tmp_path / "cache"
    env = {**os.environ, CACHE_ENV: str(root), compiled_cache.LIMIT_ENV: "0"}
    code = f"JIT = {JIT!r}\n" + _EVICTING_CHILD
    children = [
        subprocess.Popen(
            [sys.executable, "-c", code, str(first)], env=env, stdout=subprocess.PIPE, text=True
        )
        for first in (4, 5, 6)
    ]
    outputs = [c.communicate(timeout=300)[0].split() for c in children]
    assert [c.returncode for c in children] == [0, 0, 0]
    for out in outputs:
        for k, value in zip(out[::2], out[1::2], strict=True):
            expected = _interpreted(_oscillator(float(k)))[0, -1]
            assert float(value) == pytest.approx(expected, rel=1e-7, abs=1e-9)
    assert len(list((root / "compiled").glob("*.casadi"))) <= 3  # one per last writer


def test_eviction_deletes_only_stale_jit_files(tmp_path, monkeypatch):
    """A kill leaves a build's or a load's files in ``jit/``; an eviction deletes those not
    written for an hour (a load rewrites its library), never a fresh one, never another file."""
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    folder = tmp_path / "jit"
    folder.mkdir()
    stale, fresh = folder / "tmp_casadi_compiler_shellAb12Cd.so", folder / "jit_tmpXy34Zw.c"
    other = folder / "notes.so.txt"
    for path in (stale, fresh, other):
        path.write_bytes(b"x" * 100)
    old = time.time() - jit_folder.STALE_AFTER - 60
    for path in (stale, other):
        os.utime(path, (old, old))
    compiled_cache.evict()
    assert not stale.exists() and fresh.exists() and other.exists()


def test_a_relative_cache_folder_builds_and_loads(tmp_path, monkeypatch, caplog):
    """``PLANETIAS_CACHE_DIR=.cache`` (relative): the JIT's folder is given to CasADi as an
    absolute path, so the build inside it and a later load find their files."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv(CACHE_ENV, "relative-cache")
    first, log1 = _build(caplog, _oscillator())
    second, log2 = _build(caplog, _oscillator())
    assert log1[0].startswith("miss") and log2[0].startswith("hit"), (log1, log2)
    np.testing.assert_array_equal(first, second)
    assert sorted(os.listdir(tmp_path)) == ["relative-cache"]
    jit = tmp_path / "relative-cache" / "jit"
    assert jit.is_dir() and not [p for p in jit.rglob("*") if p.is_dir()]  # not jit/.../jit
