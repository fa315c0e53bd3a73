#!/bin/sh
# check_version.sh VERSION PROGRAM... : each PROGRAM --version exits 0 and
# prints "NAME VERSION (git REV)" with REV a git describe of this tree
# (hex, optionally -dirty) or "unknown".
version=$1; shift
fail=0
for prog in "$@"; do
  name=$(basename "$prog")
  out=$("$prog" --version 2>&1); rc=$?
  if [ $rc -ne 0 ]; then echo "FAIL $name --version: exit $rc: $out"; fail=1; continue; fi
  if ! printf '%s\n' "$out" | grep -Eq "^$name $(printf '%s' "$version" | sed 's/\./\\./g') \(git ([0-9a-f]{7,}(-dirty)?|[^ ]+-g[0-9a-f]{7,}(-dirty)?|unknown)\)$"; then
    echo "FAIL $name --version printed: $out"; fail=1; continue
  fi
  echo "ok $out"
done
exit $fail
