#pragma once
// System: the DEM state and its time stepping, a thin orchestrator over
// parts with one job each:
//
//  * Particles (particles.hpp): the particle store, structure of arrays;
//  * PairList (pair_list.hpp): cell binning, the half Verlet list with the
//    tangential history beside its entries, the reverse index, insertion
//    and relisting of the movers without a rebuild;
//  * WallContacts (wall_contacts.hpp): wall candidates and, per particle,
//    the resolution of the touching triangles into one physical contact
//    per smooth or convex surface (docs/dem.md, "Wall contacts");
//  * ContactForces (contact_forces.hpp): the pair force loop and the
//    gather per particle in a fixed order (own pairs, reverse pairs, wall
//    contacts), so results do not depend on the thread count or on when
//    the list is rebuilt; the contact law is the ContactModel of
//    dem/contact/registry.hpp;
//  * WearBook (wear_book.hpp): wear booked to the touched triangles in
//    particle order;
//  * the integrator (integrator.hpp): velocity Verlet for translation and
//    rotation (spheres, I = 2/5 m r^2);
//  * PlaneSensors (sensors.hpp), the checkpoint (checkpoint.cpp, binary_io.hpp)
//    and the blow-up check (blowup.hpp), which throws SimulationError
//    naming particle, time and likely cause.
//
// System owns the parts, decides when the lists are rebuilt, relisted or
// refreshed (run_steps), and keeps the indices of all parts in step when
// particles are added, removed or re-sorted.
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <random>
#include <string>
#include <vector>

#include "dem/contact/material.hpp"
#include "dem/contact/registry.hpp"
#include "dem/core/contact_forces.hpp"
#include "dem/core/integrator.hpp"
#include "dem/core/pair_list.hpp"
#include "dem/core/particles.hpp"
#include "dem/core/sensors.hpp"
#include "dem/core/sim_params.hpp"
#include "dem/core/vec3.hpp"
#include "dem/core/wall_contacts.hpp"
#include "dem/core/wear_book.hpp"
#include "dem/walls/wall.hpp"

namespace bionicwear::dem {

class System {
 public:
  System(MaterialTable materials, SimParams params);

  // --- setup ---------------------------------------------------------------
  int add_wall(Wall w);  ///< returns its index
  /// Adds a particle; returns its index.  Ids are assigned in order.
  size_t add_particle(const ParticleInit& p);
  /// Reserves storage for n particles (avoids growth slack in memory use).
  void reserve(size_t n);
  /// Removes the particles whose `remove[k]` is true (stable order).
  void remove_particles(const std::vector<char>& remove);

  // --- stepping ------------------------------------------------------------
  /// Advances `n` steps.  Throws SimulationError on blow-up.
  void run_steps(int64_t n);
  void step() { run_steps(1); }

  // --- state ---------------------------------------------------------------
  size_t size() const { return particles_.size(); }
  double time() const { return time_; }
  int64_t step_count() const { return step_; }
  const SimParams& params() const { return params_; }
  SimParams& mutable_params() { return params_; }
  const MaterialTable& materials() const { return mats_; }
  std::vector<Wall>& walls() { return walls_; }
  const std::vector<Wall>& walls() const { return walls_; }

  const Vec3& position(size_t i) const { return particles_.x[i]; }
  const Vec3& velocity(size_t i) const { return particles_.v[i]; }
  const Vec3& omega(size_t i) const { return particles_.w[i]; }
  const Vec3& force(size_t i) const { return particles_.f[i]; }
  double radius(size_t i) const { return particles_.r[i]; }
  double mass(size_t i) const { return particles_.m[i]; }
  int material(size_t i) const { return particles_.mat[i]; }
  uint64_t id(size_t i) const { return particles_.id[i]; }
  void set_velocity(size_t i, const Vec3& v) { particles_.v[i] = v; }
  void set_position(size_t i, const Vec3& x) { particles_.x[i] = x; force_rebuild(); }
  void set_body_force(size_t i, const Vec3& f) { particles_.bf[i] = f; }
  void set_omega(size_t i, const Vec3& w) { particles_.w[i] = w; }
  /// Force, on the walls, of particle i's wall contacts at the last step.
  const StepTotals& last_totals() const { return totals_; }
  /// Number of wall contacts of particle i at the last step.
  int wall_contacts(size_t i) const { return wall_contacts_.ns[i]; }
  double max_radius() const;
  double kinetic_energy() const;  ///< translational + rotational [J]

  /// Forces a neighbour-list rebuild before the next force evaluation.
  void force_rebuild() { need_rebuild_ = true; }
  /// Neighbour list (half list, i<j) for tests: every pair within r_i + r_j +
  /// skin at the last rebuild, and a particle added since with every particle
  /// within r_i + r_j + skin of it in the reference positions (docs/dem.md).
  std::vector<std::pair<uint32_t, uint32_t>> neighbor_pairs();
  /// Pair-list rebuilds so far (each also refreshes the wall candidates
  /// when a particle could have reached an unlisted triangle, or after the
  /// particles were re-sorted).  Added and removed particles are listed
  /// without a rebuild (list_insert_count()) unless a new particle is
  /// larger than any at the last rebuild.
  int64_t rebuild_count() const { return pairs_.rebuilds; }
  /// Insertions (one per batch of added particles) listed without a rebuild.
  int64_t list_insert_count() const { return pairs_.inserts; }
  /// List updates that relisted part of the particles instead of a rebuild,
  /// and the particles relisted in them.
  int64_t relist_count() const { return pairs_.relists; }
  int64_t relisted_particles() const { return pairs_.relisted; }
  /// Wall-candidate refreshes so far (with or without a pair rebuild).
  int64_t wall_refresh_count() const { return wall_contacts_.refreshes; }
  /// Particle-particle pairs in the current list (for bench statistics).
  size_t neighbor_count() const { return pairs_.nb_j.size(); }
  /// (particle, triangle) wall candidates in the current list.
  size_t wall_candidate_count() const { return wall_contacts_.wc_tri.size(); }

  // --- sensors: planes counting mass crossing along their normal ---------
  int add_plane_sensor(const Vec3& point, const Vec3& normal);
  /// Total mass [kg] that crossed the plane in + normal direction minus
  /// the mass that crossed back.
  double sensor_mass(int k) const { return sensors_.mass(k); }
  int64_t sensor_count(int k) const { return sensors_.crossings(k); }

  // --- checkpoint ----------------------------------------------------------
  void save(std::ostream& out) const;
  void load(std::istream& in);  ///< on a system built with the same walls/materials

  /// Memory used by particle and contact storage, bytes.
  size_t memory_bytes() const;

  std::mt19937_64& rng() { return rng_; }

 private:
  /// Pair list (and, with `walls`, the wall candidates).  `reorder` re-sorts
  /// the particles first, which changes their indices: it needs `walls`.
  void rebuild(bool reorder = false, bool walls = true);
  /// Lists the particles added since the last list build (indices
  /// listed_n .. size()-1) without a rebuild (docs/dem.md "Inserting and
  /// removing without a rebuild"), with `walls` also their wall candidates.
  void list_new_particles(bool walls);
  /// Re-sort: particle k becomes old particle new2old[k], in every part.
  void permute(const std::vector<uint32_t>& new2old);
  /// Forces at the current positions; with `kick` also the second half
  /// kick.  Returns nonzero when a particle was flagged (blow-up).
  int compute_forces(bool kick);
  void check_blowup() const;
  /// Advances the time by one step and moves the walls to it.
  void advance_time(double wall_speed);
  /// Brings the pair list and the wall candidates up to date after a drift
  /// with displacement bounds `b`: rebuilt, relisted or refreshed as the
  /// bounds require (docs/dem.md "Neighbour list").
  void update_lists(const DriftBounds& b, size_t n);

  MaterialTable mats_;
  SimParams params_;
  std::vector<Wall> walls_;
  double time_ = 0;
  int64_t step_ = 0;
  uint64_t next_id_ = 0;
  bool need_rebuild_ = true;
  bool forces_valid_ = false;

  Particles particles_;
  PairList pairs_;
  WallContacts wall_contacts_;
  ContactForces forces_;
  PlaneSensors sensors_;
  StepTotals totals_;
  std::mt19937_64 rng_{12345};
};

}  // namespace bionicwear::dem
