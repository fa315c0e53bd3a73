#!/bin/sh
# Batch replay (docs/batch.md): 20 logs through betamu-batch --jobs 2 give the
# same per-log outputs as 20 single betamu-replay runs, and so does the
# documented GNU parallel command (and, where python3-dask is installed, the
# Dask script) over the same 20 logs: frames (.log) and ticks (.csv) byte for
# byte, the summaries equal apart from the log path. Also: a failing log does
# not stop the others and makes the batch exit 1; two logs with the same name
# are refused before anything runs.
#   batch.sh BINDIR SOURCEDIR parallel|dask
# "parallel": betamu-batch and GNU parallel; "dask": the Dask script only
# (exit 77, skipped, where python3-dask is not installed).
set -eu
export LC_ALL=C   # the glob's order is the summary.jsonl order the check expects
bin=$1
src=$2
mode=$3
if [ "$mode" = dask ] && ! /usr/bin/python3 -c 'import dask.bag' 2>/dev/null; then
  echo "skip: python3-dask is not installed (tools/debian-packages-full.txt)"; exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/betamu-batch.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
mkdir logs single

# 20 short logs: 5 scenarios x 4 seeds, 3 s each.
for s in fig4_lane_change fault_bad_crc fault_dropout mu_step_dry_wet sine_dwell_80kmh; do
  for seed in 1 2 3 4; do
    "$bin/betamu-sim" "$s" --seed "$seed" --duration 3 --log "logs/${s}_s$seed.log" >/dev/null
  done
done
[ "$(ls logs | wc -l)" -eq 20 ] || { echo "expected 20 logs"; exit 1; }

for l in logs/*.log; do
  n=$(basename "$l" .log)
  "$bin/betamu-replay" "$l" --output "single/$n.log" --csv "single/$n.csv" \
    --summary-json "single/$n.json" 2>/dev/null
done
[ "$(wc -l <single/fig4_lane_change_s1.log)" -gt 500 ] || { echo "FAIL: too few frames"; exit 1; }

compare() {  # compare DIR: DIR/NAME.{log,csv} as single/'s
  for l in logs/*.log; do
    n=$(basename "$l" .log)
    for ext in log csv; do
      cmp -s "single/$n.$ext" "$1/$n.$ext" || { echo "FAIL: $1/$n.$ext differs from the single run"; exit 1; }
    done
  done
  echo "ok: $1: 20 x .log and .csv identical to the single runs"
}

if [ "$mode" = dask ]; then
  /usr/bin/python3 "$src/tools/replay/scripts/dask_replay.py" --jobs 2 --replay "$bin/betamu-replay" \
    --csv dask logs/*.log
  compare dask
  for l in logs/*.log; do
    n=$(basename "$l" .log)
    cmp -s "single/$n.json" "dask/$n.json" || { echo "FAIL: dask/$n.json differs"; exit 1; }
  done
  echo "ok: dask: 20 summaries identical to the single runs'"
  exit 0
fi

command -v parallel >/dev/null || { echo "FAIL: GNU parallel is not installed (tools/debian-packages.txt)"; exit 1; }
"$bin/betamu-batch" --jobs 2 --out-dir batch --csv logs/*.log 2>batch.err

# The GNU parallel command of docs/batch.md (with the binary directory and --csv).
mkdir par
parallel -j 2 "$bin/betamu-replay" {} --output par/{/.}.log --csv par/{/.}.csv \
  --summary-json par/{/.}.json ::: logs/*.log 2>/dev/null

compare batch
compare par
# Summaries: batch's summary.jsonl (argument order, exit status 0) and
# parallel's NAME.json equal the single runs' apart from the log path.
/usr/bin/python3 - logs single batch/summary.jsonl par <<'PY'
import json, os, sys
logs_dir, single, jsonl, par = sys.argv[1:]
logs = sorted(os.listdir(logs_dir))
def strip(s):
    s = dict(s); s["log"] = dict(s["log"]); del s["log"]["path"]; return s
lines = [json.loads(l) for l in open(jsonl)]
assert len(lines) == 20, len(lines)
for log, line in zip(logs, lines):
    n = log[:-4]
    assert line["log"] == os.path.join(logs_dir, log), (line["log"], log)
    assert line["name"] == n and line["exit_status"] == 0 and line["stderr"] is None, line
    ref = strip(json.load(open(os.path.join(single, n + ".json"))))
    assert ref["ticks"] > 0
    assert strip(line["summary"]) == ref, n
    assert strip(json.load(open(os.path.join(par, n + ".json")))) == ref, n
print("ok: summaries of betamu-batch and parallel equal the single runs' (20)")
PY

# A failing log does not stop the others; the batch exits 1 and says which.
printf 'not a log\n' >bad.log
cp logs/fig4_lane_change_s1.log good.log
gzip -c logs/fault_bad_crc_s2.log >gz.log.gz
rc=0
"$bin/betamu-batch" --jobs 2 --out-dir mixed good.log bad.log gz.log.gz 2>mixed.err || rc=$?
[ "$rc" -eq 1 ] || { echo "FAIL: batch with a bad log exited $rc, not 1"; exit 1; }
cmp -s mixed/good.log single/fig4_lane_change_s1.log || { echo "FAIL: good log beside a bad one"; exit 1; }
cmp -s mixed/gz.log single/fault_bad_crc_s2.log || { echo "FAIL: gzip log (NAME without .log.gz)"; exit 1; }
[ ! -e mixed/bad.log ] || [ ! -s mixed/bad.log ] || { echo "FAIL: output for the bad log"; exit 1; }
/usr/bin/python3 - mixed/summary.jsonl <<'PY'
import json, sys
l = [json.loads(x) for x in open(sys.argv[1])]
assert [x["log"] for x in l] == ["good.log", "bad.log", "gz.log.gz"], l
assert [x["exit_status"] for x in l] == [0, 2, 0], [x["exit_status"] for x in l]
assert l[1]["summary"] is None and "bad.log" in l[1]["stderr"], l[1]
assert l[0]["summary"]["ticks"] > 0 and l[2]["summary"]["ticks"] > 0
print("ok: a failing log: exit status 2 in its line, the others replayed, batch exit 1")
PY

# Same NAME twice: refused, nothing run.
mkdir other && cp good.log other/good.log.gz
rc=0
"$bin/betamu-batch" --out-dir dup good.log other/good.log.gz 2>dup.err || rc=$?
[ "$rc" -eq 2 ] || { echo "FAIL: duplicate names exited $rc, not 2"; exit 1; }
grep -q 'both have the name good' dup.err || { echo "FAIL: message"; cat dup.err; exit 1; }
[ ! -e dup ] || { echo "FAIL: duplicate names: something ran"; exit 1; }
echo "ok: duplicate names refused before anything runs"

"$bin/betamu-batch" --version | grep -q '^betamu-batch ' || { echo "FAIL: --version"; exit 1; }
echo "ok: --version"
