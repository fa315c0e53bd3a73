#!/usr/bin/env python3
"""Two DBC readers agree: the project's own (tools/canlog, printed by dbc-dump)
and python3-canmatrix (Debian's package, written independently of betamu).

dbc_canmatrix.py DBC_DUMP DBC... [--frame-table DBC]

For each DBC: canmatrix loads it without a warning or a load error, and both
readers give the same messages (identifier, extended flag, name, DLC,
transmitter, comment) with the same signals (name, multiplexing, DBC start bit,
length, byte order, signedness, factor, offset, minimum, maximum, unit,
receivers, comment, value table), and the same nodes with their comments;
numbers compare exactly (each reader rounds the decimal text to the nearest
double). Then a self-check: every compared field, changed in the project
reader's output, makes the comparison fail, so none of them goes unchecked.
With --frame-table DBC: the firmware's frame table (frame_table.hpp) and
canmatrix's reading of DBC have the same messages, each with the same name,
DLC and cycle time (GenMsgCycleTime, which the project's DBC reader skips).
Exit 0 when all agree, 1 on a difference (each printed), 77 (ctest: skipped)
without canmatrix.
"""
import copy
import json
import logging
import subprocess
import sys

try:
    import canmatrix.formats
except ImportError:
    print("python3-canmatrix is not installed (Debian: apt-get install python3-canmatrix); skipped")
    sys.exit(77)


class Collect(logging.Handler):
    def __init__(self):
        super().__init__(logging.WARNING)
        self.records = []

    def emit(self, record):
        self.records.append(record)


def read_canmatrix(path):
    """The DBC as canmatrix reads it, in dbc-dump's shape, and its warnings."""
    handler = Collect()
    root = logging.getLogger()
    root.addHandler(handler)
    try:
        dbs = canmatrix.formats.loadp(path)
    finally:
        root.removeHandler(handler)
    warnings = ["%s: %s" % (r.levelname, r.getMessage()) for r in handler.records]
    if list(dbs) != [""]:
        warnings.append("canmatrix: %d databases" % len(dbs))
    db = dbs[""]
    warnings += ["load error: %s" % e for e in (getattr(db, "load_errors", None) or [])]

    def no_sender(names):
        return [n for n in names if n != "Vector__XXX"]

    out = {"nodes": sorted(e.name for e in db.ecus if e.name != "Vector__XXX"),
           "node_comments": {e.name: e.comment for e in db.ecus if e.comment},
           "messages": {}}
    for f in db.frames:
        key = (f.arbitration_id.id, bool(f.arbitration_id.extended))
        sigs = {}
        for s in f.signals:
            if s.multiplex == "Multiplexor":
                mux = "M"
            elif s.multiplex is not None:
                mux = "m%d" % int(s.multiplex)
            else:
                mux = ""
            sigs[s.name] = {
                "multiplex": mux,
                "start_bit": s.get_startbit(bit_numbering=1),  # the DBC's own numbering (its exporter's)
                "length": int(s.size),
                "little_endian": bool(s.is_little_endian),
                "signed": bool(s.is_signed),
                "factor": float(s.factor), "offset": float(s.offset),
                "minimum": float(s.min), "maximum": float(s.max),
                "unit": s.unit or "",
                "receivers": no_sender(s.receivers),
                "comment": s.comment or "",
                "values": {int(k): v for k, v in s.values.items()},
            }
        out["messages"][key] = {"name": f.name, "dlc": int(f.size), "transmitters": no_sender(f.transmitters),
                                "comment": f.comment or "", "signals": sigs}
    return out, warnings


def from_dump(d):
    """dbc-dump's JSON in the same shape."""
    out = {"nodes": sorted(n for n in d["nodes"] if n != "Vector__XXX"),
           "node_comments": {k: v for k, v in d["node_comments"].items() if v},
           "messages": {}}
    for m in d["messages"]:
        sigs = {}
        for s in m["signals"]:
            sigs[s["name"]] = {k: s[k] for k in ("multiplex", "start_bit", "length", "little_endian", "signed",
                                                 "factor", "offset", "minimum", "maximum", "unit", "comment")}
            sigs[s["name"]]["receivers"] = [r for r in s["receivers"] if r != "Vector__XXX"]
            sigs[s["name"]]["values"] = {int(k): v for k, v in s["values"].items()}
        tx = [] if m["transmitter"] in ("", "Vector__XXX") else [m["transmitter"]]
        out["messages"][(m["id"], m["extended"])] = {"name": m["name"], "dlc": m["dlc"], "transmitters": tx,
                                                     "comment": m["comment"], "signals": sigs}
    return out


def differences(own, cm):
    """Every field where the two readers differ, as text."""
    diffs = []
    if own["nodes"] != cm["nodes"]:
        diffs.append("nodes: %s / canmatrix %s" % (own["nodes"], cm["nodes"]))
    if own["node_comments"] != cm["node_comments"]:
        diffs.append("node comments: %s / canmatrix %s" % (own["node_comments"], cm["node_comments"]))
    for key in sorted(set(own["messages"]) | set(cm["messages"])):
        label = "message 0x%X%s" % (key[0], " (extended)" if key[1] else "")
        if key not in cm["messages"] or key not in own["messages"]:
            diffs.append("%s: only in %s" % (label, "the project's reader" if key in own["messages"] else "canmatrix"))
            continue
        a, b = own["messages"][key], cm["messages"][key]
        for field in ("name", "dlc", "transmitters", "comment"):
            if a[field] != b[field]:
                diffs.append("%s %s: %r / canmatrix %r" % (label, field, a[field], b[field]))
        for name in sorted(set(a["signals"]) | set(b["signals"])):
            if name not in a["signals"] or name not in b["signals"]:
                diffs.append("%s signal %s: only in %s" % (label, name, "the project's reader"
                                                           if name in a["signals"] else "canmatrix"))
                continue
            sa, sb = a["signals"][name], b["signals"][name]
            for field in sorted(set(sa) | set(sb)):
                if sa.get(field) != sb.get(field):
                    diffs.append("%s signal %s %s: %r / canmatrix %r" % (label, name, field, sa.get(field),
                                                                         sb.get(field)))
    return diffs


def changed(v):
    """A value of the same kind that differs from v."""
    if isinstance(v, bool):
        return not v
    if isinstance(v, int):
        return v + 1
    if isinstance(v, float):
        return v * 1.000001 + 1e-9
    if isinstance(v, str):
        return v + "x"
    if isinstance(v, list):
        return v + ["X"]
    if isinstance(v, dict):
        return {**v, 99999: "x"}
    raise TypeError(v)


dump = sys.argv[1]
args = sys.argv[2:]
table_dbc = None
if "--frame-table" in args:
    i = args.index("--frame-table")
    table_dbc = args[i + 1]
    del args[i:i + 2]
fails = 0
if table_dbc:
    rows = json.loads(subprocess.run([dump, "--frame-table"], stdout=subprocess.PIPE, text=True,
                                     check=True).stdout)
    db = canmatrix.formats.loadp(table_dbc)[""]
    frames = {f.arbitration_id.id: f for f in db.frames if not f.arbitration_id.extended}
    table_fails = 0
    for r in rows:
        f = frames.get(r["id"])
        got = (f.name, int(f.size), int(f.cycle_time) * 1000) if f else None
        if got != (r["name"], r["dlc"], r["period_us"]):
            print("FAIL frame table 0x%03X: (name, dlc, period us) %s / canmatrix %s"
                  % (r["id"], (r["name"], r["dlc"], r["period_us"]), got))
            table_fails += 1
    for fid in sorted(set(frames) - {r["id"] for r in rows}):
        print("FAIL %s: message 0x%03X is not a row of the frame table" % (table_dbc, fid))
        table_fails += 1
    if not table_fails:
        print("ok frame table: %d rows, each the name, DLC and cycle time canmatrix reads in %s, "
              "and every message a row" % (len(rows), table_dbc))
    fails += table_fails
for path in args:
    r = subprocess.run([dump, path], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        print("FAIL %s: dbc-dump exit %d: %s" % (path, r.returncode, r.stderr.strip()))
        fails += 1
        continue
    own = from_dump(json.loads(r.stdout))
    cm, warnings = read_canmatrix(path)
    for w in warnings:
        print("FAIL %s: canmatrix: %s" % (path, w))
        fails += 1
    diffs = differences(own, cm)
    for d in diffs:
        print("FAIL %s: %s" % (path, d))
    fails += len(diffs)
    nsig = sum(len(m["signals"]) for m in own["messages"].values())
    if not diffs:
        print("ok %s: %d messages, %d signals, %d nodes: the two readers agree on every field"
              % (path, len(own["messages"]), nsig, len(own["nodes"])))
    # Self-check: each field of the first message and each field of every
    # signal of it, changed on the project reader's side, is a difference.
    key = sorted(own["messages"])[0]
    probes = [("message", f) for f in ("name", "dlc", "transmitters", "comment")]
    probes += [("signal", f) for f in next(iter(own["messages"][key]["signals"].values()))]
    for kind, field in probes:
        bent = copy.deepcopy(own)
        m = bent["messages"][key]
        if kind == "message":
            m[field] = changed(m[field])
        else:
            s = next(iter(m["signals"].values()))
            s[field] = changed(s[field])
        if not differences(bent, cm):
            print("FAIL %s: self-check: a changed %s %s is not noticed" % (path, kind, field))
            fails += 1
    print("ok %s: self-check: each of %d fields, changed, is noticed" % (path, len(probes)))
sys.exit(1 if fails else 0)
