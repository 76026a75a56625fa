// The scenario runner: events at fixed step numbers (so that a restarted
// run repeats an uninterrupted one exactly), outputs, checkpoints.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <zlib.h>

#include "dem/wear/wear.hpp"
#include "dem/core/binary_io.hpp"
#include "dem/io/particle_vtk.hpp"
#include "dem/scenario/scenario.hpp"
#include "util/atomic_file.hpp"
#include "util/error.hpp"
#include "util/metadata.hpp"
#include "util/output_dir.hpp"
#include "util/progress.hpp"
#include "mesher/vtk_io.hpp"

namespace bionicwear::dem {
namespace {

constexpr uint64_t kRunMagic = 0x42575255'4e434b31ULL;  // "BWRUNCK1"

struct RunState {
  std::vector<std::vector<double>> rows;
  std::vector<std::pair<double, std::string>> particle_frames;
  std::map<std::string, std::vector<std::pair<double, std::string>>> wall_frames;
  std::vector<double> due;       // per factory: mass or count owed
  std::vector<double> pending;   // per factory: drawn radius not yet placed (0 = none)
  std::vector<int64_t> inserted; // per factory
  int64_t deleted = 0;
  double run_seconds = 0;        // wall time spent before a restart
  int64_t frame = 0;
};

using bin::check_count;
using bin::get;
using bin::get_str;
using bin::put;
using bin::put_str;

void put_frames(std::ostream& o, const std::vector<std::pair<double, std::string>>& f) {
  put<uint64_t>(o, f.size());
  for (const auto& [t, s] : f) { put(o, t); put_str(o, s); }
}
std::vector<std::pair<double, std::string>> get_frames(std::istream& in) {
  uint64_t n = 0;
  get(in, n);
  check_count(in, n, sizeof(double) + sizeof(uint64_t), "frame");
  std::vector<std::pair<double, std::string>> f(n);
  for (auto& [t, s] : f) { get(in, t); s = get_str(in); }
  return f;
}
template <typename T>
void put_vec(std::ostream& o, const std::vector<T>& v) {
  put<uint64_t>(o, v.size());
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <typename T>
std::vector<T> get_vec(std::istream& in) {
  uint64_t n = 0;
  get(in, n);
  check_count(in, n, sizeof(T), "array");
  std::vector<T> v(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw InputError("checkpoint: truncated file");
  return v;
}

void save_state(std::ostream& o, const RunState& s) {
  put(o, kRunMagic);
  put<uint64_t>(o, s.rows.size());
  for (const auto& r : s.rows) put_vec(o, r);
  put_frames(o, s.particle_frames);
  put<uint64_t>(o, s.wall_frames.size());
  for (const auto& [k, f] : s.wall_frames) { put_str(o, k); put_frames(o, f); }
  put_vec(o, s.due);
  put_vec(o, s.pending);
  put_vec(o, s.inserted);
  put(o, s.deleted);
  put(o, s.run_seconds);
  put(o, s.frame);
}
void load_state(std::istream& in, RunState& s) {
  uint64_t magic = 0;
  get(in, magic);
  if (magic != kRunMagic) throw InputError("checkpoint: not a bionicwear simulate checkpoint");
  uint64_t n = 0;
  get(in, n);
  check_count(in, n, sizeof(uint64_t), "row");
  s.rows.resize(n);
  for (auto& r : s.rows) r = get_vec<double>(in);
  s.particle_frames = get_frames(in);
  get(in, n);
  check_count(in, n, 2 * sizeof(uint64_t), "wall-frame list");
  for (uint64_t k = 0; k < n; ++k) {
    const std::string key = get_str(in);
    s.wall_frames[key] = get_frames(in);
  }
  s.due = get_vec<double>(in);
  s.pending = get_vec<double>(in);
  s.inserted = get_vec<int64_t>(in);
  get(in, s.deleted);
  get(in, s.run_seconds);
  get(in, s.frame);
}

// --- the checkpoint file ----------------------------------------------------
// A fixed 40-byte header, then the payload (RunState, then System::save):
//   [0, 8)   magic "BWSIMCKP"
//   [8, 12)  format version (kCheckpointVersion)
//   [12, 16) 0 (reserved)
//   [16, 24) scenario hash (FNV-1a 64 of the resolved scenario, scenario_hash())
//   [24, 32) payload size in bytes
//   [32, 36) CRC-32 (zlib) of the payload
//   [36, 40) CRC-32 of bytes [0, 36)
// Native endianness.  Any mismatch is an InputError naming the reason.
constexpr char kCheckpointMagic[8] = {'B', 'W', 'S', 'I', 'M', 'C', 'K', 'P'};
constexpr uint32_t kCheckpointVersion = 3;
constexpr size_t kCheckpointHeader = 40;
/// Limit: a checkpoint file is read whole into memory; at most 8 GiB
/// (about 1.5e7 particles at ~560 bytes each).
constexpr uint64_t kMaxCheckpointBytes = uint64_t(8) << 30;

uint32_t crc32_of(const char* data, size_t n) {
  return static_cast<uint32_t>(crc32_z(crc32_z(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(data), n));
}
uint64_t hash64(const Scenario& sc) { return std::stoull(scenario_hash(sc), nullptr, 16); }

std::string checkpoint_bytes(const std::string& payload, uint64_t scenario) {
  std::string h(kCheckpointHeader, '\0');
  auto at = [&](size_t off, const auto& v) { std::memcpy(h.data() + off, &v, sizeof(v)); };
  std::memcpy(h.data(), kCheckpointMagic, 8);
  at(8, kCheckpointVersion);
  at(16, scenario);
  at(24, static_cast<uint64_t>(payload.size()));
  at(32, crc32_of(payload.data(), payload.size()));
  at(36, crc32_of(h.data(), 36));
  return h + payload;
}

/// Reads `ck`, checks header, CRCs and scenario, returns the payload.
std::string read_checkpoint(const std::filesystem::path& ck, const Scenario& sc) {
  const std::string key = "--restart";
  auto bad = [&](const std::string& why) {
    return bad_value(key, ck.string(), why + " (rule: a checkpoint is restarted only intact, by the scenario that "
                                             "wrote it, with this format version)");
  };
  std::error_code ec;
  const auto st = std::filesystem::status(ck, ec);
  if (ec || !std::filesystem::exists(st))
    throw bad_value(key, ck.parent_path().string(), "no checkpoint.bin in this folder (nothing to restart)");
  if (!std::filesystem::is_regular_file(st)) throw bad_value(key, ck.string(), "checkpoint.bin is not a regular file");
  const uint64_t size = std::filesystem::file_size(ck, ec);
  if (ec) throw bad_value(key, ck.string(), "cannot read the checkpoint: " + ec.message());
  if (size > kMaxCheckpointBytes)
    throw bad_value(key, ck.string(), fmt::format("checkpoint of {} bytes is above the limit of {} bytes (8 GiB)",
                                                  size, kMaxCheckpointBytes));
  if (size < kCheckpointHeader)
    throw bad(fmt::format("truncated checkpoint: {} bytes, shorter than its {}-byte header", size, kCheckpointHeader));
  std::ifstream in(ck, std::ios::binary);
  std::string bytes(static_cast<size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (!in) throw bad_value(key, ck.string(), "cannot read the checkpoint");
  auto field = [&](size_t off, auto v) {
    std::memcpy(&v, bytes.data() + off, sizeof(v));
    return v;
  };
  if (std::memcmp(bytes.data(), kCheckpointMagic, 8) != 0)
    throw bad("not a bionicwear simulate checkpoint (bad magic; written by another program or an older version?)");
  const uint32_t header_crc = field(36, uint32_t{});
  if (header_crc != crc32_of(bytes.data(), 36))
    throw bad(fmt::format("corrupt checkpoint header (CRC-32 {:08x} stored, {:08x} computed)", header_crc,
                          crc32_of(bytes.data(), 36)));
  const uint32_t version = field(8, uint32_t{});
  if (version != kCheckpointVersion)
    throw bad(fmt::format("checkpoint format version {}, this build reads version {}", version, kCheckpointVersion));
  const uint64_t psize = field(24, uint64_t{});
  if (psize != size - kCheckpointHeader)
    throw bad(fmt::format("{} checkpoint: the header announces {} payload bytes, the file holds {}",
                          psize > size - kCheckpointHeader ? "truncated" : "corrupt", psize, size - kCheckpointHeader));
  const uint32_t pcrc = field(32, uint32_t{});
  const uint32_t got = crc32_of(bytes.data() + kCheckpointHeader, bytes.size() - kCheckpointHeader);
  if (pcrc != got) throw bad(fmt::format("corrupt checkpoint payload (CRC-32 {:08x} stored, {:08x} computed)", pcrc, got));
  const uint64_t hs = field(16, uint64_t{});
  if (hs != hash64(sc))
    throw bad_value(key, ck.string(),
                    fmt::format("the checkpoint was written by another scenario (hash {:016x}; {} now hashes to "
                                "{:016x}): the scenario changed since the checkpoint (rule: restart with the scenario "
                                "that wrote it, or run from the start into a new folder)",
                                hs, sc.file.string(), hash64(sc)));
  return bytes.substr(kCheckpointHeader);
}

double sphere_mass(double r, double rho) { return rho * 4.0 / 3.0 * M_PI * r * r * r; }

// Inserts the particles owed by factory k; no overlap with existing ones.
void run_factory(System& sys, const FactorySpec& F, size_t k, RunState& st, double interval) {
  const Material& M = sys.materials()[F.material];
  st.due[k] += (F.mass_rate > 0 ? F.mass_rate : F.count_rate) * interval;
  std::vector<double> w(F.radii.size());
  for (size_t q = 0; q < w.size(); ++q) w[q] = F.mass_fractions[q] / std::pow(F.radii[q], 3);
  std::discrete_distribution<size_t> pick(w.begin(), w.end());
  const double rmax_f = *std::max_element(F.radii.begin(), F.radii.end());
  const double rsys = std::max(sys.max_radius(), rmax_f);
  std::vector<size_t> near;
  for (size_t i = 0; i < sys.size(); ++i) {
    const Vec3& p = sys.position(i);
    bool in = true;
    for (int a = 0; a < 3; ++a) in &= p[a] > F.box_min[a] - 2 * rsys && p[a] < F.box_max[a] + 2 * rsys;
    if (in) near.push_back(i);
  }
  std::uniform_real_distribution<double> u(0, 1);
  for (int guard = 0; guard < 100000; ++guard) {
    if (st.pending[k] <= 0) st.pending[k] = F.radii[pick(sys.rng())];
    const double r = st.pending[k];
    const double cost = F.mass_rate > 0 ? sphere_mass(r, M.density_kg_m3) : 1.0;
    if (st.due[k] < cost) break;
    bool placed = false;
    for (int attempt = 0; attempt < 50 && !placed; ++attempt) {
      Vec3 p;
      for (int a = 0; a < 3; ++a) {
        const double lo = F.box_min[a] + r, hi = F.box_max[a] - r;
        p[a] = hi > lo ? lo + (hi - lo) * u(sys.rng()) : 0.5 * (F.box_min[a] + F.box_max[a]);
      }
      bool ok = true;
      for (size_t i : near) {
        const double rr = r + sys.radius(i);
        if (norm2(sys.position(i) - p) < rr * rr) {
          ok = false;
          break;
        }
      }
      if (!ok) continue;
      ParticleInit pi;
      pi.position = p;
      pi.velocity = F.velocity;
      pi.radius = r;
      pi.material = F.material;
      pi.body_force = F.body_force;
      near.push_back(sys.add_particle(pi));
      placed = true;
    }
    if (!placed) break;  // box full: keep the debt for the next interval
    st.due[k] -= cost;
    st.pending[k] = 0;
    ++st.inserted[k];
  }
}

struct ZoneKey {
  size_t wall;
  int zone;
};

}  // namespace

std::string scenario_hash(const Scenario& sc) { return short_hash(sc.resolved.dump()); }

nlohmann::json run_scenario(const Scenario& sc, const RunOptions& opt) {
  if (sc.threads > 0) omp_set_num_threads(sc.threads);
  System sys(sc.materials, sc.params);
  sys.rng().seed(sc.seed);
  for (const auto& w : sc.walls) sys.add_wall(w);
  for (const auto& p : sc.particles) sys.add_particle(p);
  for (const auto& s : sc.sensors) sys.add_plane_sensor(s.point, s.normal);
  RunState st;
  st.due.assign(sc.factories.size(), 0.0);
  st.pending.assign(sc.factories.size(), 0.0);
  st.inserted.assign(sc.factories.size(), 0);
  const std::filesystem::path out = opt.out_dir;
  const double dt = sc.params.dt;
  // duration / dt lies in [0.5, kMaxSteps] (load_scenario checked it)
  const int64_t total = static_cast<int64_t>(std::llround(sc.duration / dt));
  if (total < 1) throw bad_value("simulation.duration", sc.duration, fmt::format("gives 0 steps of dt = {} s", dt));
  // The options, checked before anything is read, built or written.
  if (opt.stop_at)
    require(std::isfinite(*opt.stop_at) && *opt.stop_at >= dt, "--stop-at", *opt.stop_at,
            fmt::format("must be a finite simulated time of at least one step dt = {:.4g} s", dt));
  require(std::isfinite(opt.checkpoint_every) && opt.checkpoint_every >= 0, "--checkpoint-every",
          opt.checkpoint_every, "must be a finite number >= 0 (simulated seconds; 0 = no checkpoints)");
  if (opt.checkpoint_every > 0)
    require(opt.checkpoint_every >= dt, "--checkpoint-every", opt.checkpoint_every,
            fmt::format("must be 0 (none) or at least one step dt = {:.4g} s", dt));
  const int64_t stop = opt.stop_at && *opt.stop_at < sc.duration
                           ? std::min(total, static_cast<int64_t>(std::llround(*opt.stop_at / dt)))
                           : total;
  const int64_t ck_every = opt.checkpoint_every <= 0             ? 0
                           : opt.checkpoint_every >= sc.duration ? total + 1  // never before the end
                                                                 : std::max<int64_t>(1, std::llround(opt.checkpoint_every / dt));
  if (!opt.restart_dir.empty()) {
    // header, CRCs and scenario hash first; then every count is bounded
    const std::string payload = read_checkpoint(opt.restart_dir / "checkpoint.bin", sc);
    std::istringstream in(payload, std::ios::binary);
    try {
      load_state(in, st);
      if (st.due.size() != sc.factories.size() || st.pending.size() != sc.factories.size() ||
          st.inserted.size() != sc.factories.size())
        throw InputError(fmt::format("checkpoint: has {} factories, scenario {}", st.due.size(), sc.factories.size()));
      sys.load(in);
      if (in.peek() != std::char_traits<char>::eof()) throw InputError("checkpoint: bytes after the end of the state");
    } catch (const InputError& e) {
      throw bad_value("--restart", (opt.restart_dir / "checkpoint.bin").string(), e.what());
    }
  }

  // zones: (wall, zone) pairs in order
  std::vector<ZoneKey> zones;
  std::vector<std::string> zone_names;
  for (size_t w = 0; w < sys.walls().size(); ++w) {
    const auto names = sys.walls()[w].zone_names();
    for (size_t z = 0; z < names.size(); ++z) {
      zones.push_back({w, static_cast<int>(z)});
      zone_names.push_back(sys.walls()[w].name() + "/" + names[z]);
    }
  }
  struct ZoneTotals { double archard = 0, ec = 0, ed = 0, imass = 0, ivol = 0, in = 0, it = 0, count = 0, area = 0; };
  auto zone_totals = [&]() {
    std::vector<ZoneTotals> zt(zones.size());
    size_t base = 0;
    for (size_t w = 0; w < sys.walls().size(); ++w) {
      const Wall& W = sys.walls()[w];
      const Material& M = sys.materials()[W.material()];
      const size_t nz = W.zone_names().size();
      for (size_t t = 0; t < W.num_triangles(); ++t) {
        ZoneTotals& z = zt[base + static_cast<size_t>(std::min<int>(W.zone(t), static_cast<int>(nz) - 1))];
        z.archard += W.wear.archard_m3[t];
        z.ec += W.wear.cutting_j[t];
        z.ed += W.wear.deformation_j[t];
        z.in += W.wear.impulse_n_ns[t];
        z.it += W.wear.impulse_t_ns[t];
        z.count += W.wear.contacts[t];
        z.area += W.area(t);
      }
      for (size_t z = 0; z < nz; ++z) {
        ZoneTotals& q = zt[base + z];
        q.imass = ImpactEnergyWear::mass(q.ec, q.ed, M.eps_cutting_j_kg, M.eps_deformation_j_kg);
        q.ivol = q.imass / M.density_kg_m3;
      }
      base += nz;
    }
    return zt;
  };
  std::vector<std::string> header = {"time_s", "particles", "particle_mass_kg", "wall_normal_force_N",
                                     "wall_tangential_force_N", "wall_contacts", "pair_contacts"};
  for (const auto& s : sc.sensors) {
    header.push_back(s.name + "_mass_kg");
    header.push_back(s.name + "_count");
  }
  for (const auto& z : zone_names) {
    header.push_back(z + ":archard_m3");
    header.push_back(z + ":cutting_J");
    header.push_back(z + ":deformation_J");
    header.push_back(z + ":impact_mass_kg");
  }
  for (const auto& r : st.rows)
    if (r.size() != header.size())
      throw bad_value("--restart", (opt.restart_dir / "checkpoint.bin").string(),
                      fmt::format("checkpoint: a time-series row has {} columns, the scenario {}", r.size(), header.size()));
  // Only now, with every input checked, is the output folder claimed.
  std::optional<OutputDir> claimed;
  if (opt.claim) claimed.emplace(out, *opt.claim);
  std::filesystem::create_directories(out);
  std::filesystem::create_directories(out / "vtk");
  auto record_row = [&]() {
    std::vector<double> r = {sys.time(), static_cast<double>(sys.size())};
    double mass = 0;
    for (size_t i = 0; i < sys.size(); ++i) mass += sys.mass(i);
    r.push_back(mass);
    r.push_back(sys.last_totals().fn);
    r.push_back(sys.last_totals().ft);
    r.push_back(static_cast<double>(sys.last_totals().wall_contacts));
    r.push_back(static_cast<double>(sys.last_totals().pair_contacts));
    for (size_t k = 0; k < sc.sensors.size(); ++k) {
      r.push_back(sys.sensor_mass(static_cast<int>(k)));
      r.push_back(static_cast<double>(sys.sensor_count(static_cast<int>(k))));
    }
    for (const auto& z : zone_totals()) {
      r.push_back(z.archard);
      r.push_back(z.ec);
      r.push_back(z.ed);
      r.push_back(z.imass);
    }
    st.rows.push_back(std::move(r));
  };
  auto wall_fields = [&](const Wall& W) {
    const Material& M = sys.materials()[W.material()];
    std::vector<double> depth(W.num_triangles()), im(W.num_triangles()), iv(W.num_triangles());
    for (size_t t = 0; t < W.num_triangles(); ++t) {
      depth[t] = W.area(t) > 0 ? W.wear.archard_m3[t] / W.area(t) : 0;
      im[t] = ImpactEnergyWear::mass(W.wear.cutting_j[t], W.wear.deformation_j[t], M.eps_cutting_j_kg, M.eps_deformation_j_kg);
      iv[t] = im[t] / M.density_kg_m3;
    }
    return std::vector<mesher::CellField>{{"archard_m3", W.wear.archard_m3},   {"archard_depth_m", depth},
                                          {"cutting_J", W.wear.cutting_j},      {"deformation_J", W.wear.deformation_j},
                                          {"impact_mass_kg", im},              {"impact_volume_m3", iv},
                                          {"impulse_normal_Ns", W.wear.impulse_n_ns},
                                          {"impulse_tangential_Ns", W.wear.impulse_t_ns},
                                          {"contacts", W.wear.contacts}};
  };
  auto lab_mesh = [&](const Wall& W) {
    mesher::WallMesh m = W.mesh();
    for (auto& v : m.vertices) {
      const Vec3 p = W.to_lab({v[0], v[1], v[2]});
      v = {p.x, p.y, p.z};
    }
    return m;
  };
  auto write_frame = [&]() {
    const std::string pf = fmt::format("particles_{:06d}.vtp", st.frame);
    write_particles_vtp(out / "vtk" / pf, sys);
    st.particle_frames.emplace_back(sys.time(), "vtk/" + pf);
    for (const Wall& W : sys.walls()) {
      const std::string wf = fmt::format("wall_{}_{:06d}.vtp", W.name(), st.frame);
      mesher::write_vtp(out / "vtk" / wf, lab_mesh(W), wall_fields(W));
      st.wall_frames[W.name()].emplace_back(sys.time(), "vtk/" + wf);
    }
    ++st.frame;
  };
  auto write_checkpoint = [&](double elapsed) {
    RunState s2 = st;
    s2.run_seconds += elapsed;
    std::ostringstream body(std::ios::binary);
    save_state(body, s2);
    sys.save(body);
    const std::string bytes = checkpoint_bytes(body.str(), hash64(sc));
    AtomicFile f(out / "checkpoint.bin", true);
    f.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.commit();
  };

  if (sys.step_count() == 0) {
    record_row();
    if (sc.vtk_every > 0) write_frame();
  }
  std::optional<Progress> prog;
  if (opt.progress) prog.emplace("simulate", sc.duration, false);
  const auto t0 = std::chrono::steady_clock::now();
  int64_t psteps = 0;
  auto next_multiple = [](int64_t s, int64_t every) { return every > 0 ? (s / every + 1) * every : INT64_MAX; };
  while (sys.step_count() < stop) {
    const int64_t s = sys.step_count();
    int64_t next = stop;
    next = std::min(next, next_multiple(s, sc.output_every));
    next = std::min(next, next_multiple(s, sc.vtk_every));
    next = std::min(next, next_multiple(s, sc.sink_every));
    next = std::min(next, next_multiple(s, ck_every));
    for (const auto& F : sc.factories) next = std::min(next, next_multiple(s, F.every_steps));
    if (s == 0) next = std::min<int64_t>(next, 0);
    // factories also fire at step 0 (before the first step)
    if (s == 0 && st.inserted.size() && std::all_of(st.inserted.begin(), st.inserted.end(), [](int64_t v) { return v == 0; })) {
      for (size_t k = 0; k < sc.factories.size(); ++k) {
        const FactorySpec& F = sc.factories[k];
        if (F.start <= 0 && F.stop > 0) run_factory(sys, F, k, st, F.every_steps * dt);
      }
      if (next == 0) next = std::min(stop, next_multiple(0, 1));
    }
    const int64_t n = std::max<int64_t>(1, next - s);
    psteps += n * static_cast<int64_t>(sys.size());
    sys.run_steps(n);
    const int64_t k = sys.step_count();
    const double t = sys.time();
    for (size_t q = 0; q < sc.factories.size(); ++q) {
      const FactorySpec& F = sc.factories[q];
      if (k % F.every_steps == 0 && t >= F.start && t < F.stop) run_factory(sys, F, q, st, F.every_steps * dt);
    }
    if (!sc.sinks.empty() && k % sc.sink_every == 0) {
      std::vector<char> rm(sys.size(), 0);
      int64_t nrm = 0;
      for (size_t i = 0; i < sys.size(); ++i) {
        const Vec3& p = sys.position(i);
        for (const auto& K : sc.sinks) {
          bool in = true;
          for (int a = 0; a < 3; ++a) in &= p[a] >= K.box_min[a] && p[a] <= K.box_max[a];
          if (in != K.delete_outside) {
            rm[i] = 1;
            ++nrm;
            break;
          }
        }
      }
      if (nrm) {
        sys.remove_particles(rm);
        st.deleted += nrm;
      }
    }
    if (k % sc.output_every == 0 || k == total) record_row();
    if (sc.vtk_every > 0 && (k % sc.vtk_every == 0)) write_frame();
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (ck_every > 0 && k % ck_every == 0 && k < total) write_checkpoint(elapsed);
    if (prog) prog->update(t, fmt::format("{} particles, {:.3g} p-steps/s", sys.size(), elapsed > 0 ? psteps / elapsed : 0.0));
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (sys.step_count() < total) {
    // stopped early on request (--stop-at): leave a checkpoint to restart from
    write_checkpoint(elapsed);
    if (prog) prog->finish("stopped");
    return {{"stopped_at_s", sys.time()}, {"checkpoint", (out / "checkpoint.bin").string()}};
  }
  if (prog) prog->finish();
  // No empty success: a run that simulated nothing, or whose factories
  // placed no particle at all (and no [[particles]] were given), failed.
  if (!(sys.time() > 0) || sys.step_count() == 0)
    throw SimulationError(fmt::format("simulated {} s in {} steps: nothing was simulated", sys.time(), sys.step_count()));
  if (!sc.factories.empty() && sc.particles.empty() && std::all_of(st.inserted.begin(), st.inserted.end(), [](int64_t v) { return v == 0; }))
    throw SimulationError(fmt::format("no factory placed a particle in {} s: the rates deliver less than one "
                                      "particle in their windows, or every insertion overlapped; nothing to report",
                                      sys.time()));
  if (sc.vtk_every > 0 && (st.particle_frames.empty() || st.particle_frames.back().first < sys.time())) write_frame();
  // outputs
  {
    std::string csv;
    for (size_t c = 0; c < header.size(); ++c) csv += (c ? "," : "") + header[c];
    csv += "\n";
    for (const auto& r : st.rows) {
      for (size_t c = 0; c < r.size(); ++c) csv += fmt::format("{}{:.10g}", c ? "," : "", r[c]);
      csv += "\n";
    }
    write_file_atomic(out / "timeseries.csv", csv);
  }
  const auto zt = zone_totals();
  nlohmann::json zj = nlohmann::json::object();
  {
    std::string csv = "zone,area_m2,archard_m3,cutting_J,deformation_J,impact_mass_kg,impact_volume_m3,impulse_normal_Ns,impulse_tangential_Ns,contacts\n";
    for (size_t z = 0; z < zt.size(); ++z) {
      const auto& q = zt[z];
      csv += fmt::format("{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", zone_names[z], q.area,
                         q.archard, q.ec, q.ed, q.imass, q.ivol, q.in, q.it, q.count);
      zj[zone_names[z]] = {{"area_m2", q.area},
                           {"archard_m3", q.archard},
                           {"archard_rate_m3_s", q.archard / sys.time()},
                           {"cutting_energy_J", q.ec},
                           {"deformation_energy_J", q.ed},
                           {"impact_mass_kg", q.imass},
                           {"impact_volume_m3", q.ivol},
                           {"impulse_normal_Ns", q.in},
                           {"impulse_tangential_Ns", q.it},
                           {"contacts", q.count}};
    }
    write_file_atomic(out / "zones.csv", csv);
  }
  if (sc.vtk_every > 0) {
    write_pvd(out / "particles.pvd", st.particle_frames);
    for (const auto& [name, frames] : st.wall_frames) write_pvd(out / fmt::format("wall_{}.pvd", name), frames);
  }
  for (const Wall& W : sys.walls())
    mesher::write_vtp(out / fmt::format("wall_{}_final.vtp", W.name()), lab_mesh(W), wall_fields(W));
  nlohmann::json thr = nlohmann::json::object();
  for (size_t k = 0; k < sc.sensors.size(); ++k) {
    const double m = sys.sensor_mass(static_cast<int>(k));
    // steady rate over the second half of the run from the time series
    double rate_half = 0;
    const size_t col = 7 + 2 * k;
    if (st.rows.size() >= 3) {
      const auto& a = st.rows[st.rows.size() / 2];
      const auto& b = st.rows.back();
      if (b[0] > a[0]) rate_half = (b[col] - a[col]) / (b[0] - a[0]);
    }
    thr[sc.sensors[k].name] = {{"mass_kg", m},
                               {"count", sys.sensor_count(static_cast<int>(k))},
                               {"mean_rate_kg_s", m / sys.time()},
                               {"rate_second_half_kg_s", rate_half}};
  }
  const double run_s = st.run_seconds + elapsed;
  double inserted = 0;
  for (auto v : st.inserted) inserted += static_cast<double>(v);
  for (size_t k = 0; k < sc.factories.size(); ++k) {
    const FactorySpec& F = sc.factories[k];
    const double asked = st.due[k] + static_cast<double>(st.inserted[k]);
    if (F.count_rate > 0 && st.due[k] >= 1 && st.due[k] > 0.01 * asked)
      fmt::print(stderr, "warning: factories[{}] ({}): {:.0f} of the particles asked (count_rate) were not placed (the box was full: every insertion attempt overlapped)\n",
                 k, F.name, st.due[k]);
  }
  nlohmann::json summary = {{"scenario", sc.file.string()},
                            {"simulated_time_s", sys.time()},
                            {"steps", sys.step_count()},
                            {"dt_s", dt},
                            {"particles_final", sys.size()},
                            {"particles_inserted", inserted},
                            {"particles_deleted", st.deleted},
                            {"zones", zj},
                            {"throughput", thr},
                            {"run_time_s", run_s},
                            {"particle_steps_per_s", elapsed > 0 ? psteps / elapsed : 0.0},
                            {"threads", omp_get_max_threads()},
                            {"seed", sc.seed},
                            {"version", version_string()},
                            {"restarted", !opt.restart_dir.empty()},
                            {"config", sc.resolved},
                            {"metadata", run_metadata()},
                            {"notes", "impact_mass_kg = E_c/eps_c + E_d/eps_d (the thesis calls it m^3; it is a mass); "
                                      "impact_volume_m3 = mass / wall density"}};
  write_file_atomic(out / "summary.json", summary.dump(2));
  std::error_code ec;
  std::filesystem::remove(out / "checkpoint.bin", ec);
  return summary;
}

}  // namespace bionicwear::dem
