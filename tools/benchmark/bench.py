"""tools/bench's measurements (see tools/bench for the modes; docs/performance.md).

Instruction counts: callgrind's "Collected" total of `betamu-bench --count
KERNEL 2N` minus that of N, divided by N (start-up and warm-up cancel).
Wall time: Google Benchmark's real time per iteration (ns), this machine.
The minimum of each kernel: tools/benchmark/minimum.toml (counted operations
plus measured libm costs; the I/O paths: a hand-written reference kernel).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
MIN_FILE = os.path.join(HERE, "minimum.toml")
BUDGET_FILE = os.path.join(HERE, "budgets.toml")
BUDGET_MARGIN = 1.05  # a regression guard: today's count + 5 %

# kernel -> (N for the callgrind difference, toggle-collect pattern or None)
STEP_N = 1000
KERNELS = {
    "step_default": STEP_N, "step_paper": STEP_N, "step_linear": STEP_N,
    "step_traction": STEP_N, "step_hostile": STEP_N, "tick": STEP_N,
    "decode": 20000, "ref_decode": 20000, "encode": 20000, "ref_encode": 20000,
    "logline": 20000, "ref_logline": 20000,
    "libm_none": 20000, "atanf": 20000, "sinf": 20000, "cosf": 20000, "tanf": 20000,
    "sqrtf": 20000, "expf": 20000,
}
LIBM = ["atanf", "sinf", "cosf", "tanf", "sqrtf", "expf"]


def callgrind_total(cmd, out_file="/dev/null"):
    r = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out_file] + cmd,
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("tools/bench: %s failed:\n%s" % (" ".join(cmd), r.stderr[-2000:]))
    m = re.search(r"Collected : (\d+)", r.stderr)
    if not m:
        sys.exit("tools/bench: no callgrind total for %s" % " ".join(cmd))
    return int(m.group(1))


def count(bin_dir, kernel, n=None):
    n = n or KERNELS[kernel]
    exe = os.path.join(bin_dir, "betamu-bench")
    a = callgrind_total([exe, "--count", kernel, str(2 * n)])
    b = callgrind_total([exe, "--count", kernel, str(n)])
    return (a - b) / n


def google(bin_dir):
    exe = os.path.join(bin_dir, "betamu-bench")
    r = subprocess.run([exe, "--benchmark_format=json", "--benchmark_min_time=0.2"],
                       capture_output=True, text=True, check=True)
    data = json.loads(r.stdout)
    ns = {}
    for b in data["benchmarks"]:
        scale = {"ns": 1.0, "us": 1e3, "ms": 1e6}[b["time_unit"]]
        ns[b["name"]] = b["real_time"] * scale
    return ns


def load_minimum(ref_ir):
    """(committed libm costs, {kernel: (as built, method)}) from minimum.toml."""
    with open(MIN_FILE, "rb") as f:
        m = tomllib.load(f)
    committed = m["libm"]
    kernels = m["kernel"]

    def total(name, which):
        spec = kernels[name]
        t = total(spec["include"], which) if "include" in spec else 0.0
        for it in spec["items"]:
            one = it.get("ops", 0) + sum(it.get(fn, 0) * committed[fn] for fn in LIBM)
            one += sum(it.get(r, 0) * ref_ir[r] for r in ("ref_decode", "ref_encode", "ref_logline"))
            t += one * it.get(which, 1)
        return t

    return committed, {k: (total(k, "times_built"), total(k, "times_method")) for k in kernels}


def read_budgets():
    with open(BUDGET_FILE, "rb") as f:
        return tomllib.load(f)


# ---- replay -----------------------------------------------------------------

LINE = re.compile(r"^\((\d+)\.(\d{6})\)(.*)$")


def read_log(path):
    recs = []
    with open(path) as f:
        for line in f:
            m = LINE.match(line)
            if m:
                recs.append((int(m.group(1)) * 1000000 + int(m.group(2)), m.group(3)))
    return recs


def write_copies(recs, copies, path):
    """copies of the log back to back, each shifted by its span + 10 ms."""
    t0, t1 = recs[0][0], recs[-1][0]
    shift = t1 - t0 + 10000
    with open(path, "w") as f:
        for k in range(copies):
            d = k * shift
            f.writelines("(%d.%06d)%s\n" % ((t + d) // 1000000, (t + d) % 1000000, rest) for t, rest in recs)
    return shift


# The replay tick's parts (docs/performance.md, "Replay reader and writer"):
# inclusive callgrind costs of these functions (regular expressions on the
# demangled names). "reader": every record read, both passes (through the
# spool); "source": the control task's frame source (its reads included);
# "writer": the --output candump lines.
SPLIT = {
    "reader": r"^betamu::replay::SpooledSource::next\(",
    "tick": r"^betamu::task::ControlTask::tick\(",
    "source": r"^betamu::replay::\(anonymous namespace\)::StreamSource::next\(",
    "estimator": r"^betamu::core::Estimator::step\(",
    "writer": r"WriteSink::on_tick\(",
}


def inclusive(path):
    """{function: inclusive instructions} of a callgrind output file."""
    r = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", path],
                       capture_output=True, text=True)
    d = {}
    for line in r.stdout.splitlines():
        m = re.match(r"\s*([\d,]+) \([^)]*\)\s+(?:\?\?\?|[^:]*):(.*?) \[", line)
        if m:
            d[m.group(2)] = d.get(m.group(2), 0) + int(m.group(1).replace(",", ""))
    return d


def replay_split(cg1, cg3, ticks):
    """Per added tick: reader, task (ControlTask::tick without its frame
    source's reads), estimator, writer and the rest; None without
    callgrind_annotate."""
    try:
        a, b = inclusive(cg1), inclusive(cg3)
    except OSError:
        return None

    pats = dict(SPLIT)

    def per(key):
        pat = re.compile(pats[key])
        return (sum(v for k, v in b.items() if pat.search(k)) -
                sum(v for k, v in a.items() if pat.search(k))) / ticks

    parts = {k: per(k) for k in SPLIT}
    if parts["reader"] == 0:  # a replay without the spool (a build before it): the log reader
        pats["reader"] = r"^betamu::canlog::LogReader::next\("
        parts["reader"] = per("reader")
    return {"reader": parts["reader"], "task": parts["tick"] - parts["source"],
            "estimator": parts["estimator"], "writer": parts["writer"]}


def replay_cmd(bin_dir, root, log, output):
    return [os.path.join(bin_dir, "betamu-replay"), log, "--vehicle",
            os.path.join(root, "config/vehicles/compact-4wm-ev.toml"), "--output", output]


def replay_figures(bin_dir, root, out, full):
    log1 = os.path.join(out, "fig5.log")
    subprocess.run([os.path.join(bin_dir, "betamu-sim"), "fig5_const_steer_accel", "--log", log1],
                   check=True, capture_output=True)
    recs = read_log(log1)
    log3 = os.path.join(out, "fig5x3.log")
    shift = write_copies(recs, 3, log3)
    added_ticks = 2 * shift / 10000.0
    sink = os.path.join(out, "replay-out.log")
    cg1, cg3 = os.path.join(out, "replay-1x.callgrind"), os.path.join(out, "replay-3x.callgrind")
    i1 = callgrind_total(replay_cmd(bin_dir, root, log1, sink), cg1)
    i3 = callgrind_total(replay_cmd(bin_dir, root, log3, sink), cg3)
    res = {"log_s": shift / 1e6, "frames": len(recs), "instr_per_tick": (i3 - i1) / added_ticks}
    split = replay_split(cg1, cg3, added_ticks)
    if split:
        split["rest"] = res["instr_per_tick"] - split["reader"] - split["task"] - split["writer"]
        res["split"] = split
    if not full:
        return res

    def wall(log, reps):
        best = None
        for _ in range(reps):
            t = time.perf_counter()
            subprocess.run(replay_cmd(bin_dir, root, log, sink), check=True, capture_output=True)
            dt = time.perf_counter() - t
            best = dt if best is None or dt < best else best
        return best

    w1, w3 = wall(log1, 5), wall(log3, 5)
    res["ns_per_tick"] = (w3 - w1) / added_ticks * 1e9
    per_copy = shift / 1e6
    hour = os.path.join(out, "fig5-1h.log")
    ten = os.path.join(out, "fig5-10min.log")
    write_copies(recs, int(round(3600.0 / per_copy)), hour)
    write_copies(recs, int(round(600.0 / per_copy)), ten)
    n_hour = int(round(3600.0 / per_copy))
    res["hour_s"] = n_hour * per_copy
    res["hour_wall_s"] = wall(hour, 3)
    res["hour_x_real_time"] = res["hour_s"] / res["hour_wall_s"]
    res["hour_frames"] = n_hour * len(recs)

    def rss_kb(log):
        r = subprocess.run(["/usr/bin/time", "-v"] + replay_cmd(bin_dir, root, log, sink),
                           capture_output=True, text=True, check=True)
        return int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", r.stderr).group(1))

    res["rss_10min_kb"] = rss_kb(ten)
    res["rss_1h_kb"] = rss_kb(hour)
    for p in (hour, ten, log3):
        os.remove(p)
    return res


SHIM_SECS = 5  # seconds of the fig5 log canplayer plays (about 700 ticks with start and stop)
SHIM_RUNS = 2  # runs of shim-syscalls.sh: the execution time varies with the machine's load


def shim_figures(bin_dir, out):
    """betamu-linux over the vcan shim (tools/benchmark/shim-syscalls.sh): system
    calls per tick (strace -c -f) and the execution time per tick it prints
    (median, p99; a run without strace). None when a tool is missing."""
    lib = os.path.join(os.path.dirname(bin_dir), "lib", "libvcanshim.so")
    need = [os.path.join(bin_dir, "betamu-linux"), os.path.join(bin_dir, "betamu-sim"), lib]
    if any(not os.path.exists(p) for p in need) or any(
            subprocess.run(["sh", "-c", "command -v " + t], capture_output=True).returncode != 0
            for t in ("strace", "canplayer")):
        return None
    runs = []
    for i in range(SHIM_RUNS):
        d = os.path.join(out, "shim%d" % (i + 1))
        env = dict(os.environ, BETAMU_BIN=bin_dir)
        r = subprocess.run([os.path.join(HERE, "shim-syscalls.sh"), lib, d, str(SHIM_SECS)],
                           capture_output=True, text=True, env=env)
        if r.returncode != 0:
            sys.exit("tools/bench: shim-syscalls.sh failed:\n%s" % (r.stdout + r.stderr)[-2000:])
        with open(os.path.join(d, "stats-strace.txt")) as f:
            cycles = int(re.search(r"^  cycles: (\d+)", f.read(), re.M).group(1))
        calls = {}
        with open(os.path.join(d, "strace.txt")) as f:
            for line in f:  # % time, seconds, usecs/call, calls, [errors], syscall
                w = line.split()
                if len(w) >= 5 and re.match(r"^[0-9.]+$", w[0]) and w[-1] != "total":
                    calls[w[-1]] = int(w[3])
        with open(os.path.join(d, "stats.txt")) as f:
            m = re.search(r"per tick median (\d+) us, p99 (\d+) us", f.read())
        run = {"cycles": cycles, "per_tick": {k: v / cycles for k, v in calls.items()},
               "exec_median_us": int(m.group(1)), "exec_p99_us": int(m.group(2))}
        # the tick's own calls: everything betamu-linux makes in its loop (start-up
        # and exit calls are a few hundred over the run: under 0.5 per tick)
        run["all_per_tick"] = sum(calls.values()) / cycles
        runs.append(run)
    return runs


def shim_table(runs):
    L = ["| betamu-linux over the shim | SO_MEMINFO (getsockopt) per tick | recvmsg per tick "
         "| sendto per tick | all system calls per tick | execution per tick, median / p99 |",
         "|---|---:|---:|---:|---:|---:|"]
    for i, r in enumerate(runs):
        t = r["per_tick"]
        L.append("| run %d (%d ticks) | %.2f | %.2f | %.2f | %.2f | %d / %d us |"
                 % (i + 1, r["cycles"], t.get("getsockopt", 0.0), t.get("recvmsg", 0.0),
                    t.get("sendto", 0.0), r["all_per_tick"], r["exec_median_us"], r["exec_p99_us"]))
    return "\n".join(L) + "\n"


def replay_table(rep, per_tick):
    L = ["| replay, fig5 log concatenated | value |", "|---|---:|"]
    if per_tick:
        L.append("| instructions per 10 ms tick (3x minus 1x copy, callgrind) | %.0f |" % rep["instr_per_tick"])
        L.append("| ns per 10 ms tick (3x minus 1x copy, best of 5) | %.0f |" % rep["ns_per_tick"])
    sp = rep.get("split")
    if sp:
        L.append("| ... reader, both passes (instructions per tick) | %.0f |" % sp["reader"])
        L.append("| ... control task (ControlTask::tick without its frame reads) | %.0f |" % sp["task"])
        L.append("| ... ... of which Estimator::step | %.0f |" % sp["estimator"])
        L.append("| ... writer (--output candump lines) | %.0f |" % sp["writer"])
        L.append("| ... rest (replay loop, dispatch) | %.0f |" % sp["rest"])
    L.append("| one-hour log: %.0f s, %d frames: wall time, best of 3 | %.3f s |"
             % (rep["hour_s"], rep["hour_frames"], rep["hour_wall_s"]))
    L.append("| x real time | %.0f |" % rep["hour_x_real_time"])
    L.append("| frames per second | %.0f |" % (rep["hour_frames"] / rep["hour_wall_s"]))
    L.append("| peak RSS, ten-minute log | %.1f MB |" % (rep["rss_10min_kb"] / 1024.0))
    L.append("| peak RSS, one-hour log | %.1f MB (%.2fx) |"
             % (rep["rss_1h_kb"] / 1024.0, rep["rss_1h_kb"] / rep["rss_10min_kb"]))
    return "\n".join(L) + "\n"


# ---- main -------------------------------------------------------------------

ROWS = [
    ("step_default", "estimation step, default (nonlinear, decoupled gain), corner + traction"),
    ("step_paper", "estimation step, paper gain"),
    ("step_linear", "estimation step, linear model"),
    ("step_traction", "estimation step, straight traction (longitudinal mu on 4 wheels)"),
    ("step_hostile", "estimation step, hostile inputs (random over the CAN ranges, flags flipping)"),
    ("tick", "control-task tick (6 input frames, receive checks, alignment, step, 3 frames out)"),
    ("decode", "frame decode with its receive check (IMU)"),
    ("encode", "frame encode (BETA_MU)"),
    ("logline", "log reader, one candump -L line"),
]
REF = {"decode": "ref_decode", "encode": "ref_encode", "logline": "ref_logline"}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mode", default="full")
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--root", required=True)
    a = ap.parse_args()

    if a.mode == "replay":
        rep = replay_figures(a.bin, a.root, a.out, True)
        text = replay_table(rep, per_tick=True)
        with open(os.path.join(a.out, "replay.md"), "w") as f:
            f.write(text)
        with open(os.path.join(a.out, "replay.json"), "w") as f:
            json.dump(rep, f, indent=1)
        sys.stdout.write(text)
        return 0

    if a.mode == "shim":
        runs = shim_figures(a.bin, a.out)
        if runs is None:
            sys.exit("tools/bench: --shim needs betamu-linux, betamu-sim, libvcanshim.so, strace and canplayer")
        text = shim_table(runs)
        with open(os.path.join(a.out, "shim.md"), "w") as f:
            f.write(text)
        sys.stdout.write(text)
        return 0

    if a.mode in ("check", "update"):
        c = count(a.bin, "step_default")
        if a.mode == "update":
            with open(BUDGET_FILE, "w") as f:
                f.write("# Instruction budgets (callgrind, host-release build), asserted by the\n"
                        "# ctest bench_step_budget. Regenerate with tools/bench --update-budgets\n"
                        "# (today's count + 5 %%) in a commit of its own.\n"
                        "[budget]\nstep_default = %d  # measured %.0f\n" % (int(c * BUDGET_MARGIN + 0.5), c))
            print("step_default: %.0f instructions, budget %d" % (c, int(c * BUDGET_MARGIN + 0.5)))
            return 0
        budget = read_budgets()["budget"]["step_default"]
        print("step_default: %.0f instructions per Estimator::step, budget %d" % (c, budget))
        if c > budget:
            print("FAIL: over budget (tools/bench --update-budgets after a deliberate change)")
            return 1
        return 0

    ir = {k: count(a.bin, k) for k in KERNELS}
    libm_cost = {fn: ir[fn] - ir["libm_none"] for fn in LIBM}
    committed, mins = load_minimum(ir)
    minimum = {k: v[0] for k, v in mins.items()}
    method = {k: v[1] for k, v in mins.items()}
    for k, ref in REF.items():
        minimum[k] = method[k] = ir[ref]
    ns = google(a.bin) if a.mode == "full" else {}
    rep = replay_figures(a.bin, a.root, a.out, a.mode == "full")
    # replay per tick: the tick's minimum plus six log lines (reference parser)
    # and formatting three (the reference encoder stands in for the formatter)
    minimum["replay"] = minimum["tick"] + 6 * ir["ref_logline"] + 3 * ir["ref_encode"]
    method["replay"] = method["tick"] + 6 * ir["ref_logline"] + 3 * ir["ref_encode"]
    ir["replay"] = rep["instr_per_tick"]
    if "ns_per_tick" in rep:
        ns["replay"] = rep["ns_per_tick"]

    L = []
    L.append("| kernel | instructions | ns | minimum, as built | ratio | minimum, method | ratio |")
    L.append("|---|---:|---:|---:|---:|---:|---:|")
    rows = ROWS + [("replay", "replay per 10 ms tick (3x minus 1x fig5 log)")]
    for k, desc in rows:
        n = "%.0f" % ns[k] if k in ns else "-"
        mn, me = minimum[k], method[k]
        L.append("| %s (`%s`) | %.0f | %s | %.0f | %.1f | %.0f | %.1f |"
                 % (desc, k, ir[k], n, mn, ir[k] / mn, me, ir[k] / me))
    L.append("")
    L.append("| libm call | measured now (instructions) | committed in minimum.toml |")
    L.append("|---|---:|---:|")
    for fn in LIBM:
        L.append("| %s | %.1f | %s |" % (fn, libm_cost[fn], committed[fn]))
    L.append("")
    L.append("| reference kernel | instructions |")
    L.append("|---|---:|")
    for ref in ("ref_decode", "ref_encode", "ref_logline"):
        L.append("| %s | %.1f |" % (ref, ir[ref]))
    if "hour_wall_s" in rep:
        L.append("")
        L.append(replay_table(rep, per_tick=False).rstrip("\n"))
    shim = shim_figures(a.bin, a.out) if a.mode == "full" else None
    if shim is not None:
        L.append("")
        L.append(shim_table(shim).rstrip("\n"))
    budgets = read_budgets()["budget"]
    L.append("")
    L.append("Budget (asserted by ctest bench_step_budget): step_default <= %d instructions."
             % budgets["step_default"])
    text = "\n".join(L) + "\n"
    with open(os.path.join(a.out, "results.md"), "w") as f:
        f.write(text)
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump({"instructions": ir, "ns": ns, "minimum": minimum, "libm": libm_cost, "replay": rep,
                   "shim": shim}, f,
                  indent=1)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
