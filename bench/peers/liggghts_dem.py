#!/usr/bin/python3
"""LIGGGHTS 3.8 DEM timing on a fluidize v1 packing.

usage: liggghts_dem.py PACKING.csv STEPS [--dt DT] [--model hooke|hooke/stiffness] [--keep DIR]
JSON on stdout: us_per_particle_step = Loop time / (steps N), one process, one thread.

Set-up: atom_style granular, boundary p f p (periodic x, z), fix wall/gran on the plane y = 0,
gravity on the buoyant weight along -y, fix nve/sphere, dt = fluidize's 0.3 min sqrt(m/kn).
Stiffness mapping (see docs/peers.md):
  model hooke (the issue's `pair gran model hooke tangential history`): LIGGGHTS computes
    kn = 16/15 sqrt(R*) Y* (15 m* v_c^2 / (16 sqrt(R*) Y*))^(1/5) and kt = kn.
    With kn = 2 E R* (YADE/fluidize, R* = r1 r2/(r1+r2)) as the target for the mean sphere pair and
    v_c = 1 m/s, Y* = kn^(5/4) / (16/15 sqrt(R*) m*^(1/4) v_c^(1/2)); Y = 2 (1 - nu^2) Y*.
    For equal spheres kn grows like r as in YADE; kt/kn = 1 (not 0.5): the hooke model has no ratio.
  model hooke/stiffness: kn and kt given directly (kn = E r_mean, kt = 0.5 kn), constant per type.
Restitution 1 (no viscous damping, as fluidize without a restitution), friction tan 30 deg.
A warm-up of 500 steps (not timed) precedes the timed run.
"""
import argparse, json, math, os, re, subprocess, sys, tempfile, time
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peerlib as pl


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("packing")
    ap.add_argument("steps", type=int)
    ap.add_argument("--dt", type=float, default=0.0)
    ap.add_argument("--model", default="hooke", choices=["hooke", "hooke/stiffness"])
    ap.add_argument("--warmup", type=int, default=500)
    ap.add_argument("--keep", default=None, help="directory to keep the input/log files")
    a = ap.parse_args()
    if a.steps <= 0:
        print("liggghts_dem.py: STEPS = %d: must be > 0" % a.steps, file=sys.stderr); sys.exit(2)
    lx, lz, rows = pl.read_packing(a.packing)
    N = len(rows)
    dt = a.dt if a.dt > 0 else pl.dt_fluidize(rows)
    r_mean = sum(r[3] for r in rows) / N
    ytop = max(r[1] + r[3] for r in rows)
    work = a.keep or tempfile.mkdtemp(prefix="liggghts_dem_")
    os.makedirs(work, exist_ok=True)
    data = os.path.join(work, "packing.data")
    with open(data, "w") as f:
        f.write("fluidize packing %s\n\n%d atoms\n1 atom types\n\n" % (a.packing, N))
        f.write("0 %.17g xlo xhi\n0 %.17g ylo yhi\n0 %.17g zlo zhi\n\nAtoms\n\n" % (lx, 3.0 * ytop, lz))
        for i, (x, y, z, r) in enumerate(rows):
            f.write("%d 1 %.17g %.17g %.17g %.17g %.17g\n" % (i + 1, 2 * r, pl.RHO_S, x, y, z))
    nu = 0.3
    kn_target = pl.YOUNG * r_mean            # 2 E R*, R* = r/2 for the mean pair
    reff = r_mean / 2.0
    meff = pl.RHO_S * 4.0 / 3.0 * math.pi * r_mean ** 3 / 2.0
    vc = 1.0
    yeff = kn_target ** 1.25 / (16.0 / 15.0 * math.sqrt(reff) * meff ** 0.25 * vc ** 0.5)
    young_lig = 2.0 * (1.0 - nu * nu) * yeff
    kn_check = 16. / 15. * math.sqrt(reff) * yeff * (15. * meff * vc * vc / (16. * math.sqrt(reff) * yeff)) ** 0.2
    mu_f = math.tan(math.radians(pl.FRICTION_DEG))
    if a.model == "hooke":
        mat = ("fix m5 all property/global characteristicVelocity scalar %.17g\n" % vc)
        model = "hooke tangential history"
    else:
        mat = ("fix m5 all property/global kn peratomtypepair 1 %.17g\n"
               "fix m6 all property/global kt peratomtypepair 1 %.17g\n"
               "fix m7 all property/global gamman peratomtypepair 1 0\n"
               "fix m8 all property/global gammat peratomtypepair 1 0\n" % (kn_target, pl.KS_OVER_KN * kn_target))
        model = "hooke/stiffness tangential history"
    skin = 0.1 * r_mean
    inp = os.path.join(work, "in.bench")
    with open(inp, "w") as f:
        f.write("""atom_style granular
atom_modify map array
boundary p f p
newton off
communicate single vel yes
units si
processors 1 1 1
read_data {data}
neighbor {skin:.17g} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {Y:.17g}
fix m2 all property/global poissonsRatio peratomtype {nu}
fix m3 all property/global coefficientRestitution peratomtypepair 1 1.0
fix m4 all property/global coefficientFriction peratomtypepair 1 {mu:.17g}
{mat}
pair_style gran model {model}
pair_coeff * *
timestep {dt:.17g}
fix gravi all gravity {g:.17g} vector 0.0 -1.0 0.0
fix bottom all wall/gran model {model} primitive type 1 yplane 0.0
fix integr all nve/sphere
thermo_style custom step atoms ke
thermo 100000
run {warm}
run {steps}
""".format(data=data, skin=skin, Y=young_lig, nu=nu, mu=mu_f, mat=mat, model=model, dt=dt,
           g=pl.G_BUOY, warm=a.warmup, steps=a.steps))
    log = os.path.join(work, "log.liggghts")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    t0 = time.time()
    p = subprocess.run(["liggghts", "-in", inp, "-log", log, "-echo", "none", "-screen", "none"],
                       cwd=work, env=env, capture_output=True, text=True)
    wall_total = time.time() - t0
    text = open(log).read() if os.path.exists(log) else ""
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    if p.returncode != 0 or len(loops) < 2:
        err = [l for l in text.splitlines() if "ERROR" in l] or (p.stderr or p.stdout).splitlines()[-5:]
        print(json.dumps({"peer": "liggghts", "error": err, "work": work}))
        sys.exit(1)
    T, procs, S, n_at = float(loops[-1][0]), int(loops[-1][1]), int(loops[-1][2]), int(loops[-1][3])
    pair_s = re.findall(r"^Pair\s*\|\s*([0-9.eE+-]+)", text, re.M)
    neigh_s = re.findall(r"^Neigh\s*\|\s*([0-9.eE+-]+)", text, re.M)
    res = {"peer": "liggghts", "version": "3.8.0 (Debian)", "model": model, "packing": os.path.abspath(a.packing),
           "N": N, "atoms_end": n_at, "steps": S, "dt": dt, "threads": procs, "loop_s": T,
           "us_per_particle_step": T / (S * n_at) * 1e6,
           "pair_s": float(pair_s[-1]) if pair_s else None, "neigh_s": float(neigh_s[-1]) if neigh_s else None,
           "kn_mean_pair": kn_check if a.model == "hooke" else kn_target,
           "kt_over_kn": 1.0 if a.model == "hooke" else pl.KS_OVER_KN,
           "youngsModulus_liggghts": young_lig, "characteristicVelocity": vc,
           "warmup_steps": a.warmup, "wall_total_s": wall_total, "work": work,
           "machine": pl.machine(), "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    if n_at != N:
        res["warning"] = "atoms lost: %d of %d remain" % (n_at, N)
    print(json.dumps(res))


if __name__ == "__main__":
    main()
