#!/usr/bin/python3
"""SIGTERM during the start-up of `fluidize inject` (issue 16): the reading, the triangulation and
the permeability calibration come before the first step. A signal there must end the run with
status 128 + 15 and no half-written file: no temporary (NAME.tmp<pid>), no levels.csv nor
summary.json (nothing was run), and the stderr line says so. A signal that lands after the first
step is the interrupted run of interrupt.py (summary.json complete = false); both are counted.
The signal is sent once the program has blocked SIGTERM (its first line; /proc/PID/status SigBlk),
at a random moment within the start-up measured first (time to the first progress line).
Usage: startup_signal.py FLUIDIZE_BIN SOURCE_DIR WORK_DIR
"""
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


def sigterm_blocked(pid):
    """True once the process runs fluidize with its own mask: SIGTERM blocked, SIGUSR1 not (past the
    loader, in main). Before, while libraries start threads (OpenBLAS on loading), glibc blocks
    every signal for a moment and the default action follows; that window before main is not the
    program's to close."""
    try:
        if os.path.realpath("/proc/%d/exe" % pid) != os.path.realpath(fb):
            return False
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("SigBlk:"):
                    mask = int(line.split()[1], 16)
                    return mask & (1 << (signal.SIGTERM - 1)) != 0 and mask & (1 << (signal.SIGUSR1 - 1)) == 0
    except OSError:
        pass
    return False


def start(out):
    p = subprocess.Popen([fb, "inject", smoke, "--out", out], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while not sigterm_blocked(p.pid) and p.poll() is None and time.time() - t0 < 30:
        time.sleep(0.0005)
    return p


def whole_files(out):
    """Problems with the files in `out`: temporaries, or a table/JSON/VTK not ending as written."""
    bad = []
    for path in glob.glob(os.path.join(out, "**", "*"), recursive=True):
        if os.path.isdir(path):
            continue
        name = os.path.basename(path)
        if ".tmp" in name:
            bad.append(name + " (a temporary)")
            continue
        data = open(path, "rb").read()
        if name.endswith(".json"):
            try:
                json.loads(data)
            except ValueError:
                bad.append(name + " (not whole JSON)")
        elif name.endswith(".csv") and data and not data.endswith(b"\n"):
            bad.append(name + " (cut line)")
        elif name.endswith((".vtp", ".vtu", ".pvd")) and not data.rstrip().endswith(b"</VTKFile>"):
            bad.append(name + " (cut VTK)")
    return bad


# the start-up's length here: from the process start to its first progress line (the first
# line comes once steps are done, so the start-up itself is shorter)
out = os.path.join(work, "measure")
t0 = time.time()
p = start(out)
first = p.stderr.readline()
startup_s = time.time() - t0
p.send_signal(signal.SIGTERM)
p.communicate(timeout=60)
check(first.startswith("inject: "), "the first stderr line is the progress line: " + first.strip())
print("start-up to the first progress line: %.2f s" % startup_s, file=sys.stderr)

in_startup = 0
tries = 8
for seed in range(tries):
    rnd = random.Random(seed)
    o = os.path.join(work, "sig_%d" % seed)
    # the first try at once (the reading), the others spread over the start-up
    delay = 0.0 if seed == 0 else rnd.uniform(0.0, 0.35 * startup_s)
    p = start(o)
    time.sleep(delay)
    p.send_signal(signal.SIGTERM)
    try:
        _, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        p.communicate()
        check(False, "seed %d: ended within 60 s of SIGTERM" % seed)
        continue
    early = "during the start-up" in err
    if seed == 0:
        check(early, "a SIGTERM as soon as main runs (the reading) is one of the start-up")
    in_startup += early
    bad = whole_files(o)
    ok = p.returncode == 128 + signal.SIGTERM and not bad and "error" not in err
    if early:
        ok = ok and not os.path.exists(os.path.join(o, "levels.csv")) and not os.path.exists(os.path.join(o, "summary.json"))
    else:
        s = json.load(open(os.path.join(o, "summary.json"))) if os.path.isfile(os.path.join(o, "summary.json")) else {}
        ok = ok and s.get("complete") is False
    check(ok, "seed %d: SIGTERM after %.3f s (%s) -> exit %d, files %s: %s" % (
        seed, delay, "start-up" if early else "after the first step", p.returncode, bad or "whole",
        err.strip()[-300:]))
# the first (at once) is in the reading; of the others, spread over a third of the measured time
# to the first progress line, some land in the triangulation and calibration (loaded machines vary)
check(in_startup >= 2, "%d of %d signals landed in the start-up (at least 2 expected)" % (in_startup, tries))
print("startup_signal: %d of %d SIGTERMs in the start-up, %d failure(s)" % (in_startup, tries, len(fails)), file=sys.stderr)
sys.exit(1 if fails else 0)
