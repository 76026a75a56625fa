// The particle factory never places a particle overlapping one already
// there, across a periodic slice's faces too.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/core/system.hpp"
#include "dem/engine/factory.hpp"

using namespace bionicwear::dem;

TEST(Factory, NoOverlapAcrossThePeriodicFaces) {
  MaterialTable t;
  const int ore = t.add({"ore", 4850, 65e9, 0.24});
  t.set_pair(ore, ore, {0.4, 0.5, 0});
  t.finalize();
  SimParams sp;
  sp.periodic_axis = 1;
  sp.periodic_lo = -0.01;
  sp.periodic_hi = 0.01;
  System sys(t, sp);
  // Particles hugging one periodic face: candidates near the other face meet their images.
  for (double x = -0.018; x <= 0.018; x += 0.003)
    for (double z = -0.018; z <= 0.018; z += 0.003)
      for (double y : {-0.0099}) {
        ParticleInit p;
        p.position = {x, y, z};
        p.radius = 0.0012;
        p.material = ore;
        sys.add_particle(p);
      }
  const size_t before = sys.size();
  FactorySetup f;
  f.rules = InsertionRules::stream();
  f.box.centre = {0, 0, 0};
  f.box.size = {0.04, 0.02, 0.04};  // the full slice across y
  f.material = ore;
  f.count_rate = 4000;
  f.radii = {0.0012};
  f.mass_fractions = {1.0};
  f.own_seed = 7;
  ParticleFactory fac(f);
  fac.feed(sys, 0.1, 0.1);
  ASSERT_GT(sys.size(), before + 20);
  const double period = sp.periodic_hi - sp.periodic_lo;
  for (size_t i = before; i < sys.size(); ++i)
    for (size_t j = 0; j < sys.size(); ++j) {
      if (i == j) continue;
      Vec3 d = sys.position(i) - sys.position(j);
      d.y -= period * std::round(d.y / period);  // minimum image
      EXPECT_GE(norm(d), sys.radius(i) + sys.radius(j) - 1e-12) << i << " overlaps " << j;
    }
}
