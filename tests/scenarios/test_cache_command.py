"""``planetias cache info|clear``: the compiled cache's folder, entries, size and limit."""

from __future__ import annotations

import hashlib
import json
import logging

from planetias import cli
from planetias.infrastructure import compiled_cache

MIB = 2**20


def _entry(size: int) -> bytes:
    """Bytes of an entry as the cache writes them: its header, then ``size`` bytes."""
    payload = b"x" * (size - 1 - len(f"{compiled_cache._FORMAT} sha256=") - 64)
    digest = hashlib.sha256(payload).hexdigest()
    return f"{compiled_cache._FORMAT} sha256={digest}\n".encode() + payload


def _fake_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("PLANETIAS_CACHE_DIR", str(tmp_path / "root"))
    folder = tmp_path / "root" / "compiled"
    folder.mkdir(parents=True)
    (folder / f"ident_state_625-{'0123' * 8}.casadi").write_bytes(_entry(MIB))
    (folder / f"ident_variational_60-{'4567' * 8}.casadi").write_bytes(_entry(MIB // 2))
    (folder / ".tmp-abc").write_bytes(b"z" * MIB)  # a writer at work: neither counted nor removed
    (folder / f"ident_variational_60-{'4567' * 8}.casadi.building").touch()
    return folder


def _foreign_files(folder, outside):
    """Files in the cache folder that this program did not write (issue 23)."""
    (folder / "notes.casadi").write_bytes(b"my own casadi function")
    (folder / f"mine-{'ab' * 16}.casadi").write_bytes(b"not an entry, though named like one")
    (outside / f"linked-{'cd' * 16}.casadi").write_bytes(_entry(4096))
    (folder / f"linked-{'cd' * 16}.casadi").symlink_to(outside / f"linked-{'cd' * 16}.casadi")
    return sorted(p.name for p in folder.iterdir())


def test_info_shows_the_folder_the_entries_their_size_and_the_limit(tmp_path, monkeypatch, capsys):
    folder = _fake_cache(tmp_path, monkeypatch)
    monkeypatch.setenv("PLANETIAS_CACHE_MAX_MB", "300")
    assert cli.main(["cache", "info"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines == [
        f"folder: {folder}",
        "entries: 2",
        "total: 1.5 MiB",
        "limit: 300 MiB ($PLANETIAS_CACHE_MAX_MB)",
    ]
    monkeypatch.delenv("PLANETIAS_CACHE_MAX_MB")
    assert cli.main(["cache", "info", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {
        "folder": str(folder),
        "entries": 2,
        "total_bytes": 3 * MIB // 2,
        "limit_bytes": 2 * 1024 * MIB,
    }


def test_clear_removes_the_entries_only(tmp_path, monkeypatch, capsys):
    folder = _fake_cache(tmp_path, monkeypatch)
    assert cli.main(["cache", "clear"]) == 0
    assert capsys.readouterr().out == f"removed 2 entries (1.5 MiB) from {folder}\n"
    assert sorted(p.name for p in folder.iterdir()) == [
        ".tmp-abc",
        f"ident_variational_60-{'4567' * 8}.casadi.building",
    ]
    assert cli.main(["cache", "clear", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["removed"] == 0


def test_a_bad_limit_is_a_warning_not_an_error(tmp_path, monkeypatch, capsys, caplog):
    _fake_cache(tmp_path, monkeypatch)
    monkeypatch.setenv("PLANETIAS_CACHE_MAX_MB", "two gigs")
    with caplog.at_level(logging.WARNING, logger="planetias.infrastructure.compiled_cache"):
        assert cli.main(["cache", "info"]) == 0
    assert "limit: 2048 MiB" in capsys.readouterr().out
    assert [r.levelname for r in caplog.records] == ["WARNING"]
    assert "'two gigs'" in caplog.records[0].getMessage()


def test_an_unknown_action_is_a_usage_error(capsys):
    assert cli.main(["cache", "purge"]) == 2
    assert "invalid choice" in capsys.readouterr().err


def test_clear_and_eviction_delete_only_the_programs_own_entries(tmp_path, monkeypatch, capsys):
    folder = _fake_cache(tmp_path, monkeypatch)
    outside = tmp_path / "outside"
    outside.mkdir()
    foreign = _foreign_files(folder, outside)
    monkeypatch.setenv("PLANETIAS_CACHE_MAX_MB", "0")
    assert compiled_cache.evict() == (2, 3 * MIB // 2)  # the two entries, nothing else
    entries = {f"ident_state_625-{'0123' * 8}.casadi", f"ident_variational_60-{'4567' * 8}.casadi"}
    assert sorted(p.name for p in folder.iterdir()) == [n for n in foreign if n not in entries]
    assert (folder / "notes.casadi").read_bytes() == b"my own casadi function"
    assert (folder / f"mine-{'ab' * 16}.casadi").exists()
    assert (outside / f"linked-{'cd' * 16}.casadi").exists()
    assert cli.main(["cache", "clear"]) == 0
    assert capsys.readouterr().out.startswith("removed 0 entries")
    assert (folder / "notes.casadi").exists() and (folder / f"linked-{'cd' * 16}.casadi").exists()


def test_a_compiled_folder_linked_out_of_the_cache_is_left_alone(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("PLANETIAS_CACHE_DIR", str(tmp_path / "root"))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    entry = elsewhere / f"ident_state_625-{'0123' * 8}.casadi"
    entry.write_bytes(_entry(MIB))
    (tmp_path / "root").mkdir()
    (tmp_path / "root" / "compiled").symlink_to(elsewhere)
    assert cli.main(["cache", "clear"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is a symbolic link" in err and "nothing" in err
    assert entry.read_bytes() == _entry(MIB)
    monkeypatch.setenv("PLANETIAS_CACHE_MAX_MB", "0")
    assert compiled_cache.evict() == (0, 0)
    assert entry.exists()
