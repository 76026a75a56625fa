// Scenario TOML parsing with strict key checking (schema: docs/dem.md).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "dem/contact/timestep.hpp"
#include "dem/scenario/scenario.hpp"
#include "dem/walls/primitives.hpp"
#include "util/error.hpp"
#include "util/toml_reader.hpp"
#include "mesher/stl_io.hpp"

namespace bionicwear::dem {
namespace {

/// A 3-vector [x, y, z] of finite numbers.
Vec3 vec3(TomlReader& t, const std::string& k) {
  const auto v = t.required_numbers(k);
  if (v.size() != 3) throw t.error_of(k, v.size(), "must have 3 components");
  return {v[0], v[1], v[2]};
}
Vec3 vec3(TomlReader& t, const std::string& k, const Vec3& def) { return t.has(k) ? vec3(t, k) : def; }

nlohmann::json j3(const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

// An input file must be a regular file: a folder, a FIFO or a device is
// refused naming the path (a FIFO would block the read, a folder reads as
// an empty table).
void require_input_file(const std::filesystem::path& p, const std::string& key) {
  std::error_code ec;
  const auto st = std::filesystem::status(p, ec);
  if (ec || !std::filesystem::exists(st)) throw bad_value(key, p.string(), "no such file");
  if (std::filesystem::is_directory(st))
    throw bad_value(key, p.string(), "is a folder, not a file (rule: give the path of the file itself)");
  if (!std::filesystem::is_regular_file(st))
    throw bad_value(key, p.string(), "is not a regular file (a FIFO, socket or device); refusing to read it");
}

// Documented limits, checked before anything is allocated or run:
/// at most 1e9 time steps (duration / dt);
constexpr double kMaxSteps = 1e9;
/// at most 1e7 particles over the run (the factories' rate x window, plus
/// [[particles]]);
constexpr double kMaxParticles = 1e7;
/// at most 1e7 time-series rows (duration / output.every) and 1e5 VTK
/// frames (duration / output.vtk_every);
constexpr double kMaxRows = 1e7, kMaxFrames = 1e5;
/// at most 256 threads.
constexpr int64_t kMaxThreads = 256;
/// Random sequential insertion (the factories' inserter) jams at a packing
/// fraction of about 0.38: a box cannot take more spheres than that at once.
constexpr double kInsertionPacking = 0.38;

}  // namespace


namespace {

/// The smallest Rayleigh step over every radius of the run, the radius
/// that sets it, and the largest radius.
struct RadiusBounds {
  double t_rayleigh = 1e300, rmax = 0;
  std::string key;  ///< "KEY = RADIUS" of the radius that sets t_rayleigh
  void note(const Material& m, double r, const std::string& k) {
    const double t = rayleigh_step(r, m.density_kg_m3, m.shear_modulus_pa, m.poisson);
    if (t < t_rayleigh) key = fmt::format("{} = {}", k, r);
    t_rayleigh = std::min(t_rayleigh, t);
    rmax = std::max(rmax, r);
  }
};

/// A material name at `k`, as its index.
int material_index(const Scenario& sc, TomlReader& t, const std::string& k) {
  const std::string n = t.required_string(k);
  const int i = sc.materials.index(n);
  if (i < 0) throw t.error(k, n, "unknown material");
  return i;
}

// ------------------------------------------------------------ materials --
void read_materials(Scenario& sc, TomlReader& root) {
  for (TomlReader& m : root.tables("materials")) {
    m.expect_keys({"name", "density", "shear_modulus", "youngs_modulus", "poisson", "archard_alpha", "eps_cutting",
                   "eps_deformation"});
    Material M;
    M.name = m.required_string("name");
    M.density_kg_m3 = m.required_number("density");
    M.poisson = m.required_number("poisson");
    if (m.has("shear_modulus") == m.has("youngs_modulus"))
      throw m.error("shear_modulus", "...", "give exactly one of shear_modulus, youngs_modulus (Pa)");
    M.shear_modulus_pa = m.has("shear_modulus") ? m.required_number("shear_modulus")
                                                : m.required_number("youngs_modulus") / (2 * (1 + M.poisson));
    M.archard_alpha_m2_n = m.number("archard_alpha", 0);
    M.eps_cutting_j_kg = m.number("eps_cutting", 0);
    M.eps_deformation_j_kg = m.number("eps_deformation", 0);
    M.validate(m.table_path());
    sc.materials.add(M);
    sc.resolved["materials"].push_back({{"name", M.name}, {"density", M.density_kg_m3},
                                        {"shear_modulus", M.shear_modulus_pa}, {"poisson", M.poisson},
                                        {"archard_alpha", M.archard_alpha_m2_n}, {"eps_cutting", M.eps_cutting_j_kg},
                                        {"eps_deformation", M.eps_deformation_j_kg}});
  }
  if (sc.materials.size() == 0)
    throw root.error("materials", "(none)", "at least one [[materials]] table is needed");
}

void read_pairs(Scenario& sc, TomlReader& root) {
  for (TomlReader& p : root.tables("pairs")) {
    p.expect_keys({"materials", "restitution", "friction", "rolling_friction"});
    PairParams pp;
    pp.restitution = p.required_number("restitution");
    pp.friction = p.required_number("friction");
    pp.rolling = p.number("rolling_friction", 0);
    pp.validate(p.table_path());
    const std::vector<std::string> names = p.strings("materials", {});
    if (names.size() != 2)
      throw p.error("materials", toml_text(p.get("materials")), "must be an array of two material names");
    const int a0 = sc.materials.index(names[0]), a1 = sc.materials.index(names[1]);
    if (a0 < 0) throw p.error("materials", names[0], "unknown material");
    if (a1 < 0) throw p.error("materials", names[1], "unknown material");
    sc.materials.set_pair(a0, a1, pp);
    sc.resolved["pairs"].push_back({{"materials", names}, {"restitution", pp.restitution}, {"friction", pp.friction},
                                    {"rolling_friction", pp.rolling}});
  }
}

// ----------------------------------------------------------- simulation --
/// [simulation] but the time step (which needs every radius first).
void read_simulation(Scenario& sc, TomlReader& S) {
  S.expect_keys({"duration", "dt", "dt_rayleigh_fraction", "force_dt", "gravity", "seed", "skin", "wall_skin",
                 "relist_above", "merge_angle_deg", "threads", "max_speed", "max_overlap_fraction"});
  sc.duration = S.required_number("duration");
  S.require(sc.duration > 0, "duration", sc.duration, "must be > 0 (s)");
  sc.params.gravity = vec3(S, "gravity", {0, 0, -9.81});
  const int64_t seed = S.integer("seed", 1);
  S.require(seed >= 0, "seed", seed, "must be an integer >= 0 (a negative seed wraps to 2^64 - 1)");
  sc.seed = static_cast<uint64_t>(seed);
  // skin, wall_skin: default (absent) = 0.4 x the largest radius; given,
  // they must be > 0 (checked against the radii in resolve_time_step).
  sc.params.skin = S.number("skin", -1);
  sc.params.wall_skin = S.number("wall_skin", -1);
  if (S.has("skin"))
    S.require(sc.params.skin > 0, "skin", sc.params.skin,
              "must be > 0 (m); leave it out for the default 0.4 x largest radius");
  if (S.has("wall_skin"))
    S.require(sc.params.wall_skin > 0, "wall_skin", sc.params.wall_skin,
              "must be > 0 (m); leave it out for the pair skin");
  sc.params.relist_above = S.number("relist_above", sc.params.relist_above);
  S.require(sc.params.relist_above >= 0 && sc.params.relist_above < 1, "relist_above", sc.params.relist_above,
            "must lie in [0, 1) (fraction of the pair list's bound; 0: full rebuilds)");
  sc.params.merge_angle_deg = S.number("merge_angle_deg", 10, NumberRange::closed(0, 90, "deg"));
  sc.params.max_speed = S.number("max_speed", 200);
  S.require(sc.params.max_speed > 0, "max_speed", sc.params.max_speed, "must be > 0 (m/s; blow-up detection)");
  sc.params.max_overlap_fraction = S.number("max_overlap_fraction", 0.5);
  S.require(sc.params.max_overlap_fraction > 0 && sc.params.max_overlap_fraction <= 1, "max_overlap_fraction",
            sc.params.max_overlap_fraction, "must lie in (0, 1] (fraction of the radius; blow-up detection)");
  const int64_t th = S.integer("threads", 0);
  S.require(th >= 0 && th <= kMaxThreads, "threads", th,
            fmt::format("must lie in [0, {}] (0 = OpenMP default)", kMaxThreads));
  sc.threads = static_cast<int>(th);
}

void read_contact(Scenario& sc, TomlReader& root) {
  TomlReader C = root.table("contact");
  if (C.present()) {
    C.expect_keys({"normal", "damping", "tangential", "rolling", "wear", "clamp_attraction"});
    const ContactModel defaults;
    ContactModel::SlotNames names;
    for (int k = 0; k < kContactSlots; ++k) {
      const auto s = static_cast<ContactSlot>(k);
      names[static_cast<size_t>(k)] = C.string(slot_name(s), defaults.info(s).name);
    }
    sc.params.model = ContactModel::from_slots(names, "contact");
    sc.params.model.clamp_attraction = C.boolean("clamp_attraction", false);
  }
  sc.resolved["contact"] = sc.params.model.describe();
}

// ------------------------------------------------- particles, factories --
void read_particles(Scenario& sc, TomlReader& root, RadiusBounds& radii) {
  for (TomlReader& p : root.tables("particles")) {
    p.expect_keys({"material", "radius", "position", "velocity", "omega", "body_force", "fix_rotation", "lock"});
    ParticleInit pi;
    pi.material = material_index(sc, p, "material");
    pi.radius = p.required_number("radius");
    p.require(pi.radius > 0, "radius", pi.radius, "must be > 0 (m)");
    pi.position = vec3(p, "position");
    pi.velocity = vec3(p, "velocity", {});
    pi.omega = vec3(p, "omega", {});
    pi.body_force = vec3(p, "body_force", {});
    if (p.boolean("fix_rotation", false)) pi.flags |= kNoRotation;
    const std::string lock = p.string("lock", "");
    for (char c : lock) {
      if (c == 'x') pi.flags |= kLockX;
      else if (c == 'y') pi.flags |= kLockY;
      else if (c == 'z') pi.flags |= kLockZ;
      else throw p.error("lock", lock, "letters x, y, z only (velocity components held at zero)");
    }
    radii.note(sc.materials[pi.material], pi.radius, p.path("radius"));
    sc.particles.push_back(pi);
    sc.resolved["particles"].push_back({{"material", sc.materials[pi.material].name}, {"radius", pi.radius},
                                        {"position", j3(pi.position)}, {"velocity", j3(pi.velocity)},
                                        {"lock", lock}});
  }
}

/// The rates and the insertion window of a factory.
void read_factory_rates(const Scenario& sc, TomlReader& f, FactorySpec& F) {
  if (f.has("mass_rate") == f.has("count_rate"))
    throw f.error("mass_rate", "...", "give exactly one of mass_rate (kg/s), count_rate (1/s)");
  F.mass_rate = f.number("mass_rate", 0);
  F.count_rate = f.number("count_rate", 0);
  if (f.has("mass_rate")) f.require(F.mass_rate > 0, "mass_rate", F.mass_rate, "must be > 0 (kg/s)");
  if (f.has("count_rate")) f.require(F.count_rate > 0, "count_rate", F.count_rate, "must be > 0 (1/s)");
  F.start = f.number("start", 0);
  F.stop = f.number("stop", 1e300);
  f.require(F.stop > F.start, "stop", F.stop,
            fmt::format("must be > start = {} s (a factory that stops before it starts inserts nothing)", F.start));
  f.require(F.stop > 0, "stop", F.stop, "must be > 0 s (the run starts at t = 0)");
  f.require(F.start < sc.duration, "start", F.start,
            fmt::format("must be < simulation.duration = {} s (the factory would never insert)", sc.duration));
}

/// [[factories]]; returns each factory's interval (s, 0 = every 100 steps),
/// turned into steps once dt is known.
std::vector<double> read_factories(Scenario& sc, TomlReader& root, RadiusBounds& radii) {
  std::vector<double> intervals;
  for (TomlReader& f : root.tables("factories")) {
    f.expect_keys({"name", "material", "box_min", "box_max", "mass_rate", "count_rate", "start", "stop", "velocity",
                   "radii", "mass_fractions", "interval", "body_force"});
    FactorySpec F;
    F.name = f.string("name", "factory");
    F.material = material_index(sc, f, "material");
    F.box_min = vec3(f, "box_min");
    F.box_max = vec3(f, "box_max");
    for (int k = 0; k < 3; ++k)
      f.require(F.box_max[k] > F.box_min[k], "box_max", F.box_max[k], "must exceed box_min in every axis");
    read_factory_rates(sc, f, F);
    F.velocity = vec3(f, "velocity", {});
    F.body_force = vec3(f, "body_force", {});
    F.radii = f.required_numbers("radii");
    F.mass_fractions = f.numbers("mass_fractions", std::vector<double>(F.radii.size(), 1.0));
    f.require(!F.radii.empty(), "radii", 0, "needs at least one radius");
    f.require(F.mass_fractions.size() == F.radii.size(), "mass_fractions", F.mass_fractions.size(),
              "needs one fraction per radius");
    for (size_t k = 0; k < F.radii.size(); ++k) {
      f.require(F.radii[k] > 0, "radii", F.radii[k], "radii must be > 0 (m)");
      f.require(F.mass_fractions[k] >= 0, "mass_fractions", F.mass_fractions[k], "must be >= 0");
      radii.note(sc.materials[F.material], F.radii[k], f.path("radii"));
    }
    const double iv = f.number("interval", 0);
    f.require(iv >= 0, "interval", iv, "must be >= 0 (s; 0 = every 100 steps)");
    intervals.push_back(iv);
    sc.factories.push_back(F);
    sc.resolved["factories"].push_back(
        {{"name", F.name}, {"material", sc.materials[F.material].name}, {"box_min", j3(F.box_min)},
         {"box_max", j3(F.box_max)}, {"mass_rate", F.mass_rate}, {"count_rate", F.count_rate}, {"start", F.start},
         {"stop", F.stop}, {"velocity", j3(F.velocity)}, {"radii", F.radii}, {"mass_fractions", F.mass_fractions},
         {"interval", iv}});
  }
  return intervals;
}

// ------------------------------------------------------------ time step --
/// Steps of a time span: at least one (t / dt clamped far above kMaxSteps
/// so that llround cannot overflow).
int64_t steps_of(double t, double dt) {
  return std::max<int64_t>(1, static_cast<int64_t>(std::llround(std::min(t / dt, 4e18))));
}

/// dt from simulation.dt or dt_rayleigh_fraction and the Rayleigh step of
/// every radius; the step-count limits; the skins against the radii.
void resolve_time_step(Scenario& sc, TomlReader& S, const RadiusBounds& radii) {
  const double tr = radii.t_rayleigh;
  if (tr > 1e299) throw input_error(S.file(), "particles", "(none)", "need [[particles]] or [[factories]]");
  sc.rayleigh_step = tr;
  if (S.has("dt") && S.has("dt_rayleigh_fraction"))
    throw S.error("dt", "...", "give either dt or dt_rayleigh_fraction, not both");
  const bool by_fraction = !S.has("dt");
  const std::string dt_key = by_fraction ? "dt_rayleigh_fraction" : "dt";
  const double fr = S.number("dt_rayleigh_fraction", 0.5);
  if (by_fraction) {
    S.require(fr > 0, dt_key, fr, "must be > 0 (dt = fraction x Rayleigh step)");
    sc.params.dt = fr * tr;
    if (!S.boolean("force_dt", false) && fr > kMaxRayleighFraction * (1 + 1e-9))
      throw S.error_of(dt_key, fr,
                       fmt::format("above the stable limit 1.87 (187 % of the Rayleigh step t_R = {:.4g} s); set "
                                   "simulation.force_dt = true to run anyway",
                                   tr));
  } else {
    sc.params.dt = S.required_number("dt");
    // (by fraction, dt > 0 and the stable limit are checked on the fraction above)
    check_time_step(sc.params.dt, tr, S.boolean("force_dt", false), S.path(dt_key));
  }
  const double dt = sc.params.dt;
  // Steps from dt and duration: at least one, at most kMaxSteps.
  const double steps = sc.duration / dt;
  const std::string what = by_fraction
                               ? fmt::format("dt = {:.4g} s of the Rayleigh step t_R = {:.4g} s set by {}", dt, tr, radii.key)
                               : fmt::format("dt = {:.4g} s", dt);
  const double shown = by_fraction ? fr : dt;
  if (!(steps <= kMaxSteps))
    throw S.error_of(dt_key, shown,
                     fmt::format("{} gives {:.3g} steps for simulation.duration = {} s, above the limit of {:.0e} steps",
                                 what, steps, sc.duration, kMaxSteps));
  if (!(std::llround(steps) >= 1))
    throw S.error_of(dt_key, shown,
                     fmt::format("{} is longer than twice simulation.duration = {} s: the run would take 0 steps "
                                 "(rule: duration / dt >= 0.5)",
                                 what, sc.duration));
  if (S.has("skin"))
    S.require(sc.params.skin <= 10 * radii.rmax, "skin", sc.params.skin,
              fmt::format("must be at most 10 x the largest radius ({} m): a larger skin lists nearly every pair",
                          radii.rmax));
  if (S.has("wall_skin"))
    S.require(sc.params.wall_skin <= 100 * radii.rmax, "wall_skin", sc.params.wall_skin,
              fmt::format("must be at most 100 x the largest radius ({} m)", radii.rmax));
  sc.resolved["simulation"] = {{"duration", sc.duration}, {"dt", dt}, {"rayleigh_step", tr},
                               {"dt_fraction_of_rayleigh", dt / tr}, {"gravity", j3(sc.params.gravity)},
                               {"seed", sc.seed}, {"skin", sc.params.skin}, {"wall_skin", sc.params.wall_skin},
                               {"relist_above", sc.params.relist_above},
                               {"merge_angle_deg", sc.params.merge_angle_deg}, {"max_speed", sc.params.max_speed},
                               {"max_overlap_fraction", sc.params.max_overlap_fraction}};
}

// ------------------------------------------------------- particle budget --
/// Particle counts from the factories, estimated before anything runs:
/// each must deliver at least one particle, none more per insertion than
/// its box can take, all together at most kMaxParticles.
void check_particle_budget(const Scenario& sc) {
  const double dt = sc.params.dt;
  double total = static_cast<double>(sc.particles.size());
  std::string biggest;
  double biggest_n = -1;
  for (size_t k = 0; k < sc.factories.size(); ++k) {
    const FactorySpec& F = sc.factories[k];
    const Material& M = sc.materials[F.material];
    const std::string fk = fmt::format("factories[{}]", k);
    const std::string rk = fk + (F.mass_rate > 0 ? ".mass_rate" : ".count_rate");
    const double rate = F.mass_rate > 0 ? F.mass_rate : F.count_rate;
    const double interval = static_cast<double>(F.every_steps) * dt;
    const double window = std::min(F.stop, sc.duration) - std::max(F.start, 0.0);
    // particles per unit of rate: 1 per count, 1 / mean particle mass per kg
    double wsum = 0, wm = 0, rmin = 1e300, mmin = 1e300;
    for (size_t q = 0; q < F.radii.size(); ++q) {
      const double m = M.density_kg_m3 * 4.0 / 3.0 * M_PI * std::pow(F.radii[q], 3);
      const double w = F.mass_fractions[q] / std::pow(F.radii[q], 3);
      wsum += w;
      wm += w * m;
      rmin = std::min(rmin, F.radii[q]);
      mmin = std::min(mmin, m);
    }
    require(wsum > 0, fk + ".mass_fractions", 0, "at least one fraction must be > 0");
    const double per_unit = F.mass_rate > 0 ? wsum / wm : 1.0;
    const double n = rate * window * per_unit;
    // at most: one interval more (the factory also fires at t = 0)
    const double n_max = rate * (window + interval) / (F.mass_rate > 0 ? mmin : 1.0);
    if (n_max < 1)
      throw bad_value(rk, rate,
                      fmt::format("delivers less than one particle in the factory's window of {:.4g} s (rule: "
                                  "rate x window must reach one particle{})",
                                  window, F.mass_rate > 0 ? fmt::format(" of {:.4g} kg", mmin) : ""));
    // what one insertion must place, against what the box takes at once
    double cells = 1;
    for (int a = 0; a < 3; ++a) cells *= std::max(1.0, (F.box_max[a] - F.box_min[a]) / (2 * rmin));
    const double capacity = std::max(1.0, std::floor(cells * kInsertionPacking / (M_PI / 6)));
    const double per_insertion = rate * interval * per_unit;
    if (per_insertion > std::min(capacity, 1e5))
      throw bad_value(rk, rate,
                      fmt::format("asks for {:.4g} particles per insertion (every {:.4g} s), more than the box "
                                  "takes at once (about {:.4g} spheres of radius {} m at the inserter's packing "
                                  "{}, at most 1e5): the factory cannot deliver this rate",
                                  per_insertion, interval, capacity, rmin, kInsertionPacking));
    total += n;
    if (n > biggest_n) {
      biggest_n = n;
      biggest = rk + fmt::format(" = {}", rate);
    }
  }
  if (total > kMaxParticles)
    throw InputError(fmt::format("{}: the run asks for about {:.3g} particles in all (factories' rate x window, "
                                 "plus [[particles]]), above the limit of {:.0e}",
                                 biggest.empty() ? "particles" : biggest, total, kMaxParticles));
}

// --------------------------------------------------------------- output --
void read_output(Scenario& sc, TomlReader& root) {
  const double dt = sc.params.dt;
  double every = sc.duration / 100, vtk = 0;
  TomlReader O = root.table("output");
  if (O.present()) {
    O.expect_keys({"every", "vtk_every"});
    every = O.number("every", every);
    vtk = O.number("vtk_every", 0);
    O.require(every > 0, "every", every, "must be > 0 (s)");
    O.require(vtk >= 0, "vtk_every", vtk, "must be >= 0 (s), 0 = no VTK frames");
  }
  sc.output_every = steps_of(every, dt);
  sc.vtk_every = vtk > 0 ? steps_of(vtk, dt) : 0;
  const double steps = std::llround(sc.duration / dt);
  O.require(steps / static_cast<double>(sc.output_every) <= kMaxRows, "every", every,
            fmt::format("gives {:.3g} time-series rows, above the limit of {:.0e}", steps / sc.output_every, kMaxRows));
  if (sc.vtk_every > 0)
    O.require(steps / static_cast<double>(sc.vtk_every) <= kMaxFrames, "vtk_every", vtk,
              fmt::format("gives {:.3g} VTK frames, above the limit of {:.0e}", steps / sc.vtk_every, kMaxFrames));
  sc.resolved["output"] = {{"every", sc.output_every * dt}, {"vtk_every", sc.vtk_every * dt}};
}

void read_periodic(Scenario& sc, TomlReader& root) {
  TomlReader P = root.table("periodic");
  if (!P.present()) return;
  P.expect_keys({"axis", "min", "max"});
  const std::string ax = P.required_string("axis");
  if (ax != "x" && ax != "y" && ax != "z") throw P.error("axis", ax, "must be x, y or z");
  sc.params.periodic_axis = ax[0] - 'x';
  sc.params.periodic_lo = P.required_number("min");
  sc.params.periodic_hi = P.required_number("max");
  P.require(sc.params.periodic_hi > sc.params.periodic_lo, "max", sc.params.periodic_hi, "must exceed periodic.min");
  sc.resolved["periodic"] = {{"axis", ax}, {"min", sc.params.periodic_lo}, {"max", sc.params.periodic_hi}};
}

// ---------------------------------------------------------------- walls --
/// A primitive's errors name their keys relative to the wall ("mesh_size",
/// "box.max"): they get the wall's path in front.
template <class F>
mesher::WallMesh in_wall(const TomlReader& w, const F& make) {
  try {
    return make();
  } catch (const InputError& e) {
    throw InputError(w.table_path() + "." + e.what());
  }
}

std::string vec_text(const Vec3& v) { return fmt::format("[{}, {}, {}]", v.x, v.y, v.z); }

mesher::WallMesh read_stl_wall(TomlReader& w, const std::filesystem::path& scenario_file, nlohmann::json& jw) {
  std::filesystem::path p = w.required_string("stl");
  if (p.is_relative()) p = scenario_file.parent_path() / p;
  require_input_file(p, w.path("stl"));
  mesher::WallMesh mesh = mesher::read_stl(p);
  const double s = w.number("stl_scale", 1.0);
  w.require(s > 0, "stl_scale", s, "must be > 0");
  for (auto& v : mesh.vertices)
    for (auto& c : v) c *= s;
  jw["stl"] = p.string();
  jw["stl_scale"] = s;
  return mesh;
}

mesher::WallMesh read_plane_wall(TomlReader& w, double h, nlohmann::json& jw) {
  TomlReader P = w.required_table("plane");
  P.expect_keys({"origin", "u", "v"});
  const Vec3 origin = vec3(P, "origin"), u = vec3(P, "u"), v = vec3(P, "v");
  // a plane needs two edges that span an area: neither zero nor parallel
  P.require(norm(u) > 0, "u", vec_text(u), "must be non-zero (an edge of the plane)");
  P.require(norm(v) > 0, "v", vec_text(v), "must be non-zero (an edge of the plane)");
  P.require(norm(cross(u, v)) > 1e-9 * norm(u) * norm(v), "v", vec_text(v),
            "must not be parallel to u (the plane would have no area)");
  jw["plane"] = {{"origin", j3(origin)}, {"u", j3(u)}, {"v", j3(v)}};
  return in_wall(w, [&] { return make_plane(origin, u, v, h); });
}

mesher::WallMesh read_box_wall(TomlReader& w, double h, nlohmann::json& jw) {
  TomlReader B = w.required_table("box");
  B.expect_keys({"min", "max", "inside"});
  const Vec3 lo = vec3(B, "min"), hi = vec3(B, "max");
  const bool inside = B.boolean("inside", true);
  jw["box"] = {{"min", j3(lo)}, {"max", j3(hi)}, {"inside", inside}};
  return in_wall(w, [&] { return make_box(lo, hi, h, inside); });
}

mesher::WallMesh read_cylinder_wall(TomlReader& w, double h, nlohmann::json& jw) {
  TomlReader C = w.required_table("cylinder");
  C.expect_keys({"base", "axis", "radius", "length", "segments", "caps", "inside"});
  const int64_t seg = C.integer("segments", 64);
  C.require(seg >= 3 && seg <= 1000000, "segments", seg, "must lie in [3, 1e6]");
  const Vec3 base = vec3(C, "base"), axis = vec3(C, "axis");
  const double radius = C.required_number("radius"), length = C.required_number("length");
  const bool caps = C.boolean("caps", true), inside = C.boolean("inside", true);
  jw["cylinder"] = {{"base", j3(base)}, {"axis", j3(axis)}, {"radius", radius}, {"length", length},
                    {"segments", seg}, {"caps", caps}, {"inside", inside}};
  return in_wall(w, [&] { return make_cylinder(base, axis, radius, length, static_cast<int>(seg), h, caps, inside); });
}

WallMotion read_motion(TomlReader& w, nlohmann::json& jw) {
  WallMotion mo;
  TomlReader M = w.table("motion");
  if (!M.present()) return mo;
  M.expect_keys({"axis", "axis_point", "omega", "period", "velocity", "start"});
  mo.axis = vec3(M, "axis", {0, 0, 1});
  mo.axis_point = vec3(M, "axis_point", {});
  if (M.has("omega") && M.has("period")) throw M.error("omega", "...", "give omega (rad/s) or period (s), not both");
  mo.omega_rad_s = M.has("period") ? 2 * M_PI / M.required_number("period") : M.number("omega", 0);
  mo.velocity_m_s = vec3(M, "velocity", {});
  mo.start_s = M.number("start", 0);
  M.require(norm2(mo.axis) > 0, "axis", "(0,0,0)", "must be non-zero");
  jw["motion"] = {{"axis", j3(mo.axis)}, {"axis_point", j3(mo.axis_point)}, {"omega", mo.omega_rad_s},
                  {"velocity", j3(mo.velocity_m_s)}, {"start", mo.start_s}};
  return mo;
}

void read_walls(Scenario& sc, TomlReader& root) {
  for (TomlReader& w : root.tables("walls")) {
    w.expect_keys({"name", "material", "stl", "stl_scale", "plane", "box", "cylinder", "mesh_size", "zone", "motion"});
    const std::string name = w.string("name", fmt::format("wall{}", sc.walls.size()));
    const int mat = material_index(sc, w, "material");
    const int kinds = w.has("stl") + w.has("plane") + w.has("box") + w.has("cylinder");
    if (kinds != 1) throw w.error_of("stl", kinds, "give exactly one of stl, plane, box, cylinder");
    nlohmann::json jw = {{"name", name}, {"material", sc.materials[mat].name}};
    const double h = w.number("mesh_size", 0.0);
    if (!w.has("stl")) w.require(h > 0, "mesh_size", h, "must be > 0 (m) for a primitive wall");
    mesher::WallMesh mesh = w.has("stl")     ? read_stl_wall(w, sc.file, jw)
                            : w.has("plane") ? read_plane_wall(w, h, jw)
                            : w.has("box")   ? read_box_wall(w, h, jw)
                                             : read_cylinder_wall(w, h, jw);
    if (h > 0) jw["mesh_size"] = h;
    if (w.has("zone")) {
      const std::string zone = w.required_string("zone");
      mesh.zone.assign(mesh.triangles.size(), 0);
      mesh.zone_names = {zone};
      jw["zone"] = zone;
    }
    const WallMotion mo = read_motion(w, jw);
    jw["triangles"] = mesh.triangles.size();
    sc.walls.emplace_back(name, std::move(mesh), mat, mo);
    sc.resolved["walls"].push_back(jw);
  }
}

// ------------------------------------------------------- sinks, sensors --
void read_sinks(Scenario& sc, TomlReader& root) {
  for (TomlReader& s : root.tables("sinks")) {
    s.expect_keys({"box_min", "box_max", "delete"});
    SinkSpec K;
    K.box_min = vec3(s, "box_min");
    K.box_max = vec3(s, "box_max");
    const std::string d = s.string("delete", "outside");
    if (d != "outside" && d != "inside") throw s.error("delete", d, "must be \"outside\" or \"inside\"");
    K.delete_outside = d == "outside";
    sc.sinks.push_back(K);
    sc.resolved["sinks"].push_back({{"box_min", j3(K.box_min)}, {"box_max", j3(K.box_max)}, {"delete", d}});
  }
}

void read_sensors(Scenario& sc, TomlReader& root) {
  for (TomlReader& s : root.tables("sensors")) {
    s.expect_keys({"name", "point", "normal"});
    SensorSpec K{s.string("name", fmt::format("sensor{}", sc.sensors.size())), vec3(s, "point"), vec3(s, "normal")};
    s.require(norm2(K.normal) > 0, "normal", "(0,0,0)", "must be non-zero");
    sc.sensors.push_back(K);
    sc.resolved["sensors"].push_back({{"name", K.name}, {"point", j3(K.point)}, {"normal", j3(K.normal)}});
  }
}

/// Every material pair that can meet needs parameters.
void check_pairs(Scenario& sc) {
  sc.materials.finalize();
  std::set<int> pmats;
  for (const auto& p : sc.particles) pmats.insert(p.material);
  for (const auto& f : sc.factories) pmats.insert(f.material);
  for (int a : pmats) {
    for (int b : pmats)
      if (!sc.materials.pair(a, b))
        throw bad_value("pairs", sc.materials[a].name + "/" + sc.materials[b].name,
                        "no [[pairs]] entry for this material pair");
    for (const auto& w : sc.walls)
      if (!sc.materials.pair(a, w.material()))
        throw bad_value("pairs", sc.materials[a].name + "/" + sc.materials[w.material()].name,
                        "no [[pairs]] entry for this material pair (wall '" + w.name() + "')");
  }
}

/// Reads every section in dependency order: materials before what names
/// them, every radius before the time step, the time step before what is
/// counted in steps.
void read_scenario(Scenario& sc, const toml::table& table) {
  TomlReader root(&table, sc.file.string());
  root.expect_keys({"simulation", "output", "contact", "materials", "pairs", "walls", "particles", "factories",
                    "sinks", "sensors", "periodic"});
  read_materials(sc, root);
  read_pairs(sc, root);
  TomlReader S = root.required_table("simulation");
  read_simulation(sc, S);
  read_contact(sc, root);
  RadiusBounds radii;
  read_particles(sc, root, radii);
  const std::vector<double> intervals = read_factories(sc, root, radii);
  resolve_time_step(sc, S, radii);
  for (size_t k = 0; k < sc.factories.size(); ++k)
    sc.factories[k].every_steps = intervals[k] > 0 ? steps_of(intervals[k], sc.params.dt) : 100;
  check_particle_budget(sc);
  read_output(sc, root);
  read_periodic(sc, root);
  read_walls(sc, root);
  read_sinks(sc, root);
  read_sensors(sc, root);
  check_pairs(sc);
}

}  // namespace

Scenario load_scenario(const std::filesystem::path& file) {
  Scenario sc;
  sc.file = file;
  require_input_file(file, "scenario");
  const toml::table root = parse_toml_file(file);
  in_file(file.string(), [&] { read_scenario(sc, root); });
  return sc;
}

}  // namespace bionicwear::dem
