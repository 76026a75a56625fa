// Inserting particles (a factory) must not reset the tangential springs of
// existing pair contacts.
#include <omp.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/core/system.hpp"
#include "dem/walls/primitives.hpp"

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

// A factory and a sink list their particles without a rebuild (added
// particles get their pairs from the reference positions, removed ones are
// dropped from the lists).  The lists only decide which pairs and triangles
// are tested, so a stream fed and drained that way must give the state a
// full rebuild at every insertion and removal gives, to the last bit.
namespace {
struct FedStream {
  System sys;
  int64_t inserted = 0, removed = 0, contacts = 0;  // contacts: pair contacts summed over the batches
};
FedStream fed_stream(bool rebuild_each_time, double relist_above = SimParams{}.relist_above,
                     size_t parallel_min = SimParams{}.parallel_min) {
  MaterialTable t;
  const int ore = t.add({"ore", 4850, 65e9 * 0.01, 0.24});
  const int steel = t.add({"steel", 7800, 78e9 * 0.01, 0.3, 1e-12, 1.3e7, 2.8e7});
  t.set_pair(ore, ore, {0.5, 0.5, 0.1});
  t.set_pair(ore, steel, {0.5, 0.5, 0.1});
  t.set_pair(steel, steel, {0.5, 0.5, 0.0});
  t.finalize();
  SimParams sp;
  sp.dt = 2e-6;
  sp.periodic_axis = 1;  // a periodic strip, 20 mm wide
  sp.periodic_lo = -0.01;
  sp.periodic_hi = 0.01;
  sp.reorder_every = 1000;
  sp.relist_above = relist_above;
  sp.parallel_min = parallel_min;
  FedStream f{System(t, sp)};
  System& s = f.sys;
  // A 30 degree incline: the ore slides down it (tan 30 > mu 0.5).
  const double c = std::cos(M_PI / 6), sn = std::sin(M_PI / 6);
  // The incline spans the period exactly (a chute slice's mesh does).
  s.add_wall(Wall("incline", make_plane({-0.01, -0.01, 0}, {0.12 * c, 0, -0.12 * sn}, {0, 0.02, 0}, 4e-3), steel));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int batch = 0; batch < 120; ++batch) {
    // Six particles per batch, placed where they overlap nothing: above
    // the incline's top, moving down the slope, or just above a particle
    // of the stream.
    for (int q = 0, tries = 0; q < 6 && tries < 400; ++tries) {
      ParticleInit p;
      p.material = ore;
      p.radius = u01(rng) < 0.5 ? 1.5e-3 : 2e-3;
      const Vec3 normal{sn, 0, c};
      if (s.size() > 0 && u01(rng) < 0.7) {
        // dropped onto a particle of the stream from 0.1 mm: they touch
        // within ~100 steps, before the next rebuild
        const size_t j = std::min(s.size() - 1, static_cast<size_t>(u01(rng) * static_cast<double>(s.size())));
        p.position = s.position(j) + normal * (s.radius(j) + p.radius + 1e-4);
        if (p.position.y >= 0.01) p.position.y -= 0.02;
        p.velocity = s.velocity(j) - normal * 0.5;
      } else {
        const double along = 0.004 + 0.012 * u01(rng), lift = p.radius + 0.0002 + 0.008 * u01(rng);
        p.position = {along * c + lift * sn, -0.01 + 0.02 * u01(rng), -along * sn + lift * c};
        p.velocity = {1.5 * c, 0, -1.5 * sn - 0.3};
      }
      bool free = true;
      for (size_t i = 0; i < s.size() && free; ++i) {
        Vec3 d = s.position(i) - p.position;
        if (d.y > 0.01) d.y -= 0.02;
        if (d.y < -0.01) d.y += 0.02;
        free = norm(d) > s.radius(i) + p.radius + 1e-4;
      }
      if (!free) continue;
      s.add_particle(p);
      ++f.inserted;
      ++q;
    }
    if (rebuild_each_time) s.force_rebuild();
    s.run_steps(250);
    f.contacts += s.last_totals().pair_contacts;
    // sink: past 60 mm down the slope
    std::vector<char> rm(s.size(), 0);
    bool any = false;
    for (size_t i = 0; i < s.size(); ++i)
      if (s.position(i).x > 0.06 * c) rm[i] = 1, any = true, ++f.removed;
    if (any) {
      s.remove_particles(rm);
      if (rebuild_each_time) s.force_rebuild();
    }
  }
  return f;
}
// Positions, velocities, spins and the wall's wear equal to the last bit.
void expect_same_state(const System& a, const System& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(a.position(i)[k], b.position(i)[k]) << i << "," << k;  // bitwise
      ASSERT_EQ(a.velocity(i)[k], b.velocity(i)[k]) << i << "," << k;
      ASSERT_EQ(a.omega(i)[k], b.omega(i)[k]) << i << "," << k;
    }
  EXPECT_EQ(a.walls()[0].wear.archard_m3, b.walls()[0].wear.archard_m3);
  EXPECT_EQ(a.walls()[0].wear.cutting_j, b.walls()[0].wear.cutting_j);
}
}  // namespace

TEST(History, FeedingAndDrainingWithoutRebuildsChangesNothing) {
  const FedStream a = fed_stream(false);
  const FedStream b = fed_stream(true);
  EXPECT_GT(a.inserted, 500);
  EXPECT_GT(a.removed, 300);
  EXPECT_GT(a.contacts, 1000);  // the dropped particles land on the stream
  EXPECT_GT(a.sys.list_insert_count(), 100);
  EXPECT_LT(a.sys.rebuild_count(), b.sys.rebuild_count())
      << a.sys.rebuild_count() << " vs " << b.sys.rebuild_count() << " rebuilds";
  double wear = 0;
  for (double w : a.sys.walls()[0].wear.archard_m3) wear += w;
  EXPECT_GT(wear, 0.0);
  expect_same_state(a.sys, b.sys);
}

// When the list's bound trips, only the particles that moved more than
// relist_above of it get new references and their pairs found again
// (docs/dem.md "Relisting the movers").  The lists still hold every pair
// that can touch, so the state must be the full rebuilds' to the last bit:
// a mover's pair left out (or one kept from its old reference) shows as a
// missed or late contact.
TEST(History, RelistingTheMoversChangesNothing) {
  const FedStream full = fed_stream(false, 0.0);
  const FedStream part = fed_stream(false, 0.75);
  EXPECT_EQ(full.sys.relist_count(), 0);
  EXPECT_GT(part.sys.relist_count(), 20);
  EXPECT_GT(part.sys.relisted_particles(), 200);
  // fewer full rebuilds, and each relist touched only part of the stream
  EXPECT_LT(part.sys.rebuild_count(), full.sys.rebuild_count())
      << part.sys.rebuild_count() << " vs " << full.sys.rebuild_count() << " rebuilds";
  EXPECT_GT(part.contacts, 1000);
  expect_same_state(part.sys, full.sys);
}

// The same on two threads with the parallel paths on from 16 particles:
// the movers are found and merged on both threads, the wall candidates
// built and the forces summed in shares weighed by cost.  The state must still be the
// one-thread full rebuilds' to the last bit.
TEST(History, RelistingOnTwoThreadsChangesNothing) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const FedStream full = fed_stream(false, 0.0);
  omp_set_num_threads(2);
  const FedStream part = fed_stream(false, 0.75, 16);
  omp_set_num_threads(saved);
  EXPECT_GT(part.sys.relist_count(), 20);
  EXPECT_GT(part.contacts, 1000);
  expect_same_state(part.sys, full.sys);
  EXPECT_EQ(part.sys.last_totals().fn, full.sys.last_totals().fn);
}
