#include "dem/contact/material.hpp"

#include <cmath>

#include "util/error.hpp"

namespace bionicwear::dem {

void Material::validate(const std::string& k) const {
  require(density_kg_m3 > 0 && std::isfinite(density_kg_m3), k + ".density", density_kg_m3, "must be > 0");
  require(shear_modulus_pa > 0 && std::isfinite(shear_modulus_pa), k + ".shear_modulus", shear_modulus_pa,
          "must be > 0 (Pa)");
  require(poisson > -1 && poisson < 0.5, k + ".poisson", poisson, "must lie in (-1, 0.5)");
  require(archard_alpha_m2_n >= 0, k + ".archard_alpha", archard_alpha_m2_n, "must be >= 0 (m^2/N)");
  require(eps_cutting_j_kg >= 0, k + ".eps_cutting", eps_cutting_j_kg, "must be >= 0 (J/kg)");
  require(eps_deformation_j_kg >= 0, k + ".eps_deformation", eps_deformation_j_kg, "must be >= 0 (J/kg)");
}

void PairParams::validate(const std::string& k) const {
  require(restitution > 0 && restitution <= 1, k + ".restitution", restitution, "must lie in (0, 1]");
  require(friction >= 0 && std::isfinite(friction), k + ".friction", friction, "must be >= 0");
  require(rolling >= 0 && std::isfinite(rolling), k + ".rolling_friction", rolling, "must be >= 0");
}

double damping_factor(double e) {
  if (e >= 1) return 0.0;
  const double l = std::log(e);
  return 2.0 * std::sqrt(5.0 / 6.0) * (-l) / std::sqrt(l * l + M_PI * M_PI);
}

int MaterialTable::add(const Material& m) {
  if (index(m.name) >= 0) throw bad_value("materials.name", m.name, "defined twice");
  mats_.push_back(m);
  const size_t n = mats_.size();
  std::vector<PairParams> p(n * n);
  std::vector<char> h(n * n, 0);
  for (size_t a = 0; a + 1 < n; ++a)
    for (size_t b = 0; b + 1 < n; ++b) {
      p[a * n + b] = pairs_[a * (n - 1) + b];
      h[a * n + b] = have_[a * (n - 1) + b];
    }
  pairs_ = std::move(p);
  have_ = std::move(h);
  return static_cast<int>(n - 1);
}

int MaterialTable::index(const std::string& name) const {
  for (size_t k = 0; k < mats_.size(); ++k)
    if (mats_[k].name == name) return static_cast<int>(k);
  return -1;
}

void MaterialTable::set_pair(int a, int b, const PairParams& p) {
  const size_t n = mats_.size();
  pairs_[static_cast<size_t>(a) * n + static_cast<size_t>(b)] = p;
  pairs_[static_cast<size_t>(b) * n + static_cast<size_t>(a)] = p;
  have_[static_cast<size_t>(a) * n + static_cast<size_t>(b)] = 1;
  have_[static_cast<size_t>(b) * n + static_cast<size_t>(a)] = 1;
}

const PairParams* MaterialTable::pair(int a, int b) const {
  const size_t k = static_cast<size_t>(a) * mats_.size() + static_cast<size_t>(b);
  return have_[k] ? &pairs_[k] : nullptr;
}

void MaterialTable::finalize() {
  const int n = size();
  coeffs_.assign(static_cast<size_t>(n * n), PairCoeffs{});
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const Material& A = mats_[static_cast<size_t>(a)];
      const Material& B = mats_[static_cast<size_t>(b)];
      PairCoeffs& c = coeffs_[static_cast<size_t>(a * n + b)];
      c.e_star = 1.0 / ((1 - A.poisson * A.poisson) / A.youngs_pa() + (1 - B.poisson * B.poisson) / B.youngs_pa());
      c.g_star = 1.0 / ((2 - A.poisson) / A.shear_modulus_pa + (2 - B.poisson) / B.shear_modulus_pa);
      const PairParams* p = pair(a, b);
      if (p) {
        c.damp_factor = damping_factor(p->restitution);
        c.mu_s = p->friction;
        c.mu_r = p->rolling;
      }
    }
}

}  // namespace bionicwear::dem
