#include "dem/engine/factory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "analytic/contact_models.hpp"
#include "util/error.hpp"

namespace bionicwear::dem {

InsertionRules InsertionRules::scenario_box() { return InsertionRules{}; }

InsertionRules InsertionRules::stream() {
  InsertionRules r;
  r.placement = Placement::about_centre;
  r.budget = Budget::catch_up;
  r.weights = SizeWeights::per_mass;
  r.tries_per_radius = 1;
  r.max_failed_radii = 5000;
  r.keep_failed_radius = false;
  r.max_per_call = std::numeric_limits<int64_t>::max();
  return r;
}

ParticleFactory::ParticleFactory(FactorySetup setup) : setup_(std::move(setup)) {
  require(!setup_.radii.empty() && setup_.radii.size() == setup_.mass_fractions.size(), "factory.radii",
          setup_.radii.size(), "needs one mass fraction per radius");
  rmax_ = *std::max_element(setup_.radii.begin(), setup_.radii.end());
  if (setup_.own_seed) rng_.emplace(*setup_.own_seed);
}

double ParticleFactory::cost(double r, double density) const {
  return setup_.mass_rate > 0 ? analytic::sphere_mass(r, density) : 1.0;
}

std::vector<ParticleFactory::Near> ParticleFactory::nearby(const System& sys, double margin) const {
  // A candidate lies at least r inside the box, so a particle farther than
  // `margin` (>= the two largest radii) outside it cannot overlap one.
  const FactoryBox& B = setup_.box;
  std::vector<Near> near;
  for (size_t i = 0; i < sys.size(); ++i) {
    const Vec3& p = sys.position(i);
    bool in = true;
    if (setup_.rules.placement == Placement::from_faces) {
      for (int a = 0; a < 3; ++a) in &= p[a] > B.lo[a] - margin && p[a] < B.hi[a] + margin;
    } else {
      const Vec3 d = p - B.centre;
      for (size_t a = 0; a < 3; ++a) in &= std::abs(dot(d, B.axes[a])) < 0.5 * B.size[a] + margin;
    }
    if (in) near.push_back({p, sys.radius(i)});
  }
  return near;
}

Vec3 ParticleFactory::position(double r, std::mt19937_64& rng, std::uniform_real_distribution<double>& u) const {
  const FactoryBox& B = setup_.box;
  if (setup_.rules.placement == Placement::from_faces) {
    Vec3 p;
    for (int a = 0; a < 3; ++a) {
      const double lo = B.lo[a] + r, hi = B.hi[a] - r;
      p[a] = hi > lo ? lo + (hi - lo) * u(rng) : 0.5 * (B.lo[a] + B.hi[a]);
    }
    return p;
  }
  double c[3];
  for (size_t a = 0; a < 3; ++a) c[a] = (u(rng) - 0.5) * (B.size[a] - 2 * r);
  return B.centre + B.axes[0] * c[0] + B.axes[1] * c[1] + B.axes[2] * c[2];
}

bool ParticleFactory::feed(System& sys, double interval_s, double until_s) {
  const InsertionRules& R = setup_.rules;
  const double rate = setup_.mass_rate > 0 ? setup_.mass_rate : setup_.count_rate;
  double owed = 0;  // Budget::catch_up: what this call owes
  if (R.budget == Budget::debt) {
    state_.due += rate * interval_s;
  } else {
    owed = rate * until_s - state_.placed_mass;
    if (owed <= 0) return true;
  }
  const double density = sys.materials()[setup_.material].density_kg_m3;
  if (weights_.empty())
    for (size_t q = 0; q < setup_.radii.size(); ++q)
      weights_.push_back(R.weights == SizeWeights::per_cube
                             ? setup_.mass_fractions[q] / std::pow(setup_.radii[q], 3)
                             : setup_.mass_fractions[q] / analytic::sphere_mass(setup_.radii[q], density));
  std::discrete_distribution<size_t> pick(weights_.begin(), weights_.end());
  std::uniform_real_distribution<double> u(0, 1);
  std::mt19937_64& rng = rng_ ? *rng_ : sys.rng();
  std::vector<Near> near = nearby(sys, 2 * std::max(sys.max_radius(), rmax_));
  double placed = 0;
  int failed = 0;
  for (int64_t n = 0; n < R.max_per_call; ++n) {
    if (R.budget == Budget::catch_up && !(placed < owed)) break;
    if (state_.pending <= 0) state_.pending = setup_.radii[pick(rng)];
    const double r = state_.pending;
    const double c = cost(r, density);
    if (R.budget == Budget::debt && state_.due < c) break;
    bool ok = false;
    for (int attempt = 0; attempt < R.tries_per_radius && !ok; ++attempt) {
      const Vec3 p = position(r, rng, u);
      ok = std::none_of(near.begin(), near.end(),
                        [&](const Near& q) { return norm2(q.x - p) < (r + q.r) * (r + q.r); });
      if (!ok) continue;
      ParticleInit pi;
      pi.position = p;
      pi.velocity = setup_.velocity;
      pi.radius = r;
      pi.material = setup_.material;
      pi.body_force = setup_.body_force;
      sys.add_particle(pi);
      near.push_back({p, r});
    }
    if (!ok) {
      if (!R.keep_failed_radius) state_.pending = 0;
      if (++failed >= R.max_failed_radii) break;
      continue;
    }
    placed += c;
    if (R.budget == Budget::debt) state_.due -= c;
    state_.pending = 0;
    ++state_.inserted;
  }
  if (R.budget == Budget::debt) return true;
  state_.placed_mass += placed;
  return placed >= owed;
}

}  // namespace bionicwear::dem
