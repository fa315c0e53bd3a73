#!/usr/bin/env python3
"""Checks one live run of the chain canplayer -> vcan shim -> betamu-linux ->
candump -L against betamu-replay of the same log (docs/observer.md, "Tick phase"). Standard library
only (runs on Debian's python3 without numpy).

    live_vs_replay.py --live LIVE.csv --recording LIVE.log --replay REPLAY.csv
                      --played N --stats LINUX-STATS.txt [--period-ms 10]
                      [--replay-log REPLAY.log]

LIVE.log is the candump -L recording, LIVE.csv betamu-decode's CSV of it
(times moved onto the played log's clock with --align-to), REPLAY.csv
betamu-replay --csv of the played log. Checks, each printed with its numbers,
exit 1 when one fails:
  - every live BETA_MU was followed by its OBSERVER_STATE and then its
    FRICTION_DETAIL (complete column) with right CRCs (crc_ok column), and
    the recording holds as many 0x201 and 0x203 frames as 0x200 frames;
  - BETAMU_INFO (0x202): after the first tick's frames and then once a second
    of tick time, i.e. every 1000 / period-ms BETA_MU frames (fewer only by
    the deadlines betamu-linux reports missed), each with its CRC, carrying
    the low 24 bits of the configuration hash betamu-linux printed, and bytes
    0..5 (version, hash) equal to the replay's 0x202 (--replay-log);
  - live ticks cover the played log (at least 95 % of its periods);
  - no frame lost: betamu-linux accepted every played frame, rejected none;
  - beta of each live frame within 0.05 deg of the replay frame nearest in
    time, or within the replay's change over one period, whichever is larger
    (+ half a CAN step, 0.5e-4 rad), for at least 99 % of the frames;
  - the same BetaValid decision except within 20 ms of a replay transition;
  - the same LowerBoundValid (0x203) likewise.
The live ticks fall at another phase than the replay's: each live frame is
compared with the replay tick nearest in time.

A real-time run on a shared machine can be disturbed: canplayer or
betamu-linux not scheduled for tens of ms. Then live and replay did not see
the same input and need not agree. Disturbances are found in the run itself
-- a gap of more than 25 ms between two frames of one input identifier or
between two published BETA_MU frames in the recording, or a published frame
with FaultCode 7 (overrun) or Degraded (an input stale) -- and the live frames
from 20 ms before to 500 ms after each are left out of the two comparisons
(counted and printed). At least half of the frames must remain; exit status 3
says that too few did (the run proves nothing: run it again). Exit status 3
also when the beta agreement, or input frames lost (none rejected), are the
only failed checks of a run that had disturbances (the nonlinear observer's mu
state can carry them past 500 ms; a stalled betamu-linux loses frames to the
shim's queue); a run without disturbances must agree and lose nothing."""
import argparse
import bisect
import csv
import math
import re
import sys


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        sys.exit(f"{path}: no rows")
    header = rows[0]
    out = {name: [] for name in header}
    for row in rows[1:]:
        for name, cell in zip(header, row):
            out[name].append(float(cell) if cell != "" else math.nan)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--live", required=True)
    ap.add_argument("--recording", required=True, help="the candump -L recording")
    ap.add_argument("--replay", required=True)
    ap.add_argument("--played", type=int, required=True, help="frames in the played log")
    ap.add_argument("--stats", required=True, help="betamu-linux's statistics (stdout)")
    ap.add_argument("--period-ms", type=float, default=10.0)
    ap.add_argument("--replay-log", help="betamu-replay's published frames (candump -L)")
    a = ap.parse_args()
    period = a.period_ms / 1000.0
    live = read_csv(a.live)
    rep = read_csv(a.replay)
    failures = []

    def check(ok, text):
        print(("ok   " if ok else "FAIL ") + text)
        if not ok:
            failures.append(text)

    # Frames betamu-linux published: CRCs, and OBSERVER_STATE then
    # FRICTION_DETAIL after every BETA_MU.
    n_live = len(live["t"])
    bad = sum(1 for c in live["crc_ok"] if c != 1.0)
    check(bad == 0, f"{n_live} live ticks, {bad} with a bad CRC")
    incomplete = sum(1 for c in live["complete"] if c != 1.0)
    check(incomplete == 0,
          f"{n_live} live ticks, {incomplete} without OBSERVER_STATE then FRICTION_DETAIL")
    per_id = {}
    with open(a.recording) as f:
        for line in f:
            m = re.match(r"^\(\d+\.\d+\) \S+ (20[0-3])#", line)
            if m:
                per_id[m.group(1)] = per_id.get(m.group(1), 0) + 1
    n200, n201, n203 = (per_id.get(k, 0) for k in ("200", "201", "203"))
    check(n200 > 0 and n201 == n200 and n203 == n200,
          f"recorded frames per published ID: 0x200 {n200}, 0x201 {n201}, 0x203 {n203}")

    # BETAMU_INFO: where it falls among the BETA_MU frames, its CRC and content.
    stats_text = open(a.stats).read()
    m = re.search(r"missed deadlines (\d+)", stats_text)
    missed = int(m.group(1)) if m else 0
    m = re.search(r"configuration hash FNV-1a-64 0x([0-9a-f]{16})", stats_text)
    linux_hash24 = int(m.group(1), 16) & 0xFFFFFF if m else None
    every = round(1000.0 / a.period_ms)
    info_at, info_data, beta_mu_seen = [], [], 0
    with open(a.recording) as f:
        for line in f:
            m = re.match(r"^\(\d+\.\d+\) \S+ (20[0-3])#([0-9A-F]*)", line)
            if not m:
                continue
            if m.group(1) == "200":
                beta_mu_seen += 1
            elif m.group(1) == "202":
                info_at.append(beta_mu_seen)
                info_data.append(bytes.fromhex(m.group(2)))
    intervals = [b - a_ for a_, b in zip(info_at, info_at[1:])]
    ok_spacing = (bool(info_at) and info_at[0] == 1 and
                  all(every - missed <= d <= every for d in intervals) and
                  (missed > 0 or all(d == every for d in intervals)) and
                  n200 - info_at[-1] < every)
    check(ok_spacing,
          f"{len(info_at)} BETAMU_INFO frames, the first after BETA_MU frame {info_at[:1]}, then "
          f"every {sorted(set(intervals))} BETA_MU frames (want {every}; missed deadlines {missed})")

    def crc8(ident, data):
        crc = 0xFF
        for b in bytes([ident & 0xFF, ident >> 8]) + data[:7]:
            crc ^= b
            for _ in range(8):
                crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        return crc ^ 0xFF

    good = [d for d in info_data if len(d) == 8 and crc8(0x202, d) == d[7]]
    hashes = sorted({int.from_bytes(d[3:6], "little") for d in info_data if len(d) == 8})
    versions = sorted({tuple(d[0:3]) for d in info_data if len(d) == 8})
    check(len(good) == len(info_data) and hashes == [linux_hash24] and len(versions) == 1,
          f"BETAMU_INFO: {len(good)} of {len(info_data)} with a good CRC; configuration hash "
          f"(low 24 bits) {[hex(h) for h in hashes]}, betamu-linux printed "
          f"{hex(linux_hash24) if linux_hash24 is not None else None}; software "
          f"{['.'.join(map(str, v)) for v in versions]}")
    if a.replay_log:
        replay_info = set()
        with open(a.replay_log) as f:
            for line in f:
                m = re.match(r"^\(\d+\.\d+\) \S+ 202#([0-9A-F]{16})", line)
                if m:
                    replay_info.add(bytes.fromhex(m.group(1))[0:6])
        live_info = {d[0:6] for d in info_data}
        check(len(replay_info) == 1 and live_info == replay_info,
              f"BETAMU_INFO bytes 0..5 live {sorted(x.hex() for x in live_info)}, replay "
              f"{sorted(x.hex() for x in replay_info)}")

    rt = rep["t"]
    t_first, t_last = rt[0], rt[-1]
    inside = [i for i, t in enumerate(live["t"]) if t_first <= t <= t_last]
    expect = (t_last - t_first) / period
    check(len(inside) >= 0.95 * expect,
          f"{len(inside)} live ticks inside the played log, {expect:.0f} periods")

    # Frames lost on the way in: betamu-linux's per-ID table.
    text = open(a.stats).read()
    accepted = rejected = lost = lost_counter = lost_gap = 0
    for m in re.finditer(r"0x[0-9A-F]{3}: (\d+) (\d+) (\d+) \(crc \d+, counter \d+, dlc \d+, lost (\d+)"
                         r": counter-detected (\d+), gap-estimated (\d+)\)", text):
        accepted += int(m.group(1))
        rejected += int(m.group(2))
        lost += int(m.group(4))
        lost_counter += int(m.group(5))
        lost_gap += int(m.group(6))
    # (The receive checks' "lost" estimates frames from counter steps and
    # from gaps after a resynchronisation: a stalled sender shows there too.)
    check(accepted == a.played and rejected == 0,
          f"frames played {a.played}, accepted by betamu-linux {accepted}, rejected {rejected} "
          f"(receive checks' lost estimate {lost}: {lost_counter} counter-detected, "
          f"{lost_gap} gap-estimated)")
    m = re.search(r"median (\d+) us, p99 (\d+) us, max (\d+) us", text)
    if m:
        print(f"info wake-up latency median {m.group(1)} us, p99 {m.group(2)} us, max {m.group(3)} us")
    m = re.search(r"overruns: (\d+)", text)
    if m:
        print(f"info overruns {m.group(1)}")

    def nearest_replay(t):
        k = min(max(bisect.bisect_left(rt, t), 1), len(rt) - 1)
        return k - 1 if abs(t - rt[k - 1]) <= abs(rt[k] - t) else k

    # Disturbed stretches of the run (see the top).
    events = []
    frame_re = re.compile(r"^\((\d+\.\d+)\) \S+ ([0-9A-F]{3})#")
    last_seen = {}
    first_beta_mu_log = None
    with open(a.recording) as f:
        for line in f:
            m = frame_re.match(line)
            if not m:
                continue
            t, ident = float(m.group(1)), m.group(2)
            if ident == "200" and first_beta_mu_log is None:
                first_beta_mu_log = t
            if ident == "202":
                continue  # BETAMU_INFO is sent once a second: its gaps are its period
            if ident in last_seen and t - last_seen[ident] > 0.025:
                events.append((last_seen[ident], t))
            last_seen[ident] = t
    offset = live["t"][0] - first_beta_mu_log if first_beta_mu_log is not None else 0.0
    events = [(b0 + offset, b1 + offset) for b0, b1 in events]
    for i in inside:
        r = nearest_replay(live["t"][i])
        live_bad = live["fault_code"][i] == 7.0 or live["degraded"][i] == 1.0
        replay_bad = rep["fault_code"][r] == 7.0 or rep["degraded"][r] == 1.0
        if live_bad and not replay_bad:
            events.append((live["t"][i], live["t"][i]))
    events.sort()
    print(f"info {len(events)} disturbances (gaps > 25 ms, overruns, stale inputs) in the run")

    def disturbed(t):
        j = bisect.bisect_right(events, (t + 0.020, math.inf))
        # any event [e0, e1] with e0 <= t + 20 ms and e1 >= t - 500 ms
        return any(events[q][1] >= t - 0.500 for q in range(max(0, j - 64), j))

    calm = [i for i in inside if not disturbed(live["t"][i])]
    print(f"info {len(inside) - len(calm)} of {len(inside)} live frames inside the log left out "
          f"as disturbed")
    if 2 * len(calm) < len(inside):
        print("live_vs_replay: the run was disturbed too much to compare (machine overloaded?); "
              "run it again")
        return 3
    inside = calm

    # Beta: each live frame against the replay tick nearest in time.
    agree = 0
    worst = 0.0
    transitions = [rt[k] for k in range(1, len(rt)) if rep["beta_valid"][k] != rep["beta_valid"][k - 1]]
    valid_total = valid_same = 0
    for i in inside:
        t = live["t"][i]
        k = min(max(bisect.bisect_left(rt, t), 1), len(rt) - 1)
        near = k - 1 if abs(t - rt[k - 1]) <= abs(rt[k] - t) else k
        d = abs(live["beta"][i] - rep["beta"][near])
        step = abs(rep["beta"][k] - rep["beta"][k - 1])
        tol = max(math.radians(0.05), step) + 0.5e-4
        if d <= tol:
            agree += 1
        worst = max(worst, d)
        j = bisect.bisect_left(transitions, t)
        close = any(abs(transitions[q] - t) <= 0.020 for q in (j - 1, j) if 0 <= q < len(transitions))
        if not close:
            valid_total += 1
            valid_same += live["beta_valid"][i] == rep["beta_valid"][near]
    share = 100.0 * agree / max(1, len(inside))
    check(share >= 99.0,
          f"beta agrees with the nearest replay tick for {share:.2f} % of {len(inside)} live frames "
          f"(need 99 %); largest difference {math.degrees(worst):.4f} deg")
    vshare = 100.0 * valid_same / max(1, valid_total)
    check(valid_same == valid_total,
          f"BetaValid the same for {valid_same} of {valid_total} frames outside 20 ms of its "
          f"{len(transitions)} transitions ({vshare:.2f} %)")
    # FRICTION_DETAIL: LowerBoundValid the same outside 20 ms of a replay
    # transition; MuLowerBound's largest difference printed.
    lb_transitions = [rt[k] for k in range(1, len(rt))
                      if rep["lower_bound_valid"][k] != rep["lower_bound_valid"][k - 1]]
    lb_total = lb_same = 0
    lb_worst = 0.0
    for i in inside:
        t = live["t"][i]
        near = nearest_replay(t)
        lb_worst = max(lb_worst, abs(live["mu_lower_bound"][i] - rep["mu_lower_bound"][near]))
        j = bisect.bisect_left(lb_transitions, t)
        if any(abs(lb_transitions[q] - t) <= 0.020 for q in (j - 1, j) if 0 <= q < len(lb_transitions)):
            continue
        lb_total += 1
        lb_same += live["lower_bound_valid"][i] == rep["lower_bound_valid"][near]
    check(lb_same == lb_total,
          f"LowerBoundValid the same for {lb_same} of {lb_total} frames outside 20 ms of its "
          f"{len(lb_transitions)} transitions")
    print(f"info MuLowerBound: largest live - replay difference {lb_worst:.4f}")
    # Only the beta agreement failed, in a run with disturbances: the inputs
    # differed, and the nonlinear observer's mu (a held, integrated state)
    # can carry that for longer than the 500 ms left out (seen: a 29 ms gap
    # at 18.2 s moved mu by 0.044 and beta by 0.07 deg at 25.6 s on fig5).
    # Such a run proves nothing either way: run it again (exit status 3). A
    # run without disturbances must agree.
    # Input frames lost on the way in (none rejected) in a run with
    # disturbances: the shim has no back-pressure, and a betamu-linux that the
    # machine did not schedule for tens of ms finds its receive queue
    # overflowed (counted as rx overruns). Live then did not see the replay's
    # inputs either: the same verdict, run it again. Without disturbances a
    # lost frame fails the test.
    explained = [f for f in failures if f.startswith("beta agrees") or
                 (f.startswith("frames played") and rejected == 0)]
    if events and failures and len(explained) == len(failures):
        print("live_vs_replay: inputs lost or beta disagrees in a disturbed run; run it again")
        return 3
    if failures:
        print(f"live_vs_replay: {len(failures)} check(s) failed")
        return 1
    print("live_vs_replay: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
