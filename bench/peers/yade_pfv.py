# YADE 2023.02a FlowEngine (PFV) on a fluidize v1 packing: permeability and phase timings.
#
#   yade -n -j1 -x bench/peers/yade_pfv.py PACKING.csv MODE [STEPS] [DP] [OUT.json|-] [DUP]
#     MODE  periodic : PeriodicFlowEngine, cell periodic in x and z, bottom and lid boxes
#           walled   : FlowEngine on the same spheres in a box of six aabbWalls x in [0, l],
#                      z in [0, s] (spheres crossing the planes x = 0, l, z = 0, s are cut by them)
#     STEPS number of timed coupled steps (default 20), DP imposed pressure drop (default 100 Pa)
#
# Permeability: pressure DP at the bottom boundary, 0 at the top boundary (the lid's lower face
# sits on the highest sphere surface, y = top = H), spheres blocked (blockedDOFs 'xyzXYZ'),
# one step, K = |flux(top)| H / (A DP) [m^2/(Pa s)], kappa0 = K mu / D^2. The flux balance
# (flux(bottom) + flux(top), relative) is reported to check the set-up.
# Timings (wall clock of O.run, one thread):
#   first_step_s   the first step: triangulation + geometry + factorization + one solve (+ one DEM
#                  step and the first collider pass, small)
#   step_ms        one coupled step after unblocking the spheres: DEM + volume rates + solve +
#                  forces, the mesh kept (meshUpdateInterval huge, defTolerance -1)
#   dem_step_ms    the same step with the flow engine switched off (dead)
#   flow_step_ms   step_ms - dem_step_ms: YADE's per-step fluid work
#   remesh_s       the step with updateTriangulation forced plus the step after it, minus two
#                  step_ms: retriangulation + geometry + factorization
# Gravity on the buoyant weight (1 - rho_f/rho_s) g along -y, so the pressure is the excess
# pressure. Spheres are not lifted (PEERS.md pitfall about the first contact with a box only
# matters over many steps; the timed steps move the spheres by far less than 1e-3 D).
import sys, os, json, time, math
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import peerlib as pl

args = sys.argv[1:]
if len(args) < 2 or args[1] not in ("periodic", "walled"):
    print("usage: yade -n -j1 -x yade_pfv.py PACKING.csv periodic|walled [STEPS] [DP] [OUT.json]")
    sys.exit(2)
path, mode = args[0], args[1]
steps = int(args[2]) if len(args) > 2 else 20
dp = float(args[3]) if len(args) > 3 else 100.0
out = args[4] if len(args) > 4 and args[4] != "-" else None
# duplicateThreshold as a multiple of the smaller period (PEERS.md: 0.3 failed with a lid far
# above the layer, 0.5 works; the lid here sits on the layer)
dup = float(args[5]) if len(args) > 5 else 0.5
lx, lz, rows = pl.read_packing(path)
N = len(rows)
rmean = sum(r[3] for r in rows) / N
D = 2 * rmean
top = max(y + r for (x, y, z, r) in rows)
H = top
A = lx * lz
dt = pl.dt_fluidize(rows)

from yade import utils
mat = O.materials.append(FrictMat(young=pl.YOUNG, poisson=pl.KS_OVER_KN,
                                  frictionAngle=math.radians(pl.FRICTION_DEG), density=pl.RHO_S))
t = D
if mode == "periodic":
    # everything is shifted up by yoff so no sphere is near the cell's y borders (YADE's cell is
    # periodic in y too; its height is three times the layer's)
    yoff = top + 2 * t
    O.periodic = True
    O.cell.hSize = Matrix3(lx, 0, 0, 0, 3.0 * (top + 2 * t), 0, 0, 0, lz)
    bot = O.bodies.append(box(center=(lx / 2, yoff - t / 2, lz / 2), extents=(lx, t / 2, lz),
                              fixed=True, material=mat))
    lid = O.bodies.append(box(center=(lx / 2, yoff + top + t / 2, lz / 2), extents=(lx, t / 2, lz),
                              fixed=True, material=mat))
    sph = [O.bodies.append(sphere((x, y + yoff, z), r, material=mat)) for (x, y, z, r) in rows]
    flow = PeriodicFlowEngine(duplicateThreshold=dup * min(lx, lz), wallIds=[-1, -1, bot, lid, -1, -1],
                              wallThickness=t)
    collider = InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()], allowBiggerThanPeriod=True,
                                     verletDist=0.05 * rmean)
else:
    walls = aabbWalls([(0, 0, 0), (lx, top, lz)], thickness=0, material=mat)
    wid = [O.bodies.append(w) for w in walls]
    bot, lid = wid[2], wid[3]
    sph = [O.bodies.append(sphere((x, y, z), r, material=mat)) for (x, y, z, r) in rows]
    flow = FlowEngine(wallIds=wid)
    collider = InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()], verletDist=0.05 * rmean)
pl.configure_flow(flow, [0, 0, 1, 1, 0, 0], [0, 0, dp, 0, 0, 0])
newton = NewtonIntegrator(damping=0.0, gravity=(0, -pl.G_BUOY, 0))
O.engines = [
    ForceResetter(), collider,
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys()], [Law2_ScGeom_FrictPhys_CundallStrack()]),
    flow, newton,
]
O.dt = dt
for i in sph:
    O.bodies[i].state.blockedDOFs = 'xyzXYZ'

def timed(n):
    t0 = time.time(); O.run(n, True); return time.time() - t0

first = timed(1)
q_top = flow.getBoundaryFlux(lid)
q_bot = flow.getBoundaryFlux(bot)
K = abs(q_top) * H / (A * dp)
# Kozeny-Carman with the layer's mean porosity (solid volume over A H)
vs = sum(4.0 / 3.0 * math.pi * r ** 3 for (_, _, _, r) in rows)
n = 1.0 - vs / (A * H)
K_kc = D ** 2 * n ** 3 / (180.0 * (1 - n) ** 2) / pl.MU
cells = flow.nCells()
p_mid = flow.getPorePressure((lx / 2, (yoff if mode == "periodic" else 0) + H / 2, lz / 2))

# coupled steps: spheres free, same boundary conditions, the mesh kept
for i in sph:
    O.bodies[i].state.blockedDOFs = ''
timed(2)
step_s = timed(steps) / steps
flow.dead = True
timed(2)
dem_s = timed(steps) / steps
flow.dead = False
timed(1)
flow.updateTriangulation = True
rem = timed(1)
rem_next = timed(1)
# YADE uses a new triangulation from the step after the one that builds it (its doc says so), and
# that next step is also expensive: count both excesses over a normal step.
remesh_s = rem + rem_next - 2.0 * step_s
res = {"peer": "yade", "version": "2023.02a", "engine": "PeriodicFlowEngine" if mode == "periodic" else "FlowEngine",
       "mode": mode, "packing": os.path.abspath(path), "N": N, "dp": dp, "H": H, "A": A,
       "flux_top": q_top, "flux_bottom": q_bot,
       "flux_balance_rel": abs(q_top + q_bot) / max(abs(q_top), 1e-300),
       "K": K, "kappa0": K * pl.MU / D ** 2, "porosity_layer": n, "K_over_KozenyCarman": K / K_kc,
       "p_mid_over_dp": p_mid / dp, "cells": cells, "dt": dt,
       "first_step_s": first, "step_ms": step_s * 1e3, "dem_step_ms": dem_s * 1e3,
       "flow_step_ms": (step_s - dem_s) * 1e3, "remesh_s": remesh_s, "remesh_step_s": rem,
       "step_after_remesh_s": rem_next, "timed_steps": steps, "duplicate_threshold_over_period": dup if mode == "periodic" else None, "threads": 1,
       "machine": pl.machine(), "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
pl.write_result(res, out)
