#!/usr/bin/env python3
"""Metrics and plots of tools/demo: beta and mu of the live run (betamu-linux,
decoded with betamu-decode) and of the replay's linear baseline
(betamu-replay --csv) against the simulator's truth.

    demo_report.py --truth T.csv --live L.csv --replay R.csv --out DIR [--title S]

Prints beta RMS / max error (deg, over the ticks with BetaValid), mu RMS and
final error, the live-versus-replay agreement, and writes DIR/beta.png and
DIR/mu.png. Needs Debian's python3-matplotlib (and numpy)."""
import argparse
import csv
import math
import sys

import numpy as np


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        sys.exit(f"{path}: empty file")
    header = rows[0]
    cols = {name: [] for name in header}
    for line_no, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            sys.exit(f"{path}:{line_no}: {len(row)} fields, header has {len(header)}")
        for name, cell in zip(header, row):
            try:
                cols[name].append(float(cell) if cell != "" else math.nan)
            except ValueError:
                sys.exit(f"{path}:{line_no}: not a number: {cell!r}")
    return {k: np.array(v) for k, v in cols.items()}


def need(table, path, *names):
    for n in names:
        if n not in table:
            sys.exit(f"{path}: no column {n!r}")


def beta_stats(t, beta, valid, truth):
    truth_beta = np.interp(t, truth["t"], truth["beta"])
    m = valid > 0.5
    if not np.any(m):
        return 0, math.nan, math.nan
    err = np.degrees(beta[m] - truth_beta[m])
    return int(m.sum()), float(np.sqrt(np.mean(err ** 2))), float(np.max(np.abs(err)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--truth", required=True)
    ap.add_argument("--live", required=True)
    ap.add_argument("--replay", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--title", default="")
    a = ap.parse_args()

    truth = read_csv(a.truth)
    live = read_csv(a.live)
    rep = read_csv(a.replay)
    need(truth, a.truth, "t", "beta", "mu")
    need(live, a.live, "t", "beta", "mu", "beta_valid", "mu_identified")
    need(rep, a.replay, "t", "beta", "beta_linear", "beta_valid", "beta_linear_valid", "mu")
    if len(live["t"]) == 0:
        sys.exit(f"{a.live}: betamu-linux published nothing")

    t0 = rep["t"][0]
    print(f"demo: {len(live['t'])} ticks published live, {len(rep['t'])} in replay")
    n, rms, mx = beta_stats(live["t"], live["beta"], live["beta_valid"], truth)
    print(f"demo: beta error (live, nonlinear observer): RMS {rms:.3f} deg, max {mx:.3f} deg "
          f"over {n} ticks with BetaValid ({100.0 * n / len(live['t']):.0f} %)")
    n, rms_l, mx_l = beta_stats(rep["t"], rep["beta_linear"], rep["beta_linear_valid"], truth)
    print(f"demo: beta error (replay, linear baseline):   RMS {rms_l:.3f} deg, max {mx_l:.3f} deg")
    mu_truth = np.interp(live["t"], truth["t"], truth["mu"])
    mu_err = live["mu"] - mu_truth
    print(f"demo: mu error (live): RMS {np.sqrt(np.mean(mu_err ** 2)):.3f}, final {mu_err[-1]:+.3f}, "
          f"MuIdentified {100.0 * np.mean(live['mu_identified'] > 0.5):.0f} % of ticks")

    # Live versus replay: each live frame against the replay tick nearest in time.
    idx = np.clip(np.searchsorted(rep["t"], live["t"]), 1, len(rep["t"]) - 1)
    left = rep["t"][idx - 1]
    right = rep["t"][idx]
    nearest = np.where(np.abs(live["t"] - left) <= np.abs(right - live["t"]), idx - 1, idx)
    d = np.abs(live["beta"] - rep["beta"][nearest])
    step = np.abs(rep["beta"][idx] - rep["beta"][idx - 1])
    tol = np.maximum(np.radians(0.05), step) + 0.5e-4  # + half a CAN bit (1e-4 rad)
    agree = float(np.mean(d <= tol)) * 100.0
    print(f"demo: live and replay beta agree within 0.05 deg (or one period's change) "
          f"for {agree:.1f} % of the live frames")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(truth["t"] - t0, np.degrees(truth["beta"]), "k-", lw=1.5, label="truth")
    lv = np.where(live["beta_valid"] > 0.5, np.degrees(live["beta"]), np.nan)
    ax.plot(live["t"] - t0, lv, "C0-", lw=1.2, label="betamu-linux (nonlinear observer)")
    lb = np.where(rep["beta_linear_valid"] > 0.5, np.degrees(rep["beta_linear"]), np.nan)
    ax.plot(rep["t"] - t0, lb, "C3--", lw=1.0, label="linear baseline (betamu-replay)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("body slip angle beta [deg]")
    ax.set_title(f"beta: {a.title}" if a.title else "beta")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    fig.tight_layout()
    beta_png = f"{a.out}/beta.png"
    fig.savefig(beta_png, dpi=110)

    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(truth["t"] - t0, truth["mu"], "k-", lw=1.5, label="truth (road)")
    ax.plot(live["t"] - t0, live["mu"], "C0-", lw=1.2, label="betamu-linux")
    ident = np.where(live["mu_identified"] > 0.5, live["mu"], np.nan)
    ax.plot(live["t"] - t0, ident, "C2-", lw=3, alpha=0.5, label="MuIdentified = 1")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("road friction mu [1]")
    ax.set_title(f"mu: {a.title}" if a.title else "mu")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    fig.tight_layout()
    mu_png = f"{a.out}/mu.png"
    fig.savefig(mu_png, dpi=110)
    print(f"demo: plots written: {beta_png} {mu_png}")


if __name__ == "__main__":
    main()
