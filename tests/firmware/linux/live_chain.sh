#!/usr/bin/env bash
# live_chain.sh SOURCE_DIR BIN_DIR WORK_DIR [SECONDS] — the live chain of
# issue 6 on the vcan shim, briefly: betamu-sim writes the first SECONDS
# (default 5) of fig5_const_steer_accel, tools/demo-live plays them with
# Debian's canplayer in real time onto vcan0 while betamu-linux runs there and
# candump -L records (in a private network namespace when unshare -n works),
# betamu-decode checks the published CRCs and counters, betamu-replay runs the
# same log, and live_vs_replay.py compares the two (see there).
#
# betamu-linux runs the LINEAR observer here (observer.model = "linear" in a
# copy of the default vehicle): the chain (timing, frames per tick, codec) is
# what this test is about, and on main the nonlinear observer's beta still
# depends strongly on which frames fall into a tick (a tick phase shifted by 3 ms
# in betamu-replay alone moves it by up to 2.5 deg), which is the core's to fix.
# Integrator: drop the --vehicle below once that is fixed, so that the
# published nonlinear beta is compared (tools/demo prints the same agreement
# for it on every run).
set -eu -o pipefail
src=$1
bin=$2
work=$3
seconds=${4:-5}
rm -rf "$work"
mkdir -p "$work"

"$bin/betamu-sim" fig5_const_steer_accel --duration "$seconds" \
  --log "$work/sim.log" --truth "$work/truth.csv"
played=$(grep -c '^(' "$work/sim.log")

vehicle="$work/linear.toml"
sed 's/^\[observer\]$/[observer]\nmodel = "linear"/' "$src/config/vehicles/compact-4wm-ev.toml" >"$vehicle"
grep -q '^model = "linear"$' "$vehicle"

"$bin/betamu-replay" --vehicle "$vehicle" --csv "$work/replay.csv" --output "$work/replay.log" \
  "$work/sim.log"

# A run that a loaded machine disturbed too much to compare (exit status 3 of
# live_vs_replay.py) is repeated, up to 3 runs in all.
for attempt in 1 2 3; do
  echo "live_chain: run $attempt"
  BETAMU_BIN="$bin" "$src/tools/demo-live" "$work" "$seconds" --vehicle "$vehicle"

  "$bin/betamu-decode" "$work/live.log" --align-to "$work/sim.log" --csv "$work/live.csv" \
    2>"$work/decode.err"
  cat "$work/decode.err"
  # Counters: +1 mod 16 on both published frames, none repeated, none skipped
  # (the recording missed nothing either).
  grep -q ' 0 bad CRC, 0 bad DLC, 0 repeated and 0 skipped counters$' "$work/decode.err"

  rc=0
  python3 "$src/tests/firmware/linux/live_vs_replay.py" --live "$work/live.csv" \
    --recording "$work/live.log" --replay "$work/replay.csv" --played "$played" \
    --stats "$work/linux-stats.txt" || rc=$?
  [ "$rc" -eq 3 ] || exit "$rc"
done
echo "live_chain: every run was disturbed too much to compare" >&2
exit 1
