#!/usr/bin/python3
"""Bad input on every verb, tried as a new user would (issue 16): each case must stop before any
work with exit status 2 and one message naming the file or option, the key and the value, and
write nothing (its --out folder is not created).

The cases are a table: the issue's list one by one (values the physics cannot run, integer
overflows, packings that are not layers, options of the other geometry, misspelt options, ...),
then every key of `deposit --help-scenario` and `inject --help-scenario` with values outside its
accepted range or of the wrong type. The script prints the counts (tried / refused cleanly /
other) and fails on any case that is not refused cleanly.
Usage: bad_inputs.py FLUIDIZE_BIN SOURCE_DIR WORK_DIR
"""
import json
import os
import shutil
import subprocess
import sys

fb, src, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
smoke_deposit = os.path.join(src, "studies/deposit/smoke.toml")
smoke_inject = os.path.join(src, "studies/inject/smoke.toml")
smoke_packing = os.path.join(src, "studies/inject/smoke_packing.csv")
tried, clean, other = 0, 0, []
TIMEOUT = 60  # s: a case that runs longer has started work


def write(name, text, mode="w"):
    path = os.path.join(work, name)
    with open(path, mode) as f:
        f.write(text)
    return path


def case(label, args, expect, out=None, max_lines=2):
    """Runs `fluidize args`; a clean refusal is exit 2 within TIMEOUT, every string of `expect`
    in stderr, at most `max_lines` lines on stderr (one message, plus CLI11's --help hint), each
    at most 600 characters (quoted values are cut), and `out` (a path) not created."""
    global tried, clean
    tried += 1
    try:
        r = subprocess.run([fb] + args, capture_output=True, text=True, timeout=TIMEOUT, cwd=work)
    except subprocess.TimeoutExpired:
        other.append("%s: still running after %d s (not refused before the work)" % (label, TIMEOUT))
        return
    err = r.stderr.strip()
    lines = err.splitlines()
    problems = []
    if r.returncode != 2:
        problems.append("exit status %d" % r.returncode)
    for e in expect:
        if e not in err:
            problems.append("message lacks %r" % e)
    if len(lines) > max_lines:
        problems.append("%d lines on stderr" % len(lines))
    if any(len(line) > 600 for line in lines):
        problems.append("a line of %d characters" % max(len(line) for line in lines))
    if out and os.path.exists(out):
        problems.append("%s was written" % out)
        shutil.rmtree(out, ignore_errors=True)
    if problems:
        other.append("%s: %s: %s" % (label, "; ".join(problems), err[-400:]))
    else:
        clean += 1


def out_dir(label):
    return os.path.join(work, "out_" + "".join(c if c.isalnum() else "_" for c in label)[:60])


def deposit(label, sets, expect, scenario=smoke_deposit):
    o = out_dir("dep_" + label)
    args = ["deposit", scenario, "--out", o, "--quiet"]
    for s in sets:
        args += ["--set", s]
    case("deposit " + label, args, expect, o)


def inject(label, sets, expect, scenario=smoke_inject):
    o = out_dir("inj_" + label)
    args = ["inject", scenario, "--out", o, "--quiet"]
    for s in sets:
        args += ["--set", s]
    case("inject " + label, args, expect, o)


def packing_file(name, rows, period_x=0.2, period_z=0.1, header=None):
    text = header if header is not None else "# fluidize packing v1 period_x=%r period_z=%r\n" % (period_x, period_z)
    text += "x,y,z,radius\n" + "".join("%r,%r,%r,%r\n" % r for r in rows)
    return write(name, text)


# A small valid layer: a square lattice of touching spheres of radius 0.01 in a 0.2 x 0.1 box,
# two rows high (variants below break one rule at a time).
def lattice(r=0.01):
    rows = []
    for j in range(2):
        for ix in range(10):
            for iz in range(5):
                rows.append((r + 2 * r * ix, r + 2 * r * j, r + 2 * r * iz, r))
    return rows


# --- the list, one by one ------------------------------------------------------------
os.makedirs(os.path.join(work, "scenario_dir.toml"))
deposit("scenario is a folder", [], ["scenario_dir.toml", "folder"], scenario=os.path.join(work, "scenario_dir.toml"))
inject("scenario is a folder", [], ["scenario_dir.toml", "folder"], scenario=os.path.join(work, "scenario_dir.toml"))
deposit("missing scenario", [], ["no_such.toml", "readable"], scenario=os.path.join(work, "no_such.toml"))

# crashes and endless runs on values the tables accepted
for key, value, named in [
        ("particles.density", "1e200", "particles.density"), ("particles.density", "1e308", "particles.density"),
        ("particles.diameter", "1e-300", "particles.diameter"), ("contact.young", "1e-300", "contact.young"),
        ("contact.young", "1e308", "contact.young"), ("time.dt_factor", "1e-300", "time.dt_factor"),
        ("deposit.max_time", "1e4", None), ("box.period_x", "1000", "box.period_x"),
        ("box.period_z", "1e300", "box.period_z"), ("particles.count", "10000000", "particles.count"),
        ("deposit.vtk_interval", "1", "deposit.vtk_interval"), ("deposit.check_interval", "1", None)]:
    sets = [key + "=" + value]
    if key == "deposit.max_time":  # 1e4 s of 2 phases at the smoke's dt is 2.6e8 steps: ok, with young 1e9 not
        sets = ["contact.young=1e11", key + "=" + value]
        named = "deposit.max_time"
    if key == "deposit.check_interval":
        sets = ["deposit.max_time=1e4", "deposit.vtk_interval=0", key + "=" + value]
        named = "deposit.check_interval"
    deposit("%s = %s" % (key, value), sets, [named, "="])

inject("schedule.duration = 1e30", ["schedule.duration=1e30"], ["schedule.duration", "steps"])
inject("time.dt_factor = 1e-300", ["time.dt_factor=1e-300"], ["time.dt_factor", "steps"])
inject("contact.young = 1e308", ["contact.young=1e308"], ["contact.young"])
inject("contact.young = 1e-300", ["contact.young=1e-300"], ["contact.young"])
inject("particles.density = 1e200", ["particles.density=1e200"], ["particles.density"])
inject("fluid.permeability_factor = 1e-300", ["fluid.permeability_factor=1e-300"], ["fluid.permeability_factor"])
inject("schedule.settle = 1e15", ["schedule.settle=1e15"], ["schedule.settle", "steps"])
inject("ramp max 1e308 step 1e-300", ["schedule.levels=[]", "schedule.max=1e308", "schedule.step=1e-300"],
       ["schedule.step", "levels"])
inject("ramp max 1e9 step 1e-9", ["schedule.levels=[]", "schedule.max=1e9", "schedule.step=1e-9"],
       ["schedule.step", "levels"])
inject("levels = [1e300]", ["schedule.levels=[1e300]"], ["schedule.levels", "q*"])
inject("levels = [2.0]", ["schedule.levels=[2.0]"], ["schedule.levels", "q*"])
inject("flux levels = [1e3] m^3/s", ["schedule.unit=flux", "schedule.levels=[1e3]"], ["schedule.levels"])
inject("output.series_interval = 1 on a long run",
       ["schedule.hold=duration", "schedule.duration=1000", "output.series_interval=1"], ["output.series_interval"])
inject("output.vtk_levels = 1 on 20000 levels",
       ["schedule.levels=[]", "schedule.max=1", "schedule.step=5e-5", "schedule.duration=1e-4",
        "schedule.window=1e-4", "output.vtk_levels=1"], ["output.vtk_levels"])

# packings
def inject_packing(label, path, expect, perm_expect=None):
    sc = write("sc_" + "".join(c if c.isalnum() else "_" for c in label) + ".toml",
               'extends = %s\n[packing]\nfile = %s\n' % (json.dumps(smoke_inject), json.dumps(path)))
    inject("packing " + label, [], expect, scenario=sc)
    o = out_dir("perm_" + label)
    case("permeability " + label, ["permeability", path, "--vtk", o], perm_expect or expect, o)


good = lattice()
inject_packing("one radius 1e-9", packing_file("r1e-9.csv", good[:-1] + [(0.19, 0.5, 0.09, 1e-9)]), ["radius", "1e-09"])
inject_packing("period 1e-4", packing_file("p1e-4.csv", [(5e-5, 0.01, 5e-5, 0.01)] * 1, period_x=1e-4, period_z=1e-4),
               ["period_x", "1e-04"])
inject_packing("period_x 1e300", packing_file("p1e300.csv", good, period_x=1e300), ["period_x", "1e+300"])
inject_packing("radius 1e300", packing_file("r1e300.csv", good[:-1] + [(0.1, 1e300, 0.05, 1e300)]), ["radius", "1e+300"])
inject_packing("duplicated sphere", packing_file("dup.csv", good + [good[7]]), ["spheres 8 and 101", "duplicated"])
inject_packing("overlapping spheres", packing_file("over.csv", good[:-1] + [(good[0][0] + 0.005, 0.01, good[0][2], 0.01)]),
               ["overlap", "at most 5 %"])
inject_packing("sphere at y = 1e6", packing_file("y1e6.csv", good[:-1] + [(0.1, 1e6, 0.05, 0.01)]), ["y", "1e+06"])
inject_packing("floating sphere", packing_file("float.csv", good[:-1] + [(0.1, 1.0, 0.05, 0.01)]), ["y", "floats"])
inject_packing("nan radius", write("nan.csv", "# fluidize packing v1 period_x=0.2 period_z=0.1\nx,y,z,radius\n0.1,0.01,0.05,nan\n"),
               ["radius", "finite"])
inject_packing("radius ratio 100", packing_file("ratio.csv", good[:-1] + [(0.19, 0.0001, 0.09, 0.0001)]), ["radius", "1/10"])
inject_packing("one-line 2 MB", write("long.csv", "# fluidize packing v1 period_x=0.2 period_z=0.1\nx,y,z,radius\n" +
                                      "1" * 2000000 + "\n"), ["characters"])
inject_packing("x y z r file", write("yade.txt", "0.1 0.1 0.1 0.01\n"), ["fluidize import"])
inject_packing("missing", os.path.join(work, "no_such_packing.csv"), ["packing.file", "no_such_packing.csv"],
               ["no_such_packing.csv", "readable"])
inject_packing("no rows", write("empty.csv", "# fluidize packing v1 period_x=0.2 period_z=0.1\nx,y,z,radius\n"),
               ["spheres"])
inject_packing("sphere outside x", packing_file("outx.csv", good[:-1] + [(0.25, 0.01, 0.05, 0.01)]), ["x = 0.25"])

# a BOM is accepted (as in TOML), not counted: a packing written by a Windows editor
bom = write("bom.csv", "\ufeff# fluidize packing v1 period_x=0.2 period_z=0.1\nx,y,z,radius\n" +
            "".join("%r,%r,%r,%r\n" % r for r in good))
r = subprocess.run([fb, "permeability", bom, "--json"], capture_output=True, text=True, cwd=work)
if r.returncode != 0:
    other.append("a packing with a UTF-8 BOM is read: exit %d %s" % (r.returncode, r.stderr[-300:]))
bomx = write("bom.xyzr", "\ufeff" + "".join("%r %r %r %r\n" % (x, z, y, rr) for x, y, z, rr in good))
r = subprocess.run([fb, "permeability", bomx, "--xyzr", "--period-x", "0.2", "--period-z", "0.1", "--json"],
                   capture_output=True, text=True, cwd=work)
if r.returncode != 0:
    other.append("an x y z r file with a UTF-8 BOM is read: exit %d %s" % (r.returncode, r.stderr[-300:]))

# permeability: --xyzr needs the periods; the options of --xyzr apply to it only
xyzr = write("layer.xyzr", "".join("%r %r %r %r\n" % (x, z, y, rr) for x, y, z, rr in good))
case("permeability --xyzr without periods", ["permeability", xyzr, "--xyzr", "--up", "z"], ["--period-x", "required"])
case("permeability --xyzr without period-z", ["permeability", xyzr, "--xyzr", "--period-x", "0.2"], ["--period-z"])
case("permeability --period-x without --xyzr", ["permeability", smoke_packing, "--period-x", "0.2"], ["--period-x", "--xyzr"])
case("permeability --up without --xyzr", ["permeability", smoke_packing, "--up", "x"], ["--up", "--xyzr"])
case("permeability --threads 0", ["permeability", smoke_packing, "--threads", "0"], ["--threads"])
case("permeability --viscosity -1", ["permeability", smoke_packing, "--viscosity", "-1"], ["--viscosity", "-1"])
case("permeability --band 0", ["permeability", smoke_packing, "--band", "0", "--band-check", "x.csv"], ["--band"])
case("permeability --band-check in a missing folder", ["permeability", smoke_packing, "--band-check",
                                                       os.path.join(work, "nodir", "b.csv")], ["--band-check"])
case("permeability --vtk on a file", ["permeability", smoke_packing, "--vtk", smoke_packing], ["--vtk", "folder"])
case("permeability missing packing", ["permeability", os.path.join(work, "nope.csv")], ["nope.csv", "readable"])
case("import without periods", ["import", xyzr, "--out", os.path.join(work, "imp.csv")], ["--period-x"],
     os.path.join(work, "imp.csv"))
case("import duplicated spheres", ["import", write("dup.xyzr", "0.1 0.1 0.01 0.01\n0.1 0.1 0.01 0.01\n"), "--out",
                                   os.path.join(work, "imp2.csv"), "--period-x", "0.2", "--period-z", "0.2"],
     ["duplicated"], os.path.join(work, "imp2.csv"))
case("import into a missing folder", ["import", xyzr, "--out", os.path.join(work, "nodir", "p.csv"), "--period-x", "0.2",
                                      "--period-z", "0.1"], ["--out"])

# analytic: unknown options named, options of the other geometry refused, rules named by option
case("analytic thresholds --apperture", ["analytic", "thresholds", "--apperture", "0.1"], ["--apperture"])
case("analytic thresholds without --aperture", ["analytic", "thresholds"], ["--aperture", "required"])
case("analytic field without --aperture", ["analytic", "field", "--qk", "1", "--out", out_dir("field")], ["--aperture"],
     out_dir("field"))
case("analytic field without flux", ["analytic", "field", "--aperture", "0.1", "--out", out_dir("field2")], ["--qk"],
     out_dir("field2"))
case("analytic field --qk and --qstar", ["analytic", "field", "--aperture", "0.1", "--qk", "1", "--qstar", "1",
                                         "--out", out_dir("field3")], ["--qk", "--qstar"], out_dir("field3"))
for verb_args, opt, bad in [(["thresholds", "--aperture", "0.1"], "--aspect", "0"),
                            (["thresholds", "--aperture", "0.1"], "--aspect", "nan"),
                            (["thresholds"], "--aperture", "1.5"), (["thresholds"], "--aperture", "0"),
                            (["thresholds"], "--aperture", "abc"),
                            (["thresholds", "--aperture", "0.1"], "--porosity", "1"),
                            (["thresholds", "--aperture", "0.1"], "--kappa0", "-1"),
                            (["diagram", "--out", "d"], "--count", "1"), (["diagram", "--out", "d"], "--amin", "1"),
                            (["field", "--aperture", "0.1", "--qk", "1", "--out", "d"], "--nx", "1"),
                            (["field", "--aperture", "0.1", "--qk", "1", "--out", "d"], "--method", "spectral"),
                            (["cavity", "--aperture", "0.1", "--out", "d"], "--points", "1"),
                            (["cavity", "--aperture", "0.1", "--out", "d"], "--span", "0"),
                            (["cavity", "--out", "d"], "--geometry", "square")]:
    case("analytic %s %s %s" % (verb_args[0], opt, bad), ["analytic"] + verb_args + [opt, bad], [opt],
         os.path.join(work, "d"))
case("analytic cavity band without --aperture", ["analytic", "cavity", "--geometry", "band", "--out", out_dir("cav1")],
     ["--aperture", "required"], out_dir("cav1"))
case("analytic cavity --width with band", ["analytic", "cavity", "--aperture", "0.1", "--width", "0.3", "--out",
                                           out_dir("cav2")], ["--width", "disc only"], out_dir("cav2"))
case("analytic cavity --aperture with disc", ["analytic", "cavity", "--geometry", "disc", "--aperture", "0.1", "--out",
                                              out_dir("cav3")], ["--aperture", "band only"], out_dir("cav3"))
case("analytic cavity --orifice 0.5", ["analytic", "cavity", "--geometry", "disc", "--orifice", "0.5", "--out",
                                       out_dir("cav4")], ["--orifice = 0.5", "--width", "--depth"], out_dir("cav4"))
case("analytic cavity --rho-f 3000", ["analytic", "cavity", "--geometry", "disc", "--rho-f", "3000", "--out",
                                      out_dir("cav5")], ["--rho-f = 3000", "--rho-s"], out_dir("cav5"))
case("analytic diagram --aperture", ["analytic", "diagram", "--aperture", "0.3", "--out", out_dir("diag")],
     ["--aperture"], out_dir("diag"))
case("analytic unknown verb", ["analytic", "fields"], ["fields"])

# CLI: unknown verbs and options, misspelt keys, missing arguments
case("unknown verb", ["depost"], ["depost"])
case("deposit --thread", ["deposit", smoke_deposit, "--out", out_dir("thr"), "--thread", "2"], ["--thread"], out_dir("thr"))
case("deposit --threads 0", ["deposit", smoke_deposit, "--out", out_dir("thr0"), "--threads", "0"], ["--threads"],
     out_dir("thr0"))
case("inject --threads 999", ["inject", smoke_inject, "--out", out_dir("thr1"), "--threads", "999"], ["--threads"],
     out_dir("thr1"))
case("deposit without --out", ["deposit", smoke_deposit], ["--out"])
case("inject without scenario", ["inject", "--out", out_dir("nosc")], ["scenario"], out_dir("nosc"))
inject("--set fluid.viscosty", ["fluid.viscosty=0.01"], ["fluid.viscosty", "did you mean fluid.viscosity"])
inject("--set injecton.a_star", ["injecton.a_star=0.2"], ["injecton.a_star = 0.2:", "did you mean injection.a_star"])
inject("--set without =", ["fluid.viscosity"], ["--set"])
inject("--set a table", ["fluid={}"], ["fluid"])
deposit("--set deposit.frictoin_deg", ["deposit.frictoin_deg=3"], ["did you mean deposit.friction_deg"])
inject("packing file and deposit", ["packing.deposit=x.toml"], ["packing.file", "exactly one"])
inject("disc without diameter", ["injection.shape=disc"], ["injection.diameter"])
inject("disc wider than the box", ["injection.shape=disc", "injection.diameter=1"], ["injection.diameter"])
inject("window above duration", ["schedule.window=1"], ["schedule.window"])
inject("no remesh trigger", ["remesh.interval=0", "remesh.max_displacement=0"], ["remesh.interval"])
inject("walls on a periodic layer", ["box.periodic_x=false"], ["box.periodic_x"])
deposit("fluid denser than grains", ["fluid.density=3000"], ["fluid.density = 3000", "particles.density"])
deposit("period below the cut-off", ["box.period_x=0.02"], ["box.period_x"])
deposit("lid below the cloud", ["box.lid=true", "box.lid_height=0.01"], ["box.lid_height"])
bad_toml = write("syntax.toml", "[particles\ncount = 3\n")
deposit("TOML syntax error", [], ["syntax.toml", "line 1"], scenario=bad_toml)
long_toml = write("long_value.toml", '[packing]\nfile = "%s"\n' % ("p" * 100000))
inject("a 100 000-character value", [], ["packing.file", "characters"], scenario=long_toml)
ext = write("ext_dir.toml", 'extends = "scenario_dir.toml"\n')
deposit("extends a folder", [], ["extends", "scenario_dir.toml"], scenario=ext)
cyc = write("cycle.toml", 'extends = "cycle.toml"\n')
deposit("extends itself", [], ["cycle"], scenario=cyc)

# measure and bench verbs
case("measure a missing run", ["measure", os.path.join(work, "no_run")], ["no_run"])
case("measure a folder that is not a run", ["measure", work, "--out", out_dir("meas")], [work], out_dir("meas"))
case("measure --kernel-width 0", ["measure", work, "--kernel-width", "0"], ["--kernel-width"])
case("bench dem missing packing", ["bench", "dem", os.path.join(work, "none.csv")], ["none.csv"])
case("bench dem --steps 0", ["bench", "dem", smoke_packing, "--steps", "0"], ["--steps"])
case("bench pfv bad packing", ["bench", "pfv", write("bad_bench.csv", "hello\n")], ["bad_bench.csv", "line 1"])
case("bench measure duplicated spheres", ["bench", "measure", os.path.join(work, "dup.csv")], ["duplicated"])

# --- every scenario key, outside its range or of the wrong type ---------------------------------
def keys_of(verb):
    text = subprocess.run([fb, verb, "--help-scenario"], capture_output=True, text=True).stdout
    rows = []
    for line in text.splitlines():
        if not line.startswith("| `"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        rows.append((cells[0].strip("`"), cells[1], cells[4]))
    return rows


def bad_values(kind, accepted):
    """Values outside `accepted` ("(0, 1]", "[1, 1e+07]", "band|disc", "true|false"...)."""
    vals = []
    if kind in ("real", "integer", "real[]"):
        acc = accepted.replace("`", "")
        if acc[:1] in "([" and "," in acc:
            lo_s, hi_s = acc[1:].split("]")[0].split(")")[0].split(",")[:2]
            lo_s, hi_s = lo_s.strip(), hi_s.strip().split()[0]
            if lo_s not in ("-inf",):
                lo = float(lo_s)
                vals.append(repr(lo - max(1.0, abs(lo))) if acc[0] == "[" else repr(lo))
            if hi_s not in ("inf",):
                hi = float(hi_s)
                vals.append(repr(hi * 2 + 1 if hi > 0 else hi + 1))
        vals.append('"text"')
        if kind == "integer":
            vals.append("1.5")
        else:
            vals.append("nan")
    elif kind == "bool":
        vals += ["1", '"yes"']
    else:
        if "|" in accepted:
            vals.append('"no_such_choice"')
        vals.append("[1, 2]")
    return vals


counted_keys = 0
for verb, scenario, runner in (("deposit", smoke_deposit, deposit), ("inject", smoke_inject, inject)):
    for key, kind, accepted in keys_of(verb):
        counted_keys += 1
        for v in bad_values(kind, accepted):
            if kind == "real[]" and v not in ('"text"',):
                v = "[%s]" % v
            runner("%s = %s" % (key, v), ["%s=%s" % (key, v)], [key])

# --- a full disk: the reason and the file asked for, no temporary left ---------------------------
# (a 64 KiB tmpfs in a private mount namespace; skipped where unprivileged namespaces are off)
full = os.path.join(work, "full")
os.makedirs(full)
if subprocess.run(["unshare", "-rm", "true"], capture_output=True).returncode == 0:
    script = ('mount -t tmpfs -o size=64k tmpfs "$1" && "$2" analytic diagram --count 1000 --no-plot --quiet '
              '--out "$1/d"; echo "rc=$?"; ls -a "$1/d"')
    r = subprocess.run(["unshare", "-rm", "sh", "-c", script, "sh", full, fb], capture_output=True, text=True)
    ok = ("rc=1" in r.stdout and "No space left on device" in r.stderr and "diagram.csv" in r.stderr
          and ".tmp" not in r.stdout)
    print(("ok:   " if ok else "FAIL: ") + "a full disk is reported as 'No space left on device' naming "
          "diagram.csv, exit 1, no temporary left: " + r.stderr.strip()[-300:], file=sys.stderr)
    if not ok:
        other.append("full disk: " + r.stdout + r.stderr)
else:
    print("skip: full-disk check (no unprivileged mount namespace here)", file=sys.stderr)

print("bad_inputs: %d keys of deposit/inject tried out of range" % counted_keys, file=sys.stderr)
for o in other:
    print("FAIL: " + o, file=sys.stderr)
print("bad_inputs: tried %d, refused cleanly %d (exit 2, named, nothing written), other %d"
      % (tried, clean, len(other)), file=sys.stderr)
sys.exit(1 if other else 0)
