#!/usr/bin/env bash
# tools/vcan --ns NAME: calls with one NAME share a bus, different NAMEs do
# not, and neither sees, nor is seen by, the default namespace's bus.
# Three receivers in namespace A (two separate calls) and B and one without
# --ns; a frame sent in A (unique data) must reach both A receivers and no
# other, a frame sent in B only B's. Exit 77 (skipped) where network
# namespaces cannot be made (not root).
#   test_vcan_ns.sh VCAN WORKDIR
set -u
vcan=$1 work=$2
for m in "$work"/betamu-vcan-ns.*/*; do [ -e "$m" ] && umount -n "$m" 2>/dev/null; done  # an earlier run's, if killed
rm -rf "$work" && mkdir -p "$work" || exit 1
command -v candump >/dev/null && command -v cansend >/dev/null || { echo "can-utils missing"; exit 77; }
unshare -n true 2>/dev/null || { echo "SKIP: no network namespaces here (unshare -n: needs root)"; exit 77; }
export TMPDIR=$work  # the pinned namespaces live in the test's directory
a=t$$a b=t$$b
# Data unique to this run: another process on the default bus cannot send it by chance.
da=$(printf 'A1%06X' $(( $$ & 0xFFFFFF ))) db=$(printf 'B2%06X' $(( $$ & 0xFFFFFF )))
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
  "$vcan" --ns-delete "$a"; "$vcan" --ns-delete "$b"
}
trap cleanup EXIT
"$vcan" --ns "$a" candump -L vcan0 > "$work/a1.log" & pids+=($!)
"$vcan" --ns "$a" candump -L vcan0 > "$work/a2.log" & pids+=($!)
"$vcan" --ns "$b" candump -L vcan0 > "$work/b.log" & pids+=($!)
"$vcan" candump -L vcan0 > "$work/default.log" & pids+=($!)
# Each receiver is up once it has seen a frame of its own bus: send until then
# (candump has no "ready" signal), at most 10 s.
has() { grep -q " vcan0 123#$2\$" "$work/$1.log"; }
i=0
while ! { has a1 "$da" && has a2 "$da"; } && [ $i -lt 100 ]; do "$vcan" --ns "$a" cansend vcan0 "123#$da"; sleep 0.1; i=$((i + 1)); done
i=0
while ! has b "$db" && [ $i -lt 100 ]; do "$vcan" --ns "$b" cansend vcan0 "123#$db"; sleep 0.1; i=$((i + 1)); done
# A frame on the default bus, which no --ns receiver may see; its receiver
# is up once it has it.
dd=$(printf 'DD%06X' $(( $$ & 0xFFFFFF )))
i=0
while ! has default "$dd" && [ $i -lt 100 ]; do "$vcan" cansend vcan0 "123#$dd"; sleep 0.1; i=$((i + 1)); done
# Every receiver is up now: one more frame in A and in B, then a pause.
"$vcan" --ns "$a" cansend vcan0 "123#$da"
"$vcan" --ns "$b" cansend vcan0 "123#$db"
sleep 0.5
for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
wait 2>/dev/null
pids=()
fail=0
check() {  # check LOG DATA WANT(yes|no)
  if has "$1" "$2"; then got=yes; else got=no; fi
  echo "$1: 123#$2 seen: $got (want $3)"
  [ "$got" = "$3" ] || fail=1
}
check a1 "$da" yes; check a2 "$da" yes; check b "$da" no; check default "$da" no
check b "$db" yes; check a1 "$db" no; check a2 "$db" no; check default "$db" no
check default "$dd" yes; check a1 "$dd" no; check b "$dd" no
[ $fail -eq 0 ] && echo "namespaces: one name shares a bus, different names are isolated"
exit $fail
