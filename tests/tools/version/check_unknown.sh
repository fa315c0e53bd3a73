#!/bin/sh
# check_unknown.sh CMAKE version.cmake : run outside any git checkout, the
# version script records the revision "unknown" (and the version given).
cmake=$1; script=$2
dir=$(mktemp -d) || exit 1
trap 'rm -rf "$dir"' EXIT
mkdir "$dir/src"
GIT_CEILING_DIRECTORIES=$dir "$cmake" -DSOURCE_DIR="$dir/src" -DOUT="$dir/v.cpp" -DVERSION=9.8.7 -P "$script" || exit 1
grep -q 'kGitRevision = "unknown"' "$dir/v.cpp" || { echo "FAIL: revision is not unknown:"; cat "$dir/v.cpp"; exit 1; }
grep -q 'kVersion = "9.8.7"' "$dir/v.cpp" || { echo "FAIL: version"; cat "$dir/v.cpp"; exit 1; }
echo ok
