#!/usr/bin/env bash
# The README's quick commands stay in the clone: under
# `strace -f -e trace=%file` (and the process calls, to follow working
# directories), with a clean environment (system PATH,
# TMPDIR a fresh directory), betamu-sim --list, a simulation by scenario
# name, its replay (--csv, --summary-json), betamu-decode, betamu-batch,
# betamu-linux on tools/vcan (in a private network namespace where one can be
# made) and tools/demo --list read nothing outside the source tree, the build
# tree, TMPDIR and the system's directories, and write only in the first
# three (check_trace.py). Exit 77 (skipped) without strace or where it
# cannot trace.
#   test_file_access.sh SOURCE_DIR BUILD_DIR
set -u -o pipefail
src=$(cd "$1" && pwd -P) build=$(cd "$2" && pwd -P)
here=$(cd "$(dirname "$0")" && pwd)
command -v strace >/dev/null || { echo "SKIP: no strace"; exit 77; }
# Not under a tracer already (ptrace cannot nest: this test inside an strace of tools/check).
strace -qq -o /dev/null true 2>/dev/null || { echo "SKIP: strace cannot trace here (already traced?)"; exit 77; }
work=$(mktemp -d "${TMPDIR:-/tmp}/betamu-file-access.XXXXXX") || exit 1
trap 'rm -rf "$work"' EXIT
bin=$build/bin
cat > "$work/commands.sh" <<INNER
set -e -u
cd "$src"
"$bin/betamu-sim" --list > "$work/list.txt"
"$bin/betamu-sim" fig4_lane_change --log "$work/sim.log" --truth "$work/truth.csv"
"$bin/betamu-replay" --csv "$work/replay.csv" --output "$work/published.log" --summary-json "$work/summary.json" "$work/sim.log" 2> /dev/null
"$bin/betamu-decode" "$work/published.log" --csv "$work/published.csv"
"$bin/betamu-batch" --out-dir "$work/batch" "$work/sim.log" > /dev/null
tools/demo --list > /dev/null
if unshare -n true 2> /dev/null; then
  unshare -n sh -c 'ip link set lo up && exec tools/vcan "$bin/betamu-linux" --duration 0.3' > /dev/null 2>&1
else
  tools/vcan "$bin/betamu-linux" --duration 0.3 > /dev/null 2>&1
fi
INNER
env -i PATH=/usr/local/bin:/usr/bin:/bin:/usr/sbin:/sbin HOME="${HOME:-/root}" TMPDIR="$work" LANG=C.UTF-8 \
  ${VCANSHIM_LIB:+VCANSHIM_LIB=$VCANSHIM_LIB} ${ASAN_OPTIONS:+ASAN_OPTIONS=$ASAN_OPTIONS} ${UBSAN_OPTIONS:+UBSAN_OPTIONS=$UBSAN_OPTIONS} \
  strace -f -qq -y -e trace=%file,%process,fchdir -o "$work/trace" bash "$work/commands.sh" || { echo "FAIL: the commands failed"; exit 1; }
calls=$(grep -c . "$work/trace")
echo "$calls file system calls traced"
python3 "$here/check_trace.py" "$work/trace" "$(pwd -P)" "$src" "$build" "$work" || { echo "FAIL: files outside the clone, its build tree and TMPDIR"; exit 1; }
echo "nothing read outside the clone, the build tree, TMPDIR and the system's directories; nothing written outside the first three"
