#!/usr/bin/env bash
# live_chain.sh SOURCE_DIR BIN_DIR WORK_DIR [SECONDS [SCENARIO [MODEL]]] — the
# live chain (docs/control-task.md) on the vcan shim, briefly: betamu-sim writes the first
# SECONDS (default 5) of SCENARIO (default fig5_const_steer_accel),
# tools/demo-live plays them with Debian's canplayer in real time onto vcan0
# while betamu-linux runs there and candump -L records (in a private network
# namespace when unshare -n works), betamu-decode checks the published CRCs and
# counters, betamu-replay runs the same log, and live_vs_replay.py compares the
# two (see there).
#
# MODEL "linear" (the default of this script) runs betamu-linux and the replay
# with observer.model = "linear" in a copy of the default vehicle, "default"
# with the default vehicle (the nonlinear observer). The Figure 5 tests
# (CMakeLists.txt) use "default": the estimates do not depend on which frames
# fall into a tick, because the control task interpolates every input at
# tick - 10 ms (docs/observer.md "Tick phase"; tests control_task.inputs_are_interpolated_* and
# accuracy_targets.beta_and_mu_independent_of_tick_phase).
set -eu -o pipefail
src=$1
bin=$2
work=$3
seconds=${4:-5}
scenario=${5:-fig5_const_steer_accel}
model=${6:-linear}
rm -rf "$work"
mkdir -p "$work"

"$bin/betamu-sim" "$scenario" --duration "$seconds" \
  --log "$work/sim.log" --truth "$work/truth.csv"
played=$(grep -c '^(' "$work/sim.log")

case "$model" in
  linear)
    vehicle="$work/linear.toml"
    sed 's/^\[observer\]$/[observer]\nmodel = "linear"/' "$src/config/vehicles/compact-4wm-ev.toml" >"$vehicle"
    grep -q '^model = "linear"$' "$vehicle" ;;
  default) vehicle="$src/config/vehicles/compact-4wm-ev.toml" ;;
  *) echo "live_chain.sh: MODEL is linear or default" >&2; exit 2 ;;
esac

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
    --stats "$work/linux-stats.txt" --replay-log "$work/replay.log" >"$work/compare.txt" || rc=$?
  cat "$work/compare.txt"
  [ "$rc" -eq 3 ] || exit "$rc"
done
echo "live_chain: every run was disturbed too much to compare" >&2
exit 1
