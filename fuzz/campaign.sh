#!/usr/bin/env bash
# A fuzz campaign over the libFuzzer targets (make fuzz; .ci/run).
#
#   bash fuzz/campaign.sh --seconds S --workers W [--targets a,b] [--corpus-dir DIR]
#
#   --seconds S       run each target for S seconds (positive integer; -max_total_time)
#   --workers W       parallel fuzzing processes per target (positive integer;
#                     W > 1 uses libFuzzer's -fork=W)
#   --targets a,b     a subset of the targets (default: all, see fuzz/CMakeLists.txt)
#   --corpus-dir DIR  corpora root holding DIR/<target>/ (default: fuzz/corpus)
#
# Configures and builds the `fuzz` preset (only the fuzzers), runs each target,
# merges inputs that add coverage into DIR/<target>/ (-merge=1 into a temp copy,
# then only the new files are moved in), minimizes each crash (-minimize_crash=1)
# into fuzz/regressions/<target>/, and prints a summary per target: execs/s,
# coverage (cov:), new corpus files, crashes, findings by subject (from the
# fuzzers' QC_FUZZ_FINDINGS file; report-only subjects such as Eigen and GLM
# never fail a run).
#
# Exit: 0 clean; 1 a failing subject (QC_FUZZ_FAIL_SUBJECTS, default qc) had a
# finding or a target crashed; 2 bad arguments or a missing corpus directory;
# 130 interrupted (Ctrl-C / TERM: the corpus merged so far and every crash file
# written are kept).
set -uo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)

usage() {
  echo "usage: fuzz/campaign.sh --seconds S --workers W [--targets a,b] [--corpus-dir DIR]" >&2
}
die2() {
  echo "campaign.sh: $*" >&2
  usage
  exit 2
}
is_pos_int() { [[ $1 =~ ^[0-9]+$ ]] && [ "$((10#$1))" -gt 0 ]; }

# The targets, from the table in fuzz/CMakeLists.txt ("name|family|selection").
mapfile -t all_targets < <(sed -n 's/^  "\([a-z_0-9]*\)|.*/\1/p' "$here/CMakeLists.txt")
[ "${#all_targets[@]}" -gt 0 ] || die2 "no targets found in fuzz/CMakeLists.txt"

seconds="" workers="" targets_arg="" corpus_dir="$here/corpus"
while [ $# -gt 0 ]; do
  case $1 in
    --seconds) [ $# -ge 2 ] || die2 "--seconds needs a value"; seconds=$2; shift 2 ;;
    --workers) [ $# -ge 2 ] || die2 "--workers needs a value"; workers=$2; shift 2 ;;
    --targets) [ $# -ge 2 ] || die2 "--targets needs a value"; targets_arg=$2; shift 2 ;;
    --corpus-dir) [ $# -ge 2 ] || die2 "--corpus-dir needs a value"; corpus_dir=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die2 "unknown argument '$1'" ;;
  esac
done
[ -n "$seconds" ] || die2 "--seconds is required"
is_pos_int "$seconds" || die2 "--seconds must be a positive integer, got '$seconds'"
[ -n "$workers" ] || workers=1
is_pos_int "$workers" || die2 "--workers must be a positive integer, got '$workers'"
seconds=$((10#$seconds)) workers=$((10#$workers))
[ -d "$corpus_dir" ] || die2 "corpus directory '$corpus_dir' does not exist"
corpus_dir=$(cd "$corpus_dir" && pwd)

targets=()
if [ -n "$targets_arg" ]; then
  IFS=, read -r -a req <<<"$targets_arg"
  for t in "${req[@]}"; do
    [ -n "$t" ] || continue
    found=0
    for a in "${all_targets[@]}"; do [ "$a" = "$t" ] && found=1; done
    [ "$found" = 1 ] || die2 "unknown target '$t' (targets: ${all_targets[*]})"
    targets+=("$t")
  done
  [ "${#targets[@]}" -gt 0 ] || die2 "--targets names no target"
else
  targets=("${all_targets[@]}")
fi

# ---- build -------------------------------------------------------------------
cd "$root"
build_targets=()
for t in "${targets[@]}"; do build_targets+=("${t}_fuzzer"); done
echo "campaign: configuring and building the fuzz preset (${build_targets[*]})"
if ! cmake --preset fuzz >/dev/null; then
  echo "campaign: cmake --preset fuzz failed" >&2
  exit 1
fi
if ! cmake --build --preset fuzz --target "${build_targets[@]}"; then
  echo "campaign: build failed" >&2
  exit 1
fi
bindir="$root/build/fuzz/fuzz"

# ---- run -----------------------------------------------------------------------
work=$(mktemp -d "${TMPDIR:-/tmp}/qc-campaign.XXXXXX")
interrupted=0
child=""
on_signal() {
  interrupted=1
  [ -n "$child" ] && kill -INT "$child" 2>/dev/null
}
trap on_signal INT TERM

summary=()
failed=0

# Runs "$@" in the background and waits, so a trapped signal can stop it.
run_child() {
  "$@" &
  child=$!
  while :; do
    wait "$child"
    local rc=$?
    if kill -0 "$child" 2>/dev/null; then continue; fi  # woken by a signal
    child=""
    return $rc
  done
}

sha() { sha1sum "$1" | cut -d' ' -f1; }

for t in "${targets[@]}"; do
  [ "$interrupted" = 1 ] && break
  bin="$bindir/${t}_fuzzer"
  corpus="$corpus_dir/$t"
  regress="$here/regressions/$t"
  mkdir -p "$corpus" "$regress"
  tw="$work/$t"
  mkdir -p "$tw/new" "$tw/artifacts" "$tw/merge"
  findings="$tw/findings.tsv"
  : >"$findings"
  log="$tw/fuzz.log"
  echo "campaign: $t: ${seconds}s x $workers worker(s), corpus $corpus"
  args=(-max_total_time="$seconds" -print_final_stats=1 -max_len=256 -timeout=20
        -artifact_prefix="$tw/artifacts/" -dict="$here/dict/$t.dict")
  [ "$workers" -gt 1 ] && args+=(-fork="$workers")
  run_child env -C "$tw" QC_FUZZ_FINDINGS="$findings" "$bin" "${args[@]}" "$tw/new" "$corpus" "$regress" \
    >"$log" 2>&1

  # Merge: a copy of the corpus plus whatever adds coverage from the new inputs;
  # only the added files move into the corpus.
  new_files=0
  if [ -n "$(ls -A "$tw/new")" ]; then
    cp -rp "$corpus"/. "$tw/merge"/ 2>/dev/null
    declare -A have=()
    for f in "$tw/merge"/*; do [ -f "$f" ] && have[$(sha "$f")]=1; done
    run_child env -C "$tw" QC_FUZZ_FINDINGS=/dev/null "$bin" -merge=1 -max_len=256 -timeout=20 \
      "$tw/merge" "$tw/new" >"$tw/merge.log" 2>&1
    for f in "$tw/merge"/*; do
      [ -f "$f" ] || continue
      h=$(sha "$f")
      if [ -z "${have[$h]:-}" ] && [ ! -e "$corpus/$h" ]; then
        mv "$f" "$corpus/$h" && new_files=$((new_files + 1))
      fi
    done
    unset have
  fi

  # Crashes: minimized into the regressions (the raw file if minimizing fails
  # or the campaign was interrupted).
  crashes=0
  for c in "$tw/artifacts"/*; do
    [ -f "$c" ] || continue
    crashes=$((crashes + 1))
    dest="$regress/$(basename "$c" | cut -d- -f1)-$(sha "$c")"
    rm -f "$tw/min"
    if [ "$interrupted" = 0 ] && run_child env -C "$tw" QC_FUZZ_FINDINGS=/dev/null "$bin" -minimize_crash=1 \
        -max_total_time=30 -runs=20000 -exact_artifact_path="$tw/min" "$c" >"$tw/minimize.log" 2>&1; \
       [ -s "$tw/min" ]; then
      mv "$tw/min" "$dest"
    else
      cp "$c" "$dest"
    fi
    echo "campaign: $t: crash saved as ${dest#"$root"/} (reproduce: build/default/fuzz/${t}_replay ${dest#"$root"/})"
  done

  # execs/s: libFuzzer's final stat with one worker; with -fork (W > 1) the
  # parent prints no stats, and its "exec/s" is per job, so the total rate is
  # the last "#N: ... time: Ts" line's N / T (all workers together).
  execs=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  [ -n "$execs" ] || execs=$(awk '/^#[0-9]+: .* time: [0-9]+s/ { n = substr($1, 2) + 0
                                    for (i = 1; i <= NF; i++) if ($i == "time:") t = $(i + 1) + 0 }
                                  END { if (t > 0) printf "%d", n / t }' "$log")
  [ -n "$execs" ] || execs=$(grep -o 'exec/s: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2)
  by_subject=$(cut -f1-3 "$findings" | sort -u | cut -f1 | uniq -c | awk '{printf "%s%s:%s", sep, $2, $1; sep=","}')
  failing_findings=$(awk -F'\t' '$6 == "failing"' "$findings" | wc -l)
  if [ "$crashes" -gt 0 ] || [ "$failing_findings" -gt 0 ]; then
    failed=1
    echo "campaign: $t: FAILED; the end of its log ($log):"
    tail -n 30 "$log"
  fi
  cp "$findings" "$root/build/fuzz/findings-$t.tsv" 2>/dev/null
  summary+=("$(printf '%-12s %10s %8s %10s %8s  %s' "$t" "${execs:-?}" "${cov:-?}" "$new_files" "$crashes" \
    "${by_subject:-none}")")
done

echo
printf '%-12s %10s %8s %10s %8s  %s\n' target execs/s cov new_files crashes "findings by subject (unique subject/entry/kind)"
for line in "${summary[@]}"; do echo "$line"; done
echo "campaign: findings files: build/fuzz/findings-<target>.tsv; work dir $work"
if [ "$interrupted" = 1 ]; then
  echo "campaign: interrupted; corpus merged so far and crash files kept" >&2
  exit 130
fi
if [ "$failed" = 1 ]; then
  echo "campaign: FAILED: a failing subject had a finding or a target crashed (see fuzz/regressions/)" >&2
  exit 1
fi
echo "campaign: clean"
exit 0
