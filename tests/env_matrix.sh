#!/usr/bin/env bash
# The suite does not depend on its surroundings: run a fast representative
# subset of it under each setting a CI machine or a student's shell may have.
#
#   tests/env_matrix.sh                 every setting, one after the other
#   tests/env_matrix.sh tz lang-c       only the settings named
#   PYTHON=/path/to/python tests/env_matrix.sh
#   REV=b030622 tests/env_matrix.sh     an older commit (default HEAD)
#
# The committed state of this checkout (HEAD, or REV) is cloned twice into a
# fresh temporary folder: once under a path of more than 120 characters with
# spaces and accented letters, once under a short path for the other
# settings.  Each setting runs pytest once, sequentially (the subset takes
# 30-60 s on two idle cores; several minutes each on a loaded machine).  Logs
# stay in the printed folder; the exit status is 1 when any setting failed.
#
# The subset covers CLI output and exit codes, the grader and its text report,
# student paths, plots and their bytes, a lesson run, the bad-input matrix of
# the Python API (it imports helpers from `tests.`), the Numba and matplotlib
# caches, the README and the references/layering checks.
set -u

HERE=$(cd "$(dirname "$0")/.." && pwd)
PY=${PYTHON:-python}

TESTS=(
    tests/grading/test_grading_cli.py
    tests/test_contract.py
    tests/test_readme.py
    tests/test_references.py
    tests/test_layering.py
    tests/matlab/test_matlab_cli.py
    tests/unit/test_numba_kernel.py
    "tests/unit/test_plot_cli.py::test_plot_writes_the_png_and_prints_its_path"
    "tests/unit/test_plot_cli.py::test_solutions_gallery"
    "tests/lessons/test_narrator.py::test_cli_lesson_runs_and_writes_the_index"
    "tests/reliability/test_determinism.py::test_plot_twice_same_bytes"
    "tests/reliability/test_determinism.py::test_traj_csv_twice_same_bytes"
    "tests/reliability/test_determinism.py::test_compare_and_plan_same_seed_same_numbers"
    tests/reliability/test_api_bad_input.py
)

SETTINGS=(long-path columns-200 columns-40 lang-c tz home-unwritable
          home-unwritable-caches-redirected rootdir-elsewhere hashseed-random)
if [ $# -gt 0 ]; then SETTINGS=("$@"); fi

WORK=$(mktemp -d "${TMPDIR:-/tmp}/dh-sandbox-env-matrix.XXXXXX")
# 120+ characters below $WORK, with spaces and non-ASCII letters in it.
LONG="$WORK/CI workspace – élève Ångström ñandú/a folder name nobody chose, with spaces/and a third level so the path is long/dh-sandbox"
SHORT="$WORK/short/dh-sandbox"
LOGS="$WORK/logs"
mkdir -p "$LOGS" "$WORK/elsewhere"
# A HOME nobody can write, not even root: its parent is a regular file.
touch "$WORK/not-a-folder"
NO_HOME="$WORK/not-a-folder/home"

echo "env matrix in $WORK (python: $("$PY" -c 'import sys; print(sys.executable)'))"
if [ ${#LONG} -le 120 ]; then
    echo "the long path has only ${#LONG} characters" >&2
    exit 2
fi
REV=${REV:-HEAD}
for tree in "$LONG" "$SHORT"; do
    git clone -q "$HERE" "$tree" && git -C "$tree" checkout -q "$(git -C "$HERE" rev-parse "$REV")" || exit 2
    # What an install puts on the path: the packages sandbox and lessons only
    # (as the editable install's finder does), not the repository root, so
    # that `tests` is importable only the way pytest itself makes it.
    mkdir -p "$tree/.site"
    ln -s ../sandbox "$tree/.site/sandbox"
    ln -s ../lessons "$tree/.site/lessons"
done
echo "cloned $(git -C "$HERE" rev-parse --short "$REV") (${#LONG}-character path for long-path)"

# run NAME TREE CWD [--rootdir] [env's -u VAR ...] [VAR=VALUE ...]: the subset of TREE, from CWD.
run() {
    local name=$1 tree=$2 cwd=$3
    shift 3
    local extra=() paths=()
    if [ "${1:-}" = "--rootdir" ]; then
        extra=(--rootdir "$tree")
        shift
    fi
    for t in "${TESTS[@]}"; do
        if [ ! -e "$tree/${t%%::*}" ]; then
            echo "  ($name: ${t%%::*} is not in this commit; left out)"
            continue
        fi
        if [ "$cwd" = "$tree" ]; then paths+=("$t"); else paths+=("$tree/$t"); fi
    done
    local start=$SECONDS
    (
        cd "$cwd" &&
        env "$@" PYTHONPATH="$tree/.site" \
            "$PY" -m pytest -q -p no:cacheprovider "${extra[@]}" "${paths[@]}"
    ) >"$LOGS/$name.log" 2>&1
    local rc=$?
    local summary
    summary=$(grep -E "(passed|failed|error)" "$LOGS/$name.log" | tail -1)
    printf '%-36s %s  (%d s) %s\n' "$name" \
        "$([ $rc -eq 0 ] && echo PASS || echo "FAIL rc=$rc")" \
        $((SECONDS - start)) "$summary"
    return $rc
}

failed=0
for s in "${SETTINGS[@]}"; do
    case $s in
        long-path) run "$s" "$LONG" "$LONG" ;;
        columns-200) run "$s" "$SHORT" "$SHORT" COLUMNS=200 ;;
        columns-40) run "$s" "$SHORT" "$SHORT" COLUMNS=40 ;;
        lang-c) run "$s" "$SHORT" "$SHORT" LANG=C LC_ALL=C ;;
        # UTC+14 in POSIX form (needs no tz database).
        tz) run "$s" "$SHORT" "$SHORT" TZ=KIR-14 ;;
        home-unwritable)
            run "$s" "$SHORT" "$SHORT" -u XDG_CACHE_HOME -u XDG_CONFIG_HOME \
                -u MPLCONFIGDIR -u NUMBA_CACHE_DIR HOME="$NO_HOME" ;;
        home-unwritable-caches-redirected)
            mkdir -p "$WORK/caches/numba" "$WORK/caches/mpl"
            run "$s" "$SHORT" "$SHORT" HOME="$NO_HOME" \
                NUMBA_CACHE_DIR="$WORK/caches/numba" MPLCONFIGDIR="$WORK/caches/mpl" ;;
        rootdir-elsewhere) run "$s" "$SHORT" "$WORK/elsewhere" --rootdir ;;
        hashseed-random)
            # A random seed, printed so that a failure can be repeated.
            seed=$(( (RANDOM << 15 | RANDOM) % 4294967295 + 1 ))
            echo "PYTHONHASHSEED=$seed"
            run "$s" "$SHORT" "$SHORT" PYTHONHASHSEED=$seed ;;
        *) echo "unknown setting '$s'; expected one of: ${SETTINGS[*]}" >&2; exit 2 ;;
    esac || failed=1
done

echo "logs: $LOGS"
exit $failed
