#!/usr/bin/python3
"""Checkpoints and `fluidize inject --resume` on the smoke cycle (issue 16):
  - `--resume` into an absent folder starts a new run (the reference);
  - kill -9 at random moments (several seeds; one run killed twice), then --resume: levels.csv
    equals the uninterrupted run's cell for cell except the wall-time columns, and series.csv,
    measure/measure.csv and every VTK file and snapshot are byte-identical;
  - SIGTERM, then --resume: the same, also when resumed with --threads 2; and a kill -9 of a run
    solving the pressure every 4th step (remesh.fluid_interval = 4, as the paper scenarios); and a
    SIGTERM of a run building its meshes in the background (remesh.background_lag = 150);
  - a truncated and a byte-flipped checkpoint are refused (exit 2, the checksum named) and
    nothing in the folder changes (never loaded);
  - another scenario is refused (exit 2) naming the first differing key and both values;
  - a rerun without --resume into the interrupted folder is refused and suggests --resume;
  - --resume on a complete run changes nothing (exit 0); on a folder with files no run writes
    and no checkpoint it is refused (exit 2).
Usage: resume.py FLUIDIZE_BIN SOURCE_DIR WORK_DIR
"""
import csv
import filecmp
import os
import random
import shutil
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import check, fails, fresh_dir  # noqa: E402

fb, src, work = sys.argv[1:4]
fresh_dir(work)
smoke = os.path.join(src, "studies/inject/smoke.toml")
# checkpoints inside the levels too (the smoke levels last about a second of wall time)
interval = ["--set", "output.checkpoint_interval=0.25"]


def inject(out, *extra):
    return subprocess.run([fb, "inject", smoke, "--out", out, "--quiet"] + list(extra), capture_output=True, text=True)


def table(path):
    """The rows of a CSV without its wall-time columns (found by name, not by position)."""
    with open(path) as f:
        rows = list(csv.reader(f))
    keep = [i for i, name in enumerate(rows[0]) if "wall" not in name]
    return [[r[i] for i in keep] for r in rows]


def files(d):
    out = []
    for root, _, names in os.walk(d):
        out += [os.path.relpath(os.path.join(root, n), d) for n in names]
    return sorted(out)


# files whose bytes hold wall times (compared as tables, or not at all)
timed = {"levels.csv", "summary.json", os.path.join("measure", "measure.json")}


def interrupted(o, what):
    """True when the kill landed before the run's end (else the resume has nothing to do: noted)."""
    sj = os.path.join(o, "summary.json")
    done = os.path.isfile(sj) and '"complete": true' in open(sj).read()
    if done:
        print("note: %s: the run ended before the kill (the machine sped up); nothing resumed" % what, file=sys.stderr)
    return not done


def terminate_after(o, rows, extra=()):
    """Starts a checkpointing run in o, sends SIGTERM once levels.csv holds `rows` lines (header
    included; a fixed sleep raced the run's end when the machine's load changed between the
    reference run and this one); returns the exit status and stderr."""
    p = subprocess.Popen([fb, "inject", smoke, "--out", o, "--quiet"] + list(extra) + interval,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    levels = os.path.join(o, "levels.csv")
    while p.poll() is None:
        if os.path.isfile(levels) and sum(1 for _ in open(levels)) >= rows:
            break
        time.sleep(0.01)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=60)
    return p.returncode, err


def same_as_reference(o, what, reference=None):
    base = reference or ref  # the uninterrupted smoke run unless another is given
    ok = table(os.path.join(o, "levels.csv")) == table(os.path.join(base, "levels.csv"))
    check(ok, "%s: levels.csv equals the uninterrupted run's except the wall-time columns" % what)
    fr, fo = files(base), files(o)
    check(fr == fo, "%s: the same files as the uninterrupted run (extra %s, missing %s)" % (
        what, sorted(set(fo) - set(fr)), sorted(set(fr) - set(fo))))
    differ = [f for f in fr if f in fo and f not in timed and not filecmp.cmp(os.path.join(base, f), os.path.join(o, f), shallow=False)]
    check(not differ, "%s: series.csv, measure tables, VTK files and snapshots byte-identical (differ: %s)" % (what, differ))


ref = os.path.join(work, "ref")
t0 = time.time()
r = inject(ref, "--resume")
full_s = time.time() - t0
check(r.returncode == 0 and os.path.isfile(os.path.join(ref, "levels.csv")),
      "--resume into an absent folder runs the whole cycle (%s)" % r.stderr[-300:])
check(not os.path.exists(os.path.join(ref, "checkpoint.bin")), "a complete run leaves no checkpoint.bin")

# kill -9 at random moments, then resume
resumed = 0
for seed, kills in [(1, 1), (2, 1), (3, 2)]:
    rnd = random.Random(seed)
    o = os.path.join(work, "kill_%d" % seed)
    for k in range(kills):
        args = [fb, "inject", smoke, "--out", o, "--quiet"] + (["--resume"] if k else []) + interval
        p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(rnd.uniform(0.2, 0.8) * full_s / kills)
        p.kill()
        p.wait()
    really = interrupted(o, "seed %d" % seed)
    r = inject(o, "--resume")
    check(r.returncode == 0, "seed %d: resumed after %d kill -9: exit 0 (%s)" % (seed, kills, r.stderr[-300:]))
    if r.returncode == 0:
        same_as_reference(o, "seed %d (kill -9 x%d)" % (seed, kills))
        resumed += really

# SIGTERM, then resume
o = os.path.join(work, "term")
status, err = terminate_after(o, 2)  # once the first level is in levels.csv
check(status == 128 + signal.SIGTERM and os.path.isfile(os.path.join(o, "checkpoint.bin")) and "--resume" in err,
      "SIGTERM: exit 143 with a checkpoint and the command to resume (%s)" % err.strip()[-300:])
term_copy = os.path.join(work, "term_copy")
shutil.copytree(o, term_copy)
# results do not depend on the thread count, so a run may go on with another one (a job resumed
# on a node with other cores): the one-thread run resumed on two threads equals the reference
o2 = os.path.join(work, "term_two_threads")
shutil.copytree(o, o2)
r = inject(o2, "--resume", "--threads", "2")
check(r.returncode == 0, "SIGTERM, resumed with --threads 2: exit 0 (%s)" % r.stderr[-300:])
if r.returncode == 0:
    same_as_reference(o2, "SIGTERM, resumed with --threads 2")
r = inject(o, "--resume")
check(r.returncode == 0, "SIGTERM: resumed, exit 0 (%s)" % r.stderr[-300:])
if r.returncode == 0:
    same_as_reference(o, "SIGTERM")
    resumed += 1

# the paper scenarios solve the pressure every 4th step (forces held in between, mean velocities
# over the 4 steps): the held forces and positions of the last solve are part of the state
ref4 = os.path.join(work, "ref_fluid4")
every4 = ["--set", "remesh.fluid_interval=4"]
r = inject(ref4, *every4)
check(r.returncode == 0, "fluid_interval = 4 reference run: exit 0 (%s)" % r.stderr[-300:])
o = os.path.join(work, "kill_fluid4")
p = subprocess.Popen([fb, "inject", smoke, "--out", o, "--quiet"] + every4 + interval, stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL)
time.sleep(random.Random(4).uniform(0.3, 0.7) * full_s)
p.kill()
p.wait()
really = interrupted(o, "fluid_interval = 4")
r = inject(o, "--resume", *every4)
check(r.returncode == 0, "fluid_interval = 4: resumed after kill -9: exit 0 (%s)" % r.stderr[-300:])
if r.returncode == 0:
    ref_saved, ref = ref, ref4
    same_as_reference(o, "fluid_interval = 4 (kill -9)")
    ref = ref_saved
    resumed += really

# the next mesh built in the background (remesh.background_lag = 150 of the smoke's 200-step
# interval, so most checkpoints hold a mesh in build, which the resumed run builds again): SIGTERM
# once the second level is written, then --resume
reflag = os.path.join(work, "ref_lag")
lag = ["--set", "remesh.background_lag=150"]
r = inject(reflag, *lag)
check(r.returncode == 0, "background lag reference run: exit 0 (%s)" % r.stderr[-300:])
o = os.path.join(work, "term_lag")
status, err = terminate_after(o, 3, lag)
check(status == 128 + signal.SIGTERM and os.path.isfile(os.path.join(o, "checkpoint.bin")),
      "background lag, SIGTERM: exit 143 with a checkpoint (%s)" % err.strip()[-300:])
r = inject(o, "--resume", *lag)
check(r.returncode == 0, "background lag: resumed after SIGTERM, exit 0 (%s)" % r.stderr[-300:])
if r.returncode == 0:
    same_as_reference(o, "background lag 150 (SIGTERM)", reflag)
    resumed += 1

# another run in that folder without --resume: refused, pointing at --resume
r = inject(term_copy)
check(r.returncode == 2 and "--resume" in r.stderr, "a rerun without --resume is refused and names --resume: " +
      r.stderr.strip()[-300:])

# corrupt checkpoints: detected by the checksum, refused, never loaded
ck = os.path.join(term_copy, "checkpoint.bin")
data = open(ck, "rb").read()
for name, bad in [("truncated", data[: len(data) * 2 // 3]),
                  ("byte-flipped", data[:len(data) // 2] + bytes([data[len(data) // 2] ^ 0x04]) + data[len(data) // 2 + 1:])]:
    d = os.path.join(work, name)
    shutil.copytree(term_copy, d)
    open(os.path.join(d, "checkpoint.bin"), "wb").write(bad)
    before = {f: os.path.getmtime(os.path.join(d, f)) for f in files(d)}
    r = inject(d, "--resume")
    after = {f: os.path.getmtime(os.path.join(d, f)) for f in files(d)}
    check(r.returncode == 2 and "CRC-32" in r.stderr and "checkpoint.bin" in r.stderr,
          "a %s checkpoint is refused with exit 2 naming the checksum: %s" % (name, r.stderr.strip()[-300:]))
    check(before == after, "the %s checkpoint was not loaded (the folder is unchanged)" % name)

# another scenario: refused naming the first differing key and both values
r = inject(term_copy, "--resume", "--set", "fluid.viscosity=0.02")
check(r.returncode == 2 and "fluid.viscosity" in r.stderr and "0.02" in r.stderr and "0.0183" in r.stderr,
      "another scenario is refused naming the key and both values: " + r.stderr.strip()[-300:])

# --resume on a complete run: nothing changes
stamp = os.path.getmtime(os.path.join(ref, "summary.json"))
r = inject(ref, "--resume")
check(r.returncode == 0 and os.path.getmtime(os.path.join(ref, "summary.json")) == stamp,
      "--resume on a complete run exits 0 and changes nothing")

# --resume on a folder holding someone else's files and no checkpoint: refused
d = os.path.join(work, "foreign")
os.makedirs(d)
open(os.path.join(d, "notes.txt"), "w").write("not a run")
r = inject(d, "--resume")
check(r.returncode == 2 and "notes.txt" in r.stderr and "checkpoint.bin" in r.stderr,
      "--resume on a folder without checkpoint and with foreign files is refused: " + r.stderr.strip()[-300:])

print("resume: %d of 6 interrupted runs resumed bit for bit; %d failure(s)" % (resumed, len(fails)), file=sys.stderr)
sys.exit(1 if fails else 0)
