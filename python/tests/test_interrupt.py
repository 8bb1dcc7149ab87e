"""Ctrl-C (SIGINT) during a run from Python: KeyboardInterrupt, no half-written file."""
import os
import signal
import subprocess
import sys
import time

from conftest import SMOKE_INJECT

SCRIPT = r"""
import sys, fluidize
try:
    fluidize.inject(sys.argv[1], sys.argv[2], quiet=False,
                    set=["schedule.levels=[2e-4, 4e-4, 6e-4, 8e-4, 1e-3, 1.2e-3, 1.4e-3, 1.6e-3]",
                         "schedule.duration=0.2", "measure.fields=false", "output.plots=false"])
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    sys.exit(3)
print("finished", flush=True)
"""


def test_sigint_stops_cleanly(tmp_path):
    out = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-c", SCRIPT, SMOKE_INJECT, str(out)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=os.environ)
    # wait until the first level has ended (levels.csv exists), then interrupt
    deadline = time.time() + 120
    while not (out / "levels.csv").exists() and time.time() < deadline and p.poll() is None:
        time.sleep(0.05)
    assert p.poll() is None, "the run ended before it could be interrupted: " + p.stderr.read()
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 3 and "KeyboardInterrupt" in stdout, f"rc {p.returncode}\n{stdout}\n{stderr}"
    names = os.listdir(out)
    assert not [n for n in names if ".tmp" in n], f"no temporary file left: {names}"
    assert "summary.json" not in names, "an interrupted run has no summary.json"
    lines = open(out / "levels.csv").read().splitlines()
    assert 2 <= len(lines) < 9, "levels.csv holds whole rows of the finished levels only"
    width = len(lines[0].split(","))
    assert all(len(l.split(",")) == width for l in lines)


SESSION = r"""
import sys, fluidize
run = fluidize.Injection(sys.argv[1], quiet=True, set=["schedule.duration=0.2", "measure.fields=false"])
run.hold_level(q_star=2e-4)
print("level", flush=True)
try:
    while True:
        run.hold_level(q_star=4e-4)
except KeyboardInterrupt:
    levels = len(run.levels)
    run.step(2)  # the run can still be driven after the interrupt
    print("KeyboardInterrupt", levels, len(run.levels), flush=True)
    sys.exit(3)
"""


def test_sigint_during_driven_level():
    p = subprocess.Popen([sys.executable, "-c", SESSION, SMOKE_INJECT], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=os.environ)
    assert p.stdout.readline().strip() == "level", p.stderr.read()
    time.sleep(0.3)  # inside a later level
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 3, f"rc {p.returncode}\n{stdout}\n{stderr}"
    words = stdout.split()
    assert words[0] == "KeyboardInterrupt" and words[1] == words[2], "the interrupted level is not recorded"
