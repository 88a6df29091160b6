#!/usr/bin/env bash
# Export check: the possession tables that `ssl-skills label` writes (CSV, Parquet, a Hive
# dataset) and the reports that `ssl-skills report` writes (CSV, Parquet, JSON) must be
# readable by independent clients with the documented columns. Installs Python `polars` and
# `pyarrow` from PyPI into a virtual environment and runs scripts/check-exports.py.
#
# Usage: scripts/check-exports.sh [PATH_TO_SSL_SKILLS_BINARY]
# Exits 0 with a SKIP line only when the package index cannot be reached and CI is not
# `true`; under CI a check that cannot install its packages fails.
set -euo pipefail
cd "$(dirname "$0")/.."

# shellcheck source=scripts/python-env.sh
source scripts/python-env.sh
check_setup check-exports "${1:-}"
venv="${EXPORTS_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/ssl-skills-exports-venv}"
ensure_venv "$venv" "polars, pyarrow" polars pyarrow
"$venv/bin/python" -c 'import polars, pyarrow; print("python readers: polars", polars.__version__, "pyarrow", pyarrow.__version__)'

log=fixtures/reference-logs/short-6v6.log
status=0
"$bin" --quiet label "$log" -o "$work/possessions.csv" --dataset "$work/dataset" || status=$?
"$bin" --quiet label "$log" -o "$work/possessions.parquet" || status=$?
# Exit code 3 (some data skipped) still writes complete outputs.
[[ $status -eq 0 || $status -eq 3 ]] || { echo "check-exports: label failed ($status)" >&2; exit 1; }
for format in csv parquet json; do
    "$bin" --quiet report "$work/possessions.csv" --format "$format" -o "$work/report.$format"
done
"$venv/bin/python" scripts/check-exports.py "$work"
echo "export check: passed"
