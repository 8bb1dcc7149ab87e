# YADE 2023.02a DEM timing on a fluidize v1 packing (the paper's contact law).
#
#   yade -n -j1 -x bench/peers/yade_dem.py PACKING.csv STEPS [DT] [OUT.json]
#
# FrictMat(E = 1e7, ks/kn = 0.5, 30 deg) + Ip2_FrictMat_FrictMat_FrictPhys +
# Law2_ScGeom_FrictPhys_CundallStrack; cell periodic in x and z (y is periodic in YADE too, so the
# cell is three times taller than the layer); a fixed bottom box (top face at y = 0, twice the period
# wide, allowBiggerThanPeriod); gravity on the buoyant weight along -y; no damping while timing.
# DT defaults to fluidize's 0.3 min sqrt(m/kn).
#
# Pitfall (PEERS.md): a sphere whose bound already overlaps the bigger-than-period box at the first
# collider pass never gets its contact and falls through. So the packing is lifted by `gap`
# (beyond verletDist) and allowed to settle back on the box during a warm-up with local damping 0.2,
# which is not timed; then damping is set to 0 and STEPS steps are timed.
# JSON on stdout (last line) and in OUT.json if given.
import sys, os, json, time, math
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import peerlib as pl

args = sys.argv[1:]
if len(args) < 2:
    print("usage: yade -n -j1 -x yade_dem.py PACKING.csv STEPS [DT] [OUT.json]"); sys.exit(2)
path, steps = args[0], int(args[1])
lx, lz, rows = pl.read_packing(path)
dt = float(args[2]) if len(args) > 2 and float(args[2]) > 0 else pl.dt_fluidize(rows)
out = args[3] if len(args) > 3 else None
N = len(rows)
rmin = min(r[3] for r in rows)
verlet = 0.05 * rmin
gap = 5.0 * verlet  # both bounds are enlarged by verletDist: the gap must exceed 2 verletDist
ytop = max(r[1] + r[3] for r in rows)

from yade import utils
O.periodic = True
O.cell.hSize = Matrix3(lx, 0, 0, 0, 3.0 * (ytop + 4 * rmin), 0, 0, 0, lz)
mat = O.materials.append(FrictMat(young=pl.YOUNG, poisson=pl.KS_OVER_KN,
                                  frictionAngle=math.radians(pl.FRICTION_DEG), density=pl.RHO_S))
t = 2 * rmin
O.bodies.append(box(center=(lx / 2, -t / 2, lz / 2), extents=(lx, t / 2, lz), fixed=True, material=mat))
for (x, y, z, r) in rows:
    O.bodies.append(sphere((x, y + gap, z), r, material=mat))
newton = NewtonIntegrator(damping=0.2, gravity=(0, -pl.G_BUOY, 0))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()], allowBiggerThanPeriod=True,
                          verletDist=verlet),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys()],
                    [Law2_ScGeom_FrictPhys_CundallStrack()]),
    newton,
]
O.dt = dt
warm = 1500
tw = time.time()
O.run(warm, True)
warm_s = time.time() - tw
ymin = min(b.state.pos[1] - b.shape.radius for b in O.bodies if isinstance(b.shape, Sphere))
newton.damping = 0.0
O.timingEnabled = True
t0 = time.time()
O.run(steps, True)
wall = time.time() - t0
ymin2 = min(b.state.pos[1] - b.shape.radius for b in O.bodies if isinstance(b.shape, Sphere))
fallen = sum(1 for b in O.bodies if isinstance(b.shape, Sphere) and b.state.pos[1] - b.shape.radius < -0.1 * rmin)
split = {}
for e in O.engines:
    name = e.__class__.__name__
    split[name + "_s"] = e.execTime * 1e-9
contacts = sum(1 for I in O.interactions if I.isReal)
res = {"peer": "yade", "version": "2023.02a", "packing": os.path.abspath(path), "N": N, "steps": steps,
       "dt": dt, "threads": 1, "wall_s": wall, "us_per_particle_step": wall / (steps * N) * 1e6,
       "warmup_steps": warm, "warmup_s": warm_s, "contacts": contacts,
       "coordination": 2.0 * contacts / N, "min_bottom_gap_after_warmup": ymin,
       "min_bottom_gap_end": ymin2, "fallen_through_bottom": fallen, "engine_split_s": split, "unbalanced_force": utils.unbalancedForce(),
       "machine": pl.machine(), "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
pl.write_result(res, out)
