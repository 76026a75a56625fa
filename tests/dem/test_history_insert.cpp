// Inserting particles (a factory) must not reset the tangential springs of
// existing pair contacts.
#include <gtest/gtest.h>

#include "dem/core/system.hpp"

using namespace bionicwear::dem;

namespace {
System sheared_pair(bool insert_far) {
  MaterialTable t;
  const int a = t.add({"ore", 4850, 65e9, 0.24});
  t.set_pair(a, a, {0.5, 0.5, 0.0});
  SimParams sp;
  sp.gravity = {0, 0, 0};
  sp.dt = 1e-7;
  System s(t, sp);
  ParticleInit p;
  p.radius = 2e-3;
  p.position = {0, 0, 0};
  p.flags = kNoRotation;
  s.add_particle(p);
  ParticleInit q = p;  // pressed onto the first and sheared sideways
  q.position = {0, 0, 3.999e-3};
  q.body_force = {0.2, 0, -5.0};
  s.add_particle(q);
  ParticleInit r = p;
  r.body_force = {0, 0, 5.0};
  s.set_body_force(0, r.body_force);
  s.run_steps(3000);
  if (insert_far) {
    ParticleInit far = p;
    far.position = {0.5, 0.5, 0.5};
    s.add_particle(far);
  }
  s.run_steps(3000);
  return s;
}
}  // namespace

TEST(History, InsertingAParticleKeepsPairSprings) {
  const System a = sheared_pair(false);
  const System b = sheared_pair(true);
  // The sheared pair sticks (0.2 N < mu 5 N): its spring holds the shear.
  // With the history dropped at the insertion the relative position jumps.
  for (size_t i = 0; i < 2; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(a.position(i)[k], b.position(i)[k]) << i << "," << k;
}

// The physics must not depend on when the neighbour list is rebuilt: a pair
// that separates in the step of a rebuild must lose its tangential spring
// exactly as it does between rebuilds (a stale spring would come back at
// the next touch).
TEST(History, RebuildCadenceDoesNotChangeTheResult) {
  // A sphere bouncing on a held one, off-centre, under gravity: every
  // bounce separates the pair and touches it again within the skin.
  auto make = [] {
    MaterialTable t;
    const int a = t.add({"ore", 4850, 65e9 * 0.01, 0.24});
    t.set_pair(a, a, {0.5, 0.5, 0.0});
    SimParams sp;
    sp.dt = 2e-6;
    sp.skin = 2e-3;
    System s(t, sp);
    ParticleInit p;
    p.radius = 2e-3;
    p.flags = kLockX | kLockY | kLockZ | kNoRotation;
    p.body_force = {0, 0, 4850 * 4.0 / 3.0 * M_PI * 8e-9 * 9.81};  // holds it against gravity
    s.add_particle(p);
    p = ParticleInit{};
    p.radius = 2e-3;
    p.position = {0.3e-3, 0, 4.1e-3};
    p.velocity = {0.02, 0.01, -0.1};  // ten bounces in 20 000 steps
    s.add_particle(p);
    return s;
  };
  System a = make(), b = make();
  for (int k = 0; k < 20000; ++k) {
    b.force_rebuild();  // rebuild before every step
    a.step();
    b.step();
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(a.position(1)[k], b.position(1)[k]);  // bitwise
    EXPECT_EQ(a.velocity(1)[k], b.velocity(1)[k]);
    EXPECT_EQ(a.omega(1)[k], b.omega(1)[k]);
  }
  EXPECT_GT(b.rebuild_count(), a.rebuild_count() + 1000);
}
