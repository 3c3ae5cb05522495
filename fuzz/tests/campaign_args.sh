#!/usr/bin/env bash
# fuzz/campaign.sh must reject bad arguments with exit 2, before building anything.
set -uo pipefail
campaign=$1
fail=0
expect2() {
  local why=$1; shift
  local out rc
  out=$(bash "$campaign" "$@" 2>&1 </dev/null)
  rc=$?
  if [ "$rc" -ne 2 ]; then
    echo "FAIL ($why): campaign.sh $* exited $rc, want 2"; echo "$out"; fail=1
  elif [ -z "$out" ]; then
    echo "FAIL ($why): campaign.sh $* exited 2 without a message"; fail=1
  else
    echo "ok   ($why): $(echo "$out" | head -n 1)"
  fi
}
expect2 "zero seconds" --seconds 0 --workers 1
expect2 "negative seconds" --seconds -5 --workers 1
expect2 "non-integer seconds" --seconds 1.5 --workers 1
expect2 "non-numeric seconds" --seconds abc --workers 1
expect2 "missing seconds value" --workers 1 --seconds
expect2 "zero workers" --seconds 5 --workers 0
expect2 "unknown target" --seconds 5 --workers 1 --targets algebra,nosuchtarget
expect2 "missing corpus dir" --seconds 5 --workers 1 --corpus-dir /nonexistent/qc-corpus-dir
expect2 "unknown option" --seconds 5 --bogus
exit $fail
