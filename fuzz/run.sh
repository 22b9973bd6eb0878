#!/usr/bin/env bash
# Runs each fuzz target for SECONDS, one after the other (one process, one
# core), seeding first where a corpus is missing, and prints one line per
# target: executions, seconds, executions per second and what it found
# (crashes, timeouts over 1 s, out-of-memory). Exits non-zero when any target
# found anything or did not run (an exit libFuzzer gives only to a failure,
# or no executions); the inputs are in fuzz/artifacts/<target>/. An unknown
# target name or a failed seeding stops the run with exit code 2.
#
# Usage: fuzz/run.sh SECONDS [TARGET...]
# Each target runs with -malloc_limit_mb at the fuzz memory budget (BUDGET in
# src/lib.rs) and -rss_limit_mb at the budget plus RSS_HEADROOM_MB.
#
# Environment: VP4D_FUZZ_SANITIZER (default none; `address` for ASan),
# VP4D_FUZZ_ARGS (more libFuzzer flags), VP4D_CORPUS (for seed.sh),
# RSS_HEADROOM_MB (default 512).
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
secs=${1:?usage: fuzz/run.sh SECONDS [TARGET...]}
shift
if [ $# -gt 0 ]; then
  targets=("$@")
  for t in "${targets[@]}"; do
    [ -f "fuzz_targets/$t.rs" ] || { echo "run.sh: no fuzz target $t" >&2; exit 2; }
  done
else
  targets=()
  for f in fuzz_targets/*.rs; do targets+=("$(basename "$f" .rs)"); done
fi
sanitizer=${VP4D_FUZZ_SANITIZER:-none}
# The memory budget every target sets (BUDGET in src/lib.rs, MiB). No single
# allocation may exceed it (-malloc_limit_mb: what an estimate should have
# refused is then a finding, as it would be in a host with that much memory;
# libFuzzer checks single allocations only in sanitizer builds, ASan's), and
# the process's RSS may exceed it by RSS_HEADROOM_MB only: the binary, the
# corpus in memory and, under ASan, its shadow and freed-memory quarantine.
budget_mb=$(sed -n 's/^pub const BUDGET: u64 = \([0-9]*\) << 20;.*/\1/p' src/lib.rs)
[ -n "$budget_mb" ] || { echo "run.sh: no BUDGET (MiB << 20) in fuzz/src/lib.rs" >&2; exit 2; }
rss_headroom_mb=${RSS_HEADROOM_MB:-512}
triple=$(rustc +nightly -vV | sed -n 's/^host: //p')

cargo +nightly fuzz build -s "$sanitizer" >/dev/null || { echo "run.sh: the fuzz build failed" >&2; exit 2; }
for t in "${targets[@]}"; do
  if [ -z "$(ls -A "corpus/$t" 2>/dev/null)" ]; then
    ./seed.sh >/dev/null || { echo "run.sh: seeding failed" >&2; exit 2; }
    break
  fi
done

dict_of() {
  case $1 in
    scenario_yaml | gp_yaml) echo dict/yaml.dict ;;
    scenario_json) echo dict/json.dict ;;
    scenario_toml) echo dict/toml.dict ;;
    heightmap_npy) echo dict/npy.dict ;;
    heightmap_csv | gp_starts | colmap_csv) echo dict/csv.dict ;;
    colmap_text) echo dict/colmap.dict ;;
    gltf) echo dict/gltf.dict ;;
    plan_json) echo dict/plan.dict ;;
  esac
}

# Rendering batches on rayon's pool would take the second core.
export RAYON_NUM_THREADS=1
found_any=0
total_execs=0
echo "sanitizer $sanitizer, -malloc_limit_mb=$budget_mb, -rss_limit_mb=$((budget_mb + rss_headroom_mb))"
printf '%-14s %12s %8s %10s %8s %9s %5s\n' target executions seconds exec/s crashes timeouts ooms
for t in "${targets[@]}"; do
  mkdir -p "corpus/$t" "artifacts/$t" logs
  log=logs/$t.log
  before=$(ls "artifacts/$t" | sort)
  dict=$(dict_of "$t")
  tmp=$(mktemp -d /dev/shm/vp4d-fuzz-run.XXXXXX 2>/dev/null || mktemp -d)
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  VP4D_FUZZ_TMP=$tmp "target/$triple/release/$t" "corpus/$t" -artifact_prefix="artifacts/$t/" \
    -max_total_time="$secs" -timeout=1 -malloc_limit_mb="$budget_mb" \
    -rss_limit_mb=$((budget_mb + rss_headroom_mb)) -print_final_stats=1 \
    ${dict:+-dict=$dict} ${VP4D_FUZZ_ARGS:-} >"$log" 2>&1
  rc=$?
  end=$(date +%s.%N)
  rm -rf "$tmp"
  new=$(comm -13 <(echo "$before") <(ls "artifacts/$t" | sort))
  crashes=$(grep -c '^crash-\|^leak-' <<<"$new")
  timeouts=$(grep -c '^timeout-' <<<"$new")
  ooms=$(grep -c '^oom-' <<<"$new")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  execs=${execs:-0}
  # libFuzzer exits 0 only when its time ran out normally: any other exit
  # (a death it wrote no input for, a flag it refused, a binary that did not
  # start) or a run of no executions counts as a crash.
  if [ $((crashes + timeouts + ooms)) -eq 0 ] && { [ "$rc" -ne 0 ] || [ "$execs" -eq 0 ]; }; then
    crashes=1
  fi
  seconds=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }')
  rate=$(awk -v n="$execs" -v s="$seconds" 'BEGIN { printf "%.0f", (s > 0 ? n / s : 0) }')
  printf '%-14s %12d %8s %10s %8d %9d %5d\n' "$t" "$execs" "$seconds" "$rate" "$crashes" "$timeouts" "$ooms"
  total_execs=$((total_execs + execs))
  if [ $((crashes + timeouts + ooms)) -gt 0 ]; then
    found_any=1
    grep -m1 -A3 "panicked at\|ERROR: libFuzzer\|==ERROR" "$log" | sed 's/^/    /'
    [ "$rc" -ne 0 ] && echo "    (exit status $rc; see fuzz/$log)"
  fi
done
printf '%-14s %12d\n' total "$total_execs"
exit "$found_any"
