#!/usr/bin/env python3
"""tools/demo_report.py warns when the machine disturbed the live run.

demo_report_warning.py SOURCE_DIR WORK_DIR

Synthetic CSVs: a replay, and a live run equal to it (quiet) or with 20 % of its
frames off by 1 deg (disturbed). The quiet run prints no warning and agrees for
100 %; the disturbed one agrees for 80 % and prints the WARNING line.
"""
import os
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


write(os.path.join(work, "truth.csv"), ["t", "beta", "mu"], [(t[k], beta[k], 0.8) for k in range(n)])
write(os.path.join(work, "replay.csv"), ["t", "beta", "beta_linear", "beta_valid", "beta_linear_valid", "mu"],
      [(t[k], beta[k], beta[k], 1, 1, 0.8) for k in range(n)])
fails = 0
for name, every in (("quiet", 0), ("disturbed", 5)):
    live = os.path.join(work, name + ".csv")
    os.makedirs(os.path.join(work, name), exist_ok=True)
    write(live, ["t", "beta", "mu", "beta_valid", "mu_identified"],
          [(t[k] + 0.002, beta[k] + (0.01745 if every and k % every == 0 else 0.0), 0.8, 1, 1)
           for k in range(n)])
    py = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else "python3"
    r = subprocess.run([py, os.path.join(src, "tools/demo_report.py"), "--truth", os.path.join(work, "truth.csv"),
                        "--live", live, "--replay", os.path.join(work, "replay.csv"),
                        "--out", os.path.join(work, name)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True)
    warned = "WARNING: the machine disturbed the live run" in r.stdout
    want = bool(every)
    agree = [l for l in r.stdout.splitlines() if "agree within" in l]
    print("%s: exit %d, warned %s; %s" % (name, r.returncode, warned, agree[0] if agree else "no agreement line"))
    if r.returncode != 0 or warned != want or not agree:
        print(r.stdout)
        fails += 1
    if want and "for 80.0 % of the" not in agree[0]:
        print("FAIL: expected 80.0 % agreement")
        fails += 1
sys.exit(1 if fails else 0)
