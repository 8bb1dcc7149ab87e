# Shared helpers for the peer drivers (plain Python, imported by the YADE scripts and by
# /usr/bin/python3 drivers alike). Reads fluidize v1 packings and holds the project's defaults.
import math, os, sys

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
