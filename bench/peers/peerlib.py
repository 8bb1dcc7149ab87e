# Shared helpers for the peer drivers (plain Python, imported by the YADE scripts and by
# /usr/bin/python3 drivers alike). Reads fluidize v1 packings and holds the project's defaults.
import json, math, os, sys

D_MEAN = 0.0166          # m
RHO_S = 2230.0           # kg/m3
RHO_F = 850.0            # kg/m3
MU = 0.0183              # Pa s
G = 9.81                 # m/s2
G_BUOY = (1.0 - RHO_F / RHO_S) * G   # gravity on the buoyant weight
YOUNG = 1e7              # Pa, kn = 2 E r1 r2 / (r1 + r2)
KS_OVER_KN = 0.5
FRICTION_DEG = 30.0
DT_FACTOR = 0.3          # dt = 0.3 min sqrt(m / kn)


def read_packing(path):
    """Returns (period_x, period_z, rows) with rows = [(x, y, z, r)], fluidize v1 format."""
    with open(path) as f:
        head = f.readline()
        if not head.startswith("# fluidize packing v1"):
            raise SystemExit("%s: line 1 = %r: must be '# fluidize packing v1 period_x=<l> period_z=<s>'"
                             % (path, head.strip()))
        kv = dict(t.split("=", 1) for t in head.split() if "=" in t)
        lx, lz = float(kv["period_x"]), float(kv["period_z"])
        rows = []
        for line in f:
            line = line.strip()
            if not line or line.startswith("#") or line.startswith("x,"):
                continue
            x, y, z, r = map(float, line.split(","))
            rows.append((x, y, z, r))
    return lx, lz, rows


def dt_fluidize(rows, young=YOUNG, rho=RHO_S):
    """dt = 0.3 min sqrt(m / kn) with kn = 2 E r1 r2/(r1 + r2) between two smallest spheres
    (= E r_min); the smallest sphere on the bottom (kn = E r as YADE's sphere-box) gives the same."""
    rmin = min(r[3] for r in rows)
    m = rho * 4.0 / 3.0 * math.pi * rmin ** 3
    return DT_FACTOR * math.sqrt(m / (young * rmin))


def machine():
    try:
        with open("/proc/cpuinfo") as f:
            model = [l.split(":", 1)[1].strip() for l in f if l.startswith("model name")]
    except OSError:
        model = ["?"]
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = -1.0
    return {"cpu": model[0] if model else "?", "cores": os.cpu_count(), "load1": round(load, 2)}


def here():
    return os.path.dirname(os.path.abspath(__file__))


def fluidize_bin():
    return os.environ.get("FLUIDIZE_BIN", "/work/main/build/fluidize")


def run_json(cmd, env=None, timeout=None):
    """Runs cmd; returns (dict or None, message). The JSON is the whole stdout or its last line
    that parses as a JSON object (YADE prints its banner on stdout first)."""
    import json, subprocess
    e = dict(os.environ, PYTHONUNBUFFERED="1", OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
    if env:
        e.update(env)
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, env=e, timeout=timeout)
    except FileNotFoundError as ex:
        return None, "not found: %s" % ex
    except subprocess.TimeoutExpired:
        return None, "timed out after %s s: %s" % (timeout, " ".join(cmd))
    try:
        return json.loads(p.stdout), "ok"
    except ValueError:
        pass
    for line in reversed(p.stdout.splitlines()):
        line = line.strip()
        if line.startswith("{"):
            try:
                return json.loads(line), "ok"
            except ValueError:
                continue
    tail = (p.stderr.strip().splitlines() or p.stdout.strip().splitlines() or ["(no output)"])[-3:]
    return None, "exit %d: %s" % (p.returncode, " | ".join(tail))


def fluidize_has(verb_words):
    """True when `fluidize <verb_words> --help` succeeds (the verb exists in this binary)."""
    import subprocess
    b = fluidize_bin()
    if not os.path.exists(b):
        return False, "fluidize binary %s does not exist (set FLUIDIZE_BIN)" % b
    p = subprocess.run([b] + verb_words + ["--help"], capture_output=True, text=True)
    if p.returncode != 0:
        return False, "%s %s: not available yet (exit %d)" % (b, " ".join(verb_words), p.returncode)
    return True, "ok"


def yade_cmd(script, *args):
    return ["yade", "-n", "-j1", "-x", os.path.join(here(), script)] + [str(a) for a in args]


def solid_between(rows, a, b):
    """Solid volume of the spheres (x, y, z, r) between heights a and b (exact spherical slices)."""
    s = 0.0
    for (_, y, _, r) in rows:
        lo, hi = max(a, y - r), min(b, y + r)
        if hi > lo:
            f = lambda h: math.pi * (r * r * h - h ** 3 / 3.0)
            s += f(hi - y) - f(lo - y)
    return s


def write_result(res, out):
    """Writes the driver's JSON result to `out` (atomically, if given) and prints it as the last
    stdout line, which the side-by-side scripts read."""
    if out:
        with open(out + ".tmp", "w") as f:
            json.dump(res, f, indent=1)
        os.replace(out + ".tmp", out)
    print(json.dumps(res))


def configure_flow(flow, pressure_walls, pressure_values):
    """The settings every YADE FlowEngine driver shares: CHOLMOD (useSolver=3), the project's
    viscosity, no permeability factor, remeshing only when the driver asks, the walls' own
    positions; `pressure_walls`/`pressure_values` are bndCondIsPressure/bndCondValue in YADE's
    order xmin, xmax, ymin, ymax, zmin, zmax."""
    flow.useSolver = 3
    flow.viscosity = MU
    flow.permeabilityFactor = 1.0
    flow.meshUpdateInterval = 10 ** 9
    flow.defTolerance = -1
    flow.boundaryUseMaxMin = [0] * 6
    flow.bndCondIsPressure = list(pressure_walls)
    flow.bndCondValue = list(pressure_values)
