#!/bin/sh
# check_cli.sh PROGRAM... : the command-line conventions of docs/interfaces.md
# for each PROGRAM: --help prints a usage text (CLI11's "Usage:") on stdout and
# exits 0 without running anything (nothing on stderr); an unknown option
# exits 2 with a message on stderr and nothing on stdout (the program did not
# run instead of answering).
fail=0
dir=$(mktemp -d) || exit 1
trap 'rm -rf "$dir"' EXIT
for prog in "$@"; do
  name=$(basename "$prog")
  "$prog" --help >"$dir/out" 2>"$dir/err"; rc=$?
  if [ $rc -ne 0 ] || ! grep -q '^Usage: ' "$dir/out" || [ -s "$dir/err" ]; then
    echo "FAIL $name --help: exit $rc"; cat "$dir/out" "$dir/err"; fail=1; continue
  fi
  "$prog" --no-such-option >"$dir/out" 2>"$dir/err"; rc=$?
  if [ $rc -ne 2 ] || [ -s "$dir/out" ] || ! [ -s "$dir/err" ]; then
    echo "FAIL $name --no-such-option: exit $rc (want 2)"; cat "$dir/out" "$dir/err"; fail=1; continue
  fi
  echo "ok $name: --help exit 0, --no-such-option exit 2: $(head -n 1 "$dir/err")"
done
exit $fail
