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
#include "mesher/stl_io.hpp"

namespace bionicwear::dem {
namespace {

// A table with its key path, strict accessors and unknown-key rejection.
class Tbl {
 public:
  Tbl(const toml::table& t, std::string path) : t_(t), path_(std::move(path)) {}
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) const { return t_.contains(k); }
  void allow(std::initializer_list<const char*> keys) const {
    std::set<std::string> ok(keys.begin(), keys.end());
    for (const auto& [k, v] : t_) {
      const std::string ks(k.str());
      if (!ok.count(ks)) {
        std::string list;
        for (const auto& o : ok) list += (list.empty() ? "" : ", ") + o;
        throw bad_value(key(ks), "...", "unknown key (known here: " + list + ")");
      }
    }
  }
  double num(const std::string& k) const {
    const toml::node* n = t_.get(k);
    if (!n) throw bad_value(key(k), "(missing)", "required number");
    if (auto v = n->value<double>()) {
      if (!std::isfinite(*v)) throw bad_value(key(k), *v, "must be finite");
      // 1e-320 is finite but subnormal: no physical input of a scenario is
      // that small, and its reciprocal overflows.
      if (*v != 0 && std::fabs(*v) < std::numeric_limits<double>::min())
        throw bad_value(key(k), *v, "is subnormal (0 < |x| < 2.2e-308, below the smallest normal double): use 0 or "
                                    "a value of magnitude >= 2.2e-308");
      return *v;
    }
    throw bad_value(key(k), "(not a number)", "must be a number");
  }
  double num(const std::string& k, double def) const { return has(k) ? num(k) : def; }
  int64_t integer(const std::string& k, int64_t def) const {
    if (!has(k)) return def;
    if (auto v = t_.get(k)->value<int64_t>()) return *v;
    throw bad_value(key(k), "...", "must be an integer");
  }
  bool boolean(const std::string& k, bool def) const {
    if (!has(k)) return def;
    if (auto v = t_.get(k)->value<bool>()) return *v;
    throw bad_value(key(k), "...", "must be true or false");
  }
  std::string str(const std::string& k) const {
    const toml::node* n = t_.get(k);
    if (!n) throw bad_value(key(k), "(missing)", "required string");
    if (auto v = n->value<std::string>()) return *v;
    throw bad_value(key(k), "...", "must be a string");
  }
  std::string str(const std::string& k, const std::string& def) const { return has(k) ? str(k) : def; }
  std::vector<double> nums(const std::string& k) const {
    const toml::array* a = t_.get_as<toml::array>(k);
    if (!a) throw bad_value(key(k), has(k) ? "..." : "(missing)", "required array of numbers");
    std::vector<double> out;
    for (const auto& e : *a) {
      auto v = e.value<double>();
      if (!v || !std::isfinite(*v)) throw bad_value(key(k), "...", "must be an array of finite numbers");
      if (*v != 0 && std::fabs(*v) < std::numeric_limits<double>::min())
        throw bad_value(key(k), *v, "is subnormal (0 < |x| < 2.2e-308): use 0 or a value of magnitude >= 2.2e-308");
      out.push_back(*v);
    }
    return out;
  }
  Vec3 vec(const std::string& k) const {
    const auto v = nums(k);
    if (v.size() != 3) throw bad_value(key(k), v.size(), "must have 3 components");
    return {v[0], v[1], v[2]};
  }
  Vec3 vec(const std::string& k, const Vec3& def) const { return has(k) ? vec(k) : def; }
  Tbl sub(const std::string& k) const {
    const toml::table* s = t_.get_as<toml::table>(k);
    if (!s) throw bad_value(key(k), has(k) ? "..." : "(missing)", "must be a table");
    return Tbl(*s, key(k));
  }
  std::vector<Tbl> list(const std::string& k) const {
    std::vector<Tbl> out;
    if (!has(k)) return out;
    const toml::array* a = t_.get_as<toml::array>(k);
    if (!a) throw bad_value(key(k), "...", "must be an array of tables ([[" + k + "]])");
    size_t i = 0;
    for (const auto& e : *a) {
      const toml::table* tt = e.as_table();
      if (!tt) throw bad_value(fmt::format("{}[{}]", key(k), i), "...", "must be a table");
      out.emplace_back(*tt, fmt::format("{}[{}]", key(k), i));
      ++i;
    }
    return out;
  }

 private:
  const toml::table& t_;
  std::string path_;
};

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

Scenario load_scenario(const std::filesystem::path& file) {
  Scenario sc;
  sc.file = file;
  require_input_file(file, "scenario");
  toml::table root;
  try {
    root = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: {} (line {})", file.string(), e.description(), e.source().begin.line));
  }
  const Tbl R(root, "");
  R.allow({"simulation", "output", "contact", "materials", "pairs", "walls", "particles", "factories", "sinks",
           "sensors", "periodic"});
  nlohmann::json& J = sc.resolved;

  // --- materials ---
  for (const Tbl& m : R.list("materials")) {
    m.allow({"name", "density", "shear_modulus", "youngs_modulus", "poisson", "archard_alpha", "eps_cutting",
             "eps_deformation"});
    Material M;
    M.name = m.str("name");
    M.density_kg_m3 = m.num("density");
    M.poisson = m.num("poisson");
    if (m.has("shear_modulus") == m.has("youngs_modulus"))
      throw bad_value(m.key("shear_modulus"), "...", "give exactly one of shear_modulus, youngs_modulus (Pa)");
    M.shear_modulus_pa = m.has("shear_modulus") ? m.num("shear_modulus") : m.num("youngs_modulus") / (2 * (1 + M.poisson));
    M.archard_alpha_m2_n = m.num("archard_alpha", 0);
    M.eps_cutting_j_kg = m.num("eps_cutting", 0);
    M.eps_deformation_j_kg = m.num("eps_deformation", 0);
    M.validate(m.key("").substr(0, m.key("").size() - 1));
    sc.materials.add(M);
    J["materials"].push_back({{"name", M.name}, {"density", M.density_kg_m3}, {"shear_modulus", M.shear_modulus_pa},
                              {"poisson", M.poisson}, {"archard_alpha", M.archard_alpha_m2_n},
                              {"eps_cutting", M.eps_cutting_j_kg}, {"eps_deformation", M.eps_deformation_j_kg}});
  }
  if (sc.materials.size() == 0) throw bad_value("materials", "(none)", "at least one [[materials]] table is needed");
  auto mat_index = [&](const Tbl& t, const std::string& k) {
    const std::string n = t.str(k);
    const int i = sc.materials.index(n);
    if (i < 0) throw bad_value(t.key(k), n, "unknown material");
    return i;
  };
  for (const Tbl& p : R.list("pairs")) {
    p.allow({"materials", "restitution", "friction", "rolling_friction"});
    const toml::array* a = nullptr;
    (void)a;
    const std::string key = p.key("materials");
    PairParams pp;
    pp.restitution = p.num("restitution");
    pp.friction = p.num("friction");
    pp.rolling = p.num("rolling_friction", 0);
    pp.validate(p.key("").substr(0, p.key("").size() - 1));
    // materials = ["a", "b"]
    std::vector<std::string> names;
    {
      const toml::table& raw = root;
      (void)raw;
    }
    // re-read the array of strings
    // (Tbl has no string-array accessor; do it here)
    names.clear();
    const auto* arr = root.get_as<toml::array>("pairs");
    const size_t idx = static_cast<size_t>(std::stoul(key.substr(key.find('[') + 1)));
    const toml::table* pt = (*arr)[idx].as_table();
    const toml::array* ma = pt->get_as<toml::array>("materials");
    if (!ma || ma->size() != 2) throw bad_value(key, "...", "must be an array of two material names");
    for (const auto& e : *ma) {
      auto s = e.value<std::string>();
      if (!s) throw bad_value(key, "...", "must be an array of two material names");
      names.push_back(*s);
    }
    const int a0 = sc.materials.index(names[0]), a1 = sc.materials.index(names[1]);
    if (a0 < 0) throw bad_value(key, names[0], "unknown material");
    if (a1 < 0) throw bad_value(key, names[1], "unknown material");
    sc.materials.set_pair(a0, a1, pp);
    J["pairs"].push_back({{"materials", names}, {"restitution", pp.restitution}, {"friction", pp.friction},
                          {"rolling_friction", pp.rolling}});
  }

  // --- simulation ---
  const Tbl S = R.sub("simulation");
  S.allow({"duration", "dt", "dt_rayleigh_fraction", "force_dt", "gravity", "seed", "skin", "wall_skin",
           "relist_above", "merge_angle_deg", "threads", "max_speed", "max_overlap_fraction"});
  sc.duration = S.num("duration");
  require(sc.duration > 0, "simulation.duration", sc.duration, "must be > 0 (s)");
  sc.params.gravity = S.vec("gravity", {0, 0, -9.81});
  {
    const int64_t seed = S.integer("seed", 1);
    require(seed >= 0, "simulation.seed", seed, "must be an integer >= 0 (a negative seed wraps to 2^64 - 1)");
    sc.seed = static_cast<uint64_t>(seed);
  }
  // skin, wall_skin: default (absent) = 0.4 x the largest radius; given,
  // they must be > 0 (checked against the radii below).
  sc.params.skin = S.num("skin", -1);
  sc.params.wall_skin = S.num("wall_skin", -1);
  if (S.has("skin")) require(sc.params.skin > 0, "simulation.skin", sc.params.skin, "must be > 0 (m); leave it out for the default 0.4 x largest radius");
  if (S.has("wall_skin"))
    require(sc.params.wall_skin > 0, "simulation.wall_skin", sc.params.wall_skin,
            "must be > 0 (m); leave it out for the pair skin");
  sc.params.relist_above = S.num("relist_above", sc.params.relist_above);
  require(sc.params.relist_above >= 0 && sc.params.relist_above < 1, "simulation.relist_above",
          sc.params.relist_above, "must lie in [0, 1) (fraction of the pair list's bound; 0: full rebuilds)");
  sc.params.merge_angle_deg = S.num("merge_angle_deg", 10);
  require(sc.params.merge_angle_deg >= 0 && sc.params.merge_angle_deg <= 90, "simulation.merge_angle_deg",
          sc.params.merge_angle_deg, "must lie in [0, 90] (deg)");
  sc.params.max_speed = S.num("max_speed", 200);
  require(sc.params.max_speed > 0, "simulation.max_speed", sc.params.max_speed, "must be > 0 (m/s; blow-up detection)");
  sc.params.max_overlap_fraction = S.num("max_overlap_fraction", 0.5);
  require(sc.params.max_overlap_fraction > 0 && sc.params.max_overlap_fraction <= 1, "simulation.max_overlap_fraction",
          sc.params.max_overlap_fraction, "must lie in (0, 1] (fraction of the radius; blow-up detection)");
  {
    const int64_t th = S.integer("threads", 0);
    require(th >= 0 && th <= kMaxThreads, "simulation.threads", th,
            fmt::format("must lie in [0, {}] (0 = OpenMP default)", kMaxThreads));
    sc.threads = static_cast<int>(th);
  }

  // --- contact model ---
  if (R.has("contact")) {
    const Tbl C = R.sub("contact");
    C.allow({"normal", "damping", "tangential", "rolling", "wear", "clamp_attraction"});
    const ContactModel defaults;
    ContactModel::SlotNames names;
    for (int k = 0; k < kContactSlots; ++k) {
      const auto s = static_cast<ContactSlot>(k);
      names[static_cast<size_t>(k)] = C.str(slot_name(s), defaults.info(s).name);
    }
    sc.params.model = ContactModel::from_slots(names, "contact");
    sc.params.model.clamp_attraction = C.boolean("clamp_attraction", false);
  }
  J["contact"] = sc.params.model.describe();

  // --- particles and factories (for the Rayleigh step we need all radii) ---
  double tr = 1e300, rmax = 0;
  std::string tr_key;  // the radius that sets the Rayleigh step
  auto note_radius = [&](int mat, double r, const std::string& key) {
    const Material& M = sc.materials[mat];
    const double t = rayleigh_step(r, M.density_kg_m3, M.shear_modulus_pa, M.poisson);
    if (t < tr) tr_key = fmt::format("{} = {}", key, r);
    tr = std::min(tr, t);
    rmax = std::max(rmax, r);
  };
  for (const Tbl& p : R.list("particles")) {
    p.allow({"material", "radius", "position", "velocity", "omega", "body_force", "fix_rotation", "lock"});
    ParticleInit pi;
    pi.material = mat_index(p, "material");
    pi.radius = p.num("radius");
    require(pi.radius > 0, p.key("radius"), pi.radius, "must be > 0 (m)");
    pi.position = p.vec("position");
    pi.velocity = p.vec("velocity", {});
    pi.omega = p.vec("omega", {});
    pi.body_force = p.vec("body_force", {});
    if (p.boolean("fix_rotation", false)) pi.flags |= kNoRotation;
    const std::string lock = p.str("lock", "");
    for (char c : lock) {
      if (c == 'x') pi.flags |= kLockX;
      else if (c == 'y') pi.flags |= kLockY;
      else if (c == 'z') pi.flags |= kLockZ;
      else throw bad_value(p.key("lock"), lock, "letters x, y, z only (velocity components held at zero)");
    }
    note_radius(pi.material, pi.radius, p.key("radius"));
    sc.particles.push_back(pi);
    J["particles"].push_back({{"material", sc.materials[pi.material].name}, {"radius", pi.radius},
                              {"position", j3(pi.position)}, {"velocity", j3(pi.velocity)}, {"lock", lock}});
  }
  for (const Tbl& f : R.list("factories")) {
    f.allow({"name", "material", "box_min", "box_max", "mass_rate", "count_rate", "start", "stop", "velocity",
             "radii", "mass_fractions", "interval", "body_force"});
    FactorySpec F;
    F.name = f.str("name", "factory");
    F.material = mat_index(f, "material");
    F.box_min = f.vec("box_min");
    F.box_max = f.vec("box_max");
    for (int k = 0; k < 3; ++k)
      require(F.box_max[k] > F.box_min[k], f.key("box_max"), F.box_max[k], "must exceed box_min in every axis");
    if (f.has("mass_rate") == f.has("count_rate"))
      throw bad_value(f.key("mass_rate"), "...", "give exactly one of mass_rate (kg/s), count_rate (1/s)");
    F.mass_rate = f.num("mass_rate", 0);
    F.count_rate = f.num("count_rate", 0);
    if (f.has("mass_rate")) require(F.mass_rate > 0, f.key("mass_rate"), F.mass_rate, "must be > 0 (kg/s)");
    if (f.has("count_rate")) require(F.count_rate > 0, f.key("count_rate"), F.count_rate, "must be > 0 (1/s)");
    F.start = f.num("start", 0);
    F.stop = f.num("stop", 1e300);
    require(F.stop > F.start, f.key("stop"), F.stop,
            fmt::format("must be > start = {} s (a factory that stops before it starts inserts nothing)", F.start));
    require(F.stop > 0, f.key("stop"), F.stop, "must be > 0 s (the run starts at t = 0)");
    require(F.start < sc.duration, f.key("start"), F.start,
            fmt::format("must be < simulation.duration = {} s (the factory would never insert)", sc.duration));
    F.velocity = f.vec("velocity", {});
    F.body_force = f.vec("body_force", {});
    F.radii = f.nums("radii");
    F.mass_fractions = f.has("mass_fractions") ? f.nums("mass_fractions") : std::vector<double>(F.radii.size(), 1.0);
    require(!F.radii.empty(), f.key("radii"), 0, "needs at least one radius");
    require(F.mass_fractions.size() == F.radii.size(), f.key("mass_fractions"), F.mass_fractions.size(),
            "needs one fraction per radius");
    for (size_t k = 0; k < F.radii.size(); ++k) {
      require(F.radii[k] > 0, f.key("radii"), F.radii[k], "radii must be > 0 (m)");
      require(F.mass_fractions[k] >= 0, f.key("mass_fractions"), F.mass_fractions[k], "must be >= 0");
      note_radius(F.material, F.radii[k], f.key("radii"));
    }
    sc.factories.push_back(F);
    J["factories"].push_back({{"name", F.name}, {"material", sc.materials[F.material].name},
                              {"box_min", j3(F.box_min)}, {"box_max", j3(F.box_max)}, {"mass_rate", F.mass_rate},
                              {"count_rate", F.count_rate}, {"start", F.start}, {"stop", F.stop},
                              {"velocity", j3(F.velocity)}, {"radii", F.radii}, {"mass_fractions", F.mass_fractions},
                              {"interval", f.num("interval", 0)}});
  }
  if (tr > 1e299) throw bad_value("particles", "(none)", "need [[particles]] or [[factories]]");
  sc.rayleigh_step = tr;
  if (S.has("dt") && S.has("dt_rayleigh_fraction"))
    throw bad_value("simulation.dt", "...", "give either dt or dt_rayleigh_fraction, not both");
  const bool by_fraction = !S.has("dt");
  const std::string dt_key = by_fraction ? "simulation.dt_rayleigh_fraction" : "simulation.dt";
  if (by_fraction) {
    const double fr = S.num("dt_rayleigh_fraction", 0.5);
    require(fr > 0, "simulation.dt_rayleigh_fraction", fr, "must be > 0 (dt = fraction x Rayleigh step)");
    sc.params.dt = fr * tr;
    if (!S.boolean("force_dt", false) && fr > kMaxRayleighFraction * (1 + 1e-9))
      throw bad_value("simulation.dt_rayleigh_fraction", fr,
                      fmt::format("above the stable limit 1.87 (187 % of the Rayleigh step t_R = {:.4g} s); set "
                                  "simulation.force_dt = true to run anyway",
                                  tr));
  } else {
    sc.params.dt = S.num("dt");
  }
  // (by fraction, dt > 0 and the stable limit are checked on the fraction above)
  if (!by_fraction) check_time_step(sc.params.dt, tr, S.boolean("force_dt", false), dt_key);
  const double dt = sc.params.dt;
  {
    // Steps from dt and duration: at least one, at most kMaxSteps.
    const double steps = sc.duration / dt;
    const std::string what =
        by_fraction ? fmt::format("dt = {:.4g} s of the Rayleigh step t_R = {:.4g} s set by {}", dt, tr, tr_key)
                    : fmt::format("dt = {:.4g} s", dt);
    const double shown = by_fraction ? S.num("dt_rayleigh_fraction", 0.5) : dt;
    if (!(steps <= kMaxSteps))
      throw bad_value(dt_key, shown,
                      fmt::format("{} gives {:.3g} steps for simulation.duration = {} s, above the limit of {:.0e} "
                                  "steps",
                                  what, steps, sc.duration, kMaxSteps));
    if (!(std::llround(steps) >= 1))
      throw bad_value(dt_key, shown,
                      fmt::format("{} is longer than twice simulation.duration = {} s: the run would take 0 steps "
                                  "(rule: duration / dt >= 0.5)",
                                  what, sc.duration));
  }
  if (S.has("skin"))
    require(sc.params.skin <= 10 * rmax, "simulation.skin", sc.params.skin,
            fmt::format("must be at most 10 x the largest radius ({} m): a larger skin lists nearly every pair", rmax));
  if (S.has("wall_skin"))
    require(sc.params.wall_skin <= 100 * rmax, "simulation.wall_skin", sc.params.wall_skin,
            fmt::format("must be at most 100 x the largest radius ({} m)", rmax));
  // (t / dt is clamped far above kMaxSteps so that llround cannot overflow)
  auto steps_of = [&](double t) {
    return std::max<int64_t>(1, static_cast<int64_t>(std::llround(std::min(t / dt, 4e18))));
  };
  for (size_t k = 0; k < sc.factories.size(); ++k) {
    const Tbl f = R.list("factories")[k];
    const double iv = f.num("interval", 0);
    require(iv >= 0, f.key("interval"), iv, "must be >= 0 (s; 0 = every 100 steps)");
    sc.factories[k].every_steps = iv > 0 ? steps_of(iv) : 100;
  }
  {
    // Particle counts from the factories, estimated before anything runs:
    // each must deliver at least one particle, none more per insertion
    // than its box can take, all together at most kMaxParticles.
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
  J["simulation"] = {{"duration", sc.duration}, {"dt", dt}, {"rayleigh_step", tr}, {"dt_fraction_of_rayleigh", dt / tr},
                     {"gravity", j3(sc.params.gravity)}, {"seed", sc.seed}, {"skin", sc.params.skin},
                     {"wall_skin", sc.params.wall_skin}, {"relist_above", sc.params.relist_above},
                     {"merge_angle_deg", sc.params.merge_angle_deg}, {"max_speed", sc.params.max_speed},
                     {"max_overlap_fraction", sc.params.max_overlap_fraction}};

  // --- output ---
  {
    double every = sc.duration / 100, vtk = 0;
    if (R.has("output")) {
      const Tbl O = R.sub("output");
      O.allow({"every", "vtk_every"});
      every = O.num("every", every);
      vtk = O.num("vtk_every", 0);
      require(every > 0, "output.every", every, "must be > 0 (s)");
      require(vtk >= 0, "output.vtk_every", vtk, "must be >= 0 (s), 0 = no VTK frames");
    }
    sc.output_every = steps_of(every);
    sc.vtk_every = vtk > 0 ? steps_of(vtk) : 0;
    const double steps = std::llround(sc.duration / dt);
    require(steps / static_cast<double>(sc.output_every) <= kMaxRows, "output.every", every,
            fmt::format("gives {:.3g} time-series rows, above the limit of {:.0e}", steps / sc.output_every, kMaxRows));
    if (sc.vtk_every > 0)
      require(steps / static_cast<double>(sc.vtk_every) <= kMaxFrames, "output.vtk_every", vtk,
              fmt::format("gives {:.3g} VTK frames, above the limit of {:.0e}", steps / sc.vtk_every, kMaxFrames));
    J["output"] = {{"every", sc.output_every * dt}, {"vtk_every", sc.vtk_every * dt}};
  }

  // --- periodic ---
  if (R.has("periodic")) {
    const Tbl P = R.sub("periodic");
    P.allow({"axis", "min", "max"});
    const std::string ax = P.str("axis");
    if (ax != "x" && ax != "y" && ax != "z") throw bad_value("periodic.axis", ax, "must be x, y or z");
    sc.params.periodic_axis = ax[0] - 'x';
    sc.params.periodic_lo = P.num("min");
    sc.params.periodic_hi = P.num("max");
    require(sc.params.periodic_hi > sc.params.periodic_lo, "periodic.max", sc.params.periodic_hi, "must exceed periodic.min");
    J["periodic"] = {{"axis", ax}, {"min", sc.params.periodic_lo}, {"max", sc.params.periodic_hi}};
  }

  // --- walls ---
  for (const Tbl& w : R.list("walls")) {
    w.allow({"name", "material", "stl", "stl_scale", "plane", "box", "cylinder", "mesh_size", "zone", "motion"});
    const std::string name = w.str("name", fmt::format("wall{}", sc.walls.size()));
    const int mat = mat_index(w, "material");
    const int kinds = w.has("stl") + w.has("plane") + w.has("box") + w.has("cylinder");
    if (kinds != 1) throw bad_value(w.key("stl"), kinds, "give exactly one of stl, plane, box, cylinder");
    mesher::WallMesh mesh;
    nlohmann::json jw = {{"name", name}, {"material", sc.materials[mat].name}};
    const double h = w.num("mesh_size", 0.0);
    // the primitives name their keys relative to the wall ("mesh_size",
    // "box.max"): prefix the wall's path
    auto in_wall = [&](const auto& make) {
      try {
        return make();
      } catch (const InputError& e) {
        throw InputError(w.key("") + e.what());
      }
    };
    auto need_h = [&] { require(h > 0, w.key("mesh_size"), h, "must be > 0 (m) for a primitive wall"); };
    if (w.has("stl")) {
      std::filesystem::path p = w.str("stl");
      if (p.is_relative()) p = file.parent_path() / p;
      require_input_file(p, w.key("stl"));
      mesh = mesher::read_stl(p);
      const double s = w.num("stl_scale", 1.0);
      require(s > 0, w.key("stl_scale"), s, "must be > 0");
      for (auto& v : mesh.vertices)
        for (auto& c : v) c *= s;
      jw["stl"] = p.string();
      jw["stl_scale"] = s;
    } else if (w.has("plane")) {
      const Tbl P = w.sub("plane");
      P.allow({"origin", "u", "v"});
      need_h();
      const Vec3 u = P.vec("u"), v = P.vec("v");
      // a plane needs two edges that span an area: neither zero nor parallel
      require(norm(u) > 0, P.key("u"), fmt::format("[{}, {}, {}]", u.x, u.y, u.z), "must be non-zero (an edge of the plane)");
      require(norm(v) > 0, P.key("v"), fmt::format("[{}, {}, {}]", v.x, v.y, v.z), "must be non-zero (an edge of the plane)");
      require(norm(cross(u, v)) > 1e-9 * norm(u) * norm(v), P.key("v"), fmt::format("[{}, {}, {}]", v.x, v.y, v.z),
              "must not be parallel to u (the plane would have no area)");
      mesh = in_wall([&] { return make_plane(P.vec("origin"), u, v, h); });
      jw["plane"] = {{"origin", j3(P.vec("origin"))}, {"u", j3(P.vec("u"))}, {"v", j3(P.vec("v"))}};
    } else if (w.has("box")) {
      const Tbl B = w.sub("box");
      B.allow({"min", "max", "inside"});
      need_h();
      mesh = in_wall([&] { return make_box(B.vec("min"), B.vec("max"), h, B.boolean("inside", true)); });
      jw["box"] = {{"min", j3(B.vec("min"))}, {"max", j3(B.vec("max"))}, {"inside", B.boolean("inside", true)}};
    } else {
      const Tbl C = w.sub("cylinder");
      C.allow({"base", "axis", "radius", "length", "segments", "caps", "inside"});
      need_h();
      const int64_t seg = C.integer("segments", 64);
      require(seg >= 3 && seg <= 1000000, C.key("segments"), seg, "must lie in [3, 1e6]");
      mesh = in_wall([&] {
        return make_cylinder(C.vec("base"), C.vec("axis"), C.num("radius"), C.num("length"), static_cast<int>(seg), h,
                             C.boolean("caps", true), C.boolean("inside", true));
      });
      jw["cylinder"] = {{"base", j3(C.vec("base"))}, {"axis", j3(C.vec("axis"))}, {"radius", C.num("radius")},
                        {"length", C.num("length")}, {"segments", C.integer("segments", 64)},
                        {"caps", C.boolean("caps", true)}, {"inside", C.boolean("inside", true)}};
    }
    if (h > 0) jw["mesh_size"] = h;
    if (w.has("zone")) {
      mesh.zone.assign(mesh.triangles.size(), 0);
      mesh.zone_names = {w.str("zone")};
      jw["zone"] = w.str("zone");
    }
    WallMotion mo;
    if (w.has("motion")) {
      const Tbl M = w.sub("motion");
      M.allow({"axis", "axis_point", "omega", "period", "velocity", "start"});
      mo.axis = M.vec("axis", {0, 0, 1});
      mo.axis_point = M.vec("axis_point", {});
      if (M.has("omega") && M.has("period"))
        throw bad_value(M.key("omega"), "...", "give omega (rad/s) or period (s), not both");
      mo.omega_rad_s = M.has("period") ? 2 * M_PI / M.num("period") : M.num("omega", 0);
      mo.velocity_m_s = M.vec("velocity", {});
      mo.start_s = M.num("start", 0);
      require(norm2(mo.axis) > 0, M.key("axis"), "(0,0,0)", "must be non-zero");
      jw["motion"] = {{"axis", j3(mo.axis)}, {"axis_point", j3(mo.axis_point)}, {"omega", mo.omega_rad_s},
                      {"velocity", j3(mo.velocity_m_s)}, {"start", mo.start_s}};
    }
    jw["triangles"] = mesh.triangles.size();
    sc.walls.emplace_back(name, std::move(mesh), mat, mo);
    J["walls"].push_back(jw);
  }

  // --- sinks, sensors ---
  for (const Tbl& s : R.list("sinks")) {
    s.allow({"box_min", "box_max", "delete"});
    SinkSpec K;
    K.box_min = s.vec("box_min");
    K.box_max = s.vec("box_max");
    const std::string d = s.str("delete", "outside");
    if (d != "outside" && d != "inside") throw bad_value(s.key("delete"), d, "must be \"outside\" or \"inside\"");
    K.delete_outside = d == "outside";
    sc.sinks.push_back(K);
    J["sinks"].push_back({{"box_min", j3(K.box_min)}, {"box_max", j3(K.box_max)}, {"delete", d}});
  }
  for (const Tbl& s : R.list("sensors")) {
    s.allow({"name", "point", "normal"});
    SensorSpec K{s.str("name", fmt::format("sensor{}", sc.sensors.size())), s.vec("point"), s.vec("normal")};
    require(norm2(K.normal) > 0, s.key("normal"), "(0,0,0)", "must be non-zero");
    sc.sensors.push_back(K);
    J["sensors"].push_back({{"name", K.name}, {"point", j3(K.point)}, {"normal", j3(K.normal)}});
  }
  // every material pair that can meet needs parameters
  sc.materials.finalize();
  std::set<int> pmats;
  for (const auto& p : sc.particles) pmats.insert(p.material);
  for (const auto& f : sc.factories) pmats.insert(f.material);
  for (int a : pmats) {
    for (int b : pmats)
      if (!sc.materials.pair(a, b))
        throw bad_value("pairs", sc.materials[a].name + "/" + sc.materials[b].name, "no [[pairs]] entry for this material pair");
    for (const auto& w : sc.walls)
      if (!sc.materials.pair(a, w.material()))
        throw bad_value("pairs", sc.materials[a].name + "/" + sc.materials[w.material()].name,
                        "no [[pairs]] entry for this material pair (wall '" + w.name() + "')");
  }
  return sc;
}

}  // namespace bionicwear::dem
