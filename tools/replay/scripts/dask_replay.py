#!/usr/bin/env python3
"""Replays many logs with Dask, one betamu-replay process per log (docs/batch.md).

  dask_replay.py [--jobs N] [--replay PATH] [--csv] OUT_DIR LOG...

Writes OUT_DIR/NAME.log, OUT_DIR/NAME.json (--summary-json) and, with --csv,
OUT_DIR/NAME.csv, NAME being the log's file name without .gz, .log, .asc (as
betamu-batch names them). Dask's local threaded scheduler runs N replays at a
time; with a dask.distributed Client the same bag runs on a cluster. Exits 1
if any replay failed.
"""
import argparse
import os
import subprocess
import sys

import dask.bag as db


def log_name(path):
    n = os.path.basename(path)
    changed = True
    while changed:
        changed = False
        for ext in (".gz", ".log", ".asc"):
            if len(n) > len(ext) and n.endswith(ext):
                n = n[: -len(ext)]
                changed = True
    return n


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--replay", default="betamu-replay", help="the betamu-replay program")
    ap.add_argument("--csv", action="store_true")
    ap.add_argument("out_dir")
    ap.add_argument("logs", nargs="+")
    a = ap.parse_args()
    os.makedirs(a.out_dir, exist_ok=True)

    def replay(log):
        out = os.path.join(a.out_dir, log_name(log))
        cmd = [a.replay, log, "--output", out + ".log", "--summary-json", out + ".json"]
        if a.csv:
            cmd += ["--csv", out + ".csv"]
        return log, subprocess.run(cmd, stderr=subprocess.DEVNULL).returncode

    bag = db.from_sequence(a.logs, npartitions=len(a.logs)).map(replay)
    results = bag.compute(scheduler="threads", num_workers=a.jobs)
    failed = [(log, rc) for log, rc in results if rc != 0]
    for log, rc in failed:
        print(f"dask_replay: {log}: exit status {rc}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
