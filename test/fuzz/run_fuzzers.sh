#!/usr/bin/env bash
# Runs every fuzz target of a fuzz build (or the ones named) for a bounded time, one after the
# other, and prints a table of executions per target. Used by `make fuzz` (README "Fuzzing").
#   run_fuzzers.sh <build-fuzz dir> <seconds per target> <runs per target, -1: no limit> [target ...]
# Each target stops at whichever comes first, the seconds or the runs. It starts from its seed
# corpus (test/fuzz/corpus/<target>, read only) and keeps what it finds in
# <build>/fuzz-corpus/<target> (also reading the seeds the build writes, <build>/fuzz-seeds/<target>); a crash, sanitizer report, leak or timeout leaves the reproducer
# in <build>/fuzz-artifacts/<target>/ and fails the run.
set -uo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 <build-fuzz dir> <seconds per target> <runs per target> [target ...]" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
seconds=$2
runs=$3
shift 3
here=$(cd "$(dirname "$0")" && pwd)
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$build"/fuzz/*_fuzz; do
    [ -x "$f" ] && targets+=("$(basename "${f%_fuzz}")")
  done
fi
if [ ${#targets[@]} -eq 0 ]; then
  echo "run_fuzzers: no fuzz targets in $build/fuzz (build them: make fuzz)" >&2
  exit 2
fi

# LeakSanitizer stops the process with ptrace-like calls, which some containers forbid; there it
# dies with a "fatal error" on every input. Probe once and then run without leak checks, saying so,
# rather than fail every target for a reason that is not theirs.
detect_leaks=1
probe_dir=$(mktemp -d)
if ASAN_OPTIONS=detect_leaks=1 "$build/fuzz/${targets[0]}_fuzz" -runs=1 "$probe_dir" </dev/null 2>&1 \
    | grep -q "LeakSanitizer has encountered a fatal error"; then
  detect_leaks=0
  echo "run_fuzzers: LeakSanitizer cannot run on this machine (ptrace denied): leaks are NOT checked" >&2
fi
rm -rf "$probe_dir"

failed=0
rows=()
for t in "${targets[@]}"; do
  exe="$build/fuzz/${t}_fuzz"
  # Seeds: the committed ones (test/fuzz/corpus/<t>) and those the build writes (fuzz-seeds/<t>).
  seeds=()
  for d in "$here/corpus/$t" "$build/fuzz-seeds/$t"; do [ -d "$d" ] && seeds+=("$d"); done
  if [ ! -x "$exe" ] || [ ${#seeds[@]} -eq 0 ]; then
    echo "run_fuzzers: $t: no $exe or no seed corpus ($here/corpus/$t, $build/fuzz-seeds/$t)" >&2
    failed=1
    continue
  fi
  work="$build/fuzz-corpus/$t"
  artifacts="$build/fuzz-artifacts/$t"
  run_dir="$build/fuzz-run/$t"
  log="$build/fuzz-logs/$t.log"
  mkdir -p "$work" "$artifacts" "$run_dir" "$(dirname "$log")"
  echo "=== $t: up to ${seconds} s or $runs runs (log $log)"
  start=$(date +%s.%N)
  # Scratch files of a target (the files it loads, what `param save` writes) go to a private
  # folder on tmpfs, removed afterwards: on a disk, fsync made a boot 50 times slower. stdin is
  # closed to the shell's `source /dev/stdin`.
  # -timeout: the longest legitimate input is a loop the user asked for, e.g. `uorb top -n 100000`
  # (its bound) prints 100000 tables, ~15 s under ASan on this loaded machine; a real hang still shows.
  scratch=$(mktemp -d "${FUZZ_TMP:-/dev/shm}/omnindt-fuzz-$t-XXXXXX")
  (cd "$run_dir" && TMPDIR="$scratch" \
    ASAN_OPTIONS="detect_leaks=$detect_leaks" \
    UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    "$exe" -max_total_time="$seconds" -runs="$runs" -timeout=30 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$artifacts/" "$work" "${seeds[@]}" </dev/null >"$log" 2>&1)
  rc=$?
  end=$(date +%s.%N)
  rm -rf "$scratch"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  corpus=$(find "$work" -type f | wc -l)
  if [ $rc -eq 0 ]; then
    result=ok
  else
    result="FAIL ($(grep -m1 -oE 'ERROR: [A-Za-z]+: [a-z-]+|ERROR: libFuzzer: [a-z-]+|runtime error: .*' "$log" | cut -c1-60))"
    failed=1
    echo "--- $t failed (rc $rc); reproducer(s): $(ls "$artifacts" | tr '\n' ' ')"
    grep -m1 -A12 -E 'ERROR:|runtime error' "$log"
  fi
  rows+=("$(printf '%-14s %8.0f %12s %9s %8s  %s' "$t" "$(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')" "${execs:-?}" "${rate:-?}" "$corpus" "$result")")
done

echo
printf '%-14s %8s %12s %9s %8s  %s\n' target seconds executions "exec/s" corpus result
for r in "${rows[@]}"; do echo "$r"; done
exit $failed
