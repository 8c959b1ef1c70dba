"""`campaign` writes members.parquet beside members.csv: the same rows and columns, typed, read
back by pandas and polars equal to the CSV to the last bit; without pyarrow it is skipped."""

from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path

import pytest

from smc_offboard.campaign import report
from smc_offboard.cli import main

pd = pytest.importorskip("pandas")
pq = pytest.importorskip("pyarrow.parquet")
ROBUSTNESS = Path(__file__).resolve().parents[1] / "configs" / "campaigns" / "robustness.yaml"


def test_the_campaign_table_reads_back_typed_in_pandas_and_polars(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    # Two members, the SMC only, just past the metrics' 5 s start: the table, not the flights.
    argv = ["campaign", "--config", str(ROBUSTNESS), "--n", "2", "--duration", "5.5"]
    argv += ["--controller", "smc"]
    assert main([*argv, "--workers", "1", "--out", str(out)]) == 0
    assert "members.parquet" in capsys.readouterr().err
    with (out / "members.csv").open(encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    frame = pd.read_parquet(out / "members.parquet")
    assert list(frame.columns) == list(rows[0])  # the CSV's columns, in its order
    assert len(frame) == len(rows) == 2
    assert frame["member"].dtype == "int64" and frame["seed"].dtype == "int64"
    for name in ("plant.mass_scale", "mean_position_error_m", "chattering_p2p_n", "sim_time_s"):
        assert frame[name].dtype == "float64", name
    assert list(frame["controller"]) == [row["controller"] for row in rows]
    assert list(frame["seed"]) == [int(row["seed"]) for row in rows]
    # Floats are the run's own values: the CSV holds their repr, the Parquet the doubles.
    for name in ("plant.mass_scale", "initial_offset_ned[2]", "max_position_error_m"):
        assert list(frame[name]) == [float(row[name]) for row in rows], name
    metadata = json.loads(pq.read_schema(out / "members.parquet").metadata[b"smc_offboard"])
    assert metadata["first_seed"] == 1000 and metadata["config"] == str(ROBUSTNESS)

    polars = pytest.importorskip("polars")
    table = polars.read_parquet(out / "members.parquet")
    assert table.columns == list(rows[0])
    assert table.schema["member"] == polars.Int64
    assert table.schema["mean_position_error_m"] == polars.Float64
    assert table["max_position_error_m"].to_list() == list(frame["max_position_error_m"])


def test_columns_are_typed_and_gaps_are_null(tmp_path: Path) -> None:
    rows = [
        {"member": 0, "ok": True, "x": 1, "y": 0.5, "kind": "circle", "mixed": 1.0, "z": None},
        {"member": 1, "ok": False, "x": 2.5, "y": math.nan, "kind": "square", "mixed": "a"},
    ]
    assert [report.column_type([r.get(k) for r in rows]) for k in rows[0]] == [
        "int64",
        "bool",
        "float64",
        "float64",
        "string",
        "string",
        "int64",  # (all null: any type holds it)
    ]
    path = tmp_path / "t.parquet"
    assert report.write_parquet(rows, path, {"note": "test"})
    frame = pd.read_parquet(path)
    assert list(frame["x"]) == [1.0, 2.5] and math.isnan(frame["y"][1])
    assert list(frame["mixed"]) == ["1.0", "a"]  # as the CSV writes a float
    assert frame["z"].isna().all() and frame["ok"].dtype == "bool"


def test_without_pyarrow_there_is_no_parquet(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # import fails as if not installed
    path = tmp_path / "t.parquet"
    assert not report.write_parquet([{"member": 0}], path)
    assert not path.exists()
