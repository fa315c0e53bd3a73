#!/usr/bin/env python3
"""Metrics and plots of tools/demo: beta and mu of the live run (betamu-linux,
decoded with betamu-decode) and of the replay's linear baseline
(betamu-replay --csv) against the simulator's truth.

    demo_report.py --truth T.csv --live L.csv --replay R.csv --out DIR [--title S]
                   [--stats LINUX-STATS.txt --played N] [--replay-stats REPLAY-STDERR.txt]

Prints beta RMS / max error (deg, over the ticks with BetaValid) of the live
run and of the replay (nonlinear and linear baseline), the mu metrics of the
robustness matrix (docs/results.md, "Robustness matrix": the MuIdentified
share, its ticks within 0.1 of the road's mu and its largest overshoot, the
ticks with |RoadFriction - mu| <= 2 MuUncertainty, MuLowerBound's largest
excess over the road and its smallest ratio to the truth's peak u x mu of the
last 2 s, the time to identify from the evidence), the live-versus-replay
agreement, frames lost and betamu-linux's wake-up latency, and writes
DIR/beta.png and DIR/mu.png (150 dpi) with an SVG beside each: the live
estimate and the replay's (the same observer on the same log) over the truth;
mu.png shows the road's mu, RoadFriction with a +-MuUncertainty band,
MuLowerBound and the MuIdentified ticks. A WARNING line says when the machine
disturbed the live run: live and replay agree for less than 95 % of the live
frames, or betamu-linux lost frames, or frames never reached it, beyond what
the replay of the same log counts (--replay-stats: betamu-replay's summary, its
stderr; the replay's counts are the scenario's own injected faults). Needs Debian's
python3-matplotlib (and numpy)."""
import argparse
import csv
import math
import re
import sys

import numpy as np



kAgreeWarnBelow = 95.0  # %: live-vs-replay agreement below which the live run was disturbed (see below)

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


# The per-input lines of betamu-linux's statistics and of betamu-replay's
# summary (the same format): ID: accepted rejected ignored (..., lost N:
# counter-detected N, gap-estimated N).
kFrameLine = re.compile(r"0x([0-9A-F]{3}): (\d+) (\d+) (\d+) \(crc \d+, counter \d+, dlc \d+, lost (\d+)"
                        r": counter-detected (\d+), gap-estimated (\d+)\)")


def frame_counts(text):
    """{id: (accepted, rejected, ignored, lost, lost_counter, lost_gap)} of a statistics text."""
    return {m.group(1): tuple(int(m.group(k)) for k in range(2, 8)) for m in kFrameLine.finditer(text)}


def machine_losses(live, replay):
    """Frames the live run counted lost by the alive counters and by the gap
    estimate, and frames that never reached it, beyond the replay of the same
    log (which saw every frame of the log: its rejected and lost frames are
    the scenario's injected faults). The replay stops at its last tick, the
    live run a little later, so the live run may check a frame more per input:
    only a shortfall counts."""
    counter = gap = never = 0
    for fid, r in replay.items():
        lv = live.get(fid, (0, 0, 0, 0, 0, 0))
        counter += max(0, lv[4] - r[4])
        gap += max(0, lv[5] - r[5])
        never += max(0, (r[0] + r[1] + r[2]) - (lv[0] + lv[1] + lv[2]))
    return counter, gap, never


def legend_outside(ax):
    """The legend right of the axes, clear of every trace."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)


def save(fig, png):
    """The figure as PNG (150 dpi) and, beside it, as SVG (no date, fixed ids)."""
    fig.savefig(png, dpi=150, bbox_inches="tight")
    fig.savefig(png[:-4] + ".svg", bbox_inches="tight", metadata={"Date": None})


def mu_metrics(tab, truth):
    """The matrix's mu metrics of one run (tools/accuracy, robustness_metrics): a dict, None where a
    column is missing or nothing was counted."""
    t = tab["t"]
    mu_true = np.interp(t, truth["t"], truth["mu"])
    err = tab["mu"] - mu_true
    out = {}
    mi = tab["mu_identified"] > 0.5 if "mu_identified" in tab else np.zeros(len(t), bool)
    out["mi_share"] = float(np.mean(mi)) if len(t) else None
    out["mi_within"] = float(np.mean(np.abs(err[mi]) <= 0.1)) if np.any(mi) else None
    out["mi_overshoot"] = float(np.max(err[mi])) if np.any(mi) else None
    out["within_2sigma"] = (float(np.mean(np.abs(err) <= 2.0 * tab["mu_uncertainty"]))
                            if "mu_uncertainty" in tab else None)
    out["lb_excess"] = out["lb_ratio"] = out["t_id"] = None
    if "mu_lower_bound" in tab:
        out["lb_excess"] = float(np.max(tab["mu_lower_bound"] - mu_true))
    if "u" in truth:
        used = truth["u"] * truth["mu"]
        ratios = []
        for k in range(len(t)):
            w = (truth["t"] >= t[k] - 2.0) & (truth["t"] <= t[k] - 0.1)
            peak = float(np.max(used[w])) if np.any(w) else 0.0
            if peak >= 0.2 and "mu_lower_bound" in tab:
                ratios.append(tab["mu_lower_bound"][k] / peak)
        out["lb_ratio"] = min(ratios) if ratios else None
        ev = truth["u"] >= 0.9
        for c in ("peak_ratio_fl", "peak_ratio_fr", "peak_ratio_rl", "peak_ratio_rr"):
            if c in truth:
                ev = ev | (truth[c] >= 1.0)
        if np.any(ev):
            t_ev = truth["t"][np.argmax(ev)]
            after = mi & (t >= t_ev)
            out["t_id"] = float(t[np.argmax(after)] - t_ev) if np.any(after) else -1.0
        else:
            out["t_id"] = math.nan  # no evidence in the run
    return out


def print_mu_metrics(label, mm):
    f = lambda x, fmt="%.2f": "n/a" if x is None else fmt % x
    tid = mm["t_id"]
    tid_s = "n/a" if tid is None else ("no evidence" if tid != tid else ("never" if tid < 0 else "%.2f s" % tid))
    print(f"demo: mu ({label}): MuIdentified {f(mm['mi_share'], '%.3f')} of the ticks, "
          f"{f(mm['mi_within'], '%.3f')} of those within 0.1 of the road, largest overshoot while identified "
          f"{f(mm['mi_overshoot'], '%+.3f')}; |RoadFriction - mu| <= 2 MuUncertainty on "
          f"{f(mm['within_2sigma'], '%.3f')} of the ticks; MuLowerBound at most {f(mm['lb_excess'], '%+.3f')} "
          f"above the road, at least {f(mm['lb_ratio'], '%.3f')} x the truth's peak u x mu of the last 2 s; "
          f"identified after the evidence: {tid_s}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--truth", required=True)
    ap.add_argument("--live", required=True)
    ap.add_argument("--replay", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--title", default="")
    ap.add_argument("--stats", help="betamu-linux's statistics (its stdout)")
    ap.add_argument("--played", type=int, help="frames canplayer played")
    ap.add_argument("--replay-stats", help="betamu-replay's summary of the same log (its stderr)")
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
    # The live run starts before and ends after the played log: its error over
    # the log's time span, as the replay's.
    span = (live["t"] >= rep["t"][0]) & (live["t"] <= rep["t"][-1])
    n, rms, mx = beta_stats(live["t"][span], live["beta"][span], live["beta_valid"][span], truth)
    print(f"demo: beta error (live, nonlinear observer):   RMS {rms:.3f} deg, max {mx:.3f} deg "
          f"over {n} ticks with BetaValid ({100.0 * n / max(1, int(span.sum())):.0f} % of the log's)")
    n, rms_r, mx_r = beta_stats(rep["t"], rep["beta"], rep["beta_valid"], truth)
    print(f"demo: beta error (replay, nonlinear observer): RMS {rms_r:.3f} deg, max {mx_r:.3f} deg "
          f"over {n} ticks with BetaValid")
    n, rms_l, mx_l = beta_stats(rep["t"], rep["beta_linear"], rep["beta_linear_valid"], truth)
    print(f"demo: beta error (replay, linear baseline):    RMS {rms_l:.3f} deg, max {mx_l:.3f} deg")
    print_mu_metrics("live", mu_metrics({k: v[span] for k, v in live.items()}, truth))
    print_mu_metrics("replay", mu_metrics(rep, truth))

    # Live versus replay: each live frame inside the played log's time span
    # against the replay tick nearest in time.
    inside = (live["t"] >= rep["t"][0]) & (live["t"] <= rep["t"][-1])
    lt = live["t"][inside]
    idx = np.clip(np.searchsorted(rep["t"], lt), 1, len(rep["t"]) - 1)
    left = rep["t"][idx - 1]
    right = rep["t"][idx]
    nearest = np.where(np.abs(lt - left) <= np.abs(right - lt), idx - 1, idx)
    d = np.abs(live["beta"][inside] - rep["beta"][nearest])
    step = np.abs(rep["beta"][idx] - rep["beta"][idx - 1])
    tol = np.maximum(np.radians(0.05), step) + 0.5e-4  # + half a CAN bit (1e-4 rad)
    agree = float(np.mean(d <= tol)) * 100.0 if len(d) else math.nan
    phase = float(np.median(((lt - rep["t"][0]) * 1000.0) % (1000.0 * (rep["t"][1] - rep["t"][0])))) if len(lt) else math.nan
    print(f"demo: live and replay beta agree within 0.05 deg (or one period's change) "
          f"for {agree:.1f} % of the {len(d)} live frames inside the log; largest difference "
          f"{np.degrees(np.max(d)) if len(d) else math.nan:.3f} deg, RMS "
          f"{np.degrees(np.sqrt(np.mean(d ** 2))) if len(d) else math.nan:.3f} deg "
          f"(live ticks {phase:.1f} ms after the replay's)")
    m = o = None
    machine_counter = machine_gap = machine_never = 0  # frames the machine cost the live run
    if a.stats:
        text = open(a.stats).read()
        rows = frame_counts(text).values()
        accepted = sum(r[0] for r in rows)
        rejected = sum(r[1] for r in rows)
        lost = sum(r[3] for r in rows)
        lost_counter = sum(r[4] for r in rows)
        lost_gap = sum(r[5] for r in rows)
        played = f"{a.played} frames played, " if a.played is not None else ""
        missing = f", {a.played - accepted - rejected} never reached it" if a.played is not None else ""
        print(f"demo: frames: {played}{accepted} accepted by betamu-linux, {rejected} rejected, "
              f"{lost} lost ({lost_counter} detected by the alive counters, {lost_gap} estimated from "
              f"gaps over 100 ms){missing}")
        if a.replay_stats:
            replay_rows = frame_counts(open(a.replay_stats).read())
            if not replay_rows:
                sys.exit(f"{a.replay_stats}: no per-input frame counts (betamu-replay's summary)")
            r_rej = sum(r[1] for r in replay_rows.values())
            r_lost = sum(r[3] for r in replay_rows.values())
            machine_counter, machine_gap, machine_never = machine_losses(frame_counts(text), replay_rows)
            print(f"demo: the replay of the same log: {r_rej} rejected, {r_lost} lost (the scenario's own); "
                  f"live beyond it: {machine_counter} lost by the counters, {machine_gap} by the gap "
                  f"estimate, {machine_never} never reached betamu-linux")
        elif a.played is not None:
            machine_counter, machine_gap = lost_counter, lost_gap
            machine_never = max(0, a.played - accepted - rejected)
        m = re.search(r"median (\d+) us, p99 (\d+) us, max (\d+) us", text)
        o = re.search(r"overruns: (\d+) \(missed deadlines (\d+)\)", text)
        e = re.search(r"execution time: max (\d+) us", text)
        if m and o and e:
            print(f"demo: betamu-linux wake-up latency median {m.group(1)} us, p99 {m.group(2)} us, "
                  f"max {m.group(3)} us; execution max {e.group(1)} us; overruns {o.group(1)} "
                  f"(missed deadlines {o.group(2)})")

    # On an idle machine the live run agrees with the replay for more than 99 %
    # of its frames (the test linux_live_chain_vs_replay asks for 99 % outside
    # the ticks it finds disturbed); a live frame that disagrees is one whose
    # inputs differed, i.e. a tick the machine delayed (another program's load,
    # a late wake-up). Below 95 %, more than one frame in twenty was disturbed:
    # the live numbers above then describe the machine more than the firmware.
    # A frame betamu-linux lost (the shim's queue overflowed while it was not
    # scheduled) or never received is the machine's too, when the replay of the
    # same log, which sees every frame, did not lose or reject it; so is a gap
    # over 100 ms between an input's frames (the gap estimate counts the frames
    # such a gap would hold: a stall of betamu-linux, whose frames may only have
    # come late).
    why = []
    if not (agree >= kAgreeWarnBelow):
        why.append(f"live and replay disagree for {100.0 - agree:.1f} % of the live frames")
    if machine_counter or machine_gap or machine_never:
        why.append(f"betamu-linux counted {machine_counter + machine_gap} frames lost that the replay did not "
                   f"({machine_counter} by the alive counters, {machine_gap} estimated from gaps over 100 ms: "
                   f"a stall) and {machine_never} never reached it")
    if why:
        extra = ""
        if a.stats and m and o:
            extra = (f" (betamu-linux: wake-up latency p99 {m.group(2)} us, max {m.group(3)} us, "
                     f"{o.group(1)} overruns)")
        print(f"demo: WARNING: the machine disturbed the live run: {'; '.join(why)}{extra}. The "
              f"replay's errors are the firmware's (deterministic); rerun on an idle machine to "
              f"compare live with it.")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams["svg.hashsalt"] = "betamu"

    fig, ax = plt.subplots(figsize=(11, 4.5))
    ax.plot(truth["t"] - t0, np.degrees(truth["beta"]), "k-", lw=1.5, label="truth")
    lv = np.where(live["beta_valid"] > 0.5, np.degrees(live["beta"]), np.nan)
    ax.plot(live["t"] - t0, lv, "C0-", lw=1.2, label="betamu-linux (nonlinear observer)")
    rv = np.where(rep["beta_valid"] > 0.5, np.degrees(rep["beta"]), np.nan)
    ax.plot(rep["t"] - t0, rv, "C1:", lw=1.2, label="betamu-replay (same observer, same log)")
    lb = np.where(rep["beta_linear_valid"] > 0.5, np.degrees(rep["beta_linear"]), np.nan)
    ax.plot(rep["t"] - t0, lb, "C3--", lw=1.0, label="linear baseline (betamu-replay)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("body slip angle beta [deg]")
    ax.set_title(f"beta: {a.title}" if a.title else "beta")
    ax.grid(True, alpha=0.3)
    legend_outside(ax)
    fig.tight_layout()
    beta_png = f"{a.out}/beta.png"
    save(fig, beta_png)

    fig, ax = plt.subplots(figsize=(11, 4.5))
    lt0 = live["t"] - t0
    top = max(float(np.nanmax(truth["mu"])), float(np.nanmax(live["mu"]))) + 0.4
    if "mu_uncertainty" in live:
        # MuUncertainty is 2.0 while nothing but the default is known: the band is clipped to the axes.
        ax.fill_between(lt0, np.clip(live["mu"] - live["mu_uncertainty"], 0.0, top),
                        np.clip(live["mu"] + live["mu_uncertainty"], 0.0, top), color="C0", alpha=0.15,
                        lw=0, label="RoadFriction +- MuUncertainty (live)")
    ax.plot(truth["t"] - t0, truth["mu"], "k-", lw=1.5, label="road mu (truth)")
    ax.plot(lt0, live["mu"], "C0-", lw=1.2, label="RoadFriction (betamu-linux)")
    ax.plot(rep["t"] - t0, rep["mu"], "C1:", lw=1.2, label="RoadFriction (betamu-replay)")
    if "mu_lower_bound" in live:
        ax.plot(lt0, live["mu_lower_bound"], "C4--", lw=1.0, label="MuLowerBound (live)")
    ident = np.where(live["mu_identified"] > 0.5, live["mu"], np.nan)
    ax.plot(lt0, ident, "C2-", lw=3, alpha=0.5, label="MuIdentified = 1")
    ax.set_ylim(0.0, top)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("road friction mu [1]")
    ax.set_title(f"mu: {a.title}" if a.title else "mu")
    ax.grid(True, alpha=0.3)
    legend_outside(ax)
    fig.tight_layout()
    mu_png = f"{a.out}/mu.png"
    save(fig, mu_png)
    print(f"demo: plots written: {beta_png} {mu_png} (and .svg beside each)")


if __name__ == "__main__":
    main()
