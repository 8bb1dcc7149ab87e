# YADE 2023.02a PeriodicFlowEngine localized injection (issue 5's peer, a short part of a schedule).
#
#   yade -n -j1 -x bench/peers/yade_inject.py PACKING.csv [ASTAR [QSTAR_LIST [STEPS_PER_LEVEL [OUT.json|- [YINJ_D]]]]]
#     ASTAR          aperture a* = a / l of the band |x - l/2| < a/2 over the whole depth (default 0.1)
#     QSTAR_LIST     comma list of q* levels (default 2e-4,4e-4,6e-4), q* = q mu / (D^2 sigma'0),
#                    q = Q / s, sigma'0 = (1 - n) (rho_s - rho_f) g H
#     STEPS_PER_LEVEL coupled steps per level (default 50)
#     YINJ_D         height of the injection points above the bottom, in D (default 1.0)
#
# Set-up as yade_pfv.py (periodic): bottom box (no flux), lid box whose lower face is 1 D above the
# layer (pressure 0 there), gravity on the buoyant weight (the pressure is the excess pressure),
# spheres free, no damping, mesh kept within a level (defTolerance -1).
# Injection: clearImposedFlux(), then imposeFlux(point, -Q/n) on a grid of n points spaced about
# D/2 over the aperture at y = YINJ_D D (PEERS.md: points closer than about 1 D to the bottom fall in
# wall-adjacent cells and lose part of the flux), then updateTriangulation = True (the imposed
# fluxes are attached to cells when the mesh is built) -> one remesh per level.
# YADE 2023.02a segfaults on imposeFlux before the solver exists: one step is run first.
# Verification printed per level: the frozen check (first level, spheres blocked with zero
# velocity, one step; their velocities are given back for the free levels):
# flux out of the lid / Q must be 1; then for every level the mean over the level of flux(lid) / Q
# (not exactly 1 once grains move: the pore volume changes) and the inlet pressure
# p_inlet = mean of getPorePressure over the injection points, p* = p_inlet / sigma'0.
# Timings: remesh step (+ the step after), per coupled step (mean over the level).
#
# Optional flags (anywhere after the script name; without them the behaviour and the JSON keys
# are unchanged), added for studies/inject/yade_compare:
#   --frozen             keep the spheres blocked for every level (pure Darcy problem); JSON
#                        gains "frozen_all_levels": true
#   --probes FILE.json   at the end of every level, write getPorePressure at extra points (y
#                        measured from the bottom): the injection points, the same (x, z) grid at
#                        0.25 D and 0.5 D (bottom cells under the band), the band axis x = l/2
#                        (mean over a z grid) from 0.1 D to the layer top, and rows across x at
#                        0.25 D and 1 D (mean over z), and every cell's centre and pressure
#                        (getCellCenter, getCellPressure); also the spheres' speed at the end of
#                        the settle ("settle_motion")
#   --dump-packing FILE  write the settled spheres (after the 1500 settle steps, y from the
#                        bottom) in the fluidize v1 packing format, so fluidize can be run on the
#                        very same spheres
import sys, os, json, time, math
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import peerlib as pl

args = sys.argv[1:]
opt_frozen, opt_probes, opt_dump = False, None, None
_rest = []
_i = 0
while _i < len(args):
    if args[_i] == "--frozen":
        opt_frozen = True
    elif args[_i] in ("--probes", "--dump-packing"):
        if _i + 1 >= len(args):
            print("yade_inject.py: %s needs a file name" % args[_i]); sys.exit(2)
        if args[_i] == "--probes":
            opt_probes = args[_i + 1]
        else:
            opt_dump = args[_i + 1]
        _i += 1
    else:
        _rest.append(args[_i])
    _i += 1
args = _rest
if len(args) < 1:
    print("usage: yade -n -j1 -x yade_inject.py PACKING.csv [ASTAR [QSTAR_LIST [STEPS [OUT.json|- [YINJ_D]]]]]")
    sys.exit(2)
path = args[0]
astar = float(args[1]) if len(args) > 1 else 0.1
qstars = [float(v) for v in args[2].split(",")] if len(args) > 2 else [2e-4, 4e-4, 6e-4]
nsteps = int(args[3]) if len(args) > 3 else 50
out = args[4] if len(args) > 4 and args[4] != "-" else None
yinj_d = float(args[5]) if len(args) > 5 else 1.0
if not (0 < astar <= 1) or nsteps < 2 or any(q <= 0 for q in qstars):
    print("yade_inject.py: ASTAR in (0, 1], STEPS >= 2, q* > 0 required"); sys.exit(2)
lx, lz, rows = pl.read_packing(path)
N = len(rows)
rmean = sum(r[3] for r in rows) / N
D = 2 * rmean
top = max(y + r for (x, y, z, r) in rows)
A = lx * lz
vs = sum(4.0 / 3.0 * math.pi * r ** 3 for (_, _, _, r) in rows)
n_layer = 1.0 - vs / (A * top)
H = top
sigma0 = (1.0 - n_layer) * (pl.RHO_S - pl.RHO_F) * pl.G * H
dt = pl.dt_fluidize(rows)

from yade import utils
mat = O.materials.append(FrictMat(young=pl.YOUNG, poisson=pl.KS_OVER_KN,
                                  frictionAngle=math.radians(pl.FRICTION_DEG), density=pl.RHO_S))
t = D
lid_y = top + D
yoff = lid_y + 2 * t
O.periodic = True
O.cell.hSize = Matrix3(lx, 0, 0, 0, 3.0 * (lid_y + 2 * t), 0, 0, 0, lz)
bot = O.bodies.append(box(center=(lx / 2, yoff - t / 2, lz / 2), extents=(lx, t / 2, lz), fixed=True, material=mat))
lid = O.bodies.append(box(center=(lx / 2, yoff + lid_y + t / 2, lz / 2), extents=(lx, t / 2, lz), fixed=True, material=mat))
# PEERS.md / docs/peers.md pitfall: a sphere whose bound overlaps the box at the first collider pass
# never gets that contact and falls through; lift by 5 verletDist and let the layer settle back
# (flow engine off, damping 0.2, 1500 untimed steps) before any flow step.
verlet = 0.05 * rmean
lift = 5.0 * verlet
sph = [O.bodies.append(sphere((x, y + yoff + lift, z), r, material=mat)) for (x, y, z, r) in rows]
flow = PeriodicFlowEngine(duplicateThreshold=0.5 * min(lx, lz), wallIds=[-1, -1, bot, lid, -1, -1], wallThickness=t)
pl.configure_flow(flow, [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 0, 0])
newton = NewtonIntegrator(damping=0.2, gravity=(0, -pl.G_BUOY, 0))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()], allowBiggerThanPeriod=True, verletDist=verlet),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys()], [Law2_ScGeom_FrictPhys_CundallStrack()]),
    flow, newton,
]
O.dt = dt

a = astar * lx
x0 = lx / 2
nx = max(1, int(round(a / (0.5 * D))))
nz = max(1, int(round(lz / (0.5 * D))))
pts = [(x0 - a / 2 + (i + 0.5) * a / nx, yoff + yinj_d * D, (k + 0.5) * lz / nz) for i in range(nx) for k in range(nz)]

def set_flux(Q):
    flow.clearImposedFlux()
    for p in pts:
        flow.imposeFlux(p, -Q / len(pts))
    flow.updateTriangulation = True

def inlet_pressure():
    return sum(flow.getPorePressure(p) for p in pts) / len(pts)

probe_levels = []

def probe(qs, Q):
    zs = [(k + 0.5) * lz / nz for k in range(nz)]
    def zmean(x, y):
        return sum(flow.getPorePressure((x, yoff + y, z)) for z in zs) / len(zs)
    ys = [0.1 * D + 0.25 * D * j for j in range(int((H - 0.1 * D) / (0.25 * D)) + 1)]
    xs = [(i + 0.5) * lx / 128 for i in range(128)]
    rec = {"q_star": qs, "Q": Q, "sigma0_pa": sigma0, "flux_lid_over_Q": flow.getBoundaryFlux(lid) / Q,
           "injection_points": [[p[0], p[1] - yoff, p[2], flow.getPorePressure(p)] for p in pts],
           "bottom_grid": {}, "axis": [[y, zmean(x0, y)] for y in ys], "rows": {}}
    for hd in (0.25, 0.5):
        rec["bottom_grid"]["%g" % hd] = [[p[0], hd * D, p[2], flow.getPorePressure((p[0], yoff + hd * D, p[2]))] for p in pts]
    for hd in (0.25, 1.0):
        rec["rows"]["%g" % hd] = [[x, zmean(x, hd * D)] for x in xs]
    cells = []
    for c in range(flow.nCells()):
        cc = flow.getCellCenter(c)
        cells.append([round(cc[0], 7), round(cc[1] - yoff, 7), round(cc[2], 7), flow.getCellPressure(c)])
    rec["cells"] = cells
    probe_levels.append(rec)

levels = []
frozen = None
t_all = time.time()
flow.dead = True
t0 = time.time(); O.run(1500, True); settle_s = time.time() - t0
newton.damping = 0.0
flow.dead = False
fallen = sum(1 for i in sph if O.bodies[i].state.pos[1] - O.bodies[i].shape.radius < yoff - 0.1 * rmean)
settle_motion = None
if opt_probes:
    # the bed's motion left at the end of the settle (blocked spheres keep their velocity in YADE)
    vy = [O.bodies[i].state.vel[1] for i in sph]
    sp = [O.bodies[i].state.vel.norm() for i in sph]
    settle_motion = {"mean_speed": sum(sp) / N, "max_speed": max(sp), "mean_vy": sum(vy) / N}
if opt_dump:
    with open(opt_dump, "w") as f:
        f.write("# fluidize packing v1 period_x=%.17g period_z=%.17g\n" % (lx, lz))
        f.write("# spheres of %s after yade_inject.py's lift and 1500 settle steps (YADE 2023.02a), y from the bottom box\n" % os.path.basename(path))
        f.write("x,y,z,radius\n")
        for i in sph:
            b = O.bodies[i]
            px, pz = b.state.pos[0] % lx, b.state.pos[2] % lz
            f.write("%.17g,%.17g,%.17g,%.17g\n" % (px, b.state.pos[1] - yoff, pz, b.shape.radius))
# the solver exists only after a first step: imposeFlux before it crashes YADE 2023.02a (segfault)
# YADE keeps a blocked body's velocity (and moves it with it): the spheres still rise at a few
# mm/s after the settle (studies/inject/yade_compare), which draws fluid in during the frozen
# check. Zero the velocities while blocked and give them back when the free levels start.
kept_vel = {}
for i in sph:
    O.bodies[i].state.blockedDOFs = 'xyzXYZ'
    kept_vel[i] = (Vector3(O.bodies[i].state.vel), Vector3(O.bodies[i].state.angVel))
    O.bodies[i].state.vel = Vector3(0, 0, 0)
    O.bodies[i].state.angVel = Vector3(0, 0, 0)
t0 = time.time(); O.run(1, True); first_mesh = time.time() - t0
for li, qs in enumerate(qstars):
    Q = qs * D * D * sigma0 / pl.MU * lz
    set_flux(Q)
    if li == 0:
        t0 = time.time(); O.run(1, True); first = time.time() - t0
        t0 = time.time(); O.run(1, True); second = time.time() - t0
        frozen = {"q_star": qs, "Q": Q, "flux_lid_over_Q": flow.getBoundaryFlux(lid) / Q,
                  "flux_bottom_over_Q": flow.getBoundaryFlux(bot) / Q,
                  "p_inlet_pa": inlet_pressure(), "p_star": inlet_pressure() / sigma0,
                  "first_step_s": first_mesh, "remesh_step_s": first, "step_after_remesh_s": second}
        if not opt_frozen:
            for i in sph:
                O.bodies[i].state.blockedDOFs = ''
                O.bodies[i].state.vel, O.bodies[i].state.angVel = kept_vel[i]
        set_flux(Q)
    t0 = time.time(); O.run(1, True); rem = time.time() - t0
    t0 = time.time(); O.run(1, True); rem2 = time.time() - t0
    ps, fl = [], []
    t0 = time.time()
    for s in range(nsteps):
        O.run(1, True)
        ps.append(inlet_pressure())
        fl.append(flow.getBoundaryFlux(lid) / Q)
    wall = time.time() - t0
    # the measurement calls cost time too: time a second run without them
    t0 = time.time(); O.run(nsteps, True); wall2 = time.time() - t0
    pm = sum(ps[nsteps // 2:]) / (nsteps - nsteps // 2)
    if opt_probes:
        probe(qs, Q)
    # YADE counts some imposeFlux points 0 or 2 times (see docs/peers.md): the frozen ratio
    # flux(lid)/Q is a whole number of points over their count; p* rescaled to the flux that
    # really entered is reported beside the raw one
    fr = frozen["flux_lid_over_Q"] if frozen else 1.0
    levels.append({"q_star": qs, "Q": Q, "p_inlet_pa": pm, "p_star": pm / sigma0,
                   "p_star_last": ps[-1] / sigma0, "p_star_per_entered_flux": pm / sigma0 / fr, "flux_lid_over_Q_mean": sum(fl) / len(fl),
                   "remesh_step_s": rem, "step_after_remesh_s": rem2,
                   "step_ms_with_probes": wall / nsteps * 1e3, "step_ms": wall2 / nsteps * 1e3,
                   "steps": 2 * nsteps + 2})
    print("level q*=%.3g p*=%.4f flux(lid)/Q=%.4f step %.1f ms remesh %.2f s" %
          (qs, pm / sigma0, sum(fl) / len(fl), wall2 / nsteps * 1e3, rem), flush=True)
fz = frozen["flux_lid_over_Q"]
res = {"points_counted": fz * len(pts),
       "peer": "yade", "version": "2023.02a", "engine": "PeriodicFlowEngine", "packing": os.path.abspath(path),
       "N": N, "a_star": astar, "aperture_m": a, "injection_points": len(pts), "injection_height_D": yinj_d,
       "H": H, "porosity_layer": n_layer, "sigma0_pa": sigma0, "cells": flow.nCells(), "dt": dt,
       "frozen_check": frozen, "levels": levels, "settle_steps": 1500, "settle_s": settle_s,
       "fallen_through_bottom_after_settle": fallen,
       "fallen_through_bottom_end": sum(1 for i in sph if O.bodies[i].state.pos[1] - O.bodies[i].shape.radius < yoff - 0.1 * rmean),
       "step_ms_min": min(l["step_ms"] for l in levels), "wall_s": time.time() - t_all,
       "machine": pl.machine(), "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
if opt_frozen:
    res["frozen_all_levels"] = True
if opt_probes:
    with open(opt_probes, "w") as f:
        json.dump({"settle_motion": settle_motion, "D": D, "H": H, "period_x": lx, "period_z": lz, "a_star": astar, "levels": probe_levels}, f)
pl.write_result(res, out)
