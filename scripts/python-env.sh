# Shared by the check scripts (source it): the binary to test, a scratch folder, and a Python
# virtual environment with the packages a check needs, installed from PyPI once and kept under
# the cache folder.
#
# After `check_setup NAME BINARY_ARG`: $bin is the ssl-skills binary, $work a scratch folder
# removed on exit. `ensure_venv VENV "IMPORTS" PACKAGE...` creates or reuses VENV; when pip
# cannot reach the package index it prints a SKIP line and exits 0 — except under CI (`CI=true`,
# as CI services and `.ci/run` set it), where a check that cannot run is a failure — and any
# other failure exits 1.

check_setup() {
    check_name="$1"
    bin="${2:-}"
    if [[ -z "$bin" ]]; then
        cargo build --quiet
        bin="${CARGO_TARGET_DIR:-target}/debug/ssl-skills"
    fi
    [[ -x "$bin" ]] || { echo "$check_name: no binary at $bin" >&2; exit 1; }
    work="$(mktemp -d)"
    trap 'rm -rf "$work"' EXIT
}

ensure_venv() {
    local venv="$1" imports="$2"
    shift 2
    if [[ -x "$venv/bin/python" ]] && "$venv/bin/python" -c "import $imports" 2>/dev/null; then
        return 0
    fi
    python3 -m venv "$venv"
    if ! "$venv/bin/pip" install --quiet --disable-pip-version-check \
        --retries 2 --timeout 30 "$@" >"$work/pip.log" 2>&1; then
        if [[ "${CI:-}" != "true" ]] &&
            grep -qiE "connection|network|resolve|timed out|unreachable|proxy|Temporary failure" "$work/pip.log"; then
            echo "SKIP: $check_name: the package index cannot be reached (pip install failed):"
            tail -n 3 "$work/pip.log"
            exit 0
        fi
        cat "$work/pip.log" >&2
        echo "$check_name: pip install failed" >&2
        exit 1
    fi
}
