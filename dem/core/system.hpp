#pragma once
// System: the DEM state and its time stepping.
//
//  * particles in structure-of-arrays form (one std::vector per quantity);
//  * velocity Verlet for translation and rotation (spheres, I = 2/5 m r^2);
//  * particle-particle contacts from a half Verlet list (cell list, skin)
//    with the tangential history stored beside the list entries; forces
//    are computed per pair, then gathered per particle in a fixed order
//    (own pairs, then reverse pairs, ascending index), so results do not
//    depend on the thread count or on when the list is rebuilt;
//  * particle-triangle contacts with one physical contact per smooth or
//    convex surface (see docs/dem.md, "Wall contacts"), wear booked to the
//    touched triangles in particle order;
//  * blow-up detection that throws SimulationError naming particle, time
//    and likely cause.
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <random>
#include <string>
#include <vector>

#include "dem/contact/material.hpp"
#include "dem/contact/registry.hpp"
#include "dem/core/vec3.hpp"
#include "dem/walls/wall.hpp"

namespace bionicwear::dem {

/// Per-particle flags.
enum ParticleFlag : uint8_t {
  kNoRotation = 1,  ///< angular velocity kept at zero (pin-on-disk holder)
  kLockX = 2,       ///< velocity component x kept at zero (kinematic holder)
  kLockY = 4,
  kLockZ = 8,
};

struct ParticleInit {
  Vec3 position, velocity, omega, body_force;
  double radius = 0;
  int material = 0;
  uint8_t flags = 0;
};

struct SimParams {
  Vec3 gravity{0, 0, -9.81};
  double dt = 1e-6;                  ///< [s]
  double skin = -1;                  ///< Verlet skin [m]; < 0: 0.4 * max radius
  /// Skin of the wall candidates [m]; < 0: the pair skin.  Static walls and
  /// a fast stream: a larger one saves refreshes at the cost of a few more
  /// candidates per particle (a speed setting only, like the skin).
  double wall_skin = -1;
  ContactModel model;
  int periodic_axis = -1;            ///< -1 none, 0/1/2 = x/y/z
  double periodic_lo = 0, periodic_hi = 0;
  double merge_angle_deg = 10;       ///< wall contacts whose normals differ less are one contact
  double max_overlap_fraction = 0.5; ///< blow-up: overlap > this * radius
  size_t parallel_min = 2048;        ///< below this many particles the step runs on one thread
  int64_t reorder_every = 2000;      ///< steps between spatial re-sorts of the particle arrays (0 = never)
  /// When the pair list's bound is reached, only the particles that moved
  /// more than this fraction of it are relisted (docs/dem.md "Relisting the
  /// movers"); 0 rebuilds the whole list each time.  A speed setting only:
  /// the state is the same to the last bit for any value.
  double relist_above = 0.75;
  double max_speed = 200;            ///< blow-up: |v| above this [m/s]
};

/// One particle's wall contact kept between steps (tangential history).
struct WallSlot {
  Vec3 normal;   ///< lab normal of the contact at the last step
  Vec3 xi;       ///< tangential spring history [m]
  uint32_t tri = 0;
  uint16_t wall = 0;
};
/// Wall contacts kept per particle.  A sphere lodged in a textured pocket
/// (spike facets, ridge face, base) touches 6 distinct faces/edges; with 4
/// the two dropped contacts came and went, and each return found a deeper
/// overlap whose spring energy no work had paid for: a particle lodged for
/// 0.3 s on an S4 group-2 hood was pumped to 74 m/s (docs/dem.md).
constexpr int kMaxWallContacts = 8;

/// A booked wear increment (one triangle's share of one contact-step).
struct WearRecord {
  uint32_t tri;
  uint16_t wall;
  float share;
  double archard, ec, ed, in, it, count;
  double fn, ft;  ///< the contact's normal / tangential force on its first record, 0 on the others
};

/// Per-step totals over all walls (for time series), summed in particle
/// order: the same for any thread count.
struct StepTotals {
  double fn = 0, ft = 0;  ///< sum of normal / tangential force magnitudes on walls [N]
  int64_t wall_contacts = 0;
  int64_t pair_contacts = 0;
};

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
  size_t size() const { return r_.size(); }
  double time() const { return time_; }
  int64_t step_count() const { return step_; }
  const SimParams& params() const { return params_; }
  SimParams& mutable_params() { return params_; }
  const MaterialTable& materials() const { return mats_; }
  std::vector<Wall>& walls() { return walls_; }
  const std::vector<Wall>& walls() const { return walls_; }

  const Vec3& position(size_t i) const { return x_[i]; }
  const Vec3& velocity(size_t i) const { return v_[i]; }
  const Vec3& omega(size_t i) const { return w_[i]; }
  const Vec3& force(size_t i) const { return f_[i]; }
  double radius(size_t i) const { return r_[i]; }
  double mass(size_t i) const { return m_[i]; }
  int material(size_t i) const { return mat_[i]; }
  uint64_t id(size_t i) const { return id_[i]; }
  void set_velocity(size_t i, const Vec3& v) { v_[i] = v; }
  void set_position(size_t i, const Vec3& x) { x_[i] = x; force_rebuild(); }
  void set_body_force(size_t i, const Vec3& f) { bf_[i] = f; }
  void set_omega(size_t i, const Vec3& w) { w_[i] = w; }
  /// Force, on the walls, of particle i's wall contacts at the last step.
  const StepTotals& last_totals() const { return totals_; }
  /// Number of wall contacts of particle i at the last step.
  int wall_contacts(size_t i) const { return ns_[i]; }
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
  int64_t rebuild_count() const { return rebuilds_; }
  /// Insertions (one per batch of added particles) listed without a rebuild.
  int64_t list_insert_count() const { return list_inserts_; }
  /// List updates that relisted part of the particles instead of a rebuild,
  /// and the particles relisted in them.
  int64_t relist_count() const { return relists_; }
  int64_t relisted_particles() const { return relisted_; }
  /// Wall-candidate refreshes so far (with or without a pair rebuild).
  int64_t wall_refresh_count() const { return wall_refreshes_; }
  /// Particle-particle pairs in the current list (for bench statistics).
  size_t neighbor_count() const { return nb_j_.size(); }
  /// (particle, triangle) wall candidates in the current list.
  size_t wall_candidate_count() const { return wc_tri_.size(); }

  // --- sensors: planes counting mass crossing along their normal ---------
  int add_plane_sensor(const Vec3& point, const Vec3& normal);
  /// Total mass [kg] that crossed the plane in + normal direction minus
  /// the mass that crossed back.
  double sensor_mass(int k) const { return static_cast<double>(sensor_fixed_[static_cast<size_t>(k)]) * 1e-15; }
  int64_t sensor_count(int k) const { return sensor_count_[static_cast<size_t>(k)]; }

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
  /// Wall candidates of every particle within r_i + skin (periodic images
  /// included); valid while |x - xw0| + wall travel < skin.
  void refresh_wall_candidates();
  /// Wall candidates of particle i (appended to the three arrays); returns
  /// their number.
  uint32_t wall_candidates_of(size_t i, std::vector<uint32_t>& tmp, std::vector<uint32_t>& tri,
                              std::vector<uint16_t>& wall, std::vector<int8_t>& shift) const;
  /// Lists for the particles added since the last list build (indices
  /// listed_n_ .. size()-1), without a rebuild: their pairs by the reference
  /// positions x0 (docs/dem.md "Inserting and removing without a rebuild"),
  /// with `walls` also their wall candidates.
  void list_new_particles(bool walls);
  /// Relists the particles displaced by more than `limit` from their
  /// reference positions (less the common shift `u` the bound was checked
  /// with): new references x0 = x - u, their pairs found again by reference
  /// distance, the other pairs kept.  Returns false, changing nothing, when
  /// so many moved that a rebuild is cheaper.
  bool relist_movers(const Vec3& u, double limit);
  /// Cell grid of the pair search over `pos` (cells, packed copy).
  void bin_cells(const std::vector<Vec3>& pos, double rmax);
  /// Appends (sorted) the particles j >= jfrom, j != self, within
  /// r + r_j + skin of position xp in the binned positions; returns their number.
  uint32_t scan_cells(const Vec3& xp, double r, double rmax, size_t jfrom, std::vector<uint32_t>& out,
                      size_t self = SIZE_MAX) const;
  double in_period(double x) const;
  int cell_coord(double x, int k) const;
  /// Reverse pair index (rev_start_, rev_k_) from nb_start_ / nb_j_.
  void build_reverse_index();
  void permute(const std::vector<uint32_t>& new2old);
  /// Forces at the current positions; with `kick` also the second half
  /// kick.  Returns nonzero when a particle was flagged (blow-up).
  int compute_forces(bool kick);
  void check_blowup();
  /// Adds particle i's wall contacts to F, T, its wear records to `rec` and
  /// their number to `contacts`.
  void wall_contacts_of(size_t i, std::vector<WearRecord>& rec, int64_t& contacts, Vec3& F, Vec3& T);
  Vec3 min_image(Vec3 d) const;

  MaterialTable mats_;
  SimParams params_;
  std::vector<Wall> walls_;
  double time_ = 0;
  int64_t step_ = 0;
  uint64_t next_id_ = 0;
  bool need_rebuild_ = true;
  bool forces_valid_ = false;
  int64_t rebuilds_ = 0;
  double skin_ = 0;
  double wall_skin_ = 0;
  double bins_reach_ = 0;   ///< reach the wall triangle bins were built for
  double wall_travel_ = 0;  ///< bound of wall displacement since the last wall-candidate refresh
  int64_t wall_refreshes_ = 0;
  int64_t list_inserts_ = 0;  ///< insertions listed without a rebuild
  int64_t relists_ = 0;       ///< partial list updates (relist_movers)
  int64_t relisted_ = 0;      ///< particles relisted in them
  /// Particles 0 .. listed_n_-1 are in the pair list and wall candidates;
  /// those added after (a factory) are listed at the end of the next step.
  size_t listed_n_ = 0;
  double list_rmax_ = 0;  ///< largest radius at the last rebuild (cells, bins, periodic check)
  /// Estimate of the common displacement of the particles since the pair
  /// rebuild (centre of the last step's displacement box).  The pair list
  /// stays valid while 2 max_i |x_i - x0_i - shift_u_| < skin: pair
  /// distances change by relative displacements only, so a stream moving
  /// as a whole needs fewer rebuilds than the bound 2 max |x_i - x0_i|.
  Vec3 shift_u_{};

  // particles (SoA)
  std::vector<Vec3> x_, v_, w_, f_, t_, x0_, bf_;
  std::vector<Vec3> xw0_;  ///< positions at the last wall-candidate refresh
  std::vector<double> r_, m_, inv_m_, inv_i_;
  std::vector<int> mat_;
  std::vector<uint64_t> id_;
  std::vector<uint8_t> flags_;
  // wall contact slots, kMaxWallContacts per particle
  std::vector<WallSlot> slots_;
  std::vector<uint8_t> ns_;
  // neighbour list (CSR, half), history and per-pair results
  std::vector<uint32_t> nb_start_, nb_j_, rev_start_, rev_k_;
  std::vector<Vec3> nb_xi_;
  std::vector<uint8_t> nb_touch_;
  /// Forces and torques of the touching pairs of the current step, packed
  /// in pair order (compute_forces): nb_out_[k] is entry k's slot, valid
  /// only where nb_touch_[k] is set.  Packing keeps the gather's reads in a
  /// small array (a chute touches ~1 in 8 of its listed pairs).
  struct PairOut {
    Vec3 f, ti, tj;  ///< force on i; torques on i and on j
  };
  std::vector<uint32_t> nb_out_;
  /// Touching pairs of each particle at the last step and the blocks'
  /// cost prefixes built from them: a balance hint for the threads' shares
  /// only (stale after a re-sort until the next step; never changes a result).
  std::vector<uint16_t> touch_n_;
  std::vector<double> cost1_, cost2_;
  std::vector<PairOut> out_;                          ///< all threads' slots (several threads)
  std::vector<std::vector<PairOut>> thread_out_;      ///< each thread's slots
  std::vector<std::vector<uint32_t>> thread_out_k_;   ///< the entries they belong to
  std::vector<size_t> out_base_;                     ///< each thread's first slot in out_
  // wall candidate list (CSR)
  std::vector<uint32_t> wc_start_, wc_tri_;
  std::vector<uint16_t> wc_wall_;
  /// Periodic image of each candidate: the triangle was found from the
  /// particle's position at the refresh shifted by wc_shift_ periods along
  /// the periodic axis (0: the particle itself; +-1: it straddles a boundary).
  std::vector<int8_t> wc_shift_;
  /// Periods the particle wrapped by since the refresh (its candidates were
  /// found at x + wrap_ * L): keeps the wall candidates valid across a wrap.
  std::vector<int8_t> wrap_;
  // cell list scratch
  struct CellGrid {
    int dims[3] = {1, 1, 1};
    double h[3] = {1, 1, 1};
    Vec3 lo;
  };
  CellGrid grid_;
  std::vector<uint32_t> cell_start_, cell_items_, cell_of_;
  struct PackedParticle {
    Vec3 x;
    double r;
  };
  std::vector<PackedParticle> packed_;  ///< positions and radii in cell order (rebuild scratch)
  // per-thread wear records
  std::vector<std::vector<WearRecord>> thread_rec_;
  // per-thread neighbour lists of a rebuild (scratch)
  std::vector<std::vector<uint32_t>> thread_nb_;
  StepTotals totals_;
  // sensors
  std::vector<Vec3> sensor_p_, sensor_n_;
  std::vector<int64_t> sensor_fixed_, sensor_count_;
  // blow-up report
  std::vector<char> flag_;
  std::mt19937_64 rng_{12345};
};

}  // namespace bionicwear::dem
