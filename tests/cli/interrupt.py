#!/usr/bin/python3
"""Run folders and signals of `fluidize inject` (issue 16):
  - a complete run says so in summary.json ("complete": true);
  - a rerun into a non-empty --out is refused (exit 2, the folder named, --force suggested) and
    leaves the folder as it was; --force replaces the run: the old run's files (VTK of levels the
    new run does not reach) and stale temporaries (NAME.tmp<pid>) are gone;
  - SIGTERM (and SIGINT) at random moments of the smoke cycle (several seeds, so some land in a
    remesh, i.e. in METIS): the run ends within seconds with status 128 + signal, summary.json
    says "complete": false with the levels done, levels.csv holds exactly those rows, no
    temporary is left, and it never hangs nor reports an internal error;
  - kill -9: no summary.json (the folder is not marked complete).
Usage: interrupt.py FLUIDIZE_BIN SOURCE_DIR WORK_DIR
"""
import csv
import glob
import json
import os
import random
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import check, fails, fresh_dir  # noqa: E402

fb, src, work = sys.argv[1:4]
fresh_dir(work)
smoke = os.path.join(src, "studies/inject/smoke.toml")


def inject(out, *extra):
    return subprocess.run([fb, "inject", smoke, "--out", out, "--quiet"] + list(extra), capture_output=True, text=True)


def rows(out):
    with open(os.path.join(out, "levels.csv")) as f:
        return list(csv.DictReader(f))


out = os.path.join(work, "run")
t0 = time.time()
r = inject(out)
full_s = time.time() - t0
check(r.returncode == 0, "smoke inject: exit 0 (%s)" % r.stderr[-300:])
summary = json.load(open(os.path.join(out, "summary.json")))
check(summary.get("complete") is True, "a whole run has summary.json complete = true")
n_levels = len(rows(out))
vtps = sorted(os.path.basename(p) for p in glob.glob(os.path.join(out, "particles_*.vtp")))

# rerun into the same folder: refused, nothing touched
stamp = os.path.getmtime(os.path.join(out, "summary.json"))
r = inject(out)
check(r.returncode == 2 and "is not empty" in r.stderr and "--force" in r.stderr and out in r.stderr,
      "a rerun into a non-empty --out is refused naming it and --force: " + r.stderr.strip()[-300:])
check(os.path.getmtime(os.path.join(out, "summary.json")) == stamp, "the refused rerun leaves the folder alone")

# --force with fewer levels: old files and stale temporaries go
open(os.path.join(out, "levels.csv.tmp99999"), "w").write("half")
open(os.path.join(out, "notes.txt"), "w").write("the user's own file")
r = inject(out, "--force", "--set", "schedule.levels=[1e-4, 2e-4]")
check(r.returncode == 0, "--force rerun: exit 0 (%s)" % r.stderr[-300:])
left = sorted(os.path.basename(p) for p in glob.glob(os.path.join(out, "particles_*.vtp")))
check(len(vtps) > 2 and left == vtps[:2], "--force removed the old run's VTK files (%s left of %s)" % (left, vtps))
check(not glob.glob(os.path.join(out, "*.tmp[0-9]*")), "--force removed the stale temporary")
check(os.path.isfile(os.path.join(out, "notes.txt")), "--force keeps files a run does not write")
check(len(rows(out)) == 2, "the new levels.csv has the new run's 2 rows")

# SIGTERM / SIGINT at random moments
survived = 0
tries = [(seed, signal.SIGTERM) for seed in range(1, 6)] + [(6, signal.SIGINT)]
for seed, sig in tries:
    rnd = random.Random(seed)
    o = os.path.join(work, "sig_%d" % seed)
    p = subprocess.Popen([fb, "inject", smoke, "--out", o, "--quiet"], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True)
    time.sleep(rnd.uniform(0.3, max(0.6, 0.8 * full_s)))
    p.send_signal(sig)
    try:
        _, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        check(False, "seed %d: the run ended within 60 s of %s" % (seed, sig.name))
        continue
    if p.returncode == 0:
        print("note: seed %d finished before the signal" % seed, file=sys.stderr)
        continue
    s = json.load(open(os.path.join(o, "summary.json"))) if os.path.isfile(os.path.join(o, "summary.json")) else {}
    ok = (p.returncode == 128 + sig and s.get("complete") is False and s.get("interrupted_by_signal") == sig
          and os.path.isfile(os.path.join(o, "levels.csv")) and len(rows(o)) == s.get("levels_done")
          and not glob.glob(os.path.join(o, "**", "*.tmp[0-9]*"), recursive=True) and "error" not in err)
    check(ok, "seed %d: %s -> exit %d, complete=%s, levels_done=%s: %s" % (
        seed, sig.name, p.returncode, s.get("complete"), s.get("levels_done"), err.strip()[-200:]))
    survived += ok

# kill -9: the folder is not marked complete
o = os.path.join(work, "kill9")
p = subprocess.Popen([fb, "inject", smoke, "--out", o, "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
time.sleep(0.5 * full_s)
finished = p.poll() is not None  # the machine may have sped up since the timed run
p.kill()
p.wait()
if finished:
    print("note: the run finished before kill -9", file=sys.stderr)
else:
    check(not os.path.exists(os.path.join(o, "summary.json")), "after kill -9 there is no summary.json")
r = inject(o, "--force")
check(r.returncode == 0 and json.load(open(os.path.join(o, "summary.json"))).get("complete") is True,
      "a killed run's folder is rerun with --force to a complete run")
check(not glob.glob(os.path.join(o, "**", "*.tmp[0-9]*"), recursive=True), "no temporary left after the rerun")
print("interrupt: %d of %d signals ended the run cleanly; %d failure(s)" % (survived, len(tries), len(fails)),
      file=sys.stderr)
sys.exit(1 if fails else 0)
