#pragma once
// WallContacts: particle-triangle contacts.
//
//  * candidates: the (triangle, wall, periodic image) triples within
//    r_i + wall skin of each particle at the last refresh (CSR), valid
//    while |x - xw0| + the walls' travel < wall skin;
//  * resolution (resolve): the touching candidates of one particle reduced
//    to one physical contact per smooth or convex surface (docs/dem.md,
//    "Wall contacts"), matched to the last step's slots for the tangential
//    history, their forces added to the particle's, and their wear
//    increments recorded for the WearBook.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/contact/material.hpp"
#include "dem/core/particles.hpp"
#include "dem/core/sim_params.hpp"
#include "dem/core/vec3.hpp"
#include "dem/core/wear_book.hpp"
#include "dem/walls/wall.hpp"

namespace bionicwear::dem {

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

struct WallContacts {
  // --- candidates (CSR over the particles) ---------------------------------
  std::vector<uint32_t> wc_start, wc_tri;
  std::vector<uint16_t> wc_wall;
  /// Periodic image of each candidate: the triangle was found from the
  /// particle's position at the refresh shifted by wc_shift periods along
  /// the periodic axis (0: the particle itself; +-1: it straddles a boundary).
  std::vector<int8_t> wc_shift;
  /// Periods the particle wrapped by since the refresh (its candidates were
  /// found at x + wrap * L): keeps the wall candidates valid across a wrap.
  std::vector<int8_t> wrap;
  std::vector<Vec3> xw0;  ///< positions at the last refresh (one per particle)
  double skin = 0;        ///< wall skin [m]; 0 until the first build sets it
  double bins_reach = 0;  ///< reach the wall triangle bins were built for
  double travel = 0;      ///< bound of wall displacement since the last refresh [m]
  int64_t refreshes = 0;

  // --- contacts kept between steps, kMaxWallContacts per particle ----------
  std::vector<WallSlot> slots;
  std::vector<uint8_t> ns;  ///< contacts of each particle at the last step

  /// Per-particle storage of a new particle at x.
  void add_particle(const Vec3& x);
  void reserve(size_t n);
  /// Keeps the per-particle storage of particles new2old (ascending).
  void compact(const std::vector<uint32_t>& new2old);
  /// Keeps the candidates (and wraps) of particles new2old (ascending).
  void compact_candidates(const std::vector<uint32_t>& new2old);
  /// Particle k's storage becomes old particle new2old[k]'s (the
  /// candidates are refreshed after a re-sort).
  void permute(const std::vector<uint32_t>& new2old);
  /// Candidates of every particle within r_i + skin (periodic images
  /// included); xw0 = x, travel = 0.
  void refresh(const Particles& P, const std::vector<Wall>& walls, const SimParams& prm);
  /// Candidates of particles n0 .. size-1 (the candidates cover 0 .. n0-1).
  void insert_new(const Particles& P, const std::vector<Wall>& walls, const SimParams& prm, size_t n0);
  /// Candidates of particle i (appended to the three arrays); returns their number.
  uint32_t candidates_of(size_t i, const Particles& P, const std::vector<Wall>& walls, const SimParams& prm,
                         std::vector<uint32_t>& tmp, std::vector<uint32_t>& tri, std::vector<uint16_t>& wall,
                         std::vector<int8_t>& shift) const;
  /// Resolves particle i's wall contacts: adds their force and torque to F,
  /// T, their wear records to `rec` and their number to `contacts`; flags
  /// an overlap blow-up in P.blowup.
  void resolve(size_t i, Particles& P, const std::vector<Wall>& walls, const MaterialTable& mats,
               const SimParams& prm, std::vector<WearRecord>& rec, int64_t& contacts, Vec3& F, Vec3& T);
  size_t memory_bytes() const;
};

}  // namespace bionicwear::dem
