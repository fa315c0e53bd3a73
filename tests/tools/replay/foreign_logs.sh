#!/bin/sh
# Logs as other tools write them replay to the same output frames as the same
# frames in betamu's own candump format: python-can's CanutilsLogWriter (with
# its " R"/" T" direction field), can-utils' asc2log, an ASC file from
# log2asc, a gzip-compressed log and standard input; a BLF file is refused with
# a conversion command that works. Frames are compared by
# identifier and data bytes (an ASC clock starts at 0, so times are not).
# Also: a log with two interfaces is refused without --interface and replays
# as the one-interface log with it.
#   foreign_logs.sh BINDIR
set -eu
bin=$1
py=/usr/bin/python3   # Debian's python3, which has python3-can
work=$(mktemp -d "${TMPDIR:-/tmp}/betamu-foreign.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
"$bin/betamu-sim" fig4_lane_change --log ref.log --truth truth.csv >/dev/null
"$bin/betamu-replay" ref.log --output out_ref.log
frames() { cut -d' ' -f3 "$1"; }
n=$(wc -l <out_ref.log)
[ "$n" -gt 1000 ] || { echo "reference replay published only $n frames"; exit 1; }

check() {  # check NAME OUTPUT
  if frames "$2" | cmp -s - out_ref.frames; then
    echo "ok: $1 ($(wc -l <"$2") frames)"
  else
    echo "FAIL: $1 differs from the reference replay"; frames "$2" | diff - out_ref.frames | head -5; exit 1
  fi
}
frames out_ref.log >out_ref.frames

# python-can's own writer, fed by python-can's reader of the reference log.
"$py" - ref.log pycan.log <<'PY'
import sys, can
with can.CanutilsLogWriter(sys.argv[2]) as w:
    for m in can.CanutilsLogReader(sys.argv[1]):
        w.on_message_received(m)
PY
grep -q ' R$' pycan.log || { echo "python-can wrote no direction field (format changed?)"; exit 1; }
"$bin/betamu-replay" pycan.log --output out_pycan.log
check "python-can CanutilsLogWriter" out_pycan.log

log2asc -I ref.log -O ref.asc vcan0 2>/dev/null
"$bin/betamu-replay" ref.asc --output out_asc.log
check "ASC from log2asc" out_asc.log

asc2log -I ref.asc -O a2l.log 2>/dev/null
grep -q ' R$' a2l.log || { echo "asc2log wrote no direction field"; exit 1; }
"$bin/betamu-replay" a2l.log --output out_a2l.log
check "asc2log" out_a2l.log

gzip -c ref.log >ref.log.gz
"$bin/betamu-replay" ref.log.gz --output out_gz.log
check "gzip" out_gz.log

"$bin/betamu-replay" - --output out_stdin.log <ref.log
check "stdin" out_stdin.log

# BLF: refused with a conversion command, and that command's output replays.
"$py" - ref.log ref.blf <<'PY'
import sys, can
with can.BLFWriter(sys.argv[2]) as w:
    for m in can.CanutilsLogReader(sys.argv[1]):
        w.on_message_received(m)
PY
if "$bin/betamu-replay" ref.blf --output out_blf.log 2>err.txt; then
  echo "FAIL: a BLF file was replayed"; exit 1
fi
grep -q 'python3 -m can.logconvert ref.blf OUT.log' err.txt || { echo "FAIL: BLF message:"; cat err.txt; exit 1; }
"$py" -m can.logconvert ref.blf blf.log >/dev/null 2>&1
"$bin/betamu-replay" blf.log --output out_blf.log
check "BLF converted by the command the message names" out_blf.log

# Two interfaces: refused without --interface, the same as ref with it.
sed 's/ vcan0 / vcan1 /' ref.log | head -n 50 >other.log
sort -s -k1,1 ref.log other.log >two.log
if "$bin/betamu-replay" two.log --output out_two.log 2>err.txt; then
  echo "FAIL: a two-interface log was replayed without --interface"; exit 1
fi
grep -q 'select one with --interface NAME' err.txt || { echo "FAIL: message:"; cat err.txt; exit 1; }
[ ! -s out_two.log ] || { echo "FAIL: output written for a refused log"; exit 1; }
"$bin/betamu-replay" two.log --interface vcan0 --output out_two.log
check "two interfaces, --interface vcan0" out_two.log
echo "foreign logs: all replay as the reference"
