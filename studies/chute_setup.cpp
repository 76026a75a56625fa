#include "studies/chute_setup.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <string>

#include <fmt/format.h>

#include "dem/contact/material.hpp"
#include "dem/contact/timestep.hpp"
#include "dem/walls/wall.hpp"
#include "mesher/mesher.hpp"
#include "util/error.hpp"

namespace bionicwear::studies {

using dem::Vec3;

namespace {

Vec3 v3(const design::Vec3& a) { return {a[0], a[1], a[2]}; }

/// Wall meshes by (design, options), so that every evaluation of one design
/// in a process runs on the identical wall.  CGAL's constrained Delaunay
/// triangulation resolves the many cocircular lattice/ring points in an
/// order that depends on memory addresses: two meshes of the same design in
/// one process could differ in some diagonals (same vertices), which moved
/// the wear by ~2 % (see docs/studies.md, "Known limits").
mesher::WallMesh cached_wall_mesh(const design::Design& d, const mesher::MeshOptions& mo) {
  static std::mutex mu;
  static std::map<std::string, mesher::WallMesh> cache;
  const std::string key = design::design_to_toml(d.params) +
                          fmt::format("|{}|{}|{}|{}|{}", mo.max_edge_m, mo.slice_width_m, mo.include_sides,
                                      mo.chord_error_m, mo.thesis_like_coarse);
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  if (cache.size() > 32) cache.clear();
  return cache.emplace(key, mesher::build_wall_mesh(d, mo)).first->second;
}

/// Where the inlet box sits, its axes in the x-z plane and the particles'
/// start velocity.
struct InletBox {
  Vec3 centre, along, across, velocity;
};

InletBox ballistic_box(const OperatingPoint& op, const Vec3& p_hit, const Vec3& n_hit, const dem::SimParams& sp,
                       double rmax) {
  const Vec3 v_in = Vec3{op.inlet_vx_m_s, 0, op.inlet_vz_m_s};
  const Vec3 along = dem::normalized(v_in);
  // Box centre: upstream of the contact point along the stream, far enough
  // that the box clears the wall (distance along the stream to the wall
  // from any point of the box >= 2 rmax).
  const double vn = std::abs(dem::dot(along, n_hit));
  const double half_depth = 0.5 * op.factory_depth_m;
  const double tan_term = std::sqrt(std::max(0.0, 1 - vn * vn)) / std::max(vn, 1e-3);
  const double clear = 2 * rmax + half_depth * tan_term + 0.5 * op.factory_height_m;
  // The thesis's inlet velocity is the stream's velocity where it reaches
  // the chute (S3: the 1.45 m drop from the belt), so the box sits on the
  // ballistic path that arrives at the contact point with it: a time tau =
  // clear / |v_in| upstream, the particles start with v_in - g tau.
  const double tau = clear / dem::norm(v_in);
  InletBox b;
  b.velocity = v_in - sp.gravity * tau;
  b.centre = p_hit + n_hit * rmax - v_in * tau + sp.gravity * (0.5 * tau * tau);
  b.along = dem::normalized(b.velocity);
  b.across = dem::normalized(dem::cross(b.along, Vec3{0, 1, 0}));
  return b;
}

InletBox on_bottom_box(const OperatingPoint& op, const ChuteGeometry& g, double s_hit, double rmax) {
  // On the bottom: the box's length along the bottom ends at first
  // contact, its depth stands off the bottom; it is straight, so it is
  // lifted by the most the wall mesh (texture included) rises above its
  // centre's tangent plane under it (on a smooth arc the sagitta, L^2/8R)
  // plus a tenth of the smallest radius.
  const design::ChuteSurface& surf = g.surface();
  const double s_c = s_hit - 0.5 * op.factory_height_m;
  if (s_c - 0.5 * op.factory_height_m < surf.s_min())
    throw bad_value("operating.factory_height_mm", op.factory_height_m * 1e3,
                    fmt::format("with inlet = on_bottom the box must lie on the bottom above first contact: "
                                "{:.0f} mm of bottom there",
                                (s_hit - surf.s_min()) * 1e3));
  const design::Frame fc = surf.centreline(s_c);
  InletBox b;
  b.along = v3(fc.t);
  b.across = v3(fc.n);
  double lift = 0;
  for (const auto& v : g.mesh.vertices) {
    const Vec3 d = Vec3{v[0], v[1], v[2]} - v3(fc.point);
    if (std::abs(dem::dot(d, b.along)) <= 0.5 * op.factory_height_m + rmax && std::abs(d[1]) <= 0.5 * g.width_m &&
        std::abs(dem::dot(d, b.across)) < 0.05)
      lift = std::max(lift, dem::dot(d, b.across));
  }
  const double rmin = *std::min_element(op.radii_m.begin(), op.radii_m.end());
  b.centre = v3(fc.point) + b.across * (lift + 0.1 * rmin + 0.5 * op.factory_depth_m);
  const Vec3 v_in = Vec3{op.inlet_vx_m_s, 0, op.inlet_vz_m_s};
  b.velocity = b.along * dem::norm(v_in);
  return b;
}

}  // namespace

ChuteGeometry chute_geometry(const design::DesignParams& params, const FidelitySettings& fid, const WarmStart* warm) {
  ChuteGeometry g;
  g.slice = fid.slice_width_m > 0;
  mesher::MeshOptions mo;
  mo.max_edge_m = fid.max_edge_m;
  mo.chord_error_m = fid.chord_error_m;
  mo.thesis_like_coarse = fid.thesis_like_coarse;
  if (g.slice) {
    mo.slice_width_m = fid.slice_width_m;
    mo.include_sides = false;
  }
  // build_design lays the texture over the default region; for slices the
  // mesher re-lays it periodically in the strip.
  g.design = design::build_design(params);
  g.mesh = warm && warm->wall ? *warm->wall : cached_wall_mesh(g.design, mo);
  const double bottom = g.surface().params().bottom_width_m;
  g.width_m = g.slice ? fid.slice_width_m : bottom;
  g.scale_to_full = g.slice ? bottom / fid.slice_width_m : 1.0;
  return g;
}

dem::SystemSetup chute_system(const OperatingPoint& op, const FidelitySettings& fid, const ChuteGeometry& g,
                              std::uint64_t seed, const WarmStart* warm, ChuteMaterials* mats) {
  dem::SystemSetup s;
  dem::Material ore{"iron_ore", op.ore_density, op.ore_shear_pa * fid.stiffness_scale, op.ore_poisson, 0, 0, 0};
  dem::Material steel{"mild_steel", op.steel_density, op.steel_shear_pa * fid.stiffness_scale, op.steel_poisson,
                      op.alpha_m2_n, op.eps_c_j_kg, op.eps_d_j_kg};
  mats->ore = s.materials.add(ore);
  mats->steel = s.materials.add(steel);
  s.materials.set_pair(mats->ore, mats->ore, {op.e_pp, op.mu_pp, op.mur_pp});
  s.materials.set_pair(mats->ore, mats->steel, {op.e_pw, op.mu_pw, op.mur_pw});
  s.materials.set_pair(mats->steel, mats->steel, {0.5, 0.5, 0.0});
  s.materials.finalize();

  dem::SimParams& sp = s.params;
  sp.gravity = {0, 0, -9.81};
  const double rmin = *std::min_element(op.radii_m.begin(), op.radii_m.end());
  const double t_r = dem::rayleigh_step(rmin, op.ore_density, ore.shear_modulus_pa, op.ore_poisson);
  sp.dt = case_time_step(op.scenario, fid);
  dem::check_time_step(sp.dt, t_r, false, "fidelity.dt_s");
  // Verlet skin for a fast stream.  The lists decide only which pairs and
  // triangles are tested (results do not depend on them, docs/dem.md), so
  // the skin is a speed setting: 0.3 r_max (1.2 mm) measured 1-6 % (S3)
  // and 2 % (S4) faster than 0.4 r_max, 0.6 / 0.8 r_max 7 / 25 % slower
  // (fast cases: the rebuilds saved do not pay for the longer lists;
  // docs/benchmarks.md).
  const double rmax = *std::max_element(op.radii_m.begin(), op.radii_m.end());
  sp.skin = fid.skin_m > 0 ? fid.skin_m : 0.3 * rmax;
  // The wall candidates' skin: 0.5-1x the pair skin measured alike, 2 / 3 /
  // 4x 9 / 23 / 46 % slower (more candidates to test each step).
  sp.wall_skin = fid.wall_skin_m > 0 ? fid.wall_skin_m : sp.skin;
  if (g.slice) {
    sp.periodic_axis = 1;
    sp.periodic_lo = -0.5 * g.width_m;
    sp.periodic_hi = 0.5 * g.width_m;
  }
  s.seed = seed;
  s.walls.push_back(dem::Wall("bottom", g.mesh, mats->steel));
  if (warm && warm->particles)
    for (const auto& p : *warm->particles) {
      dem::ParticleInit pi;
      pi.position = {p.x[0], p.x[1], p.x[2]};
      pi.velocity = {p.v[0], p.v[1], p.v[2]};
      pi.omega = {p.w[0], p.w[1], p.w[2]};
      pi.radius = p.r;
      pi.material = mats->ore;
      s.particles.push_back(pi);
    }
  const design::Frame fe = g.surface().centreline(g.surface().s_max());
  s.sensors.push_back({"outlet", v3(fe.point), v3(fe.t)});
  return s;
}

dem::FactorySetup inlet_factory(const OperatingPoint& op, const ChuteGeometry& g, const dem::SimParams& sp,
                                double feed_rate_kg_s, int material, std::uint64_t seed) {
  const double rmax = *std::max_element(op.radii_m.begin(), op.radii_m.end());
  const double s_hit = g.surface().s_at_angle(op.first_contact_deg);
  const design::Frame fh = g.surface().centreline(s_hit);
  const InletBox b = op.inlet == Inlet::ballistic ? ballistic_box(op, v3(fh.point), v3(fh.n), sp, rmax)
                                                  : on_bottom_box(op, g, s_hit, rmax);
  // Rate-driven box factory (thesis Sec. 6.3.1: a box 0.1 m high across the
  // chute width just above first contact): every feed interval it inserts
  // the mass due at random positions in the box, with the inlet velocity.
  dem::FactorySetup f;
  f.rules = dem::InsertionRules::stream();
  f.box.centre = b.centre;
  f.box.axes = {b.along, b.across, Vec3{0, 1, 0}};
  f.box.size = {op.factory_height_m, op.factory_depth_m, g.width_m};
  f.material = material;
  f.velocity = b.velocity;
  f.mass_rate = feed_rate_kg_s;
  f.radii = op.radii_m;
  f.mass_fractions = op.mass_fractions;
  f.own_seed = seed ^ 0x9e3779b97f4a7c15ULL;
  return f;
}

std::vector<dem::SinkRule> chute_sinks(const ChuteGeometry& g, double rmax) {
  const design::Frame fe = g.surface().centreline(g.surface().s_max());
  double zmin = 1e300;
  for (const auto& v : g.mesh.vertices) zmin = std::min(zmin, v[2]);
  dem::SinkRule outlet;
  outlet.kind = dem::SinkRule::Kind::beyond_plane;
  outlet.point = v3(fe.point);
  outlet.normal = v3(fe.t);
  outlet.offset = 2 * rmax;
  dem::SinkRule below;
  below.kind = dem::SinkRule::Kind::below;
  below.height = zmin - 0.2;
  return {outlet, below};
}

std::vector<int> report_zones(const ChuteGeometry& g) {
  const auto& zn = design::zone_names();
  const size_t nt = g.mesh.num_triangles();
  std::vector<int> tri_zone(nt, 0);
  for (size_t t = 0; t < nt; ++t) {
    int z = g.mesh.zone.empty() ? 0 : g.mesh.zone[t];
    if (zn[static_cast<size_t>(z)] == "texture" && !g.mesh.surface_coords.empty())
      z = static_cast<int>(g.surface().zone_at(triangle_sw(g.mesh, t)[0], 0.0));
    tri_zone[t] = z;
  }
  return tri_zone;
}

void SpeedProbe::sample(const dem::System& sys) {
  for (size_t i = 0; i < sys.size(); ++i) {
    const Vec3 d = sys.position(i) - p;
    const double h = dem::dot(d, n);
    if (std::abs(dem::dot(d, t)) < 0.005 && h > -0.01 && h < 0.15) {
      mv += sys.mass(i) * dem::dot(sys.velocity(i), t);
      m += sys.mass(i);
    }
  }
}

std::vector<SpeedProbe> curved_zone_probes(const design::ChuteSurface& surf) {
  std::vector<SpeedProbe> probes;
  for (const auto& zs : surf.zones())
    if (zs.zone == design::Zone::curved)
      for (double sp_s : {zs.s_begin, zs.s_end}) {
        const design::Frame f = surf.centreline(sp_s);
        probes.push_back({v3(f.point), v3(f.t), v3(f.n)});
      }
  return probes;
}

}  // namespace bionicwear::studies
