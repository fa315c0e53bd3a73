#!/usr/bin/env bash
# cmake --install and cpack -G DEB (docs/install.md), tested on the build tree
# that ctest runs in:
#  1. `cmake --install BUILD --prefix STAGE`, then STAGE moved (mv) to MOVED;
#  2. in a private mount namespace whose source tree and build tree are
#     hidden under empty tmpfs mounts (they do not exist for the programs),
#     and a private network namespace: the installed betamu-replay --version,
#     betamu-sim --list, a simulation by scenario name on the default vehicle,
#     its replay with the installed default vehicle file given with --vehicle
#     and without it, betamu-batch on the same log, and betamu-linux for
#     0.3 s on the installed betamu-vcan's shim;
#  3. outside again: the installed programs' log and replay output are byte
#     for byte those of the build tree's programs;
#  4. `cpack -G DEB`: dpkg-deb --contents lists the programs, the shim and the
#     data, the control fields name the package, the maintainer and the
#     libraries' packages, the packaged betamu-replay (unpacked with
#     dpkg-deb -x, another prefix) answers --version, and no packaged program
#     names the source or build tree (no compiled-in path).
# Exit 77 (skipped) where no private mount namespace can be made (not root).
#   test_install.sh SOURCE_DIR BUILD_DIR [deb|no-deb]   (no-deb: steps 1 to 3 only)
set -u -o pipefail
src=$(cd "$1" && pwd -P) build=$(cd "$2" && pwd -P) deb_step=${3:-deb}
scenario=fig4_lane_change_mf  # 10 s, and derived from another scenario (base = ...)
if ! unshare -m -n true 2>/dev/null; then
  echo "SKIP: no private mount and network namespace here (unshare -m -n: needs root)"; exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/betamu-install-test.XXXXXX") || exit 1
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# 1. install, move
cmake --install "$build" --prefix "$work/stage" > "$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
mv "$work/stage" "$work/moved" || fail "mv"
P=$work/moved
echo "installed $(grep -c '^-- Installing' "$work/install.log") files; prefix moved to $P"
expected_bin="betamu-batch betamu-config-gen betamu-decode betamu-eval betamu-linux betamu-replay betamu-sim betamu-vcan"
got_bin=$(ls "$P/bin" | sort | tr '\n' ' ' | sed 's/ $//')
[ "$got_bin" = "$expected_bin" ] || fail "bin/ holds '$got_bin', expected '$expected_bin'"

# 2. run the installed programs with the source and build trees out of reach
mkdir -p "$work/run"
cat > "$work/run.sh" <<'INNER'
set -u
P=$1 W=$2 src=$3 build=$4 scenario=$5
ip link set lo up || exit 1
mount -t tmpfs none "$build" 2>/dev/null  # hidden (if outside the source tree)
mount -t tmpfs none "$src" || { echo "cannot hide $src"; exit 1; }
[ -e "$src/config" ] && { echo "the source tree is still visible"; exit 1; }
[ -e "$build/bin" ] && { echo "the build tree is still visible"; exit 1; }
cd "$W" || exit 1
set -x
"$P/bin/betamu-replay" --version | grep -E '^betamu-replay [0-9]+\.[0-9]+\.[0-9]+ \(git [^)]+\)$' || exit 1
"$P/bin/betamu-sim" --list | grep -q "^$scenario\b" || exit 1
"$P/bin/betamu-sim" "$scenario" --log sim.log --truth truth.csv || exit 1
"$P/bin/betamu-replay" --vehicle "$P/share/betamu/vehicles/compact-4wm-ev.toml" --output out.log sim.log 2> replay.err || { cat replay.err; exit 1; }
"$P/bin/betamu-replay" --output out-default.log sim.log 2> /dev/null || exit 1
"$P/bin/betamu-batch" --out-dir batch sim.log > /dev/null || exit 1
"$P/bin/betamu-vcan" "$P/bin/betamu-linux" --duration 0.3 > linux.out 2>&1 || { cat linux.out; exit 1; }
INNER
unshare -m -n --propagation private bash "$work/run.sh" "$P" "$work/run" "$src" "$build" "$scenario" \
  || fail "the installed programs, with the source and build trees hidden"

# 3. the same outputs as the build tree's programs
( cd "$work" && "$build/bin/betamu-sim" "$scenario" --log ref-sim.log --truth ref-truth.csv \
  && "$build/bin/betamu-replay" --output ref-out.log ref-sim.log 2> /dev/null ) || fail "build-tree reference run"
cmp "$work/run/sim.log" "$work/ref-sim.log" || fail "installed betamu-sim's log differs from the build tree's"
cmp "$work/run/truth.csv" "$work/ref-truth.csv" || fail "installed betamu-sim's truth differs"
cmp "$work/run/out.log" "$work/ref-out.log" || fail "installed replay (--vehicle) differs from the build tree's"
cmp "$work/run/out-default.log" "$work/ref-out.log" || fail "installed replay (default vehicle) differs"
cmp "$work/run/batch/sim.log" "$work/ref-out.log" || fail "installed betamu-batch's replay differs"
ticks=$(grep -c . "$work/ref-out.log")
echo "moved prefix, source hidden: --version, sim, replay (--vehicle and default), batch and betamu-linux on betamu-vcan work; $ticks output frames identical to the build tree's"

# 4. the Debian package
if [ "$deb_step" = no-deb ]; then echo "install test passed (no .deb for this build)"; exit 0; fi
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/pkg" > "$work/cpack.log" 2>&1 \
  || { cat "$work/cpack.log"; fail "cpack -G DEB"; }
deb=$(ls "$work"/pkg/betamu_*.deb 2>/dev/null | head -n 1)
[ -n "$deb" ] || { cat "$work/cpack.log"; fail "no betamu_*.deb"; }
dpkg-deb --contents "$deb" | awk '{print $NF}' > "$work/contents.txt"
for f in $expected_bin; do
  grep -qx "./usr/bin/$f" "$work/contents.txt" || fail "$(basename "$deb") lacks /usr/bin/$f"
done
for f in lib/betamu/libvcanshim.so share/betamu/vehicles/compact-4wm-ev.toml \
         share/betamu/scenarios/fig5_const_steer_accel.toml share/betamu/scenarios/$scenario.toml \
         share/betamu/can/betamu.dbc share/doc/betamu/README.md share/doc/betamu/install.md; do
  grep -qx "./usr/$f" "$work/contents.txt" || fail "$(basename "$deb") lacks /usr/$f"
done
n_scen=$(grep -c '^\./usr/share/betamu/scenarios/.*\.toml$' "$work/contents.txt")
n_src=$(ls "$src"/config/scenarios/*.toml | wc -l)
[ "$n_scen" -eq "$n_src" ] || fail "the package has $n_scen scenarios, the source $n_src"
[ "$(dpkg-deb -f "$deb" Package)" = betamu ] || fail "Package is not betamu"
[ -n "$(dpkg-deb -f "$deb" Maintainer)" ] || fail "no Maintainer"
depends=$(dpkg-deb -f "$deb" Depends)
for d in libc6 libstdc++6; do
  echo "$depends" | grep -q "\b$d\b" || fail "Depends ($depends) lacks $d"
done
dpkg-deb -x "$deb" "$work/debroot" || fail "dpkg-deb -x"
"$work/debroot/usr/bin/betamu-replay" --version > /dev/null || fail "the packaged betamu-replay"
# The packaged (stripped) programs and shim name no path of the source or build tree.
for f in "$work"/debroot/usr/bin/* "$work"/debroot/usr/lib/betamu/*; do
  if grep -qF -e "$src" -e "$build" "$f"; then fail "$f names the source or build tree"; fi
done
echo "$(basename "$deb"): $(wc -l < "$work/contents.txt") entries; Depends: $depends"
echo "install test passed"
