// The DEM alone on the state of a coupled run (issue 14): the positions, velocities and fluid
// forces of a level snapshot (`measure.snapshots = true` writes snapshots/level_NNNN.snap), the
// granular configuration of the run's scenario, the fluid forces held as external forces. A
// chimney keeps moving for the steps timed here, so its neighbour rebuilds and contact changes
// are those of the run; the tangential springs start from zero (not in a snapshot).
//   OMP_WAIT_POLICY=passive build/bench/dem/dem_snapshot_bench SCENARIO SNAPSHOT THREADS STEPS [SORT]
// (passive as `fluidize` sets it for itself: spinning threads stall each other on a shared machine)
// SORT = 1 re-sorts the spheres by cells of one mean diameter first (dem::sort_spatially's key):
// the locality experiment. Prints one line: a hash of the final positions (bit-identity across
// builds and thread counts), wall and CPU us per particle-step, the DEM's split, the rebuilds,
// list entries and contacts per sphere, the mean |i - j| of the pair contacts, and the 10th
// percentile and the median of the steps' wall times in microseconds.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <numeric>
#include <string>
#include <vector>

#include "coupling/config.hpp"
#include "dem/system.hpp"
#include "io/snapshot.hpp"

using namespace fluidize;

namespace {
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s SCENARIO SNAPSHOT THREADS STEPS [SORT]\n", argv[0]);
    return 2;
  }
  coupling::InjectConfig cfg = coupling::load_inject_config(argv[1]);
  const io::Snapshot s = io::read_snapshot(argv[2]);
  cfg.granular.threads = std::atoi(argv[3]);
  const long steps = std::atol(argv[4]);
  const bool sort = argc > 5 && std::atoi(argv[5]) != 0;
  const std::size_t n = s.position.size();
  std::vector<std::size_t> perm(n);
  std::iota(perm.begin(), perm.end(), std::size_t{0});
  if (sort) {
    double D = 0.0;
    for (const double r : s.radius) D += 2.0 * r / static_cast<double>(n);
    const long long ncx = std::max(1LL, static_cast<long long>(std::floor(s.period_x / D)));
    const long long ncz = std::max(1LL, static_cast<long long>(std::floor(s.period_z / D)));
    std::vector<long long> key(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& q = s.position[i];
      const long long cx = std::clamp(static_cast<long long>(q.x / s.period_x * static_cast<double>(ncx)), 0LL, ncx - 1);
      const long long cz = std::clamp(static_cast<long long>(q.z / s.period_z * static_cast<double>(ncz)), 0LL, ncz - 1);
      key[i] = (static_cast<long long>(std::floor(q.y / D)) * ncz + cz) * ncx + cx;
    }
    std::stable_sort(perm.begin(), perm.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  }
  Packing p;
  p.period_x = s.period_x;
  p.period_z = s.period_z;
  p.periodic_x = s.periodic_x;
  p.periodic_z = s.periodic_z;
  for (const std::size_t k : perm) {
    p.centers.push_back(s.position[k]);
    p.radii.push_back(s.radius[k]);
  }
  dem::System sys(p, cfg.granular);
  auto v = sys.velocities();
  auto f = sys.external_forces();
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = s.velocity[perm[i]];
    f[i] = s.fluid_force[perm[i]];
  }
  sys.run(20);
  sys.reset_timings();
  const double c0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  // each step timed too: on a shared machine the fastest tenth of the steps (p10) shows the cost
  // of a step whose threads kept their cores, the median what the load made of it
  std::vector<double> step_us(static_cast<std::size_t>(steps));
  for (long k = 0; k < steps; ++k) {
    const auto a = std::chrono::steady_clock::now();
    sys.step();
    step_us[static_cast<std::size_t>(k)] = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::sort(step_us.begin(), step_us.end());
  const auto pct = [&](double frac) { return step_us[static_cast<std::size_t>(frac * static_cast<double>(steps - 1))]; };
  const double cpu = cpu_seconds() - c0;
  const dem::StepTimings& tm = sys.timings();
  const double ps = static_cast<double>(n) * static_cast<double>(steps) / 1e6;
  double dij = 0.0;
  long pairs = 0;
  for (const dem::ContactForce& c : sys.contacts())
    if (c.j >= 0) {
      dij += std::abs(c.j - c.i);
      ++pairs;
    }
  unsigned long long h = 1469598103934665603ULL;  // FNV-1a of the final positions
  for (const Vec3& q : sys.positions()) {
    const auto* b = reinterpret_cast<const unsigned char*>(&q);
    for (std::size_t k = 0; k < sizeof(Vec3); ++k) h = (h ^ b[k]) * 1099511628211ULL;
  }
  std::printf(
      "hash=%016llx threads=%d sort=%d us/ps=%.4f cpu_us/ps=%.4f neighbour=%.4f contacts=%.4f integration=%.4f "
      "rebuilds=%ld entries/p=%.2f contacts/p=%.2f mean|i-j|=%.0f step_us_p10=%.1f p50=%.1f\n",
      h, cfg.granular.threads, sort ? 1 : 0, wall / ps, cpu / ps, tm.neighbour_s / ps, tm.contacts_s / ps,
      tm.integration_s / ps, tm.rebuilds, static_cast<double>(sys.neighbour_entries()) / static_cast<double>(n),
      2.0 * static_cast<double>(pairs) / static_cast<double>(n), pairs ? dij / static_cast<double>(pairs) : 0.0,
      pct(0.1), pct(0.5));
  return 0;
}
