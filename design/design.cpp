#include "design/design.hpp"

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "design/design_toml.hpp"
#include "util/error.hpp"
#include "util/toml_reader.hpp"

namespace bionicwear::design {
namespace {

/// A number of the file times `scale` (mm -> m); `current` (in file units)
/// when the key is absent.
double scaled(TomlReader& r, const std::string& key, double current, double scale = 1.0) {
  return r.number(key, current) * scale;
}

ChuteKind parse_kind(TomlReader& c) {
  const std::string k = c.string("kind", "loading");
  if (k == "loading") return ChuteKind::loading;
  if (k == "impact") return ChuteKind::impact;
  if (k == "plate") return ChuteKind::plate;
  if (k == "disk") return ChuteKind::disk;
  throw c.error("kind", toml_text(c.get("kind")), "rule: one of loading, impact, plate, disk");
}

MeshDefaults mesh_defaults_for(ChuteKind k) {
  MeshDefaults m;
  if (k == ChuteKind::impact) m.max_edge_m = 0.002;
  if (k == ChuteKind::plate || k == ChuteKind::disk) m.max_edge_m = 0.001;
  return m;
}

}  // namespace

DesignParams design_from_toml(const toml::table& root, const std::string& source) {
  DesignParams p;
  TomlReader top(&root, source);
  p.name = top.string("name", "");
  p.description = top.string("description", "");
  TomlReader c = top.table("chute");
  TomlReader t = top.table("texture");
  TomlReader m = top.table("mesh");
  top.finish();

  // chute
  const ChuteKind kind = parse_kind(c);
  switch (kind) {
    case ChuteKind::loading: p.chute = loading_defaults(); break;
    case ChuteKind::impact: p.chute = impact_defaults(); break;
    case ChuteKind::plate: p.chute = plate_defaults(); break;
    case ChuteKind::disk: p.chute = disk_defaults(); break;
  }
  auto& ch = p.chute;
  const double mm = 1e-3;
  ch.thickness_m = scaled(c, "thickness_mm", ch.thickness_m / mm, mm);
  if (kind == ChuteKind::plate) {
    ch.length_m = scaled(c, "length_mm", ch.length_m / mm, mm);
    ch.width_m = scaled(c, "width_mm", ch.width_m / mm, mm);
  } else if (kind == ChuteKind::disk) {
    ch.disk_radius_m = scaled(c, "disk_radius_mm", ch.disk_radius_m / mm, mm);
  } else {
    ch.radius_m = scaled(c, "radius_mm", ch.radius_m / mm, mm);
    ch.arc_start_deg = scaled(c, "arc_start_deg", ch.arc_start_deg);
    ch.arc_end_deg = scaled(c, "arc_end_deg", ch.arc_end_deg);
    ch.impact_start_deg = scaled(c, "impact_start_deg", ch.impact_start_deg);
    ch.impact_end_deg = scaled(c, "impact_end_deg", ch.impact_end_deg);
    ch.outlet_length_m = scaled(c, "outlet_length_mm", ch.outlet_length_m / mm, mm);
    ch.bottom_width_m = scaled(c, "bottom_width_mm", ch.bottom_width_m / mm, mm);
    ch.side_angle_deg = scaled(c, "side_angle_deg", ch.side_angle_deg);
    ch.side_height_m = scaled(c, "side_height_mm", ch.side_height_m / mm, mm);
  }
  c.finish();

  // texture
  auto& tx = p.texture;
  const std::string model = t.string("model", "none");
  if (model == "none") tx.model = TextureModel::none;
  else if (model == "abrasive") tx.model = TextureModel::abrasive;
  else if (model == "erosive") tx.model = TextureModel::erosive;
  else throw t.error("model", toml_text(t.get("model")), "rule: one of none, abrasive, erosive");
  if (tx.model == TextureModel::abrasive) {
    auto& a = tx.abrasive;
    a.a0_m = scaled(t, "a0", a.a0_m / mm, mm);
    a.b0_m = scaled(t, "b0", a.b0_m / mm, mm);
    a.c0_m = scaled(t, "c0", a.c0_m / mm, mm);
    a.d0_m = scaled(t, "d0", a.d0_m / mm, mm);
    a.height_m = scaled(t, "height_mm", a.height_m / mm, mm);
    a.angle_deg = scaled(t, "angle_deg", a.angle_deg);
    a.staggered = t.boolean("staggered", a.staggered);
  }
  if (tx.model == TextureModel::erosive) {
    auto& e = tx.erosive;
    e.e0_m = scaled(t, "e0", e.e0_m / mm, mm);
    e.f0_m = scaled(t, "f0", e.f0_m / mm, mm);
    e.g0_m = scaled(t, "g0", e.g0_m / mm, mm);
    e.h0_m = scaled(t, "h0", e.h0_m / mm, mm);
    e.i0_m = scaled(t, "i0", e.i0_m / mm, mm);
    e.j0_m = scaled(t, "j0", e.j0_m / mm, mm);
    const std::string shape = t.string("spike_shape", "dome");
    if (shape == "dome") e.spike_shape = ErosiveParams::SpikeShape::dome;
    else if (shape == "cone") e.spike_shape = ErosiveParams::SpikeShape::cone;
    else throw t.error("spike_shape", toml_text(t.get("spike_shape")), "rule: one of dome, cone");
    e.spike_height_m = scaled(t, "spike_height_mm", e.spike_height_m / mm, mm);
    e.ridge_angle_deg = scaled(t, "ridge_angle_deg", e.ridge_angle_deg);
  }
  if (tx.model != TextureModel::none) {
    tx.region = t.string("region", tx.region);
    tx.s_start_m = scaled(t, "s_start_mm", tx.s_start_m / mm, mm);
    tx.s_end_m = scaled(t, "s_end_mm", tx.s_end_m / mm, mm);
    tx.width_m = scaled(t, "width_mm", tx.width_m / mm, mm);
    tx.margin_m = scaled(t, "margin_mm", tx.margin_m / mm, mm);
    tx.enforce_rules = t.boolean("enforce_rules", tx.enforce_rules);
    tx.allow_overlap = t.boolean("allow_overlap", tx.allow_overlap);
    tx.d50_m = scaled(t, "d50_mm", tx.d50_m / mm, mm);
    tx.material = t.string("material", tx.material);
  }
  t.finish();

  // mesh
  p.mesh = mesh_defaults_for(kind);
  p.mesh.max_edge_m = scaled(m, "max_edge_mm", p.mesh.max_edge_m / mm, mm);
  p.mesh.chord_error_m = scaled(m, "chord_error_mm", p.mesh.chord_error_m / mm, mm);
  m.finish();
  return p;
}

DesignParams design_from_toml_text(std::string_view text, const std::string& source) {
  const toml::table t = parse_toml_text(text, source);
  if (t.empty())
    throw InputError(fmt::format("{}: the design file is empty (rule: a design names at least its [chute]; see "
                                 "studies/designs/)",
                                 source));
  return design_from_toml(t, source);
}

DesignParams load_design_params(const std::filesystem::path& path) {
  if (std::filesystem::is_directory(path))
    throw InputError(fmt::format("{}: is a folder, not a design file", path.string()));
  std::ifstream f(path);
  if (!f) throw InputError(fmt::format("{}: cannot open design file", path.string()));
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  DesignParams p = design_from_toml_text(text, path.string());
  if (p.name.empty()) p.name = path.stem().string();
  return p;
}

Design load_design(const std::filesystem::path& path) {
  return in_file(path.string(), [&] { return build_design(load_design_params(path)); });
}

Region texture_region(const DesignParams& p, const ChuteSurface& s) {
  const auto& tx = p.texture;
  Region r;
  const double hb = s.half_bottom();
  double hw = tx.width_m > 0 ? 0.5 * tx.width_m : hb;
  require(hw <= hb + 1e-12, "texture.width_mm", tx.width_m * 1e3,
          fmt::format("rule: <= bottom width ({:g} mm)", 2e3 * hb));
  r.w0 = -hw;
  r.w1 = hw;
  if (s.is_flat()) {
    if (s.is_disk()) {
      const double q = s.params().disk_radius_m / std::sqrt(2.0);
      r.s0 = -q, r.s1 = q;
      r.w0 = std::max(r.w0, -q), r.w1 = std::min(r.w1, q);
    } else {
      r.s0 = s.s_min(), r.s1 = s.s_max();
    }
    if (tx.region == "custom") r.s0 = tx.s_start_m, r.s1 = tx.s_end_m;
    return r;
  }
  std::string reg = tx.region;
  if (reg == "default") reg = tx.model == TextureModel::erosive ? "impact" : "arc";
  auto span = [&](Zone z, bool last) {
    bool found = false;
    for (const auto& zs : s.zones())
      if (zs.zone == z && (!found || last)) r.s0 = zs.s_begin, r.s1 = zs.s_end, found = true;
    require(found, "texture.region", reg, "rule: the chute has no such zone");
  };
  if (reg == "arc") r.s0 = 0, r.s1 = s.arc_length();
  else if (reg == "impact") span(Zone::impact, false);
  else if (reg == "curved") span(Zone::curved, true);
  else if (reg == "outlet") span(Zone::outlet, false);
  else if (reg == "bottom") r.s0 = s.s_min(), r.s1 = s.s_max();
  else if (reg == "custom") r.s0 = tx.s_start_m, r.s1 = tx.s_end_m;
  else
    throw bad_value("texture.region", reg, "rule: one of default, arc, impact, curved, outlet, bottom, custom");
  require(r.s0 >= s.s_min() - 1e-12 && r.s1 <= s.s_max() + 1e-12 && r.s1 > r.s0, "texture.region", reg,
          fmt::format("rule: s range {:g} .. {:g} mm must lie in the chute (0 .. {:g} mm)", r.s0 * 1e3, r.s1 * 1e3,
                      s.s_max() * 1e3));
  return r;
}

Design build_design(const DesignParams& p, const Region* region_override) {
  require(std::isfinite(p.mesh.max_edge_m) && p.mesh.max_edge_m > 0, "mesh.max_edge_mm", p.mesh.max_edge_m * 1e3,
          "rule: must be > 0");
  require(std::isfinite(p.mesh.chord_error_m) && p.mesh.chord_error_m > 0, "mesh.chord_error_mm",
          p.mesh.chord_error_m * 1e3, "rule: must be > 0");
  Design d;
  d.params = p;
  d.surface = ChuteSurface(p.chute);
  validate(p.texture);
  if (p.texture.model != TextureModel::none) {
    const Region r = region_override ? *region_override : texture_region(p, d.surface);
    d.texture = layout_texture(p.texture, r);
  }
  return d;
}

namespace {
std::string toml_escape(const std::string& in) {
  std::string o;
  for (char ch : in) {
    if (ch == '"' || ch == '\\') o.push_back('\\');
    if (ch == '\n') {
      o += "\\n";
      continue;
    }
    o.push_back(ch);
  }
  return o;
}
}  // namespace

std::string design_to_toml(const DesignParams& p) {
  std::string o;
  auto out = std::back_inserter(o);
  const auto& c = p.chute;
  fmt::format_to(out, "name = \"{}\"\ndescription = \"{}\"\n\n[chute]\nkind = \"{}\"\nthickness_mm = {:.12g}\n", toml_escape(p.name),
                 toml_escape(p.description), to_string(c.kind), c.thickness_m * 1e3);
  if (c.kind == ChuteKind::plate)
    fmt::format_to(out, "length_mm = {:.12g}\nwidth_mm = {:.12g}\n", c.length_m * 1e3, c.width_m * 1e3);
  else if (c.kind == ChuteKind::disk)
    fmt::format_to(out, "disk_radius_mm = {:.12g}\n", c.disk_radius_m * 1e3);
  else
    fmt::format_to(out,
                   "radius_mm = {:.12g}\narc_start_deg = {:.12g}\narc_end_deg = {:.12g}\nimpact_start_deg = {:.12g}\n"
                   "impact_end_deg = {:.12g}\noutlet_length_mm = {:.12g}\nbottom_width_mm = {:.12g}\nside_angle_deg = {:.12g}\n"
                   "side_height_mm = {:.12g}\n",
                   c.radius_m * 1e3, c.arc_start_deg, c.arc_end_deg, c.impact_start_deg, c.impact_end_deg,
                   c.outlet_length_m * 1e3, c.bottom_width_m * 1e3, c.side_angle_deg, c.side_height_m * 1e3);
  const auto& t = p.texture;
  fmt::format_to(out, "\n[texture]\nmodel = \"{}\"\n", to_string(t.model));
  if (t.model == TextureModel::abrasive) {
    const auto& a = t.abrasive;
    fmt::format_to(out, "a0 = {:.12g}\nb0 = {:.12g}\nc0 = {:.12g}\nd0 = {:.12g}\nheight_mm = {:.12g}\nangle_deg = {:.12g}\nstaggered = {}\n",
                   a.a0_m * 1e3, a.b0_m * 1e3, a.c0_m * 1e3, a.d0_m * 1e3, a.height_m * 1e3, a.angle_deg,
                   a.staggered);
  } else if (t.model == TextureModel::erosive) {
    const auto& e = t.erosive;
    fmt::format_to(out,
                   "e0 = {:.12g}\nf0 = {:.12g}\ng0 = {:.12g}\nh0 = {:.12g}\ni0 = {:.12g}\nj0 = {:.12g}\nspike_shape = \"{}\"\n"
                   "spike_height_mm = {:.12g}\nridge_angle_deg = {:.12g}\n",
                   e.e0_m * 1e3, e.f0_m * 1e3, e.g0_m * 1e3, e.h0_m * 1e3, e.i0_m * 1e3, e.j0_m * 1e3,
                   e.spike_shape == ErosiveParams::SpikeShape::cone ? "cone" : "dome", e.spike_height_m * 1e3,
                   e.ridge_angle_deg);
  }
  if (t.model != TextureModel::none)
    fmt::format_to(out,
                   "region = \"{}\"\ns_start_mm = {:.12g}\ns_end_mm = {:.12g}\nwidth_mm = {:.12g}\nmargin_mm = {:.12g}\n"
                   "enforce_rules = {}\nallow_overlap = {}\nd50_mm = {:.12g}\n",
                   t.region, t.s_start_m * 1e3, t.s_end_m * 1e3, t.width_m * 1e3, t.margin_m * 1e3, t.enforce_rules,
                   t.allow_overlap, t.d50_m * 1e3);
  if (t.model != TextureModel::none && !t.material.empty()) fmt::format_to(out, "material = \"{}\"\n", t.material);
  fmt::format_to(out, "\n[mesh]\nmax_edge_mm = {:.12g}\nchord_error_mm = {:.12g}\n", p.mesh.max_edge_m * 1e3,
                 p.mesh.chord_error_m * 1e3);
  return o;
}

const std::vector<std::string>& parameter_names() {
  static const std::vector<std::string> n{"a0", "b0", "c0", "d0", "e0", "f0", "g0", "h0", "i0", "j0",
                                          "height", "spike_height", "angle", "ridge_angle", "max_edge",
                                          "chord_error", "d50"};
  return n;
}

namespace {
double* parameter_slot(DesignParams& p, std::string_view name, double& scale) {
  auto& a = p.texture.abrasive;
  auto& e = p.texture.erosive;
  scale = 1e-3;
  const std::map<std::string_view, double*> mm{{"a0", &a.a0_m},        {"b0", &a.b0_m},
                                               {"c0", &a.c0_m},        {"d0", &a.d0_m},
                                               {"e0", &e.e0_m},        {"f0", &e.f0_m},
                                               {"g0", &e.g0_m},        {"h0", &e.h0_m},
                                               {"i0", &e.i0_m},        {"j0", &e.j0_m},
                                               {"height", &a.height_m}, {"spike_height", &e.spike_height_m},
                                               {"max_edge", &p.mesh.max_edge_m}, {"chord_error", &p.mesh.chord_error_m},
                                               {"d50", &p.texture.d50_m}};
  if (auto it = mm.find(name); it != mm.end()) return it->second;
  scale = 1.0;
  if (name == "angle") return &a.angle_deg;
  if (name == "ridge_angle") return &e.ridge_angle_deg;
  std::string known;
  for (const auto& n : parameter_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError(fmt::format("parameter '{}': unknown (known: {})", name, known));
}
}  // namespace

void set_parameter(DesignParams& p, std::string_view name, double value) {
  double scale;
  double* slot = parameter_slot(p, name, scale);
  require(std::isfinite(value), std::string(name), value, "rule: must be finite");
  *slot = value * scale;
}

double get_parameter(const DesignParams& p, std::string_view name) {
  double scale;
  double* slot = parameter_slot(const_cast<DesignParams&>(p), name, scale);
  return *slot / scale;
}

}  // namespace bionicwear::design
