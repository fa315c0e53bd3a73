#!/usr/bin/env bash
# config_hash_agreement.sh SOURCE_DIR BIN_DIR WORK_DIR — one configuration
# hash everywhere (docs/configuration.md, "Configuration hash"): for the
# default vehicle, FNV-1a-64 0x20ad6af2f8d4caee must be
#   - the ECU's build-time value: kBuildConfigHash in the header that
#     betamu-config-gen writes for the ECU build (build_params.hpp);
#   - what betamu-linux prints (start-up line and statistics);
#   - the configuration.hash of betamu-replay --summary-json;
#   - in BETAMU_INFO (0x202, ConfigHash = the low 24 bits 0xd4caee) of
#     betamu-linux on the bus and of betamu-replay's output;
# and 0x202's software version bytes must be the version --version prints.
# Runs through tests/drivers/socketcan/run-on-shim (betamu-linux and candump
# on the shim's vcan0 in a namespace of its own).
set -eu -o pipefail
src=$1
bin=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
vehicle="$src/config/vehicles/compact-4wm-ev.toml"
want=0x20ad6af2f8d4caee
fail() { echo "config_hash_agreement: FAILED: $*" >&2; exit 1; }

# The ECU's build-time value (the same generator the ecu preset runs).
"$bin/betamu-config-gen" "$vehicle" "$work/build_params.hpp" >/dev/null
ecu=$(sed -n 's/.*kBuildConfigHash = \(0x[0-9a-f]*\).*/\1/p' "$work/build_params.hpp")
echo "ECU build-time kBuildConfigHash: $ecu"

# betamu-linux: 1.5 s on vcan0 (BETAMU_INFO at its ticks 0 and 100), recorded.
candump -L vcan0 >"$work/linux.log" 2>"$work/candump.err" &
dump=$!
sleep 0.3
"$bin/betamu-linux" --vehicle "$vehicle" --can vcan0 --duration 1.5 >"$work/linux.out" 2>"$work/linux.err"
sleep 0.2
kill "$dump" 2>/dev/null || true
wait "$dump" 2>/dev/null || true
linux_start=$(sed -n 's/.*configuration hash FNV-1a-64 \(0x[0-9a-f]*\).*/\1/p' "$work/linux.err" | head -n 1)
linux_stats=$(sed -n 's/.*configuration hash FNV-1a-64 \(0x[0-9a-f]*\).*/\1/p' "$work/linux.out" | head -n 1)
echo "betamu-linux: start-up $linux_start, statistics $linux_stats"

# betamu-replay of 2.5 s of a simulated drive (BETAMU_INFO at ticks 0, 100, 200).
"$bin/betamu-sim" fig4_lane_change --duration 2.5 --log "$work/sim.log" >/dev/null
"$bin/betamu-replay" --vehicle "$vehicle" --summary-json "$work/summary.json" \
  --output "$work/replay.log" "$work/sim.log" 2>"$work/replay.err"

version=$("$bin/betamu-replay" --version | sed -n 's/^betamu-replay \([0-9]*\.[0-9]*\.[0-9]*\) .*/\1/p')
linux_version=$("$bin/betamu-linux" --version | sed -n 's/^betamu-linux \([0-9]*\.[0-9]*\.[0-9]*\) .*/\1/p')
echo "--version: betamu-replay $version, betamu-linux $linux_version"

python3 - "$want" "$ecu" "$linux_start" "$linux_stats" "$work/summary.json" \
          "$work/replay.log" "$work/linux.log" "$version" "$linux_version" <<'PY'
import json, re, sys
want, ecu, linux_start, linux_stats, summary, replay_log, linux_log, version, linux_version = sys.argv[1:]
want = int(want, 16)
failures = []
def check(ok, text):
    print(("ok   " if ok else "FAIL ") + text)
    if not ok:
        failures.append(text)
def crc8(ident, data):
    crc = 0xFF
    for b in bytes([ident & 0xFF, ident >> 8]) + data[:7]:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF
def info_frames(path):
    out = []
    for line in open(path):
        m = re.match(r"^\(\d+\.\d+\) \S+ 202#([0-9A-Fa-f]{16})\s*$", line)
        if m:
            out.append(bytes.fromhex(m.group(1)))
    return out
s = json.load(open(summary))["configuration"]
check(s["hash_algorithm"] == "FNV-1a-64", f"summary hash algorithm {s['hash_algorithm']}")
for name, value in (("ECU build-time kBuildConfigHash", ecu), ("betamu-linux start-up", linux_start),
                    ("betamu-linux statistics", linux_stats), ("betamu-replay --summary-json", s["hash"])):
    check(value != "" and int(value, 16) == want, f"{name}: {value} (want 0x{want:016x})")
check(version != "" and version == linux_version, f"--version {version} / {linux_version}")
vbytes = bytes(int(x) for x in version.split(".")) if version else b""
for name, path, at_least in (("betamu-replay output", replay_log, 3), ("betamu-linux on vcan0", linux_log, 2)):
    frames = info_frames(path)
    hashes = {int.from_bytes(f[3:6], "little") for f in frames}
    versions = {f[0:3] for f in frames}
    crcs = all(crc8(0x202, f) == f[7] for f in frames)
    check(len(frames) >= at_least and hashes == {want & 0xFFFFFF} and versions == {vbytes} and crcs,
          f"{name}: {len(frames)} BETAMU_INFO frames (want >= {at_least}), ConfigHash "
          f"{sorted(hex(h) for h in hashes)} (want 0x{want & 0xFFFFFF:06x}), version bytes "
          f"{sorted(v.hex() for v in versions)} (want {vbytes.hex()}), CRCs {'good' if crcs else 'BAD'}")
if failures:
    sys.exit(f"config_hash_agreement: {len(failures)} check(s) failed")
print("config_hash_agreement: one configuration hash everywhere")
PY
