"""Reads what `ssl-skills label` and `ssl-skills report` wrote with Python polars and pyarrow
(independent of the Rust writers) and checks the documented columns and the numbers.

Usage: check-exports.py DIR, where DIR holds possessions.csv, possessions.parquet, dataset/
(Hive-partitioned), report.csv, report.parquet and report.json.
"""

import json
import math
import sys
from collections import defaultdict
from pathlib import Path

import polars as pl
import pyarrow.csv
import pyarrow.dataset
import pyarrow.parquet

POSSESSION_COLUMNS = [
    "match", "team", "team_color", "robot_id", "t_start_s", "t_end_s", "log_time_start_ns",
    "maneuver", "sda_skill_at_start", "sda_sequence", "threat_at_start", "threat_any",
    "aligned_at_kick", "e_at_start", "e_at_kick", "end", "pass_outcome", "kick_target",
    "receiver_team", "receiver_id", "x_start_m", "y_start_m", "x_end_m", "y_end_m", "side",
    "opponent", "taken_by_opponent", "threat_samples",
]
REPORT_COLUMNS = [
    "team", "match", "skill", "uses", "successes", "threat_uses", "threat_pass_completed",
    "rate", "rate_ci_low", "rate_ci_high",
]
SKILLS = {"K", "A-D", "D-R", "D-M"}


def check(condition, message):
    if not condition:
        sys.exit(f"check-exports: {message}")


def wilson(k, n, z=1.959963984540054):
    p = k / n
    d = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z / d * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def main(work):
    work = Path(work)
    # Possession tables: polars and pyarrow read CSV and Parquet with the same rows.
    csv = pl.read_csv(work / "possessions.csv")
    parquet = pl.read_parquet(work / "possessions.parquet")
    arrow_csv = pyarrow.csv.read_csv(work / "possessions.csv")
    arrow_parquet = pyarrow.parquet.read_table(work / "possessions.parquet")
    for name, columns in [("csv", csv.columns), ("parquet", parquet.columns),
                          ("pyarrow csv", arrow_csv.column_names),
                          ("pyarrow parquet", arrow_parquet.column_names)]:
        check(columns == POSSESSION_COLUMNS, f"possession {name} columns {columns}")
    check(csv.height > 0, "no possessions labelled")
    check(csv.height == parquet.height == arrow_csv.num_rows == arrow_parquet.num_rows,
          "possession row counts differ")
    check(set(parquet["maneuver"]) <= SKILLS, f"maneuvers {set(parquet['maneuver'])}")
    check(set(parquet["side"]) <= {"offensive", "defensive"}, "side values")
    check(parquet["threat_at_start"].dtype == pl.Boolean, "threat_at_start is not boolean")
    check(csv["match"].to_list() == parquet["match"].to_list(), "match columns differ")
    check(set(parquet["match"]) == {"short-6v6"}, f"match names {set(parquet['match'])}")

    # The Hive dataset: team and match from the directory names.
    dataset = pyarrow.dataset.dataset(work / "dataset", format="parquet", partitioning="hive")
    table = dataset.to_table()
    check(table.num_rows == csv.height, "dataset row count")
    check(set(table.column_names) == set(POSSESSION_COLUMNS),
          f"dataset columns {table.column_names}")
    hive = pl.scan_parquet(work / "dataset" / "**" / "*.parquet", hive_partitioning=True).collect()
    check(hive.height == csv.height, "polars dataset row count")
    check(sorted(set(hive["team"].cast(pl.String))) == sorted(set(parquet["team"])), "dataset teams")

    # Reports: the same rows in CSV, Parquet and JSON, the documented columns, and numbers
    # recomputed here from the possession table.
    report_csv = pl.read_csv(work / "report.csv")
    report_parquet = pl.read_parquet(work / "report.parquet")
    report_json = json.loads((work / "report.json").read_text())
    check(report_csv.columns == REPORT_COLUMNS, f"report csv columns {report_csv.columns}")
    check(report_parquet.columns == REPORT_COLUMNS, f"report parquet columns {report_parquet.columns}")
    check(all(list(row) == REPORT_COLUMNS for row in report_json), "report json fields")
    check(report_csv.height == report_parquet.height == len(report_json), "report row counts")
    expected = defaultdict(lambda: [0, 0, 0, 0])
    for row in parquet.iter_rows(named=True):
        success = row["end"] == "kick" and row["kick_target"] in ("pass", "shot")
        reached = row["pass_outcome"] in ("completed", "goal")
        for skill in (row["maneuver"], "overall"):
            cell = expected[(row["team"], row["match"], skill)]
            cell[0] += 1
            cell[1] += success
            cell[2] += row["threat_at_start"]
            cell[3] += row["threat_at_start"] and reached
    for row, json_row in zip(report_parquet.iter_rows(named=True), report_json):
        key = (row["team"], row["match"], row["skill"])
        counts = [row["uses"], row["successes"], row["threat_uses"], row["threat_pass_completed"]]
        check(counts == expected.get(key, [0, 0, 0, 0]), f"{key}: {counts} != {expected.get(key)}")
        check([json_row[c] for c in REPORT_COLUMNS[3:7]] == counts, f"{key}: json differs")
        if row["uses"] == 0:
            check(row["rate"] is None and json_row["rate"] is None, f"{key}: rate without uses")
            continue
        low, high = wilson(row["successes"], row["uses"])
        check(abs(row["rate"] - row["successes"] / row["uses"]) < 1e-12, f"{key}: rate")
        check(abs(row["rate_ci_low"] - low) < 1e-9 and abs(row["rate_ci_high"] - high) < 1e-9,
              f"{key}: Wilson interval")
    check(report_csv["uses"].to_list() == report_parquet["uses"].to_list(), "csv/parquet uses")
    print(f"exports: {csv.height} possessions, {report_csv.height} report rows checked")


if __name__ == "__main__":
    main(sys.argv[1])
