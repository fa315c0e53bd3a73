#!/usr/bin/env python3
"""The CSV headers of betamu-replay --csv, betamu-sim --truth and betamu-decode
--csv against the tables of docs/csv-columns.md, column for column and in order.

check_csv_columns.py SOURCE_DIR BIN_DIR WORK_DIR

Simulates 0.2 s of the lane change, replays it, decodes the replay's frames
and compares each header with its table (the first cell of each row: one
column, or several comma-separated ones such as `slip_fl`, `slip_fr`, ...).
Every row needs a unit. Exit 1 on any difference, naming it.
"""
import os
import re
import subprocess
import sys

src, bin_dir, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)

SECTIONS = {  # heading of docs/csv-columns.md -> the CSV it documents
    "## Replay CSV (`betamu-replay --csv`)": "replay.csv",
    "## Truth CSV (`betamu-sim --truth`)": "truth.csv",
    "## Decoded CSV (`betamu-decode --csv`)": "decoded.csv",
}


def documented(path):
    """{csv file: [column, ...]} from the page's tables, and the problems found."""
    tables, problems, current = {}, [], None
    for n, line in enumerate(open(path, encoding="utf-8"), start=1):
        line = line.rstrip("\n")
        if line.startswith("## "):
            current = SECTIONS.get(line)
            if current:
                tables[current] = []
            continue
        if current is None or not line.startswith("| `"):
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]
        if len(cells) != 3 or not cells[1] or not cells[2]:
            problems.append("%s:%d: a row needs column, unit and meaning" % (path, n))
        tables[current] += re.findall(r"`([^`]+)`", cells[0])
    for heading, csv in SECTIONS.items():
        if csv not in tables:
            problems.append("%s: no section %r" % (path, heading))
    return tables, problems


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit("%s: exit %d\n%s" % (" ".join(cmd), r.returncode, r.stderr))


b = lambda name: os.path.join(bin_dir, name)
w = lambda name: os.path.join(work, name)
run([b("betamu-sim"), "fig4_lane_change", "--duration", "0.2", "--log", w("sim.log"), "--truth", w("truth.csv")])
run([b("betamu-replay"), "--csv", w("replay.csv"), "--output", w("replay.log"), w("sim.log")])
run([b("betamu-decode"), w("replay.log"), "--csv", w("decoded.csv")])

tables, problems = documented(os.path.join(src, "docs", "csv-columns.md"))
for csv, doc_cols in tables.items():
    with open(w(csv)) as f:
        header = f.readline().rstrip("\n").split(",")
    if header == doc_cols:
        print("ok %s: %d columns, all documented in order" % (csv, len(header)))
        continue
    missing = [c for c in header if c not in doc_cols]
    extra = [c for c in doc_cols if c not in header]
    problems.append("%s: header and docs/csv-columns.md differ: not documented %s, documented but not "
                    "written %s%s" % (csv, missing, extra,
                                      "" if missing or extra else ", order differs"))
for p in problems:
    print("FAIL " + p)
sys.exit(1 if problems else 0)
