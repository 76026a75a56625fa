#include "dem/cases/verify.hpp"

#include <cmath>

#include <fmt/format.h>

#include "dem/contact/timestep.hpp"
#include "util/params.hpp"
#include "dem/core/system.hpp"
#include "dem/engine/runner.hpp"
#include "dem/walls/primitives.hpp"
#include "analytic/contact_models.hpp"
#include "util/error.hpp"
#include "util/params.hpp"

namespace bionicwear::dem {

void CaseParams::apply(const std::map<std::string, std::string>& o) {
  for (const auto& [k, v] : o) {
    const double x = parse_number(k, v);
    if (k == "radius_m") radius_m = x;
    else if (k == "density_kg_m3") density_kg_m3 = x;
    else if (k == "shear_modulus_Pa") shear_modulus_pa = x;
    else if (k == "poisson") poisson = x;
    else if (k == "velocity_m_s") velocity_m_s = x;
    else if (k == "angle_deg") angle_deg = x;
    else if (k == "force_N") force_n = x;
    else if (k == "restitution") restitution = x;
    else if (k == "friction") friction = x;
    else if (k == "dt_s") dt_s = x;
    else if (k == "mesh_size_m") mesh_size_m = x;
    else
      throw bad_value(k, v,
                      "unknown --set key; known: radius_m, density_kg_m3, shear_modulus_Pa, poisson, "
                      "velocity_m_s, angle_deg, force_N, restitution, friction, dt_s, mesh_size_m");
  }
  require(radius_m > 0, "radius_m", radius_m, "must be > 0");
  require(density_kg_m3 > 0, "density_kg_m3", density_kg_m3, "must be > 0");
  require(shear_modulus_pa > 0, "shear_modulus_Pa", shear_modulus_pa, "must be > 0");
  require(poisson > -1 && poisson < 0.5, "poisson", poisson, "must lie in (-1, 0.5)");
  require(velocity_m_s > 0, "velocity_m_s", velocity_m_s, "must be > 0");
  require(angle_deg > 0 && angle_deg <= 90, "angle_deg", angle_deg, "must lie in (0, 90]");
  require(force_n >= 0, "force_N", force_n, "must be >= 0");
  require(restitution > 0 && restitution <= 1, "restitution", restitution, "must lie in (0, 1]");
  require(friction >= 0, "friction", friction, "must be >= 0");
  require(dt_s > 0, "dt_s", dt_s, "must be > 0");
  require(mesh_size_m > 0, "mesh_size_m", mesh_size_m, "must be > 0");
}

namespace {
/// Limit: a verification case runs at most 1e8 steps (estimated from dt_s
/// and the case's simulated time before anything is built).
constexpr double kMaxCaseSteps = 1e8;
void check_case_steps(const CaseParams& p, double simulated_s, const char* what) {
  const double steps = simulated_s / p.dt_s;
  require(steps <= kMaxCaseSteps, "dt_s", p.dt_s,
          fmt::format("gives {:.3g} steps for the {} s of the {} case, above the limit of {:.0e} steps", steps,
                      simulated_s, what, kMaxCaseSteps));
}
}  // namespace

CaseParams pin_on_disk_defaults() {
  CaseParams p;
  p.velocity_m_s = 390.8 * M_PI / 180.0 * 0.022;  // 0.1501 m/s at r0 = 22 mm
  p.force_n = 5.0;
  p.restitution = 0.4;
  p.friction = 1.0;
  p.dt_s = 1.5e-6;
  p.mesh_size_m = 1.1e-3;
  p.duration_s = 0.02;
  return p;
}

CaseParams impact_defaults() {
  CaseParams p;
  p.velocity_m_s = 3.0;
  p.angle_deg = 30;
  p.restitution = 0.4;
  p.friction = 0.6;
  p.dt_s = 1e-6;
  p.mesh_size_m = 1.1e-3;
  return p;
}

CaseParams hertz_rebound_defaults() {
  CaseParams p;
  p.velocity_m_s = 1.0;
  p.angle_deg = 90;
  p.restitution = 0.4;
  p.friction = 0.46;
  p.dt_s = 5e-8;
  p.mesh_size_m = 1.1e-3;
  return p;
}

namespace {
MaterialTable two_materials(const CaseParams& p, int* ore, int* steel) {
  MaterialTable t;
  Material a{"ore", p.density_kg_m3, p.shear_modulus_pa, p.poisson};
  Material b{"steel", p.wall_density, p.wall_shear_modulus_pa, p.wall_poisson};
  b.archard_alpha_m2_n = p.alpha_m2_n;
  a.validate("particle");
  b.validate("wall");
  *ore = t.add(a);
  *steel = t.add(b);
  PairParams pp{p.restitution, p.friction, p.rolling};
  t.set_pair(*ore, *steel, pp);
  t.set_pair(*ore, *ore, pp);
  t.finalize();
  return t;
}
}  // namespace

PinOnDiskResult run_pin_on_disk(const CaseParams& p) {
  check_case_steps(p, 3e-4 + p.duration_s, "pin-on-disk");
  int ore, steel;
  SystemSetup setup;
  setup.materials = two_materials(p, &ore, &steel);
  setup.params.gravity = {0, 0, -9.81};
  setup.params.dt = p.dt_s;
  setup.params.model.rolling = RollingPart::None;
  const double r0 = 0.022;
  const double omega = p.velocity_m_s / r0;
  const double half = 0.03;
  WallMotion mo;
  mo.axis = {0, 0, 1};
  mo.omega_rad_s = omega;
  setup.walls.push_back(
      Wall("disk", make_plane({-half, -half, 0}, {2 * half, 0, 0}, {0, 2 * half, 0}, p.mesh_size_m), steel, mo));
  ParticleInit pi;
  pi.radius = p.radius_m;
  pi.material = ore;
  pi.flags = kNoRotation | kLockX | kLockY;  // kinematic holder: horizontal position fixed
  // Start at the static Hertz overlap for F + m g so the transient is short.
  const double m = p.density_kg_m3 * 4.0 / 3.0 * M_PI * std::pow(p.radius_m, 3);
  const double fn = p.force_n + m * 9.81;
  const double estar = setup.materials.coeffs(ore, steel).e_star;
  const double d0 = std::pow(fn / (4.0 / 3.0 * estar * std::sqrt(p.radius_m)), 2.0 / 3.0);
  pi.position = {r0 * std::cos(0.1), r0 * std::sin(0.1), p.radius_m - d0};
  pi.body_force = {0, 0, -p.force_n};
  setup.particles.push_back(pi);
  Runner run(std::move(setup));
  System& sys = run.system();
  PinOnDiskResult res;
  res.rayleigh_step_s = rayleigh_step(p.radius_m, p.density_kg_m3, p.shear_modulus_pa, p.poisson);
  // settle: 3e-4 s or 200 steps
  const int64_t settle = std::max<int64_t>(200, static_cast<int64_t>(3e-4 / p.dt_s));
  sys.run_steps(settle);
  const double w0 = sum_of(sys.walls()[0].wear.archard_m3);
  const int64_t steps = std::max<int64_t>(100, static_cast<int64_t>(p.duration_s / p.dt_s));
  double sf = 0, sf2 = 0;
  LoopHooks hooks;
  hooks.next_chunk = fixed_chunks(1, steps);
  hooks.after_chunk = [&](Runner& r) {
    const double f = r.system().last_totals().fn;
    sf += f;
    sf2 += f * f;
  };
  run.run(hooks);
  const double w1 = sum_of(sys.walls()[0].wear.archard_m3);
  const double T = static_cast<double>(steps) * p.dt_s;
  res.steps = static_cast<int>(settle + steps);
  res.normal_force_n = sf / static_cast<double>(steps);
  res.normal_force_std_n = std::sqrt(std::max(0.0, sf2 / static_cast<double>(steps) - res.normal_force_n * res.normal_force_n));
  res.wear_rate_m3_s = (w1 - w0) / T;
  const double rev_time = 2 * M_PI / omega;
  res.wear_per_revolution_m3 = res.wear_rate_m3_s * rev_time;
  res.sliding_per_revolution_m = 2 * M_PI * r0;
  res.expected_per_revolution_m3 = p.alpha_m2_n * fn * res.sliding_per_revolution_m;
  return res;
}

namespace {
struct ImpactRun {
  ImpactResult r;
  double peak_overlap = 0;
};
ImpactRun impact_run(const CaseParams& p, bool plate_box) {
  check_case_steps(p, 1e-3, plate_box ? "impact" : "hertz-rebound");
  int ore, steel;
  SystemSetup setup;
  setup.materials = two_materials(p, &ore, &steel);
  SimParams& sp = setup.params;
  sp.gravity = {0, 0, 0};
  sp.dt = p.dt_s;
  sp.model.rolling = RollingPart::None;
  if (!p.damping) sp.model.damping = DampingPart::None;
  if (!p.tangential) sp.model.tangential = TangentialPart::None;
  if (plate_box)
    setup.walls.push_back(
        Wall("plate", make_box({-0.0265, -0.024, -0.006}, {0.0265, 0.024, 0}, p.mesh_size_m, false), steel));
  else
    setup.walls.push_back(
        Wall("plate", make_plane({-0.0265, -0.024, 0}, {0.053, 0, 0}, {0, 0.048, 0}, p.mesh_size_m), steel));
  const double b = p.angle_deg * M_PI / 180.0;
  const double gap = std::min(0.2 * p.radius_m, 2 * p.velocity_m_s * std::sin(b) * p.dt_s + 1e-7);
  ParticleInit pi;
  pi.radius = p.radius_m;
  pi.material = ore;
  // aim the first contact near (0.0013, 0.0007) so that it is not on a mesh line
  const double tb = std::tan(b);
  pi.position = {0.0013 - (tb > 1e-12 ? gap / tb : 0.0), 0.0007, p.radius_m + gap};
  pi.velocity = {p.velocity_m_s * std::cos(b), 0, -p.velocity_m_s * std::sin(b)};
  setup.particles.push_back(pi);
  Runner run(std::move(setup));
  System& sys = run.system();
  ImpactRun out;
  const double vn0 = p.velocity_m_s * std::sin(b);
  bool started = false;
  int64_t in_contact = 0;
  double sfn = 0, sft = 0;
  bool ended = false;
  // One step at a time until the particle has left the plate.
  LoopHooks hooks;
  hooks.next_chunk = [&, steps = fixed_chunks(1, static_cast<int64_t>(1e-3 / p.dt_s) + 1000)](const System& s) {
    return ended ? int64_t{0} : steps(s);
  };
  hooks.after_chunk = [&](Runner&) {
    const bool touching = sys.last_totals().wall_contacts > 0;
    if (touching) {
      started = true;
      ++in_contact;
      sfn += sys.last_totals().fn * p.dt_s;
      sft += sys.last_totals().ft * p.dt_s;
      out.peak_overlap = std::max(out.peak_overlap, p.radius_m - sys.position(0).z);
    } else if (started) {
      ended = true;
    }
  };
  run.run(hooks);
  if (!started) throw SimulationError("impact case: the particle never touched the plate");
  ImpactResult& r = out.r;
  const Wall& W = sys.walls()[0];
  r.cutting_energy_j = sum_of(W.wear.cutting_j);
  r.deformation_energy_j = sum_of(W.wear.deformation_j);
  r.contact_time_s = static_cast<double>(in_contact) * p.dt_s;
  r.mean_normal_force_n = sfn / r.contact_time_s;
  r.mean_tangential_force_n = sft / r.contact_time_s;
  const Vec3 v1 = sys.velocity(0);
  r.restitution_measured = v1.z / vn0;
  const double m = sys.mass(0);
  r.impulse_normal_force_n = m * (vn0 + v1.z) / r.contact_time_s;
  r.impulse_tangential_force_n = p.friction * r.impulse_normal_force_n;
  r.rebound_speed_m_s = norm(v1);
  r.rebound_angle_deg = std::atan2(v1.z, v1.x) * 180.0 / M_PI;
  r.spin_rad_s = sys.omega(0).y;
  return out;
}
}  // namespace

ImpactResult run_impact(const CaseParams& p) { return impact_run(p, true).r; }

ReboundResult run_hertz_rebound(const CaseParams& p) {
  CaseParams q = p;
  q.angle_deg = 90;
  const ImpactRun ir = impact_run(q, false);
  ReboundResult r;
  r.restitution_measured = ir.r.restitution_measured;
  r.contact_time_s = ir.r.contact_time_s;
  r.peak_overlap_m = ir.peak_overlap;
  r.mean_normal_force_n = ir.r.mean_normal_force_n;
  // elastic Hertz (Eq. 5.20 and companion), wall of infinite mass
  int ore, steel;
  MaterialTable mats = two_materials(p, &ore, &steel);
  mats.finalize();
  const double es = mats.coeffs(ore, steel).e_star;
  const double m = p.density_kg_m3 * 4.0 / 3.0 * M_PI * std::pow(p.radius_m, 3);
  const double R = p.radius_m, v = p.velocity_m_s;
  const analytic::HertzImpact h = analytic::hertz_impact(m, R, es, v);
  r.contact_time_analytic_s = h.contact_time_s;
  r.peak_overlap_analytic_m = h.max_overlap_m;
  return r;
}

}  // namespace bionicwear::dem
