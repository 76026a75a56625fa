#pragma once
// Materials and per-pair contact parameters (thesis Tables 5.3-5.9, 5.12).
// A material is a solid (particle or wall); a pair table holds the contact
// coefficients (e, mu_s, mu_r) of every material pair.  Wall materials
// carry their wear coefficients.
#include <string>
#include <vector>

#include "dem/contact/parts.hpp"

namespace bionicwear::dem {

struct Material {
  std::string name;
  double density_kg_m3 = 0;
  double shear_modulus_pa = 0;
  double poisson = 0;
  // Wear coefficients; used when the material is a wall's.
  double archard_alpha_m2_n = 0;     ///< sliding wear coefficient alpha [m^2/N] (Eq. 5.6)
  double eps_cutting_j_kg = 0;       ///< erosion factor eps_c [J/kg], 0 = not reported
  double eps_deformation_j_kg = 0;   ///< erosion factor eps_d [J/kg], 0 = not reported
  double youngs_pa() const { return 2 * shear_modulus_pa * (1 + poisson); }
  /// Throws InputError naming `key_prefix`.field on a bad value.
  void validate(const std::string& key_prefix) const;
};

struct PairParams {
  double restitution = 0.5;  ///< e in (0, 1]
  double friction = 0.5;     ///< mu_s >= 0
  double rolling = 0.0;      ///< mu_r >= 0
  void validate(const std::string& key_prefix) const;
};

/// Derived, per pair of materials, computed once (Table 5.1/5.2).
using PairCoeffs = ContactCoeffs;

class MaterialTable {
 public:
  /// Adds a material; returns its index.  Names must be unique.
  int add(const Material& m);
  int index(const std::string& name) const;  ///< -1 if absent
  const Material& operator[](int k) const { return mats_[static_cast<size_t>(k)]; }
  int size() const { return static_cast<int>(mats_.size()); }
  /// Sets the contact parameters of a pair (symmetric).
  void set_pair(int a, int b, const PairParams& p);
  /// Computes PairCoeffs for all pairs; throws InputError naming the
  /// first pair without parameters when `require_all`.
  void finalize();
  const PairCoeffs& coeffs(int a, int b) const {
    return coeffs_[static_cast<size_t>(a * size() + b)];
  }
  const PairParams* pair(int a, int b) const;

 private:
  std::vector<Material> mats_;
  std::vector<PairParams> pairs_;
  std::vector<char> have_;
  std::vector<PairCoeffs> coeffs_;
};

/// Damping factor 2 sqrt(5/6) |beta|, beta = ln e / sqrt(ln^2 e + pi^2)
/// (Table 5.1).  e = 1 gives 0.
double damping_factor(double restitution);

}  // namespace bionicwear::dem
