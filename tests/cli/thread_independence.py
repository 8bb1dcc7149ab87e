#!/usr/bin/python3
"""Results do not depend on the thread count (issue 16): the smoke deposit and the smoke inject
cycle with run.threads = 1 and 2 give the same files bit for bit (packing.csv, series.csv;
levels.csv except its wall-time column; summary.json's steps and porosity); the inject cycle also
with the next mesh built in the background (remesh.background_lag = 150).
Usage: thread_independence.py FLUIDIZE_BIN SOURCE_DIR WORK_DIR
"""
import csv
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import check, fails, fresh_dir  # noqa: E402

fb, src, work = sys.argv[1:4]
fresh_dir(work)


def run(verb, scenario, threads, *sets, tag=""):
    out = os.path.join(work, "%s_%d%s" % (verb, threads, tag))
    args = [fb, verb, os.path.join(src, scenario), "--out", out, "--quiet", "--threads", str(threads)]
    for s in sets:
        args += ["--set", s]
    r = subprocess.run(args, capture_output=True, text=True)
    check(r.returncode == 0, "%s --threads %d: exit 0 (%s)" % (verb, threads, r.stderr[-300:]))
    return out


def same_bytes(a, b, name):
    check(open(os.path.join(a, name), "rb").read() == open(os.path.join(b, name), "rb").read(),
          "%s identical with 1 and 2 threads" % name)


d1 = run("deposit", "studies/deposit/smoke.toml", 1, "deposit.vtk_interval=0")
d2 = run("deposit", "studies/deposit/smoke.toml", 2, "deposit.vtk_interval=0")
same_bytes(d1, d2, "packing.csv")
same_bytes(d1, d2, "series.csv")
s1, s2 = (json.load(open(os.path.join(d, "summary.json"))) for d in (d1, d2))
check(s1["steps"] == s2["steps"] and s1["porosity_volume"] == s2["porosity_volume"],
      "deposit steps %s/%s and porosity %s/%s equal" % (s1["steps"], s2["steps"], s1["porosity_volume"], s2["porosity_volume"]))

i1 = run("inject", "studies/inject/smoke.toml", 1)
i2 = run("inject", "studies/inject/smoke.toml", 2)
same_bytes(i1, i2, "series.csv")
rows = [list(csv.DictReader(open(os.path.join(d, "levels.csv")))) for d in (i1, i2)]
differ = [(k, r[k], q[k]) for r, q in zip(*rows) for k in r if "wall_time" not in k and r[k] != q[k]]
check(len(rows[0]) == len(rows[1]) > 0 and not differ,
      "levels.csv identical except wall time (%d rows; differing cells %s)" % (len(rows[0]), differ[:3]))
# the one team of the step (core/team.hpp) and the per-level step times in summary.json
j1, j2 = (json.load(open(os.path.join(d, "summary.json"))) for d in (i1, i2))
tt = j2.get("thread_team") or {}
check("thread_team" not in j1, "one thread: no thread team in summary.json")
check(tt.get("threads") == 2 and tt.get("jobs", 0) >= 3 * j2["solves"] + j2["steps"],
      "two threads: the team ran the rates, solve and forces of each of the %d solves and the DEM of each of the %d "
      "steps (jobs %s)" % (j2["solves"], j2["steps"], tt.get("jobs")))
check(tt.get("round_trip_ns_start", 0) > 0 and tt.get("round_trip_ns_end", 0) > 0,
      "the team's round trip measured (%s, %s ns)" % (tt.get("round_trip_ns_start"), tt.get("round_trip_ns_end")))
lv = j2.get("level_step_ms") or []
check(len(lv) == len(rows[0]) and all(0 <= l["steady_steps"] <= l["steps"] and l["step_ms"] > 0 for l in lv)
      and sum(l["steps"] for l in lv) <= j2["steps"],
      "level_step_ms: one entry per level (%d / %d), steady steps within each level's" % (len(lv), len(rows[0])))
# the next mesh built on a second thread (remesh.background_lag, issue 14): still the same files
lag = "remesh.background_lag=150"
l1 = run("inject", "studies/inject/smoke.toml", 1, lag, tag="_lag")
l2 = run("inject", "studies/inject/smoke.toml", 2, lag, tag="_lag")
same_bytes(l1, l2, "series.csv")
rows = [list(csv.DictReader(open(os.path.join(d, "levels.csv")))) for d in (l1, l2)]
differ = [(k, r[k], q[k]) for r, q in zip(*rows) for k in r if "wall_time" not in k and r[k] != q[k]]
check(len(rows[0]) == len(rows[1]) > 0 and not differ,
      "background lag 150: levels.csv identical with 1 and 2 threads except wall time (%d rows; differing cells %s)"
      % (len(rows[0]), differ[:3]))
check(open(os.path.join(l1, "series.csv"), "rb").read() != open(os.path.join(i1, "series.csv"), "rb").read(),
      "the background lag changes the run (the option is on)")
print("thread_independence: %d failure(s)" % len(fails), file=sys.stderr)
sys.exit(1 if fails else 0)
