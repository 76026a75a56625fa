// DEM core: contacts, walls, neighbour search, determinism, restart.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <sstream>

#include "dem/contact/registry.hpp"
#include "dem/core/system.hpp"
#include "dem/walls/primitives.hpp"
#include "dem/walls/triangle.hpp"
#include "util/error.hpp"
#include "mesher/wall_mesh.hpp"

using namespace bionicwear::dem;

namespace {
MaterialTable ore_steel(double e = 0.4, double mu = 0.5, double mur = 0.0) {
  MaterialTable t;
  const int a = t.add({"ore", 4850, 65e9, 0.24});
  Material s{"steel", 7932, 78e9, 0.30};
  s.archard_alpha_m2_n = 1e-12;
  const int b = t.add(s);
  t.set_pair(a, a, {e, mu, mur});
  t.set_pair(a, b, {e, mu, mur});
  t.set_pair(b, b, {e, mu, mur});
  return t;
}
/// No gravity, a fine step, and a purely elastic normal contact (no
/// damping, tangential or rolling parts): energy must be conserved.
SimParams elastic_no_gravity() {
  SimParams sp;
  sp.gravity = {0, 0, 0};
  sp.dt = 2e-8;
  sp.model.damping = DampingPart::None;
  sp.model.tangential = TangentialPart::None;
  sp.model.rolling = RollingPart::None;
  return sp;
}
double sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}
}  // namespace

TEST(Contact, RegistryRejectsUnknownPart) {
  EXPECT_THROW(ContactModel::from_names("hooke", "none", "none", "none"), bionicwear::InputError);
  const ContactModel m = ContactModel::from_names("hertz", "none", "none", "none");
  EXPECT_EQ(m.damping, DampingPart::None);
}

TEST(Contact, HertzForceAndStiffness) {
  ContactGeometry g;
  g.n = {0, 0, 1};
  g.overlap = 1e-6;
  g.r_eff = 2e-3;
  g.m_eff = 1e-4;
  ContactCoeffs c;
  c.e_star = 1e11;
  const auto r = NormalHertz::eval(g, c);
  EXPECT_NEAR(r.force, 4.0 / 3.0 * 1e11 * std::sqrt(2e-3) * 1e-9, 1e-9);
  EXPECT_NEAR(r.stiffness, 2 * 1e11 * std::sqrt(2e-3 * 1e-6), 1e-3);
}

TEST(Contact, TangentialForceIsCappedAndOpposesSliding) {
  ContactGeometry g;
  g.n = {0, 0, 1};
  g.overlap = 1e-6;
  g.r_eff = 2e-3;
  g.m_eff = 1e-4;
  g.v_rel = {1, 0, 0};
  ContactCoeffs c;
  c.g_star = 3e10;
  c.mu_s = 0.5;
  Vec3 xi;
  bool sliding = false;
  Vec3 ft;
  for (int k = 0; k < 1000; ++k) ft = TangentialMindlin::eval(xi, g, c, 10.0, 0.5, 1e-6, &sliding);
  EXPECT_TRUE(sliding);
  EXPECT_NEAR(norm(ft), 5.0, 1e-9);
  EXPECT_LT(ft.x, 0);
}

TEST(Energy, FrictionlessElasticImpactsConserveEnergy) {
  SimParams sp = elastic_no_gravity();
  System s(ore_steel(1.0, 0.0), sp);
  s.add_wall(Wall("plane", make_plane({-0.01, -0.01, 0}, {0.02, 0, 0}, {0, 0.02, 0}, 1e-3), 1));
  ParticleInit a;
  a.radius = 2e-3;
  a.position = {0, 0, 2.01e-3};
  a.velocity = {0.5, 0.1, -1.0};
  s.add_particle(a);
  ParticleInit b = a;  // a second sphere hitting the first head-on
  b.position = {-0.0041, 0.0, 0.0081};
  b.velocity = {0.3, 0.0, -1.5};
  b.radius = 1.5e-3;
  s.add_particle(b);
  const double e0 = s.kinetic_energy();
  Vec3 p0 = s.velocity(0) * s.mass(0) + s.velocity(1) * s.mass(1);
  s.run_steps(2000);
  EXPECT_NEAR(s.kinetic_energy() / e0, 1.0, 1e-4);
  (void)p0;
}

TEST(Energy, ParticleParticleElasticCollisionConservesMomentumAndEnergy) {
  SimParams sp;
  sp.gravity = {0, 0, 0};
  sp.dt = 2e-8;
  sp.model.damping = DampingPart::None;
  sp.model.tangential = TangentialPart::None;
  System s(ore_steel(1.0, 0.0), sp);
  ParticleInit a;
  a.radius = 2e-3;
  a.position = {0, 0, 0};
  a.velocity = {1, 0, 0};
  s.add_particle(a);
  ParticleInit b = a;
  b.radius = 1.5e-3;
  b.position = {3.6e-3, 0.2e-3, 0};
  b.velocity = {-1, 0, 0};
  s.add_particle(b);
  const Vec3 p0 = s.velocity(0) * s.mass(0) + s.velocity(1) * s.mass(1);
  const double e0 = s.kinetic_energy();
  s.run_steps(6000);
  const Vec3 p1 = s.velocity(0) * s.mass(0) + s.velocity(1) * s.mass(1);
  EXPECT_NEAR(norm(p1 - p0), 0.0, 1e-12);
  EXPECT_NEAR(s.kinetic_energy() / e0, 1.0, 1e-4);
  EXPECT_GT(norm(s.velocity(0) - s.velocity(1)), 1.9);  // they bounced
}

TEST(Walls, RestingSphereCarriesItsWeight) {
  SimParams sp;
  sp.dt = 1e-6;
  System s(ore_steel(0.4, 0.5), sp);
  s.add_wall(Wall("plane", make_plane({-0.01, -0.01, 0}, {0.02, 0, 0}, {0, 0.02, 0}, 0.7e-3), 1));
  ParticleInit a;
  a.radius = 2e-3;
  a.position = {0.0003, 0.0001, 2.001e-3};
  s.add_particle(a);
  s.run_steps(20000);
  EXPECT_NEAR(s.last_totals().fn / (s.mass(0) * 9.81), 1.0, 1e-4);
  EXPECT_EQ(s.last_totals().wall_contacts, 1);
}

TEST(Walls, RestingOnVertexAndEdgeGivesOneContact) {
  for (Vec3 at : {Vec3{0.0, 0.0, 0}, Vec3{0.0005, 0.0, 0}}) {  // a mesh vertex, a mesh edge
    SimParams sp;
    sp.dt = 1e-6;
    System s(ore_steel(0.4, 0.5), sp);
    s.add_wall(Wall("plane", make_plane({-0.01, -0.01, 0}, {0.02, 0, 0}, {0, 0.02, 0}, 1e-3), 1));
    ParticleInit a;
    a.radius = 2e-3;
    a.position = at + Vec3{0, 0, 2.0e-3};
    s.add_particle(a);
    s.run_steps(20000);
    EXPECT_EQ(s.last_totals().wall_contacts, 1);
    EXPECT_NEAR(s.last_totals().fn / (s.mass(0) * 9.81), 1.0, 1e-4);
  }
}

// A sphere pressed onto a plane that slides under it (particle held in x, y),
// along a mesh line (through vertices and along edges) and obliquely.
TEST(Walls, SlidingAcrossFineMeshGivesConstantForceAndWear) {
  std::vector<double> rates;
  for (double h : {0.25e-3, 0.5e-3, 1e-3}) {
    for (int path = 0; path < 2; ++path) {
      SimParams sp;
      sp.dt = 1e-6;
      System s(ore_steel(0.4, 0.5), sp);
      WallMotion mo;
      mo.velocity_m_s = path == 0 ? Vec3{-0.2, 0, 0} : Vec3{-0.2, -0.073, 0};
      s.add_wall(Wall("plane", make_plane({-0.002, -0.002, 0}, {0.006, 0, 0}, {0, 0.006, 0}, h), 1, mo));
      ParticleInit a;
      a.radius = 2e-3;
      a.flags = kNoRotation | kLockX | kLockY;
      a.body_force = {0, 0, -5.0};
      a.position = {0, 0, 2e-3 - 9.1e-7};
      s.add_particle(a);
      s.run_steps(400);  // settle
      const double w0 = sum(s.walls()[0].wear.archard_m3);
      double fmin = 1e9, fmax = -1e9;
      int contacts_max = 0;
      const int n = 8000;  // 1.6 mm of sliding, several mesh cells
      for (int k = 0; k < n; ++k) {
        s.step();
        fmin = std::min(fmin, s.last_totals().fn);
        fmax = std::max(fmax, s.last_totals().fn);
        contacts_max = std::max<int>(contacts_max, static_cast<int>(s.last_totals().wall_contacts));
      }
      const double fn = 5.0 + s.mass(0) * 9.81;
      EXPECT_EQ(contacts_max, 1) << "h " << h << " path " << path;
      EXPECT_NEAR(fmin / fn, 1.0, 2e-3) << "h " << h << " path " << path;
      EXPECT_NEAR(fmax / fn, 1.0, 2e-3) << "h " << h << " path " << path;
      const double rate = (sum(s.walls()[0].wear.archard_m3) - w0) / (n * sp.dt);
      EXPECT_NEAR(rate / (1e-12 * fn * norm(mo.velocity_m_s)), 1.0, 2e-3) << "h " << h << " path " << path;
      rates.push_back(rate);
    }
  }
}

/// elastic_no_gravity(), periodic along y over [-10, 10] mm, skin 0.5 mm.
SimParams elastic_periodic_y_10mm() {
  SimParams sp = elastic_no_gravity();
  sp.skin = 0.5e-3;
  sp.periodic_axis = 1;
  sp.periodic_lo = -0.010;
  sp.periodic_hi = 0.010;
  return sp;
}

TEST(Walls, FloorAcrossThePeriodicBoundaryPushesOnceNearTheBoundary) {
  // A floor meshed exactly over the period [-10, 10] mm in y.  A sphere
  // pressed into it near the upper boundary also sees, from its image, the
  // floor's lower boundary edge: that edge is the same physical surface as
  // the face under it and must not push a second time.  (It did: the
  // image's edge contact tilts more than the merge angle, and its contact
  // point was compared with the face's triangle without the period shift,
  // so it was kept -- a second spring that appears with an overlap pumped
  // energy into particles at the boundary.)
  System s(ore_steel(1.0, 0.0), elastic_periodic_y_10mm());
  s.add_wall(Wall("floor", make_plane({-0.010, -0.010, 0}, {0.020, 0, 0}, {0, 0.020, 0}, 2e-3), 1));
  const double r = 1e-3, delta = 0.05 * r;
  for (double y : {0.0, 0.010 - 0.25 * r, -0.010 + 0.25 * r, 0.010 - 0.05 * r, 0.010 - 0.6 * r}) {
    ParticleInit a;
    a.radius = r;
    a.position = {-0.008 + 0.004 * static_cast<double>(s.size()), y, r - delta};
    s.add_particle(a);
  }
  s.step();
  const double f_ref = s.force(0).z;
  ASSERT_GT(f_ref, 0);
  for (size_t i = 1; i < s.size(); ++i) {
    EXPECT_NEAR(s.force(i).z / f_ref, 1.0, 1e-6) << "particle at y = " << s.position(i).y;
    EXPECT_NEAR(s.force(i).y / f_ref, 0.0, 1e-6) << "particle at y = " << s.position(i).y;
    EXPECT_EQ(s.wall_contacts(i), 1) << "particle at y = " << s.position(i).y;
  }
}

TEST(Walls, ParticleStraddlingThePeriodicBoundaryMeetsTheWallOnTheFarSide) {
  // Periodic along y over [-10, 10] mm; a plate (normal -y) stands 0.5 mm
  // inside the lower boundary.  A 1 mm sphere moves +y towards the upper
  // boundary: through the boundary it meets the plate's face, and must
  // rebound elastically before its centre wraps.  Without wall images it
  // met the plate only after wrapping, 0.5 mm deep (0.5 r: a blow-up).
  System s(ore_steel(1.0, 0.0), elastic_periodic_y_10mm());
  // x in [-5, 5] mm, z in [-5, 5] mm at y = -9.5 mm; u x v = x x z = -y.
  s.add_wall(Wall("plate", make_plane({-0.005, -0.0095, -0.005}, {0.01, 0, 0}, {0, 0, 0.01}, 1e-3), 1));
  ParticleInit a;
  a.radius = 1e-3;
  a.position = {0, 0.0090, 0};  // the face is 1.5 mm away through the boundary
  a.velocity = {0, 1.0, 0};
  s.add_particle(a);
  const double e0 = s.kinetic_energy();
  double ymax = -1;
  for (int k = 0; k < 10000; ++k) {  // 2 ms: approach 0.5 mm, contact, rebound
    s.run_steps(10);
    ymax = std::max(ymax, s.position(0).y);
  }
  EXPECT_LT(s.velocity(0).y, -0.99);  // rebounded
  EXPECT_NEAR(s.kinetic_energy() / e0, 1.0, 1e-3);
  EXPECT_LT(ymax, 0.010);  // it never wrapped
  EXPECT_GT(ymax, 0.0095);  // it reached the face through the boundary
  EXPECT_LT(ymax, 0.0095 + 0.05e-3);  // with a Hertz overlap (~0.01 mm), not 0.5 mm
}

TEST(Walls, SphereInAPocketOfEightFacesGainsNoEnergy) {
  // A sphere fits snugly in a closed pocket of 8 planes (a ring of 6
  // inclined sides, floor, lid), frictionless and undamped, and rattles in
  // it: all 8 contacts come and go together.  Starting with no overlap, its
  // speed can never exceed the initial one.  With 4 wall contacts kept per
  // particle the dropped ones returned deeper each time and pumped energy
  // in (an S4 group-2 particle reached 74 m/s).
  SimParams sp = elastic_no_gravity();
  System s(ore_steel(1.0, 0.0), sp);
  const double r = 1e-3, side = 1.2e-3;
  auto face = [&](const Vec3& n) {  // plane tangent to the sphere, normal n towards the centre
    Vec3 u = norm2(cross(n, Vec3{0, 0, 1})) > 1e-12 ? normalized(cross(n, Vec3{0, 0, 1})) : Vec3{1, 0, 0};
    const Vec3 v = cross(n, u);
    const Vec3 p = n * (-r);
    s.add_wall(Wall("f", make_plane(p - (u + v) * (0.5 * side), u * side, v * side, side), 1));
  };
  const double a = 50 * M_PI / 180;
  for (int k = 0; k < 6; ++k) {
    const double phi = k * M_PI / 3;
    face({-std::sin(a) * std::cos(phi), -std::sin(a) * std::sin(phi), std::cos(a)});
  }
  face({0, 0, 1});
  face({0, 0, -1});
  ParticleInit p;
  p.radius = r;
  p.velocity = {0.05, 0.03, 0.02};
  s.add_particle(p);
  const double v0 = norm(p.velocity);
  double vmax = 0;
  for (int k = 0; k < 2000; ++k) {
    s.run_steps(10);
    vmax = std::max(vmax, norm(s.velocity(0)));
  }
  EXPECT_LT(vmax, v0 * (1 + 1e-3));
  EXPECT_LT(norm(s.position(0)), 0.2 * r);  // still in the pocket
}

TEST(Walls, ConcaveGrooveGivesTwoContacts) {
  // 90-degree V groove: the sphere rests on both flanks, each carrying m g / sqrt(2).
  SimParams sp;
  sp.dt = 1e-6;
  System s(ore_steel(0.3, 0.0), sp);
  bionicwear::mesher::WallMesh a = make_plane({0, -0.01, 0}, {0.01, 0, 0.01}, {0, 0.02, 0}, 1e-3);  // rises to +x
  bionicwear::mesher::WallMesh b = make_plane({0, -0.01, 0}, {0, 0.02, 0}, {-0.01, 0, 0.01}, 1e-3);  // rises to -x
  s.add_wall(Wall("a", a, 1));
  s.add_wall(Wall("b", b, 1));
  ParticleInit p;
  p.radius = 2e-3;
  p.position = {0, 0.0002, 2e-3 * std::sqrt(2.0) + 1e-6};
  s.add_particle(p);
  s.run_steps(30000);
  EXPECT_EQ(s.last_totals().wall_contacts, 2);
  EXPECT_NEAR(s.last_totals().fn / (s.mass(0) * 9.81 * std::sqrt(2.0)), 1.0, 1e-3);
}

TEST(Walls, ConvexRidgeGivesOneContactAtTheTop) {
  // a roof: two planes meeting at 160 degrees (convex); sphere on the ridge line
  SimParams sp;
  sp.dt = 1e-6;
  System s(ore_steel(0.3, 0.5), sp);
  const double t = std::tan(10 * M_PI / 180);
  s.add_wall(Wall("a", make_plane({0, -0.01, 0}, {0.01, 0, -0.01 * t}, {0, 0.02, 0}, 1e-3), 1));
  s.add_wall(Wall("b", make_plane({0, -0.01, 0}, {0, 0.02, 0}, {-0.01, 0, -0.01 * t}, 1e-3), 1));
  ParticleInit p;
  p.radius = 2e-3;
  p.flags = kLockX | kLockY | kNoRotation;
  p.position = {0, 0.0002, 2e-3};
  s.add_particle(p);
  s.run_steps(20000);
  EXPECT_EQ(s.last_totals().wall_contacts, 1);
  EXPECT_NEAR(s.last_totals().fn / (s.mass(0) * 9.81), 1.0, 1e-3);
}

// --- neighbour search, determinism, restart ----------------------------------

namespace {
System random_cloud(int n, unsigned seed, bool periodic) {
  SimParams sp;
  sp.skin = 0.5e-3;
  if (periodic) {
    sp.periodic_axis = 0;
    sp.periodic_lo = 0;
    sp.periodic_hi = 0.03;
  }
  System s(ore_steel(), sp);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 0.03), r(1e-3, 2.5e-3);
  for (int i = 0; i < n; ++i) {
    ParticleInit p;
    p.radius = r(rng);
    p.position = {u(rng), u(rng), u(rng)};
    s.add_particle(p);
  }
  return s;
}
}  // namespace

TEST(Neighbors, AgreeWithBruteForce) {
  for (bool periodic : {false, true}) {
    System s = random_cloud(800, 7, periodic);
    const auto list = s.neighbor_pairs();
    std::set<std::pair<uint32_t, uint32_t>> a(list.begin(), list.end());
    EXPECT_EQ(a.size(), list.size());
    std::set<std::pair<uint32_t, uint32_t>> b;
    for (uint32_t i = 0; i < s.size(); ++i)
      for (uint32_t j = i + 1; j < s.size(); ++j) {
        Vec3 d = s.position(i) - s.position(j);
        if (periodic) d.x -= 0.03 * std::round(d.x / 0.03);
        const double c = s.radius(i) + s.radius(j) + 0.5e-3;
        if (norm2(d) < c * c) b.insert({i, j});
      }
    EXPECT_EQ(a, b) << "periodic " << periodic;
    EXPECT_GT(b.size(), 100u);
  }
}

TEST(Neighbors, ListStaysCompleteWhileTheParticlesDriftAsAWhole) {
  // A chute stream: the whole cloud drifts at 3 m/s, with relative speeds
  // of a few 0.1 m/s.  Pair distances change by the relative motion only,
  // so the pair list is rebuilt for that; the wall candidates follow the
  // absolute motion.  Every touching pair must be in the list at all times.
  SimParams sp;
  sp.gravity = {0, 0, 0};
  sp.dt = 1e-6;
  sp.skin = 0.5e-3;
  System s(ore_steel(0.5, 0.3), sp);
  s.add_wall(Wall("box", make_box({-0.06, -0.06, -0.06}, {0.06, 0.06, 0.06}, 10e-3, true), 1));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> j(-1, 1);
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b)
      for (int c = 0; c < 8; ++c) {
        ParticleInit p;
        p.radius = (a + b + c) % 2 ? 1.5e-3 : 2e-3;
        p.position = {-0.015 + 4.05e-3 * a, -0.015 + 4.05e-3 * b, -0.015 + 4.05e-3 * c};
        p.velocity = {3.0 + 0.4 * j(rng), 0.4 * j(rng), -0.5 + 0.4 * j(rng)};
        s.add_particle(p);
      }
  int touching_checked = 0;
  for (int k = 0; k < 400; ++k) {
    s.run_steps(10);
    const auto list = s.neighbor_pairs();
    const std::set<std::pair<uint32_t, uint32_t>> in(list.begin(), list.end());
    for (uint32_t i = 0; i < s.size(); ++i)
      for (uint32_t q = i + 1; q < s.size(); ++q) {
        const double c = s.radius(i) + s.radius(q);
        if (norm2(s.position(i) - s.position(q)) >= c * c) continue;
        ++touching_checked;
        EXPECT_TRUE(in.count({i, q})) << "touching pair " << i << "-" << q << " missing after " << (k + 1) * 10
                                      << " steps";
      }
  }
  EXPECT_GT(touching_checked, 100) << touching_checked;
  // 12 mm of drift: >= 24 wall refreshes at a 0.5 mm skin; the bound
  // 2 max |dx| < skin would have rebuilt the pairs every ~70 steps (> 55).
  EXPECT_GE(s.wall_refresh_count(), 24);
  EXPECT_LT(s.rebuild_count(), 25) << s.rebuild_count() << " rebuilds, " << s.wall_refresh_count() << " wall refreshes";
  EXPECT_EQ(s.last_totals().wall_contacts, 0);
}

namespace {
// A small pile: lattice of particles falling into a box, with wear on.
System pile(int nx, double skin = 0, double wall_skin = 0) {
  SimParams sp;
  sp.dt = 2e-6;
  if (skin > 0) sp.skin = skin;
  if (wall_skin > 0) sp.wall_skin = wall_skin;
  sp.parallel_min = 64;
  sp.reorder_every = 100;  // exercise the spatial re-sort
  System s(ore_steel(0.5, 0.5, 0.1), sp);
  const double hi = -0.025 + 4.1e-3 * nx + 0.003;
  s.add_wall(Wall("box", make_box({-0.03, -0.03, 0}, {hi, hi, 0.1}, 5e-3, true), 1));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> j(-2e-4, 2e-4);
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < nx; ++b)
      for (int c = 0; c < 8; ++c) {
        ParticleInit p;
        p.radius = (a + b + c) % 3 == 0 ? 1.5e-3 : 2e-3;
        p.position = {-0.025 + 4.1e-3 * a + 0.2 * j(rng), -0.025 + 4.1e-3 * b + 0.2 * j(rng), 0.0025 + 4.1e-3 * c};
        p.velocity = {j(rng) * 2e3, j(rng) * 2e3, -0.5 + j(rng) * 2e3};
        s.add_particle(p);
      }
  return s;
}
bool same_state(const System& a, const System& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!(a.position(i) == b.position(i)) || !(a.velocity(i) == b.velocity(i)) || !(a.omega(i) == b.omega(i)))
      return false;
  return a.walls()[0].wear.archard_m3 == b.walls()[0].wear.archard_m3 &&
         a.walls()[0].wear.cutting_j == b.walls()[0].wear.cutting_j;
}
}  // namespace

TEST(Determinism, OneAndTwoThreadsGiveIdenticalResults) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  System a = pile(8);  // 512 particles, above the (test) parallel threshold
  a.run_steps(400);
  omp_set_num_threads(2);
  System b = pile(8);
  b.run_steps(400);
  omp_set_num_threads(saved);
  EXPECT_GT(sum(a.walls()[0].wear.archard_m3), 0.0);
  EXPECT_GT(a.last_totals().pair_contacts, 0);
  EXPECT_TRUE(same_state(a, b));
}

TEST(Determinism, WallForceTotalsDoNotDependOnTheThreads) {
  // The step's wall-force totals (the studies' mean forces) are summed in
  // particle order: the same for one and two threads, here with a layer of
  // 900 spheres sliding on a floor (contacts on both threads' particles).
  auto layer = [] {
    SimParams sp;
    sp.dt = 2e-6;
    sp.parallel_min = 64;
    System s(ore_steel(0.5, 0.5, 0.1), sp);
    s.add_wall(Wall("floor", make_plane({-0.1, -0.1, 0}, {0.2, 0, 0}, {0, 0.2, 0}, 5e-3), 1));
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int a = 0; a < 30; ++a)
      for (int b = 0; b < 30; ++b) {
        ParticleInit p;
        p.radius = (a + b) % 2 ? 1.5e-3 : 2e-3;
        p.position = {-0.09 + 6e-3 * a, -0.09 + 6e-3 * b, p.radius - 1e-6 * (1.5 + u(rng))};
        p.velocity = {0.3 * u(rng), 0.3 * u(rng), 0.05 * u(rng)};
        s.add_particle(p);
      }
    return s;
  };
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  System a = layer();
  a.run_steps(3);
  omp_set_num_threads(2);
  System b = layer();
  b.run_steps(3);
  omp_set_num_threads(saved);
  EXPECT_GT(a.last_totals().wall_contacts, 600);
  EXPECT_EQ(a.last_totals().fn, b.last_totals().fn);
  EXPECT_EQ(a.last_totals().ft, b.last_totals().ft);
}

TEST(Determinism, ResultsDoNotDependOnWhenTheListsAreRebuilt) {
  // The lists only decide which pairs and triangles are tested, so a run
  // that rebuilds them every step must give the same state to the last bit
  // (a pair that separates right at a rebuild must not keep its tangential
  // spring when it meets again).
  System a = pile(5);
  a.run_steps(25000);  // 50 ms: the pile has landed and settles
  System b = pile(5);
  for (int k = 0; k < 25000 / 7; ++k) {  // rebuilt every 7 steps
    b.force_rebuild();
    b.run_steps(7);
  }
  b.run_steps(25000 % 7);
  EXPECT_GE(b.rebuild_count(), 25000 / 7);
  EXPECT_LT(a.rebuild_count(), b.rebuild_count() / 2);
  EXPECT_GT(a.last_totals().pair_contacts, 20);
  EXPECT_GT(sum(a.walls()[0].wear.archard_m3), 0.0);
  EXPECT_TRUE(same_state(a, b));
}

TEST(Determinism, TheSkinIsASpeedSettingOnly) {
  // The skin changes how often the lists are rebuilt and how long they are,
  // never which pairs touch; the spatial re-sort (every 100 steps here) is
  // keyed on the radii, not the skin.  So two skins give the same state,
  // and so do two wall skins.
  System a = pile(5, 0.4e-3);
  a.run_steps(20000);
  System b = pile(5, 1.6e-3);
  b.run_steps(20000);
  System c = pile(5, 0.4e-3, 3e-3);
  c.run_steps(20000);
  EXPECT_LT(a.neighbor_count(), b.neighbor_count());  // the lists differ
  EXPECT_GT(a.last_totals().pair_contacts, 20);
  EXPECT_GT(a.last_totals().wall_contacts, 10);
  EXPECT_TRUE(same_state(a, b));
  EXPECT_TRUE(same_state(a, c));
}

TEST(Restart, CheckpointedRunEqualsUninterrupted) {
  System a = pile(6);
  a.run_steps(3000);
  System b = pile(6);
  b.run_steps(1500);
  std::stringstream ck;
  b.save(ck);
  System c = pile(6);  // same walls and materials; state from the checkpoint
  c.load(ck);
  c.run_steps(1500);
  EXPECT_GT(a.last_totals().pair_contacts, 0);
  EXPECT_TRUE(same_state(a, c));
}

TEST(Blowup, HugeStepIsReportedWithParticleAndTime) {
  SimParams sp;
  sp.dt = 1e-4;
  sp.gravity = {0, 0, 0};
  System s(ore_steel(), sp);
  s.add_wall(Wall("plane", make_plane({-0.01, -0.01, 0}, {0.02, 0, 0}, {0, 0.02, 0}, 1e-3), 1));
  ParticleInit a;
  a.radius = 2e-3;
  a.position = {0, 0, 2.1e-3};
  a.velocity = {0, 0, -5};
  s.add_particle(a);
  try {
    s.run_steps(100);
    FAIL() << "no blow-up detected";
  } catch (const bionicwear::SimulationError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("particle id 0"), std::string::npos) << m;
    EXPECT_NE(m.find("t = "), std::string::npos) << m;
  }
}

TEST(Walls, TriangleQueryAgreesWithBruteForce) {
  // A tilted box of 3 mm triangles; the bins are built for a 5 mm reach, so
  // queries up to 5 mm read one cell and larger ones several.
  Wall w("box", make_box({-0.02, -0.015, -0.01}, {0.02, 0.015, 0.01}, 3e-3, true), 1);
  const double bins_reach = 5e-3;
  w.build_bins(bins_reach);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  std::uniform_real_distribution<double> ur(0.5e-3, 9e-3);
  int hits = 0, multi = 0;
  for (int q = 0; q < 3000; ++q) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    const double reach = ur(rng);
    std::vector<uint32_t> got;
    w.query(p, reach, got);
    std::vector<uint32_t> want;
    for (uint32_t t = 0; t < w.num_triangles(); ++t)
      if (norm2(p - closest_point_on_triangle(p, w.v0(t), w.v1(t), w.v2(t)).point) < reach * reach) want.push_back(t);
    ASSERT_EQ(got, want) << "query " << q << " reach " << reach;
    hits += !want.empty();
    multi += reach > bins_reach && want.size() > 1;
  }
  EXPECT_GT(hits, 300);   // the points near the faces were tested
  EXPECT_GT(multi, 100);  // and the several-cell path with its sort
}
