// DEM engine implementation. Layout and hot loops:
//   * one array per quantity (positions, velocities, spins, radii, ...), indexed by particle;
//   * a half Verlet list (each pair once, j > i) in CSR form, built from a cell list with cells of
//     size 2 r_max + skin, rebuilt only when the largest displacement since the last build
//     exceeds skin/2 (checked exactly every step in the integration loop);
//   * the contact history (tangential force, last normal, normal force, overlap) lives in the
//     list entry and is carried to the new list on a rebuild;
//   * threads: a step runs on a ThreadTeam of T threads (core/team.hpp: created with the System,
//     or shared with the run's fluid; its helpers meet the caller at each step with a short
//     adaptive spin instead of a sleep); the pair loop's owners are cut
//     into chunks of about equal list entries, shared by pairs of threads from both ends
//     (split_owners); each contact's force is written to its own slot and each particle sums its
//     slots in a fixed order in the integration: no atomics, and the result does not depend on
//     the thread count or on which thread computed what;
//   * nothing is allocated in step() apart from a (rare) list rebuild growing its vectors.
#include "dem/system.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "core/binary.hpp"
#include "core/constants.hpp"
#include "core/team.hpp"
#include "dem/contact.hpp"
#include "dem/params.hpp"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define FLUIDIZE_DEM_CLONES __attribute__((target_clones("default", "arch=x86-64-v3")))
#else
#define FLUIDIZE_DEM_CLONES
#endif

namespace fluidize::dem {

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// Contact history of one list entry (64 bytes: one cache line).
struct Hist {
  Vec3 fs;          ///< tangential force on the owner i [N]
  Vec3 n;           ///< normal at the last step (i -> j)
  double fn = 0.0;  ///< normal force magnitude at the last step [N]
  double un = 0.0;  ///< overlap at the last step [m]; 0 = not in contact
};

/// Position and radius packed in 32 bytes: the one gather the pair loop does for every entry.
struct alignas(32) PosRad {
  double x, y, z, r;
};

struct WallHist {
  Vec3 fs;
  double fn = 0.0;
  double un = 0.0;
  Vec3 f, t;  ///< force and torque on the particle this step (valid while un != 0)
};

struct Wall {
  int axis = 1;        ///< 0 x, 1 y, 2 z
  double pos = 0.0;    ///< plane coordinate
  double sign = 1.0;   ///< +1: particles live at coordinate > pos
  std::int32_t code = ContactForce::kBottom;
  std::vector<std::uint32_t> candidates;
  std::vector<WallHist> hist;  ///< one per particle (un = 0 for every particle not a candidate)
};

inline double wrap_delta(double d, double L, double half) {
  if (d > half) return d - L;
  if (d < -half) return d + L;
  return d;
}

inline double sgn(double a) { return static_cast<double>((a > 0.0) - (a < 0.0)); }

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("dem::System: " + what);
}

}  // namespace

struct System::Impl {
  SystemConfig cfg;
  std::size_t n = 0;
  double lx = 0, lz = 0, hlx = 0, hlz = 0;
  bool px = true, pz = true;

  std::vector<Vec3> x, v, w, ext_f, ext_t, f_out, t_out, x_build;
  std::vector<PosRad> xr;  // copy of x and r for the pair loop
  std::vector<double> r, m, inv_m, inv_I, weight;
  std::vector<std::uint8_t> fixed;  // bit 0 translation, bit 1 rotation

  int T = 1;
  // The contact forces of a step, summed so that the result does not depend on the number of
  // threads, bit for bit. Per particle i, own_sum[i] is the sum of the forces (and torques on i)
  // of the entries it owns, in increasing k from zero, formed by the pair loop. Per entry k, the
  // force with its torque on the partner j goes to part[rev_pos[k]], in the order of the partners,
  // so that each particle reads its partner entries contiguously (j gets -f); zero while the pair
  // does not touch, so the sum needs no test. Each particle adds, in this fixed order, its partner
  // entries by increasing k, its own sum, then the walls.
  struct EntryForce {
    Vec3 f, t;
  };
  std::vector<EntryForce> own_sum, part;
  std::vector<std::uint32_t> rev_start, rev_pos;  ///< partner entries of p: part[rev_start[p]..rev_start[p+1])

  // Verlet list (CSR) and history.
  std::vector<std::uint32_t> nstart, nj, old_start, old_j;
  std::vector<Hist> hist, old_hist;
  std::vector<std::uint32_t> owner_split;
  std::vector<Wall> walls;
  bool dirty = true;
  double skin_abs = 0.0, rmax = 0.0, rmean = 0.0;

  // Cell list scratch.
  std::vector<std::uint32_t> cell_of, cell_start, cell_list;
  std::vector<PosRad> cpos;  // xr in cell_list order
  std::vector<std::vector<std::uint32_t>> tl_j;  // per-thread list buffers of a rebuild

  double dt = 0.0, time = 0.0;
  long nsteps = 0;
  double tanphi = 0.0, ks_ratio = 0.5, e2 = 2e7, beta2 = 0.0;
  StepTimings tim;

  Impl(const Packing& p, const SystemConfig& c) : cfg(c) {
    n = p.size();
    check(n > 0, "empty packing");
    check(p.radii.size() == n, "radii and centres differ in size");
    // ranges of the scenario keys (dem/params.hpp), then what no key covers
    if (const auto bad = check_config(c)) check(false, bad->key + " = " + bad->value + ": " + bad->rule);
    check(c.fluid_density < c.density, "fluid_density must be below density");
    check(c.gravity >= 0 && std::isfinite(c.gravity), "gravity must be >= 0");
    check(c.threads >= 1, "threads must be >= 1");
    set_friction(c.contact.friction_deg);
    set_damping(c.local_damping);
    px = c.boundaries.periodic_x;
    pz = c.boundaries.periodic_z;
    lx = p.period_x;
    lz = p.period_z;
    check(lx > 0 && lz > 0, "periods must be > 0");
    hlx = 0.5 * lx;
    hlz = 0.5 * lz;
    ks_ratio = c.contact.stiffness_ratio;
    e2 = 2.0 * c.contact.young;
    beta2 = damping_factor(c.contact.restitution);

    x = p.centers;
    r = p.radii;
    v.assign(n, Vec3{});
    w.assign(n, Vec3{});
    ext_f.assign(n, Vec3{});
    ext_t.assign(n, Vec3{});
    f_out.assign(n, Vec3{});
    t_out.assign(n, Vec3{});
    m.resize(n);
    inv_m.resize(n);
    inv_I.resize(n);
    weight.resize(n);
    fixed.assign(n, 0);
    double rsum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      check(r[i] > 0 && std::isfinite(r[i]), "radius must be > 0");
      const Vec3& q = x[i];
      check(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z), "non-finite centre");
      const double vol = 4.0 / 3.0 * kPi * r[i] * r[i] * r[i];
      m[i] = c.density * vol;
      inv_m[i] = 1.0 / m[i];
      inv_I[i] = 1.0 / (0.4 * m[i] * r[i] * r[i]);
      weight[i] = (c.density - c.fluid_density) * vol * c.gravity;
      rmax = std::max(rmax, r[i]);
      rsum += r[i];
      if (px) x[i].x -= lx * std::floor(x[i].x / lx);
      if (pz) x[i].z -= lz * std::floor(x[i].z / lz);
    }
    rmean = rsum / static_cast<double>(n);
    xr.resize(n);
    for (std::size_t i = 0; i < n; ++i) xr[i] = {x[i].x, x[i].y, x[i].z, r[i]};
    x_build = x;
    skin_abs = c.skin * 2.0 * rmean;
    const double cutoff = 2.0 * rmax + skin_abs;
    if (px) check(lx > 2.0 * cutoff, "period_x must exceed twice the cut-off 2 r_max + skin");
    if (pz) check(lz > 2.0 * cutoff, "period_z must exceed twice the cut-off 2 r_max + skin");

    auto add_wall = [&](int axis, double pos, double sign, std::int32_t code) {
      Wall wl;
      wl.axis = axis;
      wl.pos = pos;
      wl.sign = sign;
      wl.code = code;
      wl.hist.assign(n, WallHist{});
      walls.push_back(std::move(wl));
    };
    if (c.boundaries.bottom) add_wall(1, 0.0, 1.0, ContactForce::kBottom);
    if (c.boundaries.lid) add_wall(1, c.boundaries.lid_height, -1.0, ContactForce::kLid);
    if (!px) {
      add_wall(0, 0.0, 1.0, ContactForce::kWallX0);
      add_wall(0, lx, -1.0, ContactForce::kWallX1);
    }
    if (!pz) {
      add_wall(2, 0.0, 1.0, ContactForce::kWallZ0);
      add_wall(2, lz, -1.0, ContactForce::kWallZ1);
    }

    T = c.threads;
    nstart.assign(n + 1, 0);
    split_owners();
    dt = c.dt_factor * critical_dt();
    if (T > 1) {
      disp.assign(static_cast<std::size_t>(T), Disp{});
      team = std::make_shared<ThreadTeam>(T);
    }
  }

  void set_friction(double deg) {
    check(deg >= 0 && deg < 90, "friction_deg must be in [0, 90)");
    tanphi = std::tan(deg * kPi / 180.0);
    cfg.contact.friction_deg = deg;
  }
  void set_damping(double d) {
    check(d >= 0 && d < 1, "local_damping must be in [0, 1)");
    cfg.local_damping = d;
  }

  [[nodiscard]] double critical_dt() const {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i)
      best = std::min(best, std::sqrt(m[i] / (cfg.contact.young * r[i])));
    return best;
  }

  // ---------------------------------------------------------------------------------------
  void rebuild() {
    // Cells: size >= cut-off, periodic axes split the period evenly.
    const double cs = 2.0 * rmax + skin_abs;
    double ymin = std::numeric_limits<double>::infinity(), ymax = -ymin;
    for (const Vec3& q : x) {
      ymin = std::min(ymin, q.y);
      ymax = std::max(ymax, q.y);
    }
    const int ncx = std::max(1, static_cast<int>(std::floor(lx / cs)));
    const int ncz = std::max(1, static_cast<int>(std::floor(lz / cs)));
    // Cells along y; capped (the top cell then extends upwards) so that a stray sphere far above
    // the layer cannot blow up the cell array.
    const double span = std::min((ymax - ymin) / cs, 8.0 * static_cast<double>(n) + 1000.0);
    const int ncy = std::max(1, static_cast<int>(std::floor(span)) + 1);
    const double ix = ncx / lx, iz = ncz / lz, iy = 1.0 / cs;
    const std::size_t ncell = static_cast<std::size_t>(ncx) * ncy * ncz;
    auto cell_coord = [&](const Vec3& q, int& cx, int& cy, int& cz) {
      cx = std::clamp(static_cast<int>(std::floor(q.x * ix)), 0, ncx - 1);
      cy = std::clamp(static_cast<int>(std::floor((q.y - ymin) * iy)), 0, ncy - 1);
      cz = std::clamp(static_cast<int>(std::floor(q.z * iz)), 0, ncz - 1);
    };
    cell_of.resize(n);
    cell_start.assign(ncell + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      int cx, cy, cz;
      cell_coord(x[i], cx, cy, cz);
      const auto c = static_cast<std::uint32_t>((static_cast<std::size_t>(cy) * ncz + cz) * ncx + cx);
      cell_of[i] = c;
      ++cell_start[c + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) cell_start[c + 1] += cell_start[c];
    cell_list.resize(n);
    {
      std::vector<std::uint32_t>& fill = old_start;  // scratch reuse below is fine: reset after
      fill.assign(cell_start.begin(), cell_start.end() - 1);
      for (std::size_t i = 0; i < n; ++i) cell_list[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
    }
    // The cell-ordered copy of the centres and radii: the scan below reads each neighbour cell's
    // spheres as one contiguous run (no gather through cell_list).
    for (std::size_t p = 0; p < n; ++p) xr[p] = {x[p].x, x[p].y, x[p].z, r[p]};
    cpos.resize(n);
    for (std::size_t q = 0; q < n; ++q) cpos[q] = xr[cell_list[q]];
    // The neighbour cells of a sphere's cell, as runs of consecutive cell indices: along x (the
    // fastest index) the three cells cx-1, cx, cx+1 are one run unless the period wraps, then two.
    // Periodic with >= 3 cells: {-1,0,1}; with 2 cells: both once; with 1 cell: that one. Walled:
    // the cells inside the box. Each cell of the 3x3x3 block is visited once.
    struct Run {
      int lo, hi;  // cells [lo, hi] of a row
    };
    auto x_runs = [&](int cx, Run* out) -> int {
      if (!px) {
        out[0] = {std::max(cx - 1, 0), std::min(cx + 1, ncx - 1)};
        return 1;
      }
      if (ncx <= 2) {
        out[0] = {0, ncx - 1};
        return 1;
      }
      if (cx == 0) {
        out[0] = {0, 1};
        out[1] = {ncx - 1, ncx - 1};
        return 2;
      }
      if (cx == ncx - 1) {
        out[0] = {0, 0};
        out[1] = {ncx - 2, ncx - 1};
        return 2;
      }
      out[0] = {cx - 1, cx + 1};
      return 1;
    };
    auto z_cells = [&](int cz, int* out) -> int {
      if (!pz) {
        int k = 0;
        for (int zz = std::max(cz - 1, 0); zz <= std::min(cz + 1, ncz - 1); ++zz) out[k++] = zz;
        return k;
      }
      if (ncz <= 2) {
        for (int zz = 0; zz < ncz; ++zz) out[zz] = zz;
        return ncz;
      }
      out[0] = cz == 0 ? ncz - 1 : cz - 1;
      out[1] = cz;
      out[2] = cz == ncz - 1 ? 0 : cz + 1;
      return 3;
    };

    // Keep the old list and history for the transfer.
    std::swap(old_start, nstart);
    std::swap(old_j, nj);
    std::swap(old_hist, hist);
    nstart.resize(n + 1);
    const bool first = old_j.empty() && old_hist.empty() && tim.rebuilds == 0;
    // Each thread scans a contiguous range of owners into its own buffer; the buffers are then
    // concatenated in owner order. Each owner's partners j > i are sorted: the list does not
    // depend on the scan order or the thread count.
    tl_j.resize(static_cast<std::size_t>(T));
    each_thread([&](int t) {
      const std::size_t i0 = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(T);
      const std::size_t i1 = n * (static_cast<std::size_t>(t) + 1) / static_cast<std::size_t>(T);
      std::vector<std::uint32_t>& lj = tl_j[static_cast<std::size_t>(t)];
      lj.clear();
      const PosRad* __restrict C = cpos.data();
      const std::uint32_t* __restrict CL = cell_list.data();
      const std::uint32_t* __restrict CS = cell_start.data();
      // Branch-free scan: every candidate is written at the end of the buffer, which advances
      // past it only when it is kept (j > i within the cut-off); the two tests are unpredictable.
      std::size_t cnt = 0;
      const bool PX = px, PZ = pz;  // locals: the stores below may alias members
      const double Lx = lx, Lz = lz, Hx = hlx, Hz = hlz, skin = skin_abs;
      for (std::size_t i = i0; i < i1; ++i) {
        const std::size_t before = cnt;
        const PosRad pi = xr[i];
        const double ri = pi.r;
        const auto ii = static_cast<std::uint32_t>(i);
        int cx, cy, cz;
        cell_coord(x[i], cx, cy, cz);
        Run xs[2];
        const int nxr = x_runs(cx, xs);
        int zs[3];
        const int nzc = z_cells(cz, zs);
        for (int yy = std::max(cy - 1, 0); yy <= std::min(cy + 1, ncy - 1); ++yy) {
          for (int b = 0; b < nzc; ++b) {
            const std::size_t row = (static_cast<std::size_t>(yy) * ncz + zs[b]) * ncx;
            for (int a = 0; a < nxr; ++a) {
              const std::uint32_t q0 = CS[row + xs[a].lo], q1 = CS[row + xs[a].hi + 1];
              if (lj.size() < cnt + (q1 - q0)) lj.resize(std::max(2 * lj.size(), cnt + (q1 - q0) + 256));
              std::uint32_t* __restrict out = lj.data();
              for (std::uint32_t q = q0; q < q1; ++q) {
                const std::uint32_t j = CL[q];
                const PosRad pj = C[q];
                Vec3 d{pj.x - pi.x, pj.y - pi.y, pj.z - pi.z};
                if (PX) d.x = wrap_delta(d.x, Lx, Hx);
                if (PZ) d.z = wrap_delta(d.z, Lz, Hz);
                const double cut = ri + pj.r + skin;
                out[cnt] = j;
                cnt += static_cast<std::size_t>((j > ii) & (norm2(d) < cut * cut));
              }
            }
          }
        }
        std::sort(lj.begin() + static_cast<std::ptrdiff_t>(before), lj.begin() + static_cast<std::ptrdiff_t>(cnt));
        nstart[i + 1] = static_cast<std::uint32_t>(cnt - before);  // count, summed below
      }
      lj.resize(cnt);
    });
    nstart[0] = 0;
    for (std::size_t i = 0; i < n; ++i) nstart[i + 1] += nstart[i];
    nj.resize(nstart[n]);
    hist.resize(nj.size());
    each_thread([&](int t) {
      const std::size_t i0 = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(T);
      const std::size_t i1 = n * (static_cast<std::size_t>(t) + 1) / static_cast<std::size_t>(T);
      const std::vector<std::uint32_t>& lj = tl_j[static_cast<std::size_t>(t)];
      std::copy(lj.begin(), lj.end(), nj.begin() + nstart[i0]);
      std::fill(hist.begin() + nstart[i0], hist.begin() + nstart[i1], Hist{});
      // Carry the history of the contacts that were active (same owner i: j > i is kept).
      if (!first && old_start.size() == n + 1) {
        for (std::size_t i = i0; i < i1; ++i) {
          const auto b = nj.begin() + nstart[i], e = nj.begin() + nstart[i + 1];
          for (std::uint32_t k = old_start[i]; k < old_start[i + 1]; ++k) {
            if (old_hist[k].un == 0.0) continue;
            const auto it = std::lower_bound(b, e, old_j[k]);
            if (it != e && *it == old_j[k]) hist[static_cast<std::size_t>(it - nj.begin())] = old_hist[k];
          }
        }
      }
    });
    // Per-contact forces and the reverse lists (contacts by partner, in increasing k).
    // zero: the pair loop of this step writes every touching entry before the sums read them
    own_sum.assign(n, EntryForce{});
    part.assign(nj.size(), EntryForce{});
    rev_start.assign(n + 1, 0);
    for (std::uint32_t j : nj) ++rev_start[j + 1];
    for (std::size_t p = 0; p < n; ++p) rev_start[p + 1] += rev_start[p];
    rev_pos.resize(nj.size());
    {
      std::vector<std::uint32_t> fill(rev_start.begin(), rev_start.end() - 1);
      for (std::size_t k = 0; k < nj.size(); ++k) rev_pos[k] = fill[nj[k]]++;
    }
    split_owners();
    // Wall candidates.
    for (Wall& wl : walls) {
      wl.candidates.clear();
      for (std::size_t p = 0; p < n; ++p) {
        const double gap = wl.sign * (x[p][wl.axis] - wl.pos);
        if (gap < r[p] + skin_abs) wl.candidates.push_back(static_cast<std::uint32_t>(p));
        else wl.hist[p] = WallHist{};
      }
    }
    x_build = x;
    dirty = false;
    ++tim.rebuilds;
  }

  /// The pair loop's owners are cut into chunks of about equal work (entries + a share for the
  /// particle itself). The threads are paired; each pair shares a segment of chunks (the
  /// segments of equal work), one thread taking its chunks from the front, the other from the
  /// back, until they meet: the work of an entry in contact is several times that of one out of
  /// contact, and where the contacts are (a fluidized zone has few) is not known when the list is
  /// built, so the meeting point follows the load while each thread keeps (nearly) the same
  /// owners, and their contact histories in its cache, from step to step. The chunks decide only
  /// who computes what, never the result (see own_sum/part above).
  static constexpr int kChunksPerThread = 16;
  struct alignas(64) Claim {
    std::atomic<int> taken{0};
  };
  std::vector<std::uint32_t> seg_start;  ///< chunks of segment g: [seg_start[g], seg_start[g+1])
  std::unique_ptr<Claim[]> claims;       ///< chunks taken in each segment this step
  void split_owners() {
    const int nseg = (T + 1) / 2;
    const int nc = T == 1 ? 1 : kChunksPerThread * T;
    owner_split.assign(static_cast<std::size_t>(nc) + 1, 0);
    const double total = static_cast<double>(nj.size() + 2 * n);
    std::size_t i = 0;
    for (int c = 1; c < nc; ++c) {
      const double target = total * c / nc;
      while (i < n && static_cast<double>(nstart[i] + 2 * i) < target) ++i;
      owner_split[static_cast<std::size_t>(c)] = static_cast<std::uint32_t>(i);
    }
    owner_split[static_cast<std::size_t>(nc)] = static_cast<std::uint32_t>(n);
    // a segment per pair of threads (an odd last thread has one alone), in proportion to its threads
    seg_start.assign(static_cast<std::size_t>(nseg) + 1, 0);
    for (int g = 0; g <= nseg; ++g)
      seg_start[static_cast<std::size_t>(g)] = static_cast<std::uint32_t>(std::min(2 * g, T) * nc / T);
    if (!claims) claims = std::make_unique<Claim[]>(static_cast<std::size_t>(nseg));
  }
  /// The pair loop of thread t: its segment's chunks from the front (even t) or the back (odd t),
  /// all of them for a thread alone in its segment (one thread, or an odd last one).
  template <bool PX, bool PZ, bool VISC>
  [[gnu::always_inline]] inline void pair_share(int t) {
    const auto g = static_cast<std::size_t>(t / 2);
    const int c0 = static_cast<int>(seg_start[g]), c1 = static_cast<int>(seg_start[g + 1]);
    const bool alone = t + 1 == T && T % 2 == 1;
    std::atomic<int>& taken = claims[g].taken;
    for (int k = 0;; ++k) {
      // a claim is a count: the front has taken f chunks and the back b, f + b <= c1 - c0
      if (alone ? c0 + k >= c1 : taken.fetch_add(1, std::memory_order_relaxed) >= c1 - c0) break;
      pair_forces<PX, PZ, VISC>(t % 2 == 0 ? c0 + k : c1 - 1 - k);
    }
  }

  // ---------------------------------------------------------------------------------------
  template <bool PX, bool PZ, bool VISC>
  [[gnu::always_inline]] inline void pair_forces(int chunk) {
    EntryForce* __restrict OWN = own_sum.data();
    EntryForce* __restrict PART = part.data();
    const std::uint32_t* __restrict RP = rev_pos.data();
    const PosRad* __restrict P = xr.data();
    const Vec3* __restrict V = v.data();
    const Vec3* __restrict W = w.data();
    const double* __restrict M = m.data();
    const std::uint32_t* __restrict J = nj.data();
    Hist* __restrict H = hist.data();
    const double E2 = e2;
    const ContactLaw law{0.5 * dt, ks_ratio * dt, tanphi, beta2};
    const double Lx = lx, Lz = lz, Hx = hlx, Hz = hlz;
    const std::uint32_t i0 = owner_split[static_cast<std::size_t>(chunk)];
    const std::uint32_t i1 = owner_split[static_cast<std::size_t>(chunk) + 1];
    for (std::uint32_t i = i0; i < i1; ++i) {
      const PosRad pi = P[i];
      const Vec3 vi = V[i], wi = W[i];
      const double ri = pi.r;
      const std::uint32_t k1 = nstart[i + 1];
      Vec3 Fi{}, Ti{};
      for (std::uint32_t k = nstart[i]; k < k1; ++k) {
        const std::uint32_t j = J[k];
        const PosRad pj = P[j];
        Vec3 d{pj.x - pi.x, pj.y - pi.y, pj.z - pi.z};
        if constexpr (PX) d.x = wrap_delta(d.x, Lx, Hx);
        if constexpr (PZ) d.z = wrap_delta(d.z, Lz, Hz);
        const double rj = pj.r;
        const double rs = ri + rj;
        const double d2 = norm2(d);
        Hist& h = H[k];
        if (d2 >= rs * rs) {
          if (h.un != 0.0) {  // the contact ends: its entries read zero from now on
            h = Hist{};
            PART[RP[k]] = EntryForce{};
          }
          continue;
        }
        const double dist = std::sqrt(d2);
        const Vec3 nr = d * (1.0 / dist);
        const double un = rs - dist;
        const double kn = pair_stiffness(E2, ri, rj, rs);
        const double ai = ri - 0.5 * un, aj = rj - 0.5 * un;
        const Vec3 vj = V[j], wj = W[j];
        const Vec3 vrel = vj - vi - cross(ai * wi + aj * wj, nr);
        const double meff = VISC ? M[i] * M[j] / (M[i] + M[j]) : 0.0;
        const ContactStep c = contact_forces<VISC, true>(law, h.fs, h.un != 0.0, h.n, nr, wi + wj, vrel,
                                                         un, kn, meff);
        const Vec3 fs = c.fs;
        const double fn = c.fn;
        h.fs = fs;
        h.n = nr;
        h.fn = fn;
        h.un = un;
        const Vec3 tc = cross(nr, fs);
        const Vec3 fc = fs - fn * nr;
        Fi += fc;
        Ti += ai * tc;
        PART[RP[k]] = EntryForce{fc, aj * tc};
      }
      OWN[i] = EntryForce{Fi, Ti};
    }
  }

  template <bool VISC>
  [[gnu::always_inline]] inline void wall_forces(int t) {
    const ContactLaw law{0.5 * dt, ks_ratio * dt, tanphi, beta2};
    for (Wall& wl : walls) {
      const std::size_t nc = wl.candidates.size();
      const std::size_t c0 = nc * static_cast<std::size_t>(t) / static_cast<std::size_t>(T);
      const std::size_t c1 = nc * (static_cast<std::size_t>(t) + 1) / static_cast<std::size_t>(T);
      Vec3 nr{};
      nr[wl.axis] = -wl.sign;  // from the particle towards the wall
      for (std::size_t c = c0; c < c1; ++c) {
        const std::uint32_t i = wl.candidates[c];
        WallHist& h = wl.hist[i];
        const double ri = r[i];
        const double gap = wl.sign * (x[i][wl.axis] - wl.pos);
        const double un = ri - gap;
        if (un <= 0.0) {
          if (h.un != 0.0) h = WallHist{};
          continue;
        }
        const double kn = wall_stiffness(e2, ri);
        const double arm = ri - un;
        const Vec3 vrel = -v[i] - cross(arm * w[i], nr);
        // a plane's normal does not tilt: only the twist turns the stored force
        const ContactStep cs = contact_forces<VISC, false>(law, h.fs, h.un != 0.0, nr, nr, w[i], vrel, un,
                                                           kn, m[i]);
        const Vec3 fs = cs.fs;
        const double fn = cs.fn;
        h.fs = fs;
        h.fn = fn;
        h.un = un;
        h.f = fs - fn * nr;
        h.t = arm * cross(nr, fs);
      }
    }
  }

  FLUIDIZE_DEM_CLONES double integrate(int t) {
    const std::size_t i0 = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(T);
    const std::size_t i1 = n * (static_cast<std::size_t>(t) + 1) / static_cast<std::size_t>(T);
    const double d = cfg.local_damping, h = dt, hh = 0.5 * dt;
    const bool damp = d > 0.0;
    double disp2 = 0.0;
    // Each wall's candidates (increasing particle index) are walked beside i: only a candidate
    // can touch its wall, so the others never read their 80-byte history.
    constexpr std::size_t kMaxWalls = 6;
    const std::size_t nw = walls.size();
    const std::uint32_t* cand[kMaxWalls];
    const std::uint32_t* cand_end[kMaxWalls];
    for (std::size_t k = 0; k < nw; ++k) {
      const std::vector<std::uint32_t>& cv = walls[k].candidates;
      cand[k] = std::lower_bound(cv.data(), cv.data() + cv.size(), static_cast<std::uint32_t>(i0));
      cand_end[k] = cv.data() + cv.size();
    }
    for (std::size_t i = i0; i < i1; ++i) {
      Vec3 F = ext_f[i];
      F.y -= weight[i];
      Vec3 Tt = ext_t[i];
      for (std::uint32_t q = rev_start[i]; q < rev_start[i + 1]; ++q) {
        F -= part[q].f;
        Tt += part[q].t;
      }
      F += own_sum[i].f;
      Tt += own_sum[i].t;
      for (std::size_t k = 0; k < nw; ++k) {
        if (cand[k] == cand_end[k] || *cand[k] != i) continue;
        ++cand[k];
        const WallHist& wh = walls[k].hist[i];
        if (wh.un == 0.0) continue;
        F += wh.f;
        Tt += wh.t;
      }
      f_out[i] = F;
      t_out[i] = Tt;
      if (damp) {
        for (int k = 0; k < 3; ++k) {
          F[k] *= 1.0 - d * sgn(F[k] * (v[i][k] + hh * F[k] * inv_m[i]));
          Tt[k] *= 1.0 - d * sgn(Tt[k] * (w[i][k] + hh * Tt[k] * inv_I[i]));
        }
      }
      const std::uint8_t fx = fixed[i];
      Vec3 vi = v[i];
      if (!(fx & 1u)) vi += (h * inv_m[i]) * F;
      v[i] = vi;
      Vec3 xi = x[i] + h * vi;
      if (px) {
        if (xi.x >= lx) xi.x -= lx;
        else if (xi.x < 0.0) xi.x += lx;
      }
      if (pz) {
        if (xi.z >= lz) xi.z -= lz;
        else if (xi.z < 0.0) xi.z += lz;
      }
      x[i] = xi;
      xr[i].x = xi.x;
      xr[i].y = xi.y;
      xr[i].z = xi.z;
      if (!(fx & 2u)) w[i] += (h * inv_I[i]) * Tt;
      Vec3 dd = xi - x_build[i];
      if (px) dd.x = wrap_delta(dd.x, lx, hlx);
      if (pz) dd.z = wrap_delta(dd.z, lz, hlz);
      disp2 = std::max(disp2, norm2(dd));
    }
    return disp2;
  }

  // Compiled twice (baseline x86-64 and x86-64-v3 with AVX2/FMA), chosen at load time. The
  // pair and wall loops stay in this one function: the v3 clone contracts multiply-adds into
  // FMAs where the compiler sees fit, so the shape of the code decides the last bits.
  FLUIDIZE_DEM_CLONES void forces(int t) {
    const bool visc = beta2 > 0.0;
    if (visc) {
      if (px && pz) pair_share<true, true, true>(t);
      else if (px) pair_share<true, false, true>(t);
      else if (pz) pair_share<false, true, true>(t);
      else pair_share<false, false, true>(t);
      wall_forces<true>(t);
    } else {
      if (px && pz) pair_share<true, true, false>(t);
      else if (px) pair_share<true, false, false>(t);
      else if (pz) pair_share<false, true, false>(t);
      else pair_share<false, false, false>(t);
      wall_forces<false>(t);
    }
  }

  // The threads of a step (T > 1): forces, all meet, integration (each its own particles).
  struct alignas(64) Disp {
    double v = 0.0;
  };
  std::vector<Disp> disp;  ///< per thread: its largest squared displacement since the last build
  Clock::time_point* step_tc = nullptr;
  void step_job(int t) {
    if (t == ThreadTeam::kAlone) {  // the team runs alone (a busy machine): every share here
      for (int u = 0; u < T; ++u) forces(u);
      *step_tc = Clock::now();
      for (int u = 0; u < T; ++u) disp[static_cast<std::size_t>(u)].v = integrate(u);
      return;
    }
    forces(t);
    team->barrier(t);
    if (t == 0) *step_tc = Clock::now();
    disp[static_cast<std::size_t>(t)].v = integrate(t);
  }
  /// last member: if the System is its last owner, its threads stop before the rest is destroyed
  std::shared_ptr<ThreadTeam> team;
  /// f(t) for every thread t of the step, on the team (T > 1) or here (one after the other when
  /// the team runs alone: f has no meeting).
  template <typename F>
  void each_thread(F&& f) {
    if (T == 1) {
      f(0);
      return;
    }
    team->run([&](int t) {
      if (t == ThreadTeam::kAlone) {
        for (int u = 0; u < T; ++u) f(u);
      } else {
        f(t);
      }
    });
  }

  void step() {
    const auto t0 = Clock::now();
    if (dirty) rebuild();
    const auto t1 = Clock::now();
    Clock::time_point tc = t1;
    double vmax2 = 0.0;
    if (T == 1) {
      forces(0);
      tc = Clock::now();
      vmax2 = integrate(0);
    } else {
      for (int g = 0; g < (T + 1) / 2; ++g) claims[static_cast<std::size_t>(g)].taken.store(0, std::memory_order_relaxed);
      step_tc = &tc;
      team->run([this](int t) { step_job(t); });
      for (int t = 0; t < T; ++t) vmax2 = std::max(vmax2, disp[static_cast<std::size_t>(t)].v);
    }
    const auto t2 = Clock::now();
    tim.neighbour_s += seconds(t0, t1);
    tim.contacts_s += seconds(t1, tc);
    tim.integration_s += seconds(tc, t2);
    ++tim.steps;
    // Largest displacement since the last build (vmax2 holds it squared).
    if (vmax2 > 0.25 * skin_abs * skin_abs) dirty = true;
    time += dt;
    ++nsteps;
  }
};

// -------------------------------------------------------------------------------------------
System::System(const Packing& packing, const SystemConfig& config)
    : impl_(std::make_unique<Impl>(packing, config)) {}
System::~System() = default;
System::System(System&&) noexcept = default;
System& System::operator=(System&&) noexcept = default;

void System::step() { impl_->step(); }
double System::dt() const { return impl_->dt; }
void System::set_dt(double dt) {
  check(dt > 0 && std::isfinite(dt), "dt must be > 0");
  impl_->dt = dt;
}
double System::critical_dt_estimate() const { return impl_->critical_dt(); }
double System::time() const { return impl_->time; }
long System::steps() const { return impl_->nsteps; }
std::size_t System::size() const { return impl_->n; }
double System::period_x() const { return impl_->lx; }
double System::period_z() const { return impl_->lz; }
std::span<const Vec3> System::positions() const { return impl_->x; }
std::span<Vec3> System::velocities() { return impl_->v; }
std::span<const Vec3> System::velocities() const { return impl_->v; }
std::span<Vec3> System::angular_velocities() { return impl_->w; }
std::span<const Vec3> System::angular_velocities() const { return impl_->w; }
std::span<const double> System::radii() const { return impl_->r; }
std::span<const double> System::masses() const { return impl_->m; }
std::span<const Vec3> System::forces() const { return impl_->f_out; }
std::span<const Vec3> System::torques() const { return impl_->t_out; }
std::span<Vec3> System::external_forces() { return impl_->ext_f; }
std::span<Vec3> System::external_torques() { return impl_->ext_t; }
std::shared_ptr<ThreadTeam> System::team() const { return impl_->team; }

void System::set_position(std::size_t i, const Vec3& p) {
  Impl& s = *impl_;
  check(i < s.n, "particle index out of range");
  Vec3 q = p;
  if (s.px) q.x -= s.lx * std::floor(q.x / s.lx);
  if (s.pz) q.z -= s.lz * std::floor(q.z / s.lz);
  s.x[i] = q;
  s.xr[i] = {q.x, q.y, q.z, s.r[i]};
  s.dirty = true;
}

Packing System::packing() const {
  Packing p;
  p.period_x = impl_->lx;
  p.period_z = impl_->lz;
  p.periodic_x = impl_->px;
  p.periodic_z = impl_->pz;
  p.centers = impl_->x;
  p.radii = impl_->r;
  return p;
}

void System::set_fixed(std::size_t i, bool translation, bool rotation) {
  check(i < impl_->n, "particle index out of range");
  impl_->fixed[i] = static_cast<std::uint8_t>((translation ? 1u : 0u) | (rotation ? 2u : 0u));
}
void System::set_friction_deg(double phi_deg) { impl_->set_friction(phi_deg); }
void System::set_local_damping(double d) { impl_->set_damping(d); }
void System::set_gravity(double g) {
  Impl& s = *impl_;
  check(g >= 0 && std::isfinite(g), "gravity must be >= 0");
  s.cfg.gravity = g;
  for (std::size_t i = 0; i < s.n; ++i) {
    const double vol = 4.0 / 3.0 * kPi * s.r[i] * s.r[i] * s.r[i];
    s.weight[i] = (s.cfg.density - s.cfg.fluid_density) * vol * g;
  }
}
const SystemConfig& System::config() const { return impl_->cfg; }
// The whole dynamic state, so that a System built from the same packing and configuration and
// given it steps on bit for bit as the one that saved it (coupling checkpoints): the Verlet list
// and its contact histories (tangential springs), the wall histories, the last step's forces on
// each particle, the displacement reference of the list and the counters. Not state: scratch of
// a rebuild (cells), the per-entry force sums (the next pair loop writes them before they are
// read) and the thread ranges (recomputed for the loading System's thread count).
void System::save_state(ByteWriter& w) const {
  const Impl& s = *impl_;
  w.put<std::uint64_t>(s.n);
  w.put<std::uint64_t>(s.walls.size());
  for (const auto* a : {&s.x, &s.v, &s.w, &s.ext_f, &s.ext_t, &s.f_out, &s.t_out, &s.x_build})
    w.put_vector(*a);
  w.put_vector(s.xr);
  w.put_vector(s.weight);
  w.put_vector(s.fixed);
  for (const auto* a : {&s.nstart, &s.nj, &s.rev_start, &s.rev_pos}) w.put_vector(*a);
  w.put_vector(s.hist);
  for (const Wall& wl : s.walls) {
    w.put_vector(wl.candidates);
    w.put_vector(wl.hist);
  }
  w.put<std::uint8_t>(s.dirty ? 1 : 0);
  w.put(s.dt);
  w.put(s.time);
  w.put<std::int64_t>(s.nsteps);
  w.put(s.cfg.contact.friction_deg);
  w.put(s.cfg.local_damping);
  w.put(s.cfg.gravity);
  w.put<std::int64_t>(s.tim.rebuilds);
}

void System::load_state(ByteReader& rd) {
  Impl& s = *impl_;
  if (rd.get<std::uint64_t>() != s.n) throw std::runtime_error("checkpoint: particle count differs from the packing");
  if (rd.get<std::uint64_t>() != s.walls.size()) throw std::runtime_error("checkpoint: DEM walls differ");
  auto sized = [&](auto& a, std::size_t n, const char* what) {
    rd.get_vector(a);
    if (a.size() != n) throw std::runtime_error(std::string("checkpoint: DEM array ") + what + " has the wrong size");
  };
  for (auto* a : {&s.x, &s.v, &s.w, &s.ext_f, &s.ext_t, &s.f_out, &s.t_out, &s.x_build}) sized(*a, s.n, "of particles");
  sized(s.xr, s.n, "xr");
  sized(s.weight, s.n, "weight");
  sized(s.fixed, s.n, "fixed");
  sized(s.nstart, s.n + 1, "nstart");
  rd.get_vector(s.nj);
  rd.get_vector(s.rev_start);
  rd.get_vector(s.rev_pos);
  rd.get_vector(s.hist);
  if (s.hist.size() != s.nj.size() || s.nstart.back() != s.nj.size() ||
      s.rev_pos.size() != s.nj.size() || s.rev_start.size() != s.n + 1)
    throw std::runtime_error("checkpoint: DEM neighbour list and contact histories disagree");
  for (const std::uint32_t q : s.rev_pos)
    if (q >= s.nj.size()) throw std::runtime_error("checkpoint: DEM partner index out of range");
  // the step's force scratch: the next pair loop writes every touching entry
  s.own_sum.assign(s.n, Impl::EntryForce{});
  s.part.assign(s.nj.size(), Impl::EntryForce{});
  s.split_owners();  // for this run's thread count: the results do not depend on it
  for (Wall& wl : s.walls) {
    rd.get_vector(wl.candidates);
    sized(wl.hist, s.n, "wall history");
  }
  s.dirty = rd.get<std::uint8_t>() != 0;
  rd.get(s.dt);
  rd.get(s.time);
  s.nsteps = static_cast<long>(rd.get<std::int64_t>());
  s.set_friction(rd.get<double>());
  s.set_damping(rd.get<double>());
  s.cfg.gravity = rd.get<double>();
  s.tim.rebuilds = static_cast<long>(rd.get<std::int64_t>());
}


double System::kinetic_energy() const {
  const Impl& s = *impl_;
  double e = 0.0;
  for (std::size_t i = 0; i < s.n; ++i)
    e += 0.5 * s.m[i] * norm2(s.v[i]) + 0.5 / s.inv_I[i] * norm2(s.w[i]);
  return e;
}

double System::translational_kinetic_energy() const {
  const Impl& s = *impl_;
  double e = 0.0;
  for (std::size_t i = 0; i < s.n; ++i) e += 0.5 * s.m[i] * norm2(s.v[i]);
  return e;
}

double System::unbalanced_force() const {
  const Impl& s = *impl_;
  double sum_c = 0.0;
  std::size_t nc = 0;
  for (const Hist& h : s.hist)
    if (h.un != 0.0) {
      sum_c += std::sqrt(h.fn * h.fn + norm2(h.fs));
      ++nc;
    }
  for (const Wall& wl : s.walls)
    for (std::uint32_t i : wl.candidates) {
      const WallHist& h = wl.hist[i];
      if (h.un != 0.0) {
        sum_c += std::sqrt(h.fn * h.fn + norm2(h.fs));
        ++nc;
      }
    }
  if (nc == 0 || sum_c == 0.0) return std::numeric_limits<double>::infinity();
  double sum_f = 0.0;
  std::size_t nf = 0;
  for (std::size_t i = 0; i < s.n; ++i)
    if (!(s.fixed[i] & 1u)) {
      sum_f += norm(s.f_out[i]);
      ++nf;
    }
  if (nf == 0) return 0.0;
  return (sum_f / static_cast<double>(nf)) / (sum_c / static_cast<double>(nc));
}

void System::contacts(std::vector<ContactForce>& out) const {
  const Impl& s = *impl_;
  out.clear();
  for (std::size_t i = 0; i < s.n; ++i) {
    for (std::uint32_t k = s.nstart[i]; k < s.nstart[i + 1]; ++k) {
      const Hist& h = s.hist[k];
      if (h.un == 0.0) continue;
      const std::uint32_t j = s.nj[k];
      ContactForce c;
      c.i = static_cast<std::int32_t>(i);
      c.j = static_cast<std::int32_t>(j);
      c.normal = h.n;
      c.force = h.fs - h.fn * h.n;
      c.overlap = h.un;
      c.fn = h.fn;
      c.branch = (s.r[i] + s.r[j] - h.un) * h.n;
      c.point = s.x[i] + (s.r[i] - 0.5 * h.un) * h.n;
      out.push_back(c);
    }
  }
  for (const Wall& wl : s.walls)
    for (std::uint32_t i : wl.candidates) {
      const WallHist& h = wl.hist[i];
      if (h.un == 0.0) continue;
      ContactForce c;
      c.i = static_cast<std::int32_t>(i);
      c.j = wl.code;
      Vec3 nr{};
      nr[wl.axis] = -wl.sign;
      c.normal = nr;
      c.force = h.fs - h.fn * nr;
      c.overlap = h.un;
      c.fn = h.fn;
      c.branch = (s.r[i] - h.un) * nr;
      c.point = s.x[i] + c.branch;
      out.push_back(c);
    }
}

std::vector<ContactForce> System::contacts() const {
  std::vector<ContactForce> out;
  contacts(out);
  return out;
}

std::vector<int> System::contact_counts() const {
  const Impl& s = *impl_;
  std::vector<int> c(s.n, 0);
  for (std::size_t i = 0; i < s.n; ++i)
    for (std::uint32_t k = s.nstart[i]; k < s.nstart[i + 1]; ++k)
      if (s.hist[k].un != 0.0) {
        ++c[i];
        ++c[s.nj[k]];
      }
  for (const Wall& wl : s.walls)
    for (std::uint32_t i : wl.candidates)
      if (wl.hist[i].un != 0.0) ++c[i];
  return c;
}

std::size_t System::pair_contact_count() const {
  std::size_t c = 0;
  for (const Hist& h : impl_->hist) c += h.un != 0.0 ? 1 : 0;
  return c;
}

double System::max_relative_overlap() const {
  const Impl& s = *impl_;
  double best = 0.0;
  for (std::size_t i = 0; i < s.n; ++i)
    for (std::uint32_t k = s.nstart[i]; k < s.nstart[i + 1]; ++k)
      if (s.hist[k].un != 0.0)
        best = std::max(best, s.hist[k].un / std::min(s.r[i], s.r[s.nj[k]]));
  for (const Wall& wl : s.walls)
    for (std::uint32_t i : wl.candidates)
      if (wl.hist[i].un != 0.0) best = std::max(best, wl.hist[i].un / s.r[i]);
  return best;
}

const StepTimings& System::timings() const { return impl_->tim; }
void System::reset_timings() { impl_->tim = StepTimings{}; }
std::size_t System::neighbour_entries() const { return impl_->nj.size(); }

void sort_spatially(Packing& packing, double cell) {
  const std::size_t n = packing.size();
  if (n == 0 || !(cell > 0)) return;
  const int ncx = std::max(1, static_cast<int>(std::floor(packing.period_x / cell)));
  const int ncz = std::max(1, static_cast<int>(std::floor(packing.period_z / cell)));
  std::vector<std::pair<long long, std::size_t>> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& q = packing.centers[i];
    const long long cx = std::clamp(static_cast<long long>(q.x / packing.period_x * ncx), 0LL, ncx - 1LL);
    const long long cz = std::clamp(static_cast<long long>(q.z / packing.period_z * ncz), 0LL, ncz - 1LL);
    const long long cy = static_cast<long long>(std::floor(q.y / cell));
    key[i] = {(cy * ncz + cz) * ncx + cx, i};
  }
  std::stable_sort(key.begin(), key.end());
  Packing out;
  out.period_x = packing.period_x;
  out.period_z = packing.period_z;
  out.periodic_x = packing.periodic_x;
  out.periodic_z = packing.periodic_z;
  out.centers.reserve(n);
  out.radii.reserve(n);
  for (const auto& k : key) {
    out.centers.push_back(packing.centers[k.second]);
    out.radii.push_back(packing.radii[k.second]);
  }
  packing = std::move(out);
}

}  // namespace fluidize::dem

namespace fluidize::dem {

double damping_factor(double restitution) {
  if (!(restitution < 1.0)) return 0.0;
  const double le = std::log(restitution);
  return 2.0 * (-le / std::sqrt(kPi * kPi + le * le));
}

}  // namespace fluidize::dem
