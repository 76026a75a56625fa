#include "dem/cases/bench.hpp"

#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "dem/core/system.hpp"
#include "dem/engine/runner.hpp"
#include "dem/walls/primitives.hpp"
#include "util/error.hpp"
#include <fmt/format.h>

namespace bionicwear::dem {
namespace {
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

constexpr double kDrumR = 0.13, kDrumL = 0.1;  // drum radius and length (m)

void check_bench_options(const BenchOptions& o) {
  // Limits (checked before anything is allocated): threads in [0, 256]
  // (0 = OpenMP default); steps and settle steps at most 1e8; particles at
  // most what the drum takes at the fill's 36 % packing (about 4.5e4; the
  // estimate uses the mean sphere volume of the size mix below).
  constexpr int kMaxThreads = 256;
  constexpr int64_t kMaxSteps = 100000000;
  require(o.threads >= 0 && o.threads <= kMaxThreads, "--threads", o.threads,
          fmt::format("must lie in [0, {}] (0 = OMP_NUM_THREADS or all cores)", kMaxThreads));
  require(o.particles > 0, "--particles", o.particles, "must be > 0");
  require(o.steps > 0 && o.steps <= kMaxSteps, "--steps", o.steps, fmt::format("must lie in [1, {}]", kMaxSteps));
  require(o.settle_steps >= 0 && o.settle_steps <= kMaxSteps, "--settle-steps", o.settle_steps,
          fmt::format("must lie in [0, {}]", kMaxSteps));
  // number-weighted mean volume of the 1.5/2.5/4.0 mm mix (mass 25/35/40 %)
  const double mean_vol = 4.0 / 3.0 * M_PI / (0.25 / std::pow(1.5e-3, 3) + 0.35 / std::pow(2.5e-3, 3) +
                                               0.40 / std::pow(4.0e-3, 3));
  const double Rin = 0.13 - 1e-3, drum = M_PI * Rin * Rin * (0.1 - 2e-3);
  const double most = std::floor(0.36 * drum / mean_vol * 0.95);
  require(o.particles <= most, "--particles", o.particles,
          fmt::format("more than the drum holds (about {:.0f} at the fill's 36 % packing)", most));
}

/// Ore and steel, their contact pairs, the step, the rotating drum.
SystemSetup drum_setup(const BenchOptions& o, int* ore) {
  SystemSetup s;
  *ore = s.materials.add({"ore", 4865, 161.2e9 / (2 * 1.24), 0.24});
  Material steel{"steel", 7932, 200e9 / (2 * 1.30), 0.30};
  steel.archard_alpha_m2_n = 3.0e-13;
  steel.eps_cutting_j_kg = 1.3e7;
  steel.eps_deformation_j_kg = 2.8e7;
  const int st = s.materials.add(steel);
  s.materials.set_pair(*ore, *ore, {0.5, 0.5, 0.1});
  s.materials.set_pair(*ore, st, {0.5, 0.4, 0.1});
  s.materials.set_pair(st, st, {0.5, 0.4, 0.1});
  s.params.dt = 1.5e-6;
  s.params.skin = 0.8e-3;
  s.params.gravity = {0, 0, -9.81};
  const double R = kDrumR, L = kDrumL;
  WallMotion mo;
  mo.axis = {0, 1, 0};
  mo.omega_rad_s = 2 * M_PI / 2.0;
  mo.start_s = static_cast<double>(o.settle_steps) * s.params.dt;
  s.walls.push_back(Wall("drum", make_cylinder({0, -L / 2, 0}, {0, 1, 0}, R, L, 64, L, true, true), st, mo));
  s.reserve = static_cast<size_t>(o.particles);
  return s;
}

/// Random sequential insertion in the lower part of the drum, no overlaps
/// (a cell grid finds the neighbours), big particles first.
std::vector<ParticleInit> drum_fill(const BenchOptions& o, int ore) {
  const double radii[3] = {1.5e-3, 2.5e-3, 4.0e-3};
  const double mass_frac[3] = {0.25, 0.35, 0.40};
  double w[3], ws = 0;
  for (int k = 0; k < 3; ++k) ws += (w[k] = mass_frac[k] / std::pow(radii[k], 3));
  std::mt19937_64 rng(o.seed);
  std::discrete_distribution<int> pick({w[0] / ws, w[1] / ws, w[2] / ws});
  std::vector<double> rs(static_cast<size_t>(o.particles));
  for (auto& r : rs) r = radii[pick(rng)];
  std::sort(rs.begin(), rs.end(), std::greater<>());  // big ones first
  double vol = 0;
  for (double r : rs) vol += 4.0 / 3.0 * M_PI * r * r * r;
  // fill height: segment holding vol / 0.30
  const double R = kDrumR, L = kDrumL, Rin = R - 1e-3;
  double ztop = -Rin;
  for (; ztop < Rin; ztop += 1e-3) {
    const double th = 2 * std::acos(-ztop / Rin);
    const double seg = 0.5 * Rin * Rin * (th - std::sin(th)) * (L - 2e-3);
    if (seg * 0.36 >= vol) break;
  }
  const double cell = 8.2e-3;
  const int nx = static_cast<int>(2 * R / cell) + 2, ny = static_cast<int>(L / cell) + 2,
            nz = static_cast<int>(2 * R / cell) + 2;
  std::vector<std::vector<int>> grid(static_cast<size_t>(nx * ny * nz));
  std::vector<ParticleInit> placed;
  placed.reserve(rs.size());
  std::uniform_real_distribution<double> ux(-Rin, Rin), uz(-Rin, 0), uzz(-Rin, ztop);
  auto cidx = [&](const Vec3& p, int* c) {
    c[0] = std::clamp(static_cast<int>((p.x + R) / cell), 0, nx - 1);
    c[1] = std::clamp(static_cast<int>((p.y + L / 2) / cell), 0, ny - 1);
    c[2] = std::clamp(static_cast<int>((p.z + R) / cell), 0, nz - 1);
  };
  auto free_at = [&](const Vec3& p, double r, const int* c) {
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int a = c[0] + dx, b = c[1] + dy, d = c[2] + dz;
          if (a < 0 || b < 0 || d < 0 || a >= nx || b >= ny || d >= nz) continue;
          for (int q : grid[static_cast<size_t>((d * ny + b) * nx + a)]) {
            const ParticleInit& Q = placed[static_cast<size_t>(q)];
            const double rr = r + Q.radius + 0.05e-3;
            if (norm2(Q.position - p) < rr * rr) return false;
          }
        }
    return true;
  };
  for (double r : rs) {
    bool ok = false;
    for (int attempt = 0; attempt < 40000 && !ok; ++attempt) {
      const Vec3 p{ux(rng), std::uniform_real_distribution<double>(-L / 2 + r + 0.3e-3, L / 2 - r - 0.3e-3)(rng),
                   attempt < 20000 ? uzz(rng) : uz(rng) * (attempt < 30000 ? 1.0 : -1.0)};
      if (p.x * p.x + p.z * p.z > (R - r - 0.5e-3) * (R - r - 0.5e-3)) continue;
      int c[3];
      cidx(p, c);
      if (!free_at(p, r, c)) continue;
      ParticleInit pi;
      pi.position = p;
      pi.radius = r;
      pi.material = ore;
      grid[static_cast<size_t>((c[2] * ny + c[1]) * nx + c[0])].push_back(static_cast<int>(placed.size()));
      placed.push_back(pi);
      ok = true;
    }
    if (!ok) throw SimulationError("bench: could not insert all particles into the drum");
  }
  return placed;
}

}  // namespace

BenchResult run_drum_bench(const BenchOptions& o) {
  check_bench_options(o);
  if (o.threads > 0) omp_set_num_threads(o.threads);
  const auto t0 = std::chrono::steady_clock::now();
  int ore = 0;
  SystemSetup setup = drum_setup(o, &ore);
  setup.particles = drum_fill(o, ore);
  Runner run(std::move(setup));
  System& sys = run.system();
  // Settle with the drum at rest: 80 % of the settle steps under 50 g to
  // compact the loose insertion quickly, then 20 % under 1 g; then rotate.
  const int64_t fast = o.settle_steps * 4 / 5;
  sys.mutable_params().gravity = {0, 0, -50 * 9.81};
  sys.run_steps(fast);
  sys.mutable_params().gravity = {0, 0, -9.81};
  sys.run_steps(o.settle_steps - fast);
  sys.run_steps(200);  // rotation started; let the first rebuilds happen
  BenchResult res;
  res.setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int64_t rb0 = sys.rebuild_count(), wr0 = sys.wall_refresh_count();
  const auto t1 = std::chrono::steady_clock::now();
  const double c1 = cpu_seconds();
  double pc = 0, wc = 0;
  const int64_t chunk = 100;
  LoopHooks hooks;
  hooks.next_chunk = fixed_chunks(chunk, o.steps);
  hooks.after_chunk = [&](Runner& r) {
    pc += static_cast<double>(r.system().last_totals().pair_contacts);
    wc += static_cast<double>(r.system().last_totals().wall_contacts);
  };
  run.run(hooks);
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  res.cpu_seconds = cpu_seconds() - c1;
  const double nchunks = std::ceil(static_cast<double>(o.steps) / chunk);
  res.particles = static_cast<int>(sys.size());
  res.steps = o.steps;
  res.threads = omp_get_max_threads();
  res.particle_steps_per_s = static_cast<double>(res.particles) * static_cast<double>(o.steps) / res.seconds;
  res.neighbors_per_particle = static_cast<double>(sys.neighbor_count()) / res.particles;
  res.contacts_per_particle = 2 * pc / nchunks / res.particles;
  res.wall_contacts_per_particle = wc / nchunks / res.particles;
  res.bytes_per_particle = static_cast<double>(sys.memory_bytes()) / res.particles;
  res.rebuilds = sys.rebuild_count() - rb0;
  res.wall_refreshes = sys.wall_refresh_count() - wr0;
  res.wear_m3 = sum_of(sys.walls()[0].wear.archard_m3);
  return res;
}

}  // namespace bionicwear::dem
