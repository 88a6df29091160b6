#!/usr/bin/env bash
# League-wide datasets: several `ssl-skills label --dataset` writers fill one directory at the
# same time without coordination (as the machines of a league archive would), then DuckDB and
# Spark (PySpark) read it back, and their aggregates must equal `ssl-skills report`'s.
# The queries are the README's examples (scripts/dataset_queries.py).
#
# DuckDB always runs. Spark runs when `java` is on PATH (PySpark needs a JVM); without one it
# prints a SKIP line. Either exits 0 with a SKIP line only when the package index cannot be
# reached.
#
# Usage: scripts/check-datasets.sh [PATH_TO_SSL_SKILLS_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."

# shellcheck source=scripts/python-env.sh
source scripts/python-env.sh
check_setup check-datasets "${1:-}"

log=fixtures/reference-logs/short-6v6.log
cp "$log" "$work/rc2026_replay.log"
dataset="$work/dataset"
# Three writers at once, none aware of the others: a match, another match, and a second
# recording of the first match (the same game from its 20th second on: a different first
# message, so its own part files beside the first recording's).
pids=()
"$bin" --quiet label "$log" --dataset "$dataset" & pids+=($!)
"$bin" --quiet label "$work/rc2026_replay.log" --dataset "$dataset" & pids+=($!)
"$bin" --quiet label "$log" --from 20 --dataset "$dataset" & pids+=($!)
for pid in "${pids[@]}"; do
    status=0
    wait "$pid" || status=$?
    # Exit code 3 (some data skipped) still writes complete outputs.
    [[ $status -eq 0 || $status -eq 3 ]] || { echo "check-datasets: label failed ($status)" >&2; exit 1; }
done
find "$dataset" -name '.*' | grep -q . && { echo "check-datasets: temporary files left in the dataset" >&2; exit 1; }
"$bin" --quiet report "$dataset" --by team --format json -o "$work/report.json"
# What the three writers' inputs give one by one: the dataset must hold exactly their sum.
"$bin" --quiet report "$log" --by team --format json -o "$work/part-a.json" || [[ $? -eq 3 ]]
"$bin" --quiet report "$work/rc2026_replay.log" --by team --format json -o "$work/part-b.json" || [[ $? -eq 3 ]]
"$bin" --quiet report "$log" --from 20 --by team --format json -o "$work/part-c.json" || [[ $? -eq 3 ]]

venv="${DATASETS_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/ssl-skills-duckdb-venv}"
ensure_venv "$venv" "duckdb" duckdb
"$venv/bin/python" scripts/dataset_queries.py duckdb "$dataset" "$work/report.json" \
    "$work/part-a.json" "$work/part-b.json" "$work/part-c.json"

if ! command -v java >/dev/null; then
    echo "SKIP: check-datasets: Spark needs a Java runtime (java is not on PATH)"
else
    spark_venv="${SPARK_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/ssl-skills-spark-venv}"
    ensure_venv "$spark_venv" "pyspark" pyspark
    "$spark_venv/bin/python" scripts/dataset_queries.py spark "$dataset" "$work/report.json"
fi
echo "dataset check: passed"
