#pragma once
// Particles: the particle store in structure-of-arrays form (one vector per
// quantity, index i is particle i), with the operations that keep the
// arrays in step: add, reserve, stable removal (compact) and re-sorting
// (permute).  The reference positions of the pair list and of the wall
// candidates live with those parts (pair_list.hpp, wall_contacts.hpp).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/core/vec3.hpp"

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

/// Blow-up codes kept per particle (Particles::blowup), 0 when sound.
enum BlowupCode : char { kBlowupNonFinite = 1, kBlowupOverlap = 2, kBlowupSpeed = 3 };

/// Keeps entries new2old[k] of `vec` as its entries k (new2old ascending: in place).
template <class V>
void compact_by(V& vec, const std::vector<uint32_t>& new2old) {
  for (size_t k = 0; k < new2old.size(); ++k) vec[k] = vec[new2old[k]];
  vec.resize(new2old.size());
}
/// Entry k of `vec` becomes its old entry new2old[k] (any order).
template <class V>
void permute_by(V& vec, const std::vector<uint32_t>& new2old) {
  auto tmp = vec;
  for (size_t k = 0; k < new2old.size(); ++k) vec[k] = tmp[new2old[k]];
}

struct Particles {
  std::vector<Vec3> x;   ///< position [m]
  std::vector<Vec3> v;   ///< velocity [m/s]
  std::vector<Vec3> w;   ///< angular velocity [rad/s]
  std::vector<Vec3> f;   ///< force of the last evaluation [N]
  std::vector<Vec3> t;   ///< torque of the last evaluation [N m] (0 without rotation)
  std::vector<Vec3> bf;  ///< constant body force [N]
  std::vector<double> r, m, inv_m, inv_i;  ///< radius [m], mass [kg], 1/m, 1/I (0: no rotation)
  std::vector<int> mat;                     ///< material index
  std::vector<uint64_t> id;                 ///< id, assigned in order of addition
  std::vector<uint8_t> flags;               ///< ParticleFlag bits
  std::vector<char> blowup;                 ///< BlowupCode of the current step, 0 when sound

  size_t size() const { return r.size(); }
  /// Appends a particle of mass `mass` whose initial force is `force`.
  void add(const ParticleInit& p, double mass, const Vec3& force, uint64_t pid);
  void reserve(size_t n);
  /// Keeps the particles new2old (ascending), in that order.
  void compact(const std::vector<uint32_t>& new2old);
  /// Particle k becomes the old particle new2old[k].
  void permute(const std::vector<uint32_t>& new2old);
  double max_radius() const;
  double kinetic_energy() const;  ///< translational + rotational [J]
  size_t memory_bytes() const;
};

/// Order of a spatial re-sort (new2old): by a coarse cell key (cells of 4
/// largest diameters, 8 `rmax`, z-y-x order), so that neighbours sit close
/// in memory.  Deterministic: depends only on the positions and `rmax`.
std::vector<uint32_t> spatial_order(const std::vector<Vec3>& x, double rmax);

}  // namespace bionicwear::dem
