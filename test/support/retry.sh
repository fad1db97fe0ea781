#!/bin/sh
# Runs a real-time test up to N times until it passes: `retry.sh N <program> [args...]`.
# For the end-to-end tests whose images run on the wall clock (test/dds): a machine loaded far
# beyond its cores (a load of 5 on 2 during parallel builds) starves the image, its vision feed
# arrives late and a cycle aborts for a reason the code under test did not cause. Each failed
# attempt's output stays in the test log, so a real regression (failing every time) still shows
# and still fails.
set -u
attempts=$1
shift
i=1
while :; do
  "$@" && exit 0
  rc=$?
  if [ "$i" -ge "$attempts" ]; then
    exit "$rc"
  fi
  echo "retry.sh: attempt $i of $attempts failed (exit $rc); load average $(cut -d' ' -f1-3 /proc/loadavg); again" >&2
  i=$((i + 1))
done
