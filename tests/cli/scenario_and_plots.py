#!/usr/bin/python3
"""Command-line behaviour of scenario composition and of the figure scripts.
  - `--set` of an unknown key: exit status 2, the nearest key suggested, nothing written;
  - an `extends` cycle: exit status 2, both files named;
  - an inject run with `--set`: summary.json records the merged scenario (files, set, values);
  - figures are made without a shell: an --out folder named `x'; touch INJECTED; echo '` gets its
    PNG figures and no INJECTED file appears (inject and analytic verbs);
  - a figure script that fails is reported with its exit status and its stderr.
Usage: scenario_and_plots.py FLUIDIZE_BIN SOURCE_DIR WORK_DIR
"""
import glob
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import check, fails, fresh_dir  # noqa: E402

fb, src, work = sys.argv[1:4]
fresh_dir(work)


def run(args, env=None, cwd=work):
    return subprocess.run([fb] + args, capture_output=True, text=True, cwd=cwd,
                          env=dict(os.environ, **(env or {})))


smoke = os.path.join(src, "studies/inject/smoke.toml")

# --set of an unknown key
out = os.path.join(work, "unknown_set")
r = run(["inject", smoke, "--out", out, "--set", "fluid.viscosty=0.01"])
check(r.returncode == 2, "--set unknown key: exit status 2 (got %d)" % r.returncode)
check("--set: fluid.viscosty = 0.01: unknown key (did you mean fluid.viscosity?)" in r.stderr,
      "--set unknown key: message names --set, key, value and the nearest key: " + r.stderr.strip())
check(not os.path.exists(out), "--set unknown key: nothing written")
r = run(["deposit", os.path.join(src, "studies/deposit/smoke.toml"), "--out", out, "--set", "deposit.frictoin_deg=3"])
check(r.returncode == 2 and "did you mean deposit.friction_deg?" in r.stderr,
      "deposit --set of a swapped-letter key suggests deposit.friction_deg: " + r.stderr.strip())

# extends cycle
a, b = os.path.join(work, "a.toml"), os.path.join(work, "b.toml")
open(a, "w").write('extends = "b.toml"\n[injection]\na_star = 0.2\n')
open(b, "w").write('extends = "a.toml"\n')
r = run(["inject", a, "--out", out])
check(r.returncode == 2, "extends cycle: exit status 2 (got %d)" % r.returncode)
check(a in r.stderr and b in r.stderr and "cycle" in r.stderr, "extends cycle: both files named: " + r.stderr.strip())

# an inject run with --set and its figures, in a folder whose name is a shell command
weird = os.path.join(work, "x'; touch INJECTED; echo '")
r = run(["inject", smoke, "--out", weird, "--quiet", "--set", "output.plots=true", "--set", "output.vtk_levels=0"],
        env={"FLUIDIZE_PYTHON": "/usr/bin/python3"})
check(r.returncode == 0, "inject with --set and figures: exit status 0 (got %d): %s" % (r.returncode, r.stderr[-500:]))
for png in ("inject_pq.png", "inject_pqk.png", "inject_series.png"):
    p = os.path.join(weird, png)
    check(os.path.isfile(p) and os.path.getsize(p) > 0, "figure %s made in the folder named like a command" % png)
injected = glob.glob(os.path.join(work, "**", "INJECTED*"), recursive=True) + glob.glob(os.path.join(src, "INJECTED*"))
check(not injected, "no shell ran the folder name (no INJECTED file): %s" % injected)
if os.path.isfile(os.path.join(weird, "summary.json")):
    s = json.load(open(os.path.join(weird, "summary.json")))
    sc = s.get("scenario", {})
    check(sc.get("files") == [smoke], "summary.json scenario.files = [the scenario file]: %s" % sc.get("files"))
    check(sc.get("set") == ["output.plots=true", "output.vtk_levels=0"], "summary.json scenario.set: %s" % sc.get("set"))
    values = sc.get("values", {})
    check(values.get("output.plots") is True and values.get("output.vtk_levels") == 0,
          "summary.json values carry the --set values")
    keys = run(["inject", "--help-scenario"]).stdout
    listed = {line.split("`")[1] for line in keys.splitlines() if line.startswith("| `")}
    check(listed and set(values) == listed, "summary.json values hold every key of --help-scenario (%d)" % len(listed))
    check(values.get("fluid.viscosity") == 0.0183 and values.get("injection.a_star") == 0.2,
          "summary.json values: file and default values")

# the analytic verbs use the same helper
weird2 = os.path.join(work, "y'; touch INJECTED2; echo '")
r = run(["analytic", "diagram", "--out", weird2, "--count", "5", "--quiet", "--json"],
        env={"FLUIDIZE_PYTHON": "/usr/bin/python3"})
check(r.returncode == 0 and os.path.isfile(os.path.join(weird2, "diagram.png")),
      "analytic diagram draws its PNG in a folder named like a command")
check(not glob.glob(os.path.join(work, "**", "INJECTED*"), recursive=True), "no INJECTED2 file")

# a failing figure script is reported with its exit status and stderr
fake = os.path.join(work, "fake_python")
open(fake, "w").write("#!/bin/sh\necho 'fake python: no matplotlib here' >&2\nexit 3\n")
os.chmod(fake, 0o755)
r = run(["analytic", "diagram", "--out", os.path.join(work, "diag_fail"), "--count", "5", "--quiet", "--json"],
        env={"FLUIDIZE_PYTHON": fake})
check(r.returncode == 0, "a failed figure does not fail the verb (its CSV and JSON are written)")
check("failed (exit status 3)" in r.stderr and "fake python: no matplotlib here" in r.stderr,
      "the failed script is reported with its exit status and stderr, even with --quiet: " + r.stderr.strip())
check(json.loads(r.stdout).get("png") is None, "diagram.json records png = null")
r = run(["analytic", "diagram", "--out", os.path.join(work, "diag_nopy"), "--count", "5", "--quiet"],
        env={"FLUIDIZE_PYTHON": os.path.join(work, "no_such_python")})
check("cannot run" in r.stderr and "no_such_python" in r.stderr, "a missing python is reported: " + r.stderr.strip())

print("scenario_and_plots: %d failure(s)" % len(fails), file=sys.stderr)
sys.exit(1 if fails else 0)
