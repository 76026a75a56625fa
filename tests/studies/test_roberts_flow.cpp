// Roberts' curved-chute flow (thesis Eq. 2.41-2.46, 6.1-6.3) as a DEM
// analytic case: non-rotating spheres sliding along the S3 loading chute's
// arc (the shipped smooth design, meshed as the studies mesh it) obey the
// point-mass equation d(v^2)/dtheta + 2 mu v^2 = 2 g R (cos theta -
// mu sin theta) exactly, and the Archard wear they book on zone 2 is
// alpha m Int [v^2 + g R sin theta] dtheta.  This checks the wall contact,
// the Coulomb cap, the wear booking per triangle and the zone map on a
// curved triangulated surface; the dense stream of the studies differs
// from it by rolling and particle collisions (docs/studies.md).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "dem/core/system.hpp"
#include "analytic/chute_flow.hpp"
#include "design/design.hpp"
#include "mesher/mesher.hpp"

using namespace bionicwear;
namespace fs = std::filesystem;

namespace {
dem::Vec3 v3(const design::Vec3& a) { return {a[0], a[1], a[2]}; }
}  // namespace

TEST(RobertsChuteFlow, SlidingSpheresFollowThePointMassSolution) {
  const design::DesignParams p =
      design::load_design_params(fs::path(BIONICWEAR_SOURCE_DIR) / "studies" / "designs" / "loading_smooth.toml");
  const design::Design d = design::build_design(p);
  const design::ChuteSurface& surf = d.surface;
  mesher::MeshOptions mo;
  mo.slice_width_m = 0.030;
  mo.include_sides = false;
  // 1 mm facets: at the thesis's 6 mm the spheres hop over the facet kinks
  // (the 2.25 um sagitta of a 6 mm chord on R = 2 m is ten times the Hertz
  // overlap), which costs 1.7 % of the exit speed and adds 3.6 % of wear;
  // 2 mm: -1.1 % / +2.4 %; 1 mm: both within 0.01 % (docs/studies.md).
  mo.max_edge_m = 0.001;
  const mesher::WallMesh mesh = mesher::build_wall_mesh(d, mo);

  const double mu = 0.46, alpha = 3.0e-13, r = 0.002, rho = 4865, g = 9.81;
  dem::MaterialTable mats;
  const int ore = mats.add({"ore", rho, 65e9 * 0.01, 0.24});
  dem::Material steel{"steel", 7932, 78e9 * 0.01, 0.30};
  steel.archard_alpha_m2_n = alpha;
  const int st = mats.add(steel);
  mats.set_pair(ore, ore, {0.45, 0.41, 0.0});
  mats.set_pair(ore, st, {0.40, mu, 0.0});
  mats.set_pair(st, st, {0.5, 0.5, 0.0});
  dem::SimParams sp;
  sp.gravity = {0, 0, -g};
  sp.dt = 4e-6;
  sp.periodic_axis = 1;
  sp.periodic_lo = -0.015;
  sp.periodic_hi = 0.015;
  dem::System sys(mats, sp);
  sys.add_wall(dem::Wall("bottom", mesh, st));

  // Three spheres across the slice, released in zone 1 at 30 deg with 4.8
  // m/s along the bottom, pressed lightly onto it.
  const design::Frame f0 = surf.centreline(surf.s_at_angle(30.0));
  for (double w : {-0.010, 0.0, 0.010}) {
    dem::ParticleInit pi;
    pi.radius = r;
    pi.material = ore;
    pi.flags = dem::kNoRotation;
    pi.position = v3(f0.point) + v3(f0.n) * (r * 0.999) + dem::Vec3{0, w, 0};
    pi.velocity = v3(f0.t) * 4.8;
    sys.add_particle(pi);
  }
  const double theta_s = p.chute.impact_end_deg, theta_e = p.chute.arc_end_deg;
  const design::Frame fs_ = surf.centreline(surf.s_at_angle(theta_s));
  const design::Frame fe_ = surf.centreline(surf.s_at_angle(theta_e));
  const size_t n = sys.size();
  std::vector<double> v_in(n, -1), v_out(n, -1);
  int guard = 0;
  while (guard++ < 200000) {
    std::vector<double> before_s(n), before_e(n);
    for (size_t i = 0; i < n; ++i) {
      before_s[i] = dem::dot(sys.position(i) - v3(fs_.point), v3(fs_.t));
      before_e[i] = dem::dot(sys.position(i) - v3(fe_.point), v3(fe_.t));
    }
    sys.step();
    bool done = true;
    for (size_t i = 0; i < n; ++i) {
      const double as = dem::dot(sys.position(i) - v3(fs_.point), v3(fs_.t));
      const double ae = dem::dot(sys.position(i) - v3(fe_.point), v3(fe_.t));
      if (before_s[i] < 0 && as >= 0) v_in[i] = dem::norm(sys.velocity(i));
      if (before_e[i] < 0 && ae >= 0) v_out[i] = dem::norm(sys.velocity(i));
      done &= v_out[i] > 0;
    }
    if (done) break;
  }
  const dem::Wall& wall = sys.walls()[0];
  double zone2 = 0;
  for (size_t t = 0; t < wall.num_triangles(); ++t)
    if (wall.zone(t) == static_cast<int>(design::Zone::curved)) zone2 += wall.wear.archard_m3[t];

  // Point-mass solution from the measured entry speed; the centre runs on
  // the radius R - r.
  const double m = rho * 4.0 / 3.0 * M_PI * r * r * r;
  for (size_t i = 0; i < n; ++i) {
    SCOPED_TRACE(i);
    ASSERT_GT(v_in[i], 0);
    ASSERT_GT(v_out[i], 0);
    analytic::ChuteFlowInputs in;
    in.radius_m = p.chute.radius_m - r;
    in.friction = mu;
    in.entry_speed_m_s = v_in[i];
    in.entry_angle_rad = theta_s * M_PI / 180;
    in.start_angle_rad = theta_s * M_PI / 180;
    in.end_angle_rad = theta_e * M_PI / 180;
    in.mass_flow_kg_s = m;  // one sphere: the "rate" is its wear per pass
    in.wear_coefficient_m2_n = alpha;
    in.gravity_m_s2 = g;
    const analytic::ChuteFlowResult a = analytic::roberts_chute_wear(in);
    EXPECT_NEAR(v_out[i], a.speed_end_m_s, 0.002 * a.speed_end_m_s);
    if (i == 0) {
      // all three spheres slide alike: the zone-2 total is three passes
      EXPECT_NEAR(zone2, 3 * a.wear_rate_m3_s, 0.005 * 3 * a.wear_rate_m3_s);
      // and the entry speeds agree (same physics at every w)
      EXPECT_NEAR(v_in[1], v_in[0], 1e-3 * v_in[0]);
    }
  }
}
