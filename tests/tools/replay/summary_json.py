#!/usr/bin/env python3
"""betamu-replay --summary-json against what betamu-sim injected.

summary_json.py BIN_DIR SOURCE_DIR

For every fault scenario (config/scenarios/fault_*.toml): betamu-sim writes the
log and, with --injected, the frame faults it injected per frame and reason;
betamu-replay --summary-json must state exactly those rejections, by reason
(crc, counter, dlc), for every frame. Beside that, the summary's own
consistency (schema 1, no -1 anywhere, histogram sums to the ticks, shares in
[0, 1]), the text summary on stderr, and the configuration hash against an
independent computation: the canonical bytes built here from the schema rows
of firmware/params/include/betamu/params.hpp and the default vehicle file,
hashed with FNV-1a 64 written here.
"""
import glob
import json
import os
import re
import struct
import subprocess
import sys
import tempfile
import tomllib

bin_dir, src = sys.argv[1], sys.argv[2]
failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL " + msg)


def no_sentinels(obj, where):
    if isinstance(obj, dict):
        for k, v in obj.items():
            no_sentinels(v, where + "." + k)
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            no_sentinels(v, "%s[%d]" % (where, i))
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool) and obj < 0:
        fail("%s: negative value %r (a sentinel?)" % (where, obj))


def fnv1a64(data):
    h = 0xcbf29ce484222325
    for b in data:
        h ^= b
        h = (h * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def independent_config_hash():
    """Canonical bytes (docs/configuration.md) from the schema rows and the default vehicle file."""
    text = open(os.path.join(src, "firmware/params/include/betamu/params.hpp")).read()
    text = text.replace("\\\n", " ")
    vehicle = tomllib.load(open(os.path.join(src, "config/vehicles/compact-4wm-ev.toml"), "rb"))

    def macro_rows(name):
        m = re.search(r"#define %s\(X\)(.*)" % name, text)
        return re.findall(r"X\(\s*(\w+)\s*,\s*(\w+)\s*,\s*[\w.]+\s*,\s*([^,]+?)\s*,\s*([^,]+?)\s*,", m.group(1))

    def value(section, key, default):
        return vehicle.get(section, {}).get(key, default)

    out = b""
    for s, k, _req, d in macro_rows("BETAMU_FLOAT_PARAMS"):
        v = float(value(s, k, float(d.rstrip("f"))))
        out += ("%s.%s" % (s, k)).encode() + b"\0" + struct.pack("<f", v)
    for s, k, _req, d in macro_rows("BETAMU_UINT_PARAMS"):
        v = int(value(s, k, int(d.rstrip("u"))))
        out += ("%s.%s" % (s, k)).encode() + b"\0" + struct.pack("<I", v)
    for s, k, _req, d in macro_rows("BETAMU_BOOL_PARAMS"):
        v = bool(value(s, k, d == "true"))
        out += ("%s.%s" % (s, k)).encode() + b"\0" + bytes([1 if v else 0])
    m = re.search(r"#define BETAMU_ENUM_PARAMS\(X\)(.*)", text)
    for s, k, d, names in re.findall(r"X\(\s*(\w+)\s*,\s*(\w+)\s*,\s*[\w.]+\s*,\s*::betamu::\w+::(\w+)\s*,\s*::betamu::(\w+)", m.group(1)):
        lst = re.findall(r'"(\w+)"', re.search(r"%s\[\] = \{([^}]*)\}" % names, text).group(1))
        v = value(s, k, d.lower())
        out += ("%s.%s" % (s, k)).encode() + b"\0" + bytes([lst.index(v)])
    return fnv1a64(out)


scenarios = sorted(glob.glob(os.path.join(src, "config/scenarios/fault_*.toml")))
if len(scenarios) < 3:
    fail("fewer than 3 fault scenarios found")
expect_hash = "0x%016x" % independent_config_hash()
seen_reasons = {}
with tempfile.TemporaryDirectory() as tmp:
    for path in scenarios:
        name = os.path.basename(path)[:-5]
        log = os.path.join(tmp, name + ".log")
        inj = os.path.join(tmp, name + ".injected.json")
        summ = os.path.join(tmp, name + ".summary.json")
        subprocess.run([os.path.join(bin_dir, "betamu-sim"), name, "--log", log, "--injected", inj],
                       check=True, cwd=src, stdout=subprocess.DEVNULL)
        r = subprocess.run([os.path.join(bin_dir, "betamu-replay"), "--output", os.devnull,
                            "--summary-json", summ, log], cwd=src, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            fail("%s: betamu-replay exit %d: %s" % (name, r.returncode, r.stderr))
            continue
        injected = json.load(open(inj))
        s = json.load(open(summ))
        no_sentinels(s, name)
        if s.get("schema") != 1:
            fail("%s: schema %r" % (name, s.get("schema")))
        if s["configuration"]["hash_algorithm"] != "FNV-1a-64" or s["configuration"]["hash"] != expect_hash:
            fail("%s: configuration hash %s, independently %s" % (name, s["configuration"], expect_hash))
        if sum(s["fault_code_ticks"]) != s["ticks"] or len(s["fault_code_ticks"]) != 16:
            fail("%s: fault-code histogram %r does not sum to %d ticks" % (name, s["fault_code_ticks"], s["ticks"]))
        for share in ("beta_valid_share", "mu_identified_share"):
            if not (0.0 <= s[share] <= 1.0):
                fail("%s: %s = %r" % (name, share, s[share]))
        if not re.search(r"configuration hash FNV-1a-64 %s" % expect_hash, r.stderr):
            fail("%s: stderr lacks the hash:\n%s" % (name, r.stderr))
        by_id = {i["id"]: i for i in s["inputs"]}
        for fr in injected["frames"]:
            got = by_id[fr["id"]]
            if not fr["sent"]:
                continue
            if not got["expected"]:
                fail("%s: %s is sent but not expected" % (name, fr["name"]))
                continue
            for reason in ("crc", "counter", "dlc", "total"):
                seen_reasons[reason] = seen_reasons.get(reason, 0) + fr["rejected"][reason]
                if got["rejected"][reason] != fr["rejected"][reason]:
                    fail("%s: %s rejected %s: summary %d, injected %d" % (
                        name, fr["name"], reason, got["rejected"][reason], fr["rejected"][reason]))
            # Every transmission was checked, except those after the replay's last
            # tick (the grid starts at the first frame; a sender of another phase
            # may send once more before the log ends): at most one per frame.
            checked = got["accepted"] + got["rejected"]["total"]
            if not (fr["transmitted"] - 1 <= checked <= fr["transmitted"]):
                fail("%s: %s accepted %d + rejected %d != transmitted %d" % (
                    name, fr["name"], got["accepted"], got["rejected"]["total"], fr["transmitted"]))
            if got["lost"]["total"] != got["lost"]["counter_detected"] + got["lost"]["gap_estimated"]:
                fail("%s: %s lost split does not add up: %r" % (name, fr["name"], got["lost"]))
            # Nothing dropped and nothing rejected: nothing can be inferred lost.
            # (A stuck counter is rejected for a while; the first good frame after
            # more than 100 ms is then estimated from the gap.)
            if fr["dropped"] == 0 and fr["rejected"]["total"] == 0 and got["lost"]["total"] != 0:
                fail("%s: %s lost %d with nothing dropped" % (name, fr["name"], got["lost"]["total"]))
            # A rejected frame is a step in the accepted counters too: with every
            # gap under 100 ms, counter-detected losses are the rejected (CRC, DLC)
            # and the dropped frames.
            if fr["rejected"]["counter"] == 0 and got["lost"]["gap_estimated"] == 0 and \
                    got["lost"]["counter_detected"] != fr["dropped"] + fr["rejected"]["crc"] + fr["rejected"]["dlc"]:
                fail("%s: %s counter-detected lost %d, dropped %d, rejected crc+dlc %d" % (
                    name, fr["name"], got["lost"]["counter_detected"], fr["dropped"],
                    fr["rejected"]["crc"] + fr["rejected"]["dlc"]))
            line = re.search(r"%s: (\d+) (\d+) \d+ \(crc (\d+), counter (\d+), dlc (\d+)" % fr["id"], r.stderr)
            if not line or [int(x) for x in line.groups()] != [
                    got["accepted"], got["rejected"]["total"], got["rejected"]["crc"],
                    got["rejected"]["counter"], got["rejected"]["dlc"]]:
                fail("%s: stderr line for %s disagrees with the JSON" % (name, fr["id"]))
        rejected_any = sum(i["rejected"]["total"] for i in s["inputs"] if i["expected"])
        print("ok %s: %d ticks, %d rejections as injected, lost %s, faults %s" % (
            name, s["ticks"], rejected_any,
            {i["name"]: i["lost"]["total"] for i in s["inputs"] if i["expected"] and i["lost"]["total"]},
            {c: n for c, n in enumerate(s["fault_code_ticks"]) if n}))
# The scenarios do inject rejections of every reason (else the comparison proves little).
for reason in ("crc", "counter", "dlc"):
    if seen_reasons.get(reason, 0) == 0:
        fail("no fault scenario injected a %s rejection" % reason)
print("injected rejections compared: %r" % seen_reasons)
print("configuration hash of the default vehicle: FNV-1a-64 %s" % expect_hash)
sys.exit(1 if failures else 0)
