#!/usr/bin/env bash
# Interoperability: the MCAP files that `ssl-skills convert` writes must be readable by an
# independent implementation. Converts the reference logs to MCAP, installs the Python `mcap`
# and `mcap-protobuf-support` packages from PyPI into a virtual environment, and decodes every
# message with the schema embedded in the file (scripts/mcap_interop.py). A short simulated game
# (`simulate game`, with the decisions channel in JSON) is checked the same way.
#
# Usage: scripts/check-mcap-interop.sh [PATH_TO_SSL_SKILLS_BINARY]
# Exits 0 with a SKIP line only when the package index cannot be reached and CI is not
# `true`; under CI a check that cannot install its packages fails.
set -euo pipefail
cd "$(dirname "$0")/.."

# shellcheck source=scripts/python-env.sh
source scripts/python-env.sh
check_setup check-mcap-interop "${1:-}"
venv="${MCAP_INTEROP_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/ssl-skills-mcap-interop-venv}"
ensure_venv "$venv" "mcap, mcap_protobuf" mcap mcap-protobuf-support
"$venv/bin/python" -c 'import mcap, mcap_protobuf; from importlib.metadata import version as v; print("python readers: mcap", v("mcap"), "mcap-protobuf-support", v("mcap-protobuf-support"))'

args=()
for log in fixtures/reference-logs/short-6v6.log fixtures/reference-logs/match-11v11.log.gz; do
    name="$(basename "$log")"
    out="$work/${name%%.*}.mcap"
    "$bin" --quiet convert "$log" "$out"
    "$bin" --quiet info --format json "$out" >"$out.json"
    args+=("$out.json" "$out")
done
# A simulated game: vision, referee and the executor's decisions as JSON.
game="$work/game.mcap"
"$bin" --quiet simulate game --minutes 0.2 --seed 1 --record "$game"
"$bin" --quiet info --format json "$game" >"$game.json"
args+=("$game.json" "$game")
"$venv/bin/python" scripts/mcap_interop.py "${args[@]}"
echo "MCAP interop: passed"
