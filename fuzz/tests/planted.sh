#!/usr/bin/env bash
# Negative control for the differential check (registered by fuzz/CMakeLists.txt).
#   planted.sh fires       REPLAYER CORPUS [ROOT]  planted<float> failing: must fail, with the mismatch message
#   planted.sh report_only REPLAYER CORPUS [ROOT]  default failing subjects (qc): must pass, planted reported only
set -uo pipefail
mode=$1 replayer=$2 corpus=$3 root=${4:-}
# The project's budgets when they exist, else a fixture giving qc<float> mul 1 ulp.
if [ -n "$root" ] && [ -f "$root/properties/budgets.txt" ]; then
  unset QC_BUDGETS
else
  export QC_BUDGETS="$(dirname "$0")/planted_budgets.txt"
fi
out=$(mktemp)
trap 'rm -f "$out"' EXIT
case $mode in
  fires)
    QC_FUZZ_FAIL_SUBJECTS='planted<float>' "$replayer" "$corpus" >"$out" 2>&1
    rc=$?
    cat "$out"
    [ "$rc" -ne 0 ] || { echo "planted.sh: expected a nonzero exit, got 0"; exit 1; }
    grep -q 'QC_FUZZ MISMATCH: budget' "$out" || { echo "planted.sh: no budget mismatch message"; exit 1; }
    grep -q 'subject   planted<float>  (failing)' "$out" || { echo "planted.sh: mismatch not from planted<float>"; exit 1; }
    grep -q 'entry     mul ' "$out" || { echo "planted.sh: mismatch not in mul"; exit 1; }
    tail -n 1 "$out" | grep -Eq '^[0-9]+ passed, [1-9][0-9]* failed$' || { echo "planted.sh: bad closing line"; exit 1; }
    if grep -q 'subject   qc<float>' "$out"; then echo "planted.sh: qc<float> failed too"; exit 1; fi
    echo "planted.sh: the differential check fired on the planted mul"
    ;;
  report_only)
    env -u QC_FUZZ_FAIL_SUBJECTS "$replayer" "$corpus" >"$out" 2>&1
    rc=$?
    cat "$out"
    [ "$rc" -eq 0 ] || { echo "planted.sh: expected exit 0 with planted<float> report-only, got $rc"; exit 1; }
    grep -q 'subject   planted<float>  (report-only)' "$out" || { echo "planted.sh: planted finding not reported"; exit 1; }
    tail -n 1 "$out" | grep -Eq '^[1-9][0-9]* passed, 0 failed$' || { echo "planted.sh: bad closing line"; exit 1; }
    ;;
  *) echo "usage: planted.sh fires|report_only REPLAYER CORPUS"; exit 2 ;;
esac
