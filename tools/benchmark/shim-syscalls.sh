#!/bin/bash
# tools/benchmark/shim-syscalls.sh SHIM_LIB OUT_DIR [SECONDS]: betamu-linux
# over the vcan shim SHIM_LIB while canplayer plays the fig5 scenario's log
# (tools/demo's traffic) for SECONDS (default 5): once under strace -c -f
# (system calls per tick: OUT_DIR/strace.txt), once without (the execution
# time per tick in OUT_DIR/stats.txt). In a private network namespace when
# unshare -n is allowed. Used for docs/performance.md and docs/can.md.
set -u -o pipefail
lib=$1
out=$2
secs=${3:-5}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
bin="${BETAMU_BIN:-$root/build/host-release/bin}"
if [ -z "${BETAMU_SHIM_NS:-}" ] && unshare -n true 2>/dev/null; then
  exec env BETAMU_SHIM_NS=1 unshare -n sh -c 'ip link set lo up && exec "$0" "$@"' "$0" "$@"
fi
mkdir -p "$out"
"$bin/betamu-sim" fig5_const_steer_accel --log "$out/sim.log" --duration "$secs" >/dev/null || exit 1
run() {  # run PREFIX... : betamu-linux (under PREFIX) while the log plays
  LD_PRELOAD="$lib" "$@" "$bin/betamu-linux" --can vcan0 --duration $((secs + 2)) \
    >"$out/stats.tmp" 2>"$out/linux.err" &
  local pid=$!
  sleep 0.5
  LD_PRELOAD="$lib" canplayer -I "$out/sim.log" || { echo "canplayer failed" >&2; return 1; }
  sleep 0.3
  kill -INT "$pid" 2>/dev/null
  wait "$pid"
}
run strace -f -c -o "$out/strace.txt" || exit 1
mv "$out/stats.tmp" "$out/stats-strace.txt"
run || exit 1
mv "$out/stats.tmp" "$out/stats.txt"
cycles=$(awk '/^  cycles:/ { print $2 }' "$out/stats-strace.txt")
echo "cycles (under strace): $cycles"
# strace -c rows: % time, seconds, usecs/call, calls, [errors], syscall
awk -v c="$cycles" '$1 ~ /^[0-9.]+$/ && NF >= 5 {
    printf "  %-16s %8d  %.2f per tick\n", $NF, $4, $4 / c }' "$out/strace.txt"
grep "execution time" "$out/stats.txt"
