// The life loop (studies/life.hpp): parsing, the liner's geometry state,
// one design's chain of epochs and its files on disk.
#include "studies/life.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "util/atomic_file.hpp"
#include "dem/core/binary_io.hpp"
#include "util/error.hpp"
#include "mesher/mesh_metrics.hpp"
#include "mesher/mesher.hpp"
#include "mesher/stl_io.hpp"
#include "mesher/vtk_io.hpp"
#include "mesher/wear_offset.hpp"
#include "optimize/evaluator.hpp"

namespace bionicwear::studies {
namespace fs = std::filesystem;
using mesher::WallMesh;

namespace {

constexpr double kHour = 3600.0;

// ---------------------------------------------------------------- parsing --

WallMaterial read_material(const toml::table* t, const std::string& name, const WallMaterial& base) {
  TomlReader k(t, "", "materials." + name);
  WallMaterial m = base;
  m.name = name;
  m.alpha_m2_n = k.number("alpha_m2_N", m.alpha_m2_n);
  m.eps_c_j_kg = k.number("eps_c_J_kg", m.eps_c_j_kg);
  m.eps_d_j_kg = k.number("eps_d_J_kg", m.eps_d_j_kg);
  m.density_kg_m3 = k.number("density_kg_m3", m.density_kg_m3);
  k.string("description", "");
  k.finish();
  const std::string p = "materials." + name;
  require(m.alpha_m2_n > 0 && std::isfinite(m.alpha_m2_n), p + ".alpha_m2_N", m.alpha_m2_n, "must be > 0 (m^2/N)");
  require(m.eps_c_j_kg > 0 && std::isfinite(m.eps_c_j_kg), p + ".eps_c_J_kg", m.eps_c_j_kg, "must be > 0 (J/kg)");
  require(m.eps_d_j_kg > 0 && std::isfinite(m.eps_d_j_kg), p + ".eps_d_J_kg", m.eps_d_j_kg, "must be > 0 (J/kg)");
  require(m.density_kg_m3 > 0 && std::isfinite(m.density_kg_m3), p + ".density_kg_m3", m.density_kg_m3,
          "must be > 0 (kg/m^3)");
  return m;
}

LifeSettings read_life(const toml::table* t) {
  TomlReader k(t, "", "life");
  LifeSettings l;
  l.max_depth_step_fraction = k.number("max_depth_step_fraction", l.max_depth_step_fraction);
  l.smooth_step_length_m = k.number("smooth_step_length_mm", l.smooth_step_length_m * 1e3) * 1e-3;
  const auto hours = k.number("service_hours");
  l.max_epochs = static_cast<int>(k.integer("max_epochs", l.max_epochs));
  l.resettle_s = k.number("resettle_s", l.resettle_s);
  l.standing_fraction = k.number("standing_fraction", l.standing_fraction);
  l.smoothing_radius_m = k.number("smoothing_radius_mm", l.smoothing_radius_m * 1e3) * 1e-3;
  k.finish();
  const double f = l.max_depth_step_fraction;
  require(f > 0 && f <= 1, "life.max_depth_step_fraction", f, "must lie in (0, 1]");
  require(l.smooth_step_length_m > 0, "life.smooth_step_length_mm", l.smooth_step_length_m * 1e3, "must be > 0 (mm)");
  if (hours) {
    require(*hours > 0 && std::isfinite(*hours), "life.service_hours", *hours, "must be > 0 (h)");
    l.service_hours = *hours;
  }
  require(l.max_epochs >= 1 && l.max_epochs <= 10000, "life.max_epochs", l.max_epochs, "must lie in [1, 10000]");
  require(l.resettle_s >= 0 && l.resettle_s < 10, "life.resettle_s", l.resettle_s, "must lie in [0, 10) s");
  require(l.standing_fraction > 0 && l.standing_fraction < 1, "life.standing_fraction", l.standing_fraction,
          "must lie in (0, 1)");
  require(l.smoothing_radius_m >= 0, "life.smoothing_radius_mm", l.smoothing_radius_m * 1e3, "must be >= 0 (mm)");
  return l;
}

double texture_height(const design::DesignParams& p) {
  const design::Design d = design::build_design(p);
  double h = 0;
  for (const auto& b : d.texture.bumps()) h = std::max(h, b.c);
  return h;
}

// ------------------------------------------------------------- geometry --

/// The solid's top (the DEM wall): its leading triangles before the back
/// and rim, over the leading vertices they use.
struct Top {
  std::size_t nf = 0, nv = 0;
};
Top top_of(const WallMesh& solid) {
  Top t;
  const auto back = static_cast<mesher::ZoneId>(design::Zone::back);
  const auto rim = static_cast<mesher::ZoneId>(design::Zone::rim);
  while (t.nf < solid.triangles.size() && solid.zone[t.nf] != back && solid.zone[t.nf] != rim) ++t.nf;
  for (std::size_t j = 0; j < t.nf; ++j)
    for (auto v : solid.triangles[j]) t.nv = std::max<std::size_t>(t.nv, v + 1);
  return t;
}

WallMesh wall_of(const WallMesh& solid, const Top& top) {
  WallMesh w;
  w.vertices.assign(solid.vertices.begin(), solid.vertices.begin() + static_cast<std::ptrdiff_t>(top.nv));
  w.triangles.assign(solid.triangles.begin(), solid.triangles.begin() + static_cast<std::ptrdiff_t>(top.nf));
  w.zone.assign(solid.zone.begin(), solid.zone.begin() + static_cast<std::ptrdiff_t>(top.nf));
  w.zone_names = solid.zone_names;
  w.surface_coords.assign(solid.surface_coords.begin(),
                          solid.surface_coords.begin() + static_cast<std::ptrdiff_t>(top.nv));
  return w;
}

/// Texture elements: connected patches of texture-zone triangles; each
/// element's vertices and original height (the most its vertices rise).
struct Elements {
  std::vector<std::vector<std::uint32_t>> vertices;
  std::vector<double> height0;
};
Elements elements_of(const WallMesh& wall) {
  const auto tex = static_cast<mesher::ZoneId>(design::Zone::texture);
  std::vector<std::uint32_t> parent(wall.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<char> on(wall.vertices.size(), 0);
  for (std::size_t j = 0; j < wall.triangles.size(); ++j) {
    if (wall.zone[j] != tex) continue;
    const auto& f = wall.triangles[j];
    for (auto v : f) on[v] = 1;
    parent[find(f[1])] = find(f[0]);
    parent[find(f[2])] = find(f[0]);
  }
  std::map<std::uint32_t, std::size_t> index;
  Elements e;
  for (std::uint32_t v = 0; v < wall.vertices.size(); ++v) {
    if (!on[v]) continue;
    auto [it, fresh] = index.emplace(find(v), e.vertices.size());
    if (fresh) {
      e.vertices.emplace_back();
      e.height0.push_back(0);
    }
    e.vertices[it->second].push_back(v);
    e.height0[it->second] = std::max(e.height0[it->second], wall.surface_coords[v][2]);
  }
  return e;
}

/// Each element's height now: the most any of its vertices still rises.
std::vector<double> element_heights(const Elements& e, const WallMesh& wall, const std::vector<double>& depth) {
  std::vector<double> h(e.vertices.size(), 0.0);
  for (std::size_t k = 0; k < h.size(); ++k)
    for (auto v : e.vertices[k]) h[k] = std::max(h[k], wall.surface_coords[v][2] - depth[v]);
  return h;
}

/// The liner's thickness direction at each top vertex: from its twin on
/// the back (build_solid puts the back's vertices after the top's, in the
/// same order), outwards.
std::vector<std::array<double, 3>> thickness_directions(const WallMesh& solid0, const Top& top) {
  if (solid0.vertices.size() < 2 * top.nv)
    throw SimulationError("life: the liner solid has no back twin for every top vertex");
  std::vector<std::array<double, 3>> dir(top.nv);
  for (std::size_t v = 0; v < top.nv; ++v) {
    const auto& a = solid0.vertices[v];
    const auto& b = solid0.vertices[v + top.nv];
    const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2], n = std::sqrt(dx * dx + dy * dy + dz * dz);
    dir[v] = {dx / n, dy / n, dz / n};
  }
  return dir;
}

/// Per-vertex rate at which the surface drops along the thickness
/// direction.  Worn along its normal at a depth rate r, a surface that is a
/// height field over the liner drops at r / cos(theta), theta the lean of
/// its normal from the thickness direction (the level-set equation of a
/// receding surface).  At a vertex, r is the area-weighted rate of its
/// faces and the lean that of its flattest face: on a smooth patch the
/// faces agree, and at a concave edge (a convex's foot on the plate) the
/// edge recedes with the flatter face, as the faces' offsets meet there (a
/// steep flank recedes sideways, not into the plate).  The worn surface
/// stays a height field, so a convex worn flat never folds; the lean is
/// capped at cos(theta) = 0.2.
std::vector<double> drop_rates(const WallMesh& wall, const std::vector<double>& rate,
                               const std::vector<std::array<double, 3>>& dir) {
  std::vector<double> vol(wall.vertices.size(), 0.0), area(wall.vertices.size(), 0.0),
      flattest(wall.vertices.size(), 0.2);
  for (std::size_t j = 0; j < wall.triangles.size(); ++j) {
    const auto& f = wall.triangles[j];
    const double aj = mesher::triangle_area(wall, j);
    if (!(aj > 0)) continue;
    const auto n = mesher::triangle_normal(wall, j);
    double cos_lean = 0;
    for (auto v : f) cos_lean += (n[0] * dir[v][0] + n[1] * dir[v][1] + n[2] * dir[v][2]) / 3;
    for (auto v : f) {
      vol[v] += aj * rate[j];
      area[v] += aj;
      flattest[v] = std::max(flattest[v], cos_lean);
    }
  }
  std::vector<double> drop(wall.vertices.size(), 0.0);
  for (std::size_t v = 0; v < drop.size(); ++v)
    if (area[v] > 0) drop[v] = vol[v] / area[v] / flattest[v];
  // One pass of averaging over each vertex's faces damps what a single
  // vertex would otherwise run away with (a dip deepens faster under its
  // own lean: an explicit step must not feed that back at the mesh size).
  std::vector<double> sum(drop.size(), 0.0), weight(drop.size(), 0.0);
  for (std::size_t j = 0; j < wall.triangles.size(); ++j) {
    const auto& f = wall.triangles[j];
    const double mean = (drop[f[0]] + drop[f[1]] + drop[f[2]]) / 3;
    for (auto v : f) {
      sum[v] += mean;
      weight[v] += 1;
    }
  }
  for (std::size_t v = 0; v < drop.size(); ++v)
    if (weight[v] > 0) drop[v] = sum[v] / weight[v];
  return drop;
}

// ------------------------------------------------------------ persistence --

namespace bin = dem::bin;
constexpr std::uint32_t kSolidMagic = 0x4c494631, kStateMagic = 0x4c494632;

std::istringstream open_bin(const fs::path& p, std::uint32_t magic) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  std::istringstream r(ss.str());
  std::uint32_t m = 0;
  bin::get(r, m, "life state");
  if (m != magic) throw InputError(p.string() + ": not a life state file of this version; remove the design's folder");
  return r;
}

void write_solid(const fs::path& p, const WallMesh& m) {
  std::ostringstream o;
  bin::put(o, kSolidMagic);
  bin::putv(o, m.vertices);
  bin::putv(o, m.triangles);
  bin::putv(o, m.zone);
  bin::putv(o, m.surface_coords);
  write_file_atomic(p, o.str());
}
WallMesh read_solid(const fs::path& p) {
  std::istringstream r = open_bin(p, kSolidMagic);
  WallMesh m;
  bin::getv(r, m.vertices, "vertex", "life geometry");
  bin::getv(r, m.triangles, "triangle", "life geometry");
  bin::getv(r, m.zone, "zone", "life geometry");
  bin::getv(r, m.surface_coords, "surface coordinate", "life geometry");
  m.zone_names = design::zone_names();
  for (const auto& f : m.triangles)
    for (auto v : f)
      if (v >= m.vertices.size()) throw InputError(p.string() + ": corrupt life geometry; remove the design's folder");
  return m;
}

struct ChainState {
  std::vector<std::array<double, 3>> vertices;  ///< the solid's vertices now
  std::vector<double> depth;                    ///< accumulated depth per top vertex
  std::vector<CaseParticle> particles;
  double service_s = 0;
};
void write_state(const fs::path& p, const ChainState& s) {
  std::ostringstream o;
  bin::put(o, kStateMagic);
  bin::putv(o, s.vertices);
  bin::putv(o, s.depth);
  bin::putv(o, s.particles);
  bin::put(o, s.service_s);
  write_file_atomic(p, o.str());
}
ChainState read_state(const fs::path& p) {
  std::istringstream r = open_bin(p, kStateMagic);
  ChainState s;
  bin::getv(r, s.vertices, "vertex", "life state");
  bin::getv(r, s.depth, "depth", "life state");
  bin::getv(r, s.particles, "particle", "life state");
  bin::get(r, s.service_s, "life state");
  return s;
}

nlohmann::json opt_num(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

// ---------------------------------------------------------- epoch files --

/// Area-weighted mean depth on an (s, w) grid of the wall: the map's data.
struct DepthMap {
  double s0 = 0, ds = 0, w0 = 0, dw = 0;
  int ns = 0, nw = 0;
  std::vector<double> depth;  ///< ns x nw, row-major in s
};
DepthMap depth_map(const WallMesh& wall, const std::vector<double>& vdepth) {
  DepthMap m;
  double s_lo = 1e300, s_hi = -1e300, w_lo = 1e300, w_hi = -1e300;
  for (const auto& c : wall.surface_coords) {
    s_lo = std::min(s_lo, c[0]), s_hi = std::max(s_hi, c[0]);
    w_lo = std::min(w_lo, c[1]), w_hi = std::max(w_hi, c[1]);
  }
  m.ns = std::clamp(static_cast<int>((s_hi - s_lo) / 0.005), 1, 400);
  m.nw = std::clamp(static_cast<int>((w_hi - w_lo) / 0.0015), 1, 200);
  m.s0 = s_lo, m.ds = (s_hi - s_lo) / m.ns, m.w0 = w_lo, m.dw = (w_hi - w_lo) / m.nw;
  std::vector<double> vol(static_cast<std::size_t>(m.ns * m.nw), 0.0), area(vol.size(), 0.0);
  for (std::size_t j = 0; j < wall.triangles.size(); ++j) {
    const auto& f = wall.triangles[j];
    double s = 0, w = 0, d = 0;
    for (auto v : f) s += wall.surface_coords[v][0] / 3, w += wall.surface_coords[v][1] / 3, d += vdepth[v] / 3;
    const int is = std::clamp(static_cast<int>((s - m.s0) / m.ds), 0, m.ns - 1);
    const int iw = std::clamp(static_cast<int>((w - m.w0) / m.dw), 0, m.nw - 1);
    const double a = mesher::triangle_area(wall, j);
    vol[static_cast<std::size_t>(is * m.nw + iw)] += a * d;
    area[static_cast<std::size_t>(is * m.nw + iw)] += a;
  }
  m.depth.resize(vol.size());
  for (std::size_t k = 0; k < vol.size(); ++k) m.depth[k] = area[k] > 0 ? vol[k] / area[k] : 0.0;
  return m;
}

void write_depth_map_csv(const fs::path& p, const DepthMap& m) {
  std::string csv = "s_mm,w_mm,depth_mm\n";
  for (int is = 0; is < m.ns; ++is)
    for (int iw = 0; iw < m.nw; ++iw)
      csv += fmt::format("{:.2f},{:.2f},{:.6g}\n", (m.s0 + (is + 0.5) * m.ds) * 1e3, (m.w0 + (iw + 0.5) * m.dw) * 1e3,
                         m.depth[static_cast<std::size_t>(is * m.nw + iw)] * 1e3);
  write_file_atomic(p, csv);
}

}  // namespace

// ------------------------------------------------------------ EpochRecord --

nlohmann::json EpochRecord::to_json() const {
  return {{"epoch", epoch},
          {"service_hours", service_hours},
          {"duration_hours", duration_hours},
          {"wear_rate_m3_s", wear_rate_m3_s},
          {"max_depth_rate_m_s", max_depth_rate_m_s},
          {"reduction_percent", nullptr},
          {"texture_height_min_m", opt_num(texture_height_min_m)},
          {"texture_height_mean_m", opt_num(texture_height_mean_m)},
          {"elements_standing", elements_standing},
          {"step_reference_m", step_reference_m},
          {"max_depth_m", max_depth_m},
          {"min_remaining_m", min_remaining_m},
          {"removed_volume_m3", removed_volume_m3},
          {"volume_correction", volume_correction},
          {"booked_volume_m3", booked_volume_m3},
          {"worn_through", worn_through},
          {"stl", stl},
          {"case", case_result}};
}

EpochRecord EpochRecord::from_json(const nlohmann::json& j) {
  EpochRecord r;
  r.epoch = j.at("epoch").get<int>();
  r.service_hours = j.at("service_hours").get<double>();
  r.duration_hours = j.at("duration_hours").get<double>();
  r.wear_rate_m3_s = j.at("wear_rate_m3_s").get<double>();
  r.max_depth_rate_m_s = j.value("max_depth_rate_m_s", 0.0);
  if (j.at("texture_height_min_m").is_number()) r.texture_height_min_m = j["texture_height_min_m"].get<double>();
  if (j.at("texture_height_mean_m").is_number()) r.texture_height_mean_m = j["texture_height_mean_m"].get<double>();
  r.elements_standing = j.value("elements_standing", 0);
  r.step_reference_m = j.value("step_reference_m", 0.0);
  r.max_depth_m = j.at("max_depth_m").get<double>();
  r.min_remaining_m = j.at("min_remaining_m").get<double>();
  r.removed_volume_m3 = j.at("removed_volume_m3").get<double>();
  r.volume_correction = j.value("volume_correction", 1.0);
  r.booked_volume_m3 = j.at("booked_volume_m3").get<double>();
  r.worn_through = j.at("worn_through").get<bool>();
  r.stl = j.value("stl", std::string());
  r.case_result = j.value("case", nlohmann::json::object());
  return r;
}

// ----------------------------------------------------------------- parse --

LifeSpec life_from_toml_text(const std::string& text, const fs::path& base, const std::string& source,
                             const std::optional<Fidelity>& fidelity_override) {
  LifeSpec s;
  s.study = study_from_toml_text(text, base, source, fidelity_override, {"life", "materials"});
  if (s.study.kind != StudyKind::compare)
    throw bad_value("study.kind", s.study.resolved.value("kind", std::string()),
                    "a life study compares designs (kind = \"compare\")");
  const toml::table root = parse_toml_text(text, source);
  s.life = read_life(root["life"].as_table());
  const OperatingPoint& op = s.study.op;
  s.plate = {"plate", op.alpha_m2_n, op.eps_c_j_kg, op.eps_d_j_kg, op.steel_density};
  std::map<std::string, WallMaterial> materials;
  if (const toml::node* mn = root.get("materials")) {
    const toml::table* mt = mn->as_table();
    if (!mt) throw bad_value("materials", toml_text(mn), "must be a table of [materials.NAME] tables");
    for (auto&& [k, v] : *mt) {
      const std::string name(k.str());
      if (!v.is_table()) throw bad_value("materials." + name, toml_text(&v), "must be a table");
      materials[name] = read_material(v.as_table(), name, s.plate);
    }
  }
  std::vector<const StudyDesign*> all{&s.study.smooth};
  for (const auto& d : s.study.designs) all.push_back(&d);
  nlohmann::json designs = nlohmann::json::array();
  for (const StudyDesign* sd : all) {
    LifeDesign d{sd->name, sd->params, std::nullopt};
    const std::string& mat = sd->params.texture.material;
    if (!mat.empty()) {
      auto it = materials.find(mat);
      if (it == materials.end()) {
        std::string known;
        for (const auto& [n, m] : materials) known += (known.empty() ? "" : ", ") + n;
        throw bad_value(sd->path.string() + ": texture.material", "'" + mat + "'",
                        "unknown material (rule: one of the study's [materials.NAME]" +
                            (known.empty() ? std::string(": none declared") : ": " + known) + ")");
      }
      d.texture_material = it->second;
    }
    const double h = texture_height(sd->params);
    require(s.study.liner_thickness_m > h, "study.liner_thickness_mm", s.study.liner_thickness_m * 1e3,
            fmt::format("must exceed the texture height of {} ({:g} mm)", d.name, h * 1e3));
    for (const auto& other : s.designs)
      require(other.name != d.name, "study.designs", d.name, "design names must differ (each has its own folder)");
    designs.push_back({{"name", d.name}, {"texture_material", mat.empty() ? nlohmann::json(nullptr) : nlohmann::json(mat)}});
    s.designs.push_back(std::move(d));
  }
  nlohmann::json mats = nlohmann::json::object();
  for (const auto& [n, m] : materials)
    mats[n] = {{"alpha_m2_N", m.alpha_m2_n}, {"eps_c_J_kg", m.eps_c_j_kg}, {"eps_d_J_kg", m.eps_d_j_kg},
               {"density_kg_m3", m.density_kg_m3}};
  s.resolved = s.study.resolved;
  s.resolved["life"] = {{"max_depth_step_fraction", s.life.max_depth_step_fraction},
                        {"smooth_step_length_m", s.life.smooth_step_length_m},
                        {"service_hours", s.life.service_hours > 0 ? nlohmann::json(s.life.service_hours)
                                                                   : nlohmann::json(nullptr)},
                        {"max_epochs", s.life.max_epochs},
                        {"resettle_s", s.life.resettle_s},
                        {"standing_fraction", s.life.standing_fraction},
                        {"smoothing_radius_m", s.life.smoothing_radius_m}};
  s.resolved["materials"] = mats;
  s.resolved["life_designs"] = designs;
  return s;
}

LifeSpec load_life_study(const fs::path& path, const std::optional<Fidelity>& fidelity_override) {
  if (fs::is_directory(path)) throw bad_value("study", "'" + path.string() + "'", "is a folder, not a study file");
  std::ifstream in(path);
  if (!in) throw bad_value("study", "'" + path.string() + "'", "file not found or unreadable");
  std::stringstream ss;
  ss << in.rdbuf();
  return in_file(path.string(), [&] { return life_from_toml_text(ss.str(), path.parent_path(), path.string(), fidelity_override); });
}

// ------------------------------------------------------------------ chain --

namespace {

/// The finished epochs of a design already on disk (epoch.json is written
/// last) and the chain state after the last of them.
ChainState resume_chain(const fs::path& dir, const WallMesh& solid, const Top& top, LifeResult& res) {
  ChainState st;
  st.vertices = solid.vertices;
  st.depth.assign(top.nv, 0.0);
  for (int k = 0;; ++k) {
    const fs::path ed = dir / fmt::format("epoch_{:03d}", k);
    if (!fs::exists(ed / "epoch.json") || !fs::exists(ed / "state.bin")) break;
    std::ifstream in(ed / "epoch.json");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
      res.epochs.push_back(EpochRecord::from_json(j));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(fmt::format("{}: unreadable epoch record ({}); remove that epoch folder to rerun it",
                                   (ed / "epoch.json").string(), e.what()));
    }
    st = read_state(ed / "state.bin");
    if (st.vertices.size() != solid.vertices.size() || st.depth.size() != top.nv)
      throw InputError((ed / "state.bin").string() + ": does not match the design's geometry; remove the design's folder");
  }
  return st;
}

/// An epoch's wear turned into rates: per-triangle depth rate (smoothed so
/// that one hot triangle is no pit), per-vertex drop rate along the
/// thickness direction, and their maxima.
struct EpochRates {
  std::vector<double> rate, drop;
  double volume_rate = 0, max_rate = 0;
};
EpochRates epoch_rates(const WallMesh& wall, const EpochWear& ew, const LifeSettings& life,
                       const std::vector<std::array<double, 3>>& thickness_dir) {
  EpochRates r;
  r.rate.resize(wall.triangles.size());
  for (std::size_t j = 0; j < r.rate.size(); ++j) {
    const double a = mesher::triangle_area(wall, j);
    r.rate[j] = a > 0 ? std::max(0.0, ew.tri_volume_m3[j]) / a / ew.window_s : 0.0;
    r.volume_rate += std::max(0.0, ew.tri_volume_m3[j]) / ew.window_s;
  }
  r.rate = mesher::smooth_depth(wall, r.rate, life.smoothing_radius_m);
  r.drop = drop_rates(wall, r.rate, thickness_dir);
  for (double x : r.drop) r.max_rate = std::max(r.max_rate, x);
  return r;
}

/// The epoch's length: the depth step rule on the lowest element still
/// standing (or the smooth step length), cut at the first wear-through and
/// at the service time.  Fills the record's texture and step fields.
double epoch_length(EpochRecord& rec, const LifeSettings& life, const Elements& elements, bool has_texture,
                    const WallMesh& wall, const ChainState& st, const Top& top, const EpochRates& er,
                    double liner_m) {
  double h_ref = life.smooth_step_length_m;
  if (has_texture) {
    const auto h = element_heights(elements, wall, st.depth);
    double hmin = 1e300, hsum = 0;
    int standing = 0;
    for (std::size_t e = 0; e < h.size(); ++e) {
      hsum += h[e];
      if (h[e] > life.standing_fraction * elements.height0[e]) {
        ++standing;
        hmin = std::min(hmin, h[e]);
      }
    }
    rec.texture_height_min_m = *std::min_element(h.begin(), h.end());
    rec.texture_height_mean_m = hsum / static_cast<double>(h.size());
    rec.elements_standing = standing;
    if (standing > 0) h_ref = hmin;
  }
  rec.step_reference_m = h_ref;
  double dt = life.max_depth_step_fraction * h_ref / er.max_rate;
  // Wear-through: the first top vertex whose remaining material goes.
  double t_through = 1e300;
  for (std::size_t v = 0; v < top.nv; ++v) {
    if (!(er.drop[v] > 0)) continue;
    const double remaining = liner_m + wall.surface_coords[v][2] - st.depth[v];
    t_through = std::min(t_through, std::max(0.0, remaining) / er.drop[v]);
  }
  if (t_through <= dt) {
    dt = t_through;
    rec.worn_through = true;
  }
  if (life.service_hours > 0) dt = std::min(dt, life.service_hours * kHour - st.service_s);
  return dt;
}

/// Moves the top inwards by drop x dt along the thickness directions, the
/// drops scaled uniformly until the liner loses the volume booked (the
/// flattest-face lean under-removes a little at concave edges, where the
/// faces' offsets overlap; the factor is reported).  A wear-through ends
/// at the first point through, uncorrected.  Returns the top's vertices
/// before the move; `depth` receives the per-triangle depth of the epoch.
std::vector<std::array<double, 3>> wear_solid(WallMesh& solid, const WallMesh& wall, const Top& top,
                                              const EpochRates& er, double dt,
                                              const std::vector<std::array<double, 3>>& thickness_dir,
                                              EpochRecord& rec, ChainState& st, std::vector<double>& depth) {
  depth.resize(er.rate.size());
  for (std::size_t j = 0; j < er.rate.size(); ++j) {
    depth[j] = er.rate[j] * dt;
    rec.booked_volume_m3 += mesher::triangle_area(wall, j) * depth[j];
  }
  const double v_before = mesher::mesh_signed_volume(solid);
  const std::vector<std::array<double, 3>> before(solid.vertices.begin(),
                                                  solid.vertices.begin() + static_cast<std::ptrdiff_t>(top.nv));
  auto apply = [&](double scale) {
    for (std::size_t v = 0; v < top.nv; ++v)
      for (int c = 0; c < 3; ++c) solid.vertices[v][c] = before[v][c] - scale * er.drop[v] * dt * thickness_dir[v][c];
    return v_before - mesher::mesh_signed_volume(solid);
  };
  double scale = 1.0;
  for (int it = 0; it < 3 && rec.booked_volume_m3 > 0; ++it) {
    const double removed = apply(scale);
    if (!(removed > 0)) break;
    scale *= rec.booked_volume_m3 / removed;
  }
  if (!rec.worn_through) {
    rec.volume_correction = scale;
  } else {
    scale = 1.0;
  }
  rec.removed_volume_m3 = apply(scale);
  for (std::size_t v = 0; v < top.nv; ++v) st.depth[v] += scale * er.drop[v] * dt;
  return before;
}

/// The epoch's files: the worn wall (VTP with depth and rate), the depth
/// map, and the worn liner as STL (from the level set once worn through,
/// when the top may pass the back).
void write_epoch_files(const fs::path& ed, const fs::path& out, const std::string& name, int k, const WallMesh& solid,
                       const Top& top, const ChainState& st, const EpochRates& er,
                       const std::vector<std::array<double, 3>>& before, const std::vector<double>& depth,
                       double liner_m, const fs::path& dir, EpochRecord& rec,
                       const std::function<void(const std::string&)>& log) {
  fs::create_directories(ed);
  const WallMesh worn_wall = wall_of(solid, top);
  std::vector<double> tri_depth(worn_wall.triangles.size()), tri_rate(er.rate);
  for (std::size_t j = 0; j < tri_depth.size(); ++j) {
    const auto& f = worn_wall.triangles[j];
    tri_depth[j] = (st.depth[f[0]] + st.depth[f[1]] + st.depth[f[2]]) / 3;
  }
  mesher::write_vtp(ed / "wall.vtp", worn_wall, {{"depth_m", tri_depth}, {"depth_rate_m_s", tri_rate}});
  write_depth_map_csv(ed / "depth_map.csv", depth_map(worn_wall, st.depth));
  if (rec.worn_through) {
    try {
      WallMesh prev = solid;
      for (std::size_t v = 0; v < top.nv; ++v) prev.vertices[v] = before[v];
      std::vector<double> full(prev.triangles.size(), 0.0);
      std::copy(depth.begin(), depth.end(), full.begin());
      mesher::WearOffsetOptions wo;
      wo.voxel_m = std::max(0.25e-3, liner_m / 40);
      mesher::write_stl(mesher::wear_offset(prev, full, wo).mesh, ed / "worn.stl", true, mesher::LengthUnit::mm);
      rec.stl = fs::relative(ed / "worn.stl", out).string();
    } catch (const std::exception& e) {
      if (log) log(fmt::format("{}: epoch {}: worn-through liner not exported ({})", name, k, e.what()));
    }
  } else {
    const mesher::SolidCheck chk = mesher::check_solid(solid);
    if (!chk.ok())
      throw SimulationError(fmt::format("{}: epoch {}: the worn liner is not a valid solid ({}); the epochs before "
                                        "it are kept in {}",
                                        name, k, chk.problem, dir.string()));
    mesher::write_stl(solid, ed / "worn.stl", true, mesher::LengthUnit::mm);
    rec.stl = fs::relative(ed / "worn.stl", out).string();
  }
}

std::string epoch_log_line(const std::string& name, const EpochRecord& rec, double max_rate) {
  return fmt::format("{}: epoch {} at {:.1f} h for {:.1f} h: wear {:.3e} m3/s, max depth rate {:.1f} um/h, texture "
                     "{}, thinnest {:.2f} mm, removed/booked {:.4f}{}",
                     name, rec.epoch, rec.service_hours, rec.duration_hours, rec.wear_rate_m3_s,
                     max_rate * kHour * 1e6,
                     rec.texture_height_min_m ? fmt::format("{:.2f} mm min, {} standing",
                                                            *rec.texture_height_min_m * 1e3, rec.elements_standing)
                                              : std::string("none"),
                     rec.min_remaining_m * 1e3,
                     rec.booked_volume_m3 > 0 ? rec.removed_volume_m3 / rec.booked_volume_m3 : 0.0,
                     rec.worn_through ? ", worn through" : "");
}

}  // namespace

LifeResult run_life_chain(const LifeDesign& d, const LifeSettings& life, const WallMesh& solid_in, double liner_m,
                          const EpochModel& model, const fs::path& out, int max_epochs,
                          const std::function<void(const std::string&)>& log) {
  const fs::path dir = out / "designs" / d.name;
  fs::create_directories(dir);
  const fs::path solid_file = dir / "solid0.bin";
  WallMesh solid = fs::exists(solid_file) ? read_solid(solid_file) : solid_in;
  if (!fs::exists(solid_file)) write_solid(solid_file, solid);
  const Top top = top_of(solid);
  const WallMesh wall0 = wall_of(solid, top);
  const auto thickness_dir = thickness_directions(solid, top);
  const Elements elements = elements_of(wall0);
  LifeResult res;
  res.name = d.name;
  res.has_texture = !elements.vertices.empty();
  ChainState st = resume_chain(dir, solid, top, res);
  solid.vertices = st.vertices;
  if (!res.epochs.empty() && log) log(fmt::format("{}: resumed after epoch {}", d.name, res.epochs.back().epoch));

  auto finished = [&] {
    if (res.epochs.empty()) return false;
    const EpochRecord& last = res.epochs.back();
    if (last.worn_through) return true;
    return life.service_hours > 0 && last.service_hours + last.duration_hours >= life.service_hours * (1 - 1e-12);
  };
  for (int k = static_cast<int>(res.epochs.size()); k < max_epochs && !finished(); ++k) {
    const WallMesh wall = wall_of(solid, top);
    const EpochWear ew = model(wall, k == 0 ? nullptr : &st.particles, k);
    if (ew.tri_volume_m3.size() != wall.triangles.size() || !(ew.window_s > 0))
      throw SimulationError(fmt::format("{}: epoch {}: the DEM window measured no wear map", d.name, k));
    const EpochRates er = epoch_rates(wall, ew, life, thickness_dir);
    if (!(er.max_rate > 0)) throw SimulationError(fmt::format("{}: epoch {}: no wear measured on the wall", d.name, k));

    EpochRecord rec;
    rec.epoch = k;
    rec.service_hours = st.service_s / kHour;
    rec.wear_rate_m3_s = er.volume_rate * ew.scale_to_full;
    rec.max_depth_rate_m_s = er.max_rate;
    rec.case_result = ew.case_result;
    const double dt = epoch_length(rec, life, elements, res.has_texture, wall, st, top, er, liner_m);
    rec.duration_hours = dt / kHour;
    std::vector<double> depth;
    const auto before = wear_solid(solid, wall, top, er, dt, thickness_dir, rec, st, depth);
    rec.max_depth_m = *std::max_element(st.depth.begin(), st.depth.end());
    rec.min_remaining_m = 1e300;
    for (std::size_t v = 0; v < top.nv; ++v)
      rec.min_remaining_m = std::min(rec.min_remaining_m, liner_m + wall.surface_coords[v][2] - st.depth[v]);

    const fs::path ed = dir / fmt::format("epoch_{:03d}", k);
    write_epoch_files(ed, out, d.name, k, solid, top, st, er, before, depth, liner_m, dir, rec, log);
    st.service_s += dt;
    st.vertices = solid.vertices;
    st.particles = ew.particles;
    write_state(ed / "state.bin", st);
    write_file_atomic(ed / "epoch.json", rec.to_json().dump(2) + "\n");
    if (log) log(epoch_log_line(d.name, rec, er.max_rate));
    res.epochs.push_back(std::move(rec));
  }
  if (!res.epochs.empty() && res.epochs.back().worn_through)
    res.life_hours = res.epochs.back().service_hours + res.epochs.back().duration_hours;
  return res;
}

}  // namespace bionicwear::studies
