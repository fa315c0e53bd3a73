#!/usr/bin/env bash
# linux_stop.sh BIN_DIR SIGNAL WORK_DIR — betamu-linux on the shim's vcan0
# (run through tests/drivers/socketcan/run-on-shim: own network namespace)
# stops cleanly on SIGNAL (INT or TERM): exit status 0 and its statistics on
# stdout (interfaces.md). Without --duration it would run forever.
set -u
bin=$1
sig=$2
work=$3
mkdir -p "$work"
out="$work/stop-$sig.txt"
err="$work/stop-$sig.err"
"$bin/betamu-linux" --can vcan0 >"$out" 2>"$err" &
pid=$!
sleep 0.6
kill -s "$sig" "$pid"
wait "$pid"
rc=$?
cat "$out" "$err"
fail() { echo "linux_stop: $*" >&2; exit 1; }
[ "$rc" -eq 0 ] || fail "exit status $rc after SIG$sig, want 0"
grep -q '^  cycles: [1-9][0-9]*$' "$out" || fail "no cycle count in the statistics"
grep -q '^  overruns: ' "$out" || fail "no overruns line"
grep -q 'period jitter (wake-up after deadline): median [0-9]* us, p99 [0-9]* us, max [0-9]* us' "$out" \
  || fail "no jitter line"
grep -q '^  execution time: max [0-9]* us, last [0-9]* us (period [0-9]* us); per tick median [0-9]* us, p99 [0-9]* us$' "$out" \
  || fail "no execution time line with the median and p99 per tick"
grep -q '^  data age (BETA_MU send time minus the instant its inputs describe): median [0-9]* us, p99 [0-9]* us, max [0-9]* us; alignment delay [0-9]* us (chosen from the measured sender phases: [0-9]* us.*)$' "$out" \
  || fail "no data age line with the median, p99 and the alignment delay"
grep -q '^    0x100: [0-9]* [0-9]* [0-9]* ' "$out" || fail "no per-ID frame table"
grep -q 'until SIGINT/SIGTERM' "$err" || fail "no start-up line on stderr"
exit 0
