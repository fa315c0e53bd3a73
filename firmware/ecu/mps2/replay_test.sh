#!/bin/sh
# ctest ecu_replay_qemu: a few seconds of a simulated drive as a candump log
# (host betamu-sim), replayed by the host (betamu-replay) and on the emulated
# Cortex-M4F (betamu-ecu-replay.elf under QEMU, SysTick-driven), the two
# outputs compared frame by frame (compare_replay.py).
#
#   replay_test.sh HOST_BIN QEMU ELF SOURCE_DIR WORK_DIR SCENARIO SECONDS
set -eu
host_bin=$1; qemu=$2; elf=$3; src=$4; work=$5; scenario=$6; seconds=$7
mkdir -p "$work"
cd "$work"
rm -f in.log host.log target.log
"$host_bin/betamu-sim" --seed 1 --duration "$seconds" --log in.log \
  "$src/config/scenarios/$scenario.toml" >/dev/null
echo "replay_test: $(wc -l < in.log) input frames ($scenario, $seconds s)"
"$host_bin/betamu-replay" --output host.log in.log
# -icount shift=0: one instruction per ns of emulated time (repeatable
# counts); sleep=off: WFI skips to the next SysTick at once. BETAMU_QEMU_TRACE
# (tools/ecu-profile): QEMU's translation-block trace into that file.
"$qemu" -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none \
  -icount shift=0,sleep=off \
  ${BETAMU_QEMU_TRACE:+-d in_asm,exec,nochain -D "$BETAMU_QEMU_TRACE"} \
  -semihosting-config enable=on,target=native,arg=replay,arg=in.log,arg=target.log \
  -kernel "$elf"
# Every tick carries BETA_MU, OBSERVER_STATE and FRICTION_DETAIL, in that order,
# and BETAMU_INFO after them once a second of tick time (every 1 s / period
# ticks, the period taken from the host log's tick spacing: 100 at 10 ms).
python3 "$(dirname "$0")/compare_replay.py" "$src/config/can/betamu.dbc" host.log target.log \
  --per-tick 200,201,203 --every 202:1s
