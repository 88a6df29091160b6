#!/usr/bin/env bash
# Interoperability: the MCAP files that `ssl-skills convert` writes must be readable by an
# independent implementation. Converts the reference logs to MCAP, installs the Python `mcap`
# and `mcap-protobuf-support` packages from PyPI into a virtual environment, and decodes every
# message with the schema embedded in the file (scripts/mcap_interop.py).
#
# Usage: scripts/check-mcap-interop.sh [PATH_TO_SSL_SKILLS_BINARY]
# Exits 0 with a SKIP line only when the package index cannot be reached.
set -euo pipefail
cd "$(dirname "$0")/.."

bin="${1:-}"
if [[ -z "$bin" ]]; then
    cargo build --quiet
    bin="${CARGO_TARGET_DIR:-target}/debug/ssl-skills"
fi
[[ -x "$bin" ]] || { echo "check-mcap-interop: no binary at $bin" >&2; exit 1; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
venv="${MCAP_INTEROP_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/ssl-skills-mcap-interop-venv}"

if [[ ! -x "$venv/bin/python" ]] || ! "$venv/bin/python" -c 'import mcap, mcap_protobuf' 2>/dev/null; then
    python3 -m venv "$venv"
    if ! "$venv/bin/pip" install --quiet --disable-pip-version-check \
        --retries 2 --timeout 30 mcap mcap-protobuf-support >"$work/pip.log" 2>&1; then
        if grep -qiE "connection|network|resolve|timed out|unreachable|proxy|Temporary failure" "$work/pip.log"; then
            echo "SKIP: MCAP interop check: the package index cannot be reached (pip install failed):"
            tail -n 3 "$work/pip.log"
            exit 0
        fi
        cat "$work/pip.log" >&2
        echo "check-mcap-interop: pip install failed" >&2
        exit 1
    fi
fi
"$venv/bin/python" -c 'import mcap, mcap_protobuf; from importlib.metadata import version as v; print("python readers: mcap", v("mcap"), "mcap-protobuf-support", v("mcap-protobuf-support"))'

args=()
for log in fixtures/reference-logs/short-6v6.log fixtures/reference-logs/match-11v11.log.gz; do
    name="$(basename "$log")"
    out="$work/${name%%.*}.mcap"
    "$bin" --quiet convert "$log" "$out"
    "$bin" --quiet info --format json "$out" >"$out.json"
    args+=("$out.json" "$out")
done
"$venv/bin/python" scripts/mcap_interop.py "${args[@]}"
echo "MCAP interop: passed"
