"""``planetias trend``: estimates over time by gearbox, changes its intervals cannot explain."""

from __future__ import annotations

import csv
import io

from planetias.cli import main
from planetias.scenarios.batch.table import COLUMNS, write_tables


def _row(name, gearbox, time, verdict, loss=None, depth=None, status="ok"):
    row = dict.fromkeys(COLUMNS)
    row.update(name=name, gearbox=gearbox, time=time, status=status, verdict=verdict)
    for key, entry in (("tooth_stiffness_loss", loss), ("eccentricity_depth", depth)):
        if entry is not None:
            value, lo, hi = entry
            row.update({key: value, f"{key}_lo": lo, f"{key}_hi": hi})
    return row


def test_trend_flags_what_the_intervals_cannot_explain(tmp_path, capsys):
    rows = [
        _row("a3", "WT01", "2026-12-01", "localized fault", (0.30, 0.29, 0.31), (0.0, 0.0, 0.1)),
        _row("a1", "WT01", "2026-11-01", "healthy", (0.0, 0.0, 0.003), (0.0, 0.0, 0.1)),
        _row("a2", "WT01", "2026-11-15T12:00", "healthy", (0.001, 0.0, 0.004), (0.0, 0.0, 0.09)),
        _row("b1", "WT02", "1", "eccentricity", (0.0, 0.0, 0.002), (0.20, 0.18, 0.22)),
        _row("b2", "WT02", "2", "eccentricity", (0.0, 0.0, 0.002), (0.21, 0.19, 0.23)),
        _row("b3", "WT02", "3", "eccentricity", (0.0, 0.0, 0.002), (0.12, 0.10, 0.14)),
        _row("b4", "WT02", "4", None, status="error"),
    ]
    write_tables(rows, tmp_path, parquet=False)
    assert main(["trend", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    table = list(csv.DictReader(io.StringIO((tmp_path / "trend.csv").read_text())))
    assert [r["name"] for r in table] == ["a1", "a2", "a3", "b1", "b2", "b3"]
    changes = {r["name"]: (r["tooth_stiffness_loss_change"], r["eccentricity_depth_change"])
               for r in table}  # fmt: skip
    assert changes == {
        "a1": ("", ""),
        "a2": ("", ""),  # 0.001 [0, 0.004] overlaps the baseline [0, 0.003]
        "a3": ("appears", ""),
        "b1": ("", ""),
        "b2": ("", ""),  # 0.21 [0.19, 0.23] overlaps [0.18, 0.22]
        "b3": ("", "falls"),
    }
    assert table[2]["verdict_change"] == "healthy -> localized fault"
    assert "WT01: tooth stiffness loss appears at 2026-12-01: 0.3 [0.29, 0.31]" in out
    assert "3 change(s)" in out and "b4" not in out
    assert (tmp_path / "trend.png").read_bytes()[:4] == b"\x89PNG"


def test_trend_of_a_folder_without_a_table_is_exit_2(tmp_path, capsys):
    assert main(["trend", str(tmp_path)]) == 2
    assert "no results.csv" in capsys.readouterr().err


def _table(tmp_path, parquet=False):
    rows = [
        _row("a1", "WT01", "2026-11-01", "healthy", (0.0, 0.0, 0.003)),
        _row("a2", "WT01", "2026-12-01", "localized fault", (0.3, 0.29, 0.31)),
    ]
    write_tables(rows, tmp_path, parquet=parquet)
    return (tmp_path / "results.csv").read_text()


def _refused(tmp_path, capsys, expect):
    import time

    start = time.process_time()
    code = main(["trend", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and expect in err and len(err) < 300, err
    assert time.process_time() - start < 2.0
    assert not (tmp_path / "trend.csv").exists() and not (tmp_path / "trend.png").exists()


def test_a_table_that_is_not_a_batch_table_is_one_line_exit_2(tmp_path, capsys):
    text = _table(tmp_path)
    (tmp_path / "results.csv").write_bytes(text.encode() + b"\xff\xfe,\n")
    _refused(tmp_path, capsys, "is not UTF-8 text")
    (tmp_path / "results.csv").write_text(text.replace("0.29", "abc"))
    _refused(tmp_path, capsys, "row 3, column tooth_stiffness_loss_lo: 'abc' is not a number")
    (tmp_path / "results.csv").write_text(text.replace("0.29", "9" * 200_000))
    _refused(tmp_path, capsys, "not a batch table (field larger than field limit")
    (tmp_path / "results.csv").write_text(text.replace("0.29", "9" * 20_000))
    _refused(tmp_path, capsys, "a cell of 20000 characters")
    (tmp_path / "results.csv").write_text(text.replace("2026-12-01", "next week"))
    _refused(tmp_path, capsys, "row 3, column time: 'next week' is neither ISO 8601")


def test_trend_writes_its_two_files_as_a_set(tmp_path, capsys, monkeypatch):
    from planetias.scenarios.reports import batch_figures

    _table(tmp_path)
    assert main(["trend", str(tmp_path), "-q"]) == 0
    before = {n: (tmp_path / n).read_bytes() for n in ("trend.csv", "trend.png")}
    rows = [
        _row("a1", "WT01", "2026-11-01", "healthy", (0.0, 0.0, 0.003)),
        _row("a3", "WT01", "2027-01-01", "healthy", (0.0, 0.0, 0.003)),
    ]
    write_tables(rows, tmp_path, parquet=False)

    def broken(trends):
        raise KeyboardInterrupt  # Ctrl-C while the figure is drawn

    monkeypatch.setattr(batch_figures, "trend_figure", broken)
    assert main(["trend", str(tmp_path), "-q"]) == 130
    assert {n: (tmp_path / n).read_bytes() for n in before} == before  # the old set, whole
    capsys.readouterr()


def test_a_damaged_parquet_table_is_said(tmp_path, capsys):
    _table(tmp_path, parquet=True)
    assert main(["trend", str(tmp_path), "-q"]) == 0
    assert "warning" not in capsys.readouterr().err
    data = (tmp_path / "results.parquet").read_bytes()
    (tmp_path / "results.parquet").write_bytes(data[: len(data) // 2])
    assert main(["trend", str(tmp_path), "-q"]) == 0
    err = capsys.readouterr().err
    assert "results.parquet cannot be read" in err and "rerun planetias batch" in err
