"""``planetias cache info|clear``: the compiled cache's folder, entries, size and limit."""

from __future__ import annotations

import json
import logging

from planetias import cli

MIB = 2**20


def _fake_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("PLANETIAS_CACHE_DIR", str(tmp_path / "root"))
    folder = tmp_path / "root" / "compiled"
    folder.mkdir(parents=True)
    (folder / "ident_state_625-0123.casadi").write_bytes(b"x" * MIB)
    (folder / "ident_variational_60-4567.casadi").write_bytes(b"y" * (MIB // 2))
    (folder / ".tmp-abc").write_bytes(b"z" * MIB)  # a writer at work: neither counted nor removed
    (folder / "ident_variational_60-4567.casadi.building").touch()
    return folder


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
        "ident_variational_60-4567.casadi.building",
    ]
    assert cli.main(["cache", "clear", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["removed"] == 0


def test_a_bad_limit_is_a_warning_not_an_error(tmp_path, monkeypatch, capsys, caplog):
    _fake_cache(tmp_path, monkeypatch)
    monkeypatch.setenv("PLANETIAS_CACHE_MAX_MB", "two gigs")
    with caplog.at_level(logging.WARNING, logger="planetias.model.compiled_cache"):
        assert cli.main(["cache", "info"]) == 0
    assert "limit: 2048 MiB" in capsys.readouterr().out
    assert [r.levelname for r in caplog.records] == ["WARNING"]
    assert "'two gigs'" in caplog.records[0].getMessage()


def test_an_unknown_action_is_a_usage_error(capsys):
    assert cli.main(["cache", "purge"]) == 2
    assert "invalid choice" in capsys.readouterr().err
