# YADE 2023.02a periodic deposition -> fluidize packing v1.
#
#   yade -n -j1 -x bench/peers/yade_deposit.py OUT.csv N PERIOD_X_IN_D PERIOD_Z_IN_D [SEED [DEPOSITION_FRICTION_DEG [UNB1 KE1 [MAX1]]]]
#   MAX1: cap on the phase-1 steps (default 400000); a frictionless layer creeps for very long.
#   UNB1, KE1: the phase-1 stopping thresholds (unbalanced force, kinetic energy / (weight D)),
#   default 1e-2 and 1e-6; the committed 5-deg packings and yade_periodic_1000_dense used 1e-3 1e-9.
#
# Gravity acts along -y directly in YADE (no axis conversion). The cell is periodic in x and z;
# y is made "periodic" too by YADE, so the cell is made several times taller than the cloud and
# nothing ever wraps vertically. The bottom is a box whose top face is at y = 0, twice the period
# wide (allowBiggerThanPeriod), with a thickness of one diameter.
#
# Protocol (the project's shared defaults): D = 0.0166 m, diameters uniform in D(1 +- 0.02),
# rho_s = 2230, gravity on the buoyant weight (1 - 850/2230) g, FrictMat E = 1e7, ks/kn = 0.5,
# friction 5 deg during deposition, local damping 0.2, dt = 0.3 min sqrt(m/kn); once the layer is
# still (unbalanced force < 1e-3 and kinetic energy tiny), friction is set to 30 deg on the
# materials and the existing contacts and the layer is relaxed a little more.
# Output: y shifted by the largest bottom overlap so that min(y - r) = 0 (read_packing requires
# y >= r), x and z wrapped into [0, period).
import sys, math, random, json, time
import os
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import peerlib as pl  # noqa: E402

args = sys.argv[1:]
if len(args) < 4:
    print("usage: yade -n -j1 -x yade_deposit.py OUT.csv N PERIOD_X_IN_D PERIOD_Z_IN_D [SEED]")
    sys.exit(2)
out = args[0]
N = int(args[1])
D = 0.0166
lx = float(args[2]) * D
lz = float(args[3]) * D
seed = int(args[4]) if len(args) > 4 else 1
phi_dep_deg = float(args[5]) if len(args) > 5 else 5.0
unb1 = float(args[6]) if len(args) > 6 else 1e-2
ke1 = float(args[7]) if len(args) > 7 else 1e-6
max1 = int(args[8]) if len(args) > 8 else 400000
rng = random.Random(seed)

rho_s, rho_f, g = 2230.0, 850.0, 9.81
g_buoy = (1.0 - rho_f / rho_s) * g
E, alpha = 1e7, 0.5
phi_dep, phi_final = math.radians(phi_dep_deg), math.radians(30.0)

# --- random loose cloud (random sequential addition, porosity ~0.8), centres >= D above the box
r_mean = D / 2
radii = [r_mean * (1.0 + 0.02 * (2.0 * rng.random() - 1.0)) for _ in range(N)]
vs = sum(4.0 / 3.0 * math.pi * r ** 3 for r in radii)
cloud_h = vs / (0.2 * lx * lz)
y0 = D
y1 = y0 + cloud_h
cellsz = 1.05 * D * 1.02
nx, nz = max(1, int(lx / cellsz)), max(1, int(lz / cellsz))
grid = {}
centres = []
def pdist2(a, b):
    dx = a[0] - b[0]; dx -= lx * round(dx / lx)
    dz = a[2] - b[2]; dz -= lz * round(dz / lz)
    dy = a[1] - b[1]
    return dx * dx + dy * dy + dz * dz
for i, r in enumerate(radii):
    for attempt in range(100000):
        c = (rng.random() * lx, y0 + rng.random() * (y1 - y0), rng.random() * lz)
        ix, iy, iz = int(c[0] / lx * nx) % nx, int((c[1] - y0) / cellsz), int(c[2] / lz * nz) % nz
        ok = True
        for ddx in (-1, 0, 1):
            for ddy in (-1, 0, 1):
                for ddz in (-1, 0, 1):
                    for j in grid.get(((ix + ddx) % nx, iy + ddy, (iz + ddz) % nz), ()):
                        if pdist2(c, centres[j]) < (r + radii[j] + 0.05 * D) ** 2:
                            ok = False; break
                    if not ok: break
                if not ok: break
            if not ok: break
        if ok:
            centres.append(c)
            grid.setdefault((ix, iy, iz), []).append(i)
            break
    else:
        raise RuntimeError("could not place sphere %d" % i)

from yade import utils
O.periodic = True
cell_h = 3.0 * (y1 + D)
O.cell.hSize = Matrix3(lx, 0, 0, 0, cell_h, 0, 0, 0, lz)
mat = O.materials.append(FrictMat(young=E, poisson=alpha, frictionAngle=phi_dep, density=rho_s))
t = D
bottom = O.bodies.append(box(center=(lx / 2, -t / 2, lz / 2), extents=(lx, t / 2, lz), fixed=True,
                             material=mat))
ids = [O.bodies.append(sphere(c, r, material=mat)) for c, r in zip(centres, radii)]

O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()], allowBiggerThanPeriod=True,
                          verletDist=0.05 * D),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys()],
                    [Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(damping=0.2, gravity=(0, -g_buoy, 0)),
]
m_min = rho_s * 4.0 / 3.0 * math.pi * min(radii) ** 3
kn_max = E * max(radii)  # 2 E r r / (2 r); sphere-box uses the sphere radius too
O.dt = 0.3 * math.sqrt(m_min / kn_max)

def kinetic():
    return sum(0.5 * O.bodies[i].state.mass * O.bodies[i].state.vel.squaredNorm() for i in ids)
def wall_weight():
    return sum(4.0 / 3.0 * math.pi * r ** 3 * rho_s * g_buoy for r in radii)

t0 = time.time()
W = wall_weight()
def settle(max_steps, chunk=2000, tol_unb=1e-3, tol_ke=1e-9):
    done = 0
    while done < max_steps:
        O.run(chunk, True); done += chunk
        unb = utils.unbalancedForce()
        ke = kinetic() / W / D  # kinetic energy over (weight x D)
        ytop = max(O.bodies[i].state.pos[1] + O.bodies[i].shape.radius for i in ids)
        print("step %d t=%.3f unb=%.2e ke/(WD)=%.2e top=%.4f  (%.0f s)" %
              (O.iter, O.time, unb, ke, ytop, time.time() - t0), flush=True)
        if O.iter > 4000 and unb < tol_unb and ke < tol_ke:
            return True
    return False

# Phase 1 stops at the issue-3 threshold (unbalanced force < 0.01, kinetic energy small): a
# frictionless layer keeps creeping slowly for a long time after that without changing much.
ok1 = settle(max1, tol_unb=unb1, tol_ke=ke1)
# restore the final friction on the material and every existing contact
O.materials[mat].frictionAngle = phi_final
for I in O.interactions:
    if I.isReal:
        I.phys.tangensOfFrictionAngle = math.tan(phi_final)
ok2 = settle(100000)
print("settled: %s %s" % (ok1, ok2))

ys = [O.bodies[i].state.pos[1] for i in ids]
shift = -min(O.bodies[i].state.pos[1] - O.bodies[i].shape.radius for i in ids)
rows = []
for i in ids:
    b = O.bodies[i]
    p = b.state.pos
    x = p[0] % lx; z = p[2] % lz
    if x >= lx: x = 0.0
    if z >= lz: z = 0.0
    rows.append((x, p[1] + shift, z, b.shape.radius))
# height: mean of the top sphere surfaces over the upper layer (centres within 1 D of the top) is
# noisy; use the solid volume fraction up to the altitude where it drops: H from the profile.
vs = sum(4.0 / 3.0 * math.pi * r[3] ** 3 for r in rows)
ytop_max = max(r[1] + r[3] for r in rows)
# H such that the solids below y=H over H*A give the bulk porosity of the lower part:
# measure bulk porosity between 2D and ytop-3D by slicing spheres exactly.
A = lx * lz
a, b = 2 * D, ytop_max - 3 * D
n_bulk = 1.0 - pl.solid_between(rows, a, b) / (A * (b - a))
H = vs / (A * (1.0 - n_bulk))  # height of a layer of the bulk porosity holding all solids
import os
tmp = out + ".tmp"
with open(tmp, "w") as f:
    f.write("# fluidize packing v1 period_x=%.17g period_z=%.17g\n" % (lx, lz))
    f.write("# made by YADE 2023.02a bench/peers/yade_deposit.py N=%d seed=%d: D=%.4g m +-2%% uniform, "
            "rho_s=%g, buoyant g=%.4g, E=%g, ks/kn=%g, friction %g deg deposition then 30 deg, "
            "local damping 0.2, dt=%.4g s, phase-1 stop unb<%g ke<%g or %d steps, steps=%d; bulk porosity %.4f (between 2D and top-3D), "
            "H=%.4f m = %.2f D, top sphere surface %.4f m\n" %
            (N, seed, D, rho_s, g_buoy, E, alpha, phi_dep_deg, O.dt, unb1, ke1, max1, O.iter, n_bulk, H, H / D, ytop_max))
    f.write("x,y,z,radius\n")
    for r in rows:
        f.write("%.17g,%.17g,%.17g,%.17g\n" % r)
os.replace(tmp, out)
print(json.dumps({"file": out, "N": N, "period_x": lx, "period_z": lz, "steps": O.iter, "dt": O.dt,
                  "porosity_bulk": n_bulk, "H": H, "H_over_D": H / D, "top": ytop_max,
                  "bottom_shift": shift, "settled": bool(ok1 and ok2),
                  "wall_s": time.time() - t0}))
