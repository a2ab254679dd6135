#!/usr/bin/env bash
# Run the default test suite while CPU hogs keep every core busy.
#
#   bash tests/stress_ci.sh [pytest args...]      (HOGS=3 by default)
#
# The suite must pass on a loaded machine: CI runs on 2 shared cores, and a
# test that depends on the machine's load blocks every landing.  HOGS busy
# loops plus the suite itself give a load average of about HOGS + 1 (4 on the
# default, as the project's flake rule asks).  The hogs are stopped on exit,
# whatever the outcome; the script exits with pytest's code.
set -euo pipefail
cd "$(dirname "$0")/.."
HOGS="${HOGS:-3}"
pids=()
cleanup() { for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done; }
trap cleanup EXIT
for _ in $(seq "$HOGS"); do
  python3 -c "while True: pass" &
  pids+=("$!")
done
echo "stress_ci: $HOGS CPU hogs on $(nproc) cores; load before the run: $(cut -d' ' -f1-3 /proc/loadavg)"
start=$(date +%s)
set +e
python -m pytest "$@"
code=$?
set -e
echo "stress_ci: pytest exited $code after $(( $(date +%s) - start )) s; load: $(cut -d' ' -f1-3 /proc/loadavg)"
exit "$code"
