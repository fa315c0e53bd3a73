#!/usr/bin/env python3
"""tools/demo_report.py warns when the machine disturbed the live run, and
draws its figures as 150 dpi PNG with an SVG beside each.

demo_report_warning.py SOURCE_DIR WORK_DIR

Synthetic CSVs: a replay, and a live run equal to it (quiet) or with 20 % of its
frames off by 1 deg (disturbed). The quiet run prints no warning and agrees for
100 %; the disturbed one agrees for 80 % and prints the WARNING line. With
statistics texts (betamu-linux's and the replay's, the same per-input lines):
a live run that lost 12 frames beyond the 25 the replay counts (the scenario's
own faults; 12 by the gap estimate, 12 frames fewer received) warns although it
agrees for 100 %; one that lost exactly the replay's 25 does not.
"""
import os
import struct
import subprocess
import sys

src, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
n = 500
t = [1700000000.0 + 0.01 * k for k in range(n)]
beta = [0.01 * (k / n) for k in range(n)]  # rad, a slow ramp


def write(path, header, rows):
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(repr(v) if isinstance(v, float) else str(v) for v in r) + "\n")


def stats(path, accepted, rejected, lost_counter, lost_gap):
    """A statistics text with betamu-linux's per-input lines (0x100 carries the counts)."""
    with open(path, "w") as f:
        f.write("  frames per ID: accepted rejected ignored\n")
        for fid in ("100", "101", "110", "111", "120", "121"):
            a, r, lc, lg = (accepted, rejected, lost_counter, lost_gap) if fid == "100" else (n, 0, 0, 0)
            f.write(f"    0x{fid}: {a} {r} 0 (crc {r}, counter 0, dlc 0, lost {lc + lg}: "
                    f"counter-detected {lc}, gap-estimated {lg})\n")
        f.write("    0x130: - - 0 (not an input of this vehicle)\n")


write(os.path.join(work, "truth.csv"), ["t", "beta", "mu"], [(t[k], beta[k], 0.8) for k in range(n)])
write(os.path.join(work, "replay.csv"), ["t", "beta", "beta_linear", "beta_valid", "beta_linear_valid", "mu"],
      [(t[k], beta[k], beta[k], 1, 1, 0.8) for k in range(n)])
stats(os.path.join(work, "replay-stats.txt"), n - 25, 25, 25, 0)
fails = 0
# name, every k-th live frame off by 1 deg (0: none), live stats (accepted, rejected, lost counter, lost gap),
# expected warning text (None: no warning)
cases = (("quiet", 0, None, None),
         ("disturbed", 5, None, "live and replay disagree for 20.0 % of the live frames"),
         ("faults_only", 0, (n - 25, 25, 25, 0), None),
         ("lost", 0, (n - 37, 25, 25, 12),
          "betamu-linux counted 12 frames lost that the replay did not (0 by the alive counters, "
          "12 estimated from gaps over 100 ms: a stall) and 12 never reached it"))
for name, every, live_stats, want in cases:
    live = os.path.join(work, name + ".csv")
    os.makedirs(os.path.join(work, name), exist_ok=True)
    write(live, ["t", "beta", "mu", "beta_valid", "mu_identified"],
          [(t[k] + 0.002, beta[k] + (0.01745 if every and k % every == 0 else 0.0), 0.8, 1, 1)
           for k in range(n)])
    extra = []
    if live_stats:
        stats(os.path.join(work, name + "-stats.txt"), *live_stats)
        extra = ["--stats", os.path.join(work, name + "-stats.txt"),
                 "--replay-stats", os.path.join(work, "replay-stats.txt")]
    py = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else "python3"
    r = subprocess.run([py, os.path.join(src, "tools/demo_report.py"), "--truth", os.path.join(work, "truth.csv"),
                        "--live", live, "--replay", os.path.join(work, "replay.csv"),
                        "--out", os.path.join(work, name)] + extra, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    warning = [l for l in r.stdout.splitlines() if "WARNING: the machine disturbed the live run" in l]
    agree = [l for l in r.stdout.splitlines() if "agree within" in l]
    print("%s: exit %d, warning %s; %s" % (name, r.returncode, warning[0] if warning else None,
                                           agree[0] if agree else "no agreement line"))
    ok = r.returncode == 0 and agree and bool(warning) == bool(want) and (not want or want in warning[0])
    if not ok:
        print(r.stdout)
        fails += 1
    if every and agree and "for 80.0 % of the" not in agree[0]:
        print("FAIL: expected 80.0 % agreement")
        fails += 1
    # The figures: PNG at 150 dpi (its pHYs chunk: pixels per metre) and an SVG beside each.
    for fig in ("beta", "mu"):
        png = os.path.join(work, name, fig + ".png")
        svg = os.path.join(work, name, fig + ".svg")
        data = open(png, "rb").read() if os.path.exists(png) else b""
        i = data.find(b"pHYs")
        ppm = struct.unpack(">I", data[i + 4:i + 8])[0] if i >= 0 else 0
        if abs(ppm * 0.0254 - 150) > 1 or not os.path.exists(svg) or b"<svg" not in open(svg, "rb").read(4096):
            print("FAIL: %s: %.0f dpi, SVG %s" % (png, ppm * 0.0254, os.path.exists(svg)))
            fails += 1
sys.exit(1 if fails else 0)
