#pragma once
// The particle factory of every DEM driver: a box that inserts the mass (or
// count) it owes at random positions, never overlapping a particle already
// there.  How it owes, draws and places is data (InsertionRules), so the
// scenario files' factories and the chute case's stream share one loop.
#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "dem/core/system.hpp"

namespace bionicwear::dem {

/// Where in its box a factory puts a particle of radius r.  Both draw one
/// uniform u in [0, 1) per box axis, in axis order.
enum class Placement {
  /// Axis-aligned box [lo, hi]: lo + r + (hi - lo - 2r) u on each axis, read
  /// as (lo + r) + ((hi - r) - (lo + r)) u; on an axis thinner than 2r the
  /// box's middle, with no draw.
  from_faces,
  /// Oriented box: centre + sum_k axis_k (u_k - 0.5)(size_k - 2r), three
  /// draws always.
  about_centre,
};

/// How the debt of a factory turns into particles.
enum class Budget {
  /// Each call adds rate x interval to a debt kept across calls; a particle
  /// is placed only while the debt covers its cost (its mass, or 1 with a
  /// count rate), so a call never overshoots.
  debt,
  /// Each call owes rate x (time it feeds up to) minus the mass placed so
  /// far and places until that is reached; the last particle may overshoot.
  catch_up,
};

/// How the number fractions of the size classes follow from their mass
/// fractions (std::discrete_distribution normalises either).
enum class SizeWeights {
  per_cube,  ///< mass fraction / r^3
  per_mass,  ///< mass fraction / particle mass
};

struct InsertionRules {
  Placement placement = Placement::from_faces;
  Budget budget = Budget::debt;
  SizeWeights weights = SizeWeights::per_cube;
  int tries_per_radius = 50;      ///< positions tried for one drawn radius
  int max_failed_radii = 1;       ///< radii that found no place before the call gives up
  bool keep_failed_radius = true; ///< a radius that found no place is the next call's first
  int64_t max_per_call = 100000;  ///< particles placed in one call at most

  /// The scenario files' factories: a debt kept across calls, 50 tries per
  /// radius, the radius kept for the next call when the box is full.
  static InsertionRules scenario_box();
  /// The chute case's inlet stream: catch up with rate x t, a fresh radius
  /// for every try, up to 5000 failed tries per call.
  static InsertionRules stream();
};

/// A factory's box: `lo`/`hi` for Placement::from_faces, `centre`/`axes`/
/// `size` (full extents along the axes) for Placement::about_centre.
struct FactoryBox {
  Vec3 lo, hi;
  Vec3 centre;
  std::array<Vec3, 3> axes{Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
  std::array<double, 3> size{0, 0, 0};
};

struct FactorySetup {
  InsertionRules rules;
  FactoryBox box;
  int material = 0;
  Vec3 velocity, body_force;
  double mass_rate = 0;   ///< kg/s (or 0)
  double count_rate = 0;  ///< 1/s (or 0)
  std::vector<double> radii, mass_fractions;
  /// Seed of the factory's own generator; none: it draws from System::rng().
  std::optional<uint64_t> own_seed;
};

/// What a factory carries from call to call (a checkpoint stores it).
struct FactoryState {
  double due = 0;          ///< Budget::debt: mass or count owed
  double pending = 0;      ///< a drawn radius not yet placed (0 = none)
  int64_t inserted = 0;    ///< particles placed
  double placed_mass = 0;  ///< Budget::catch_up: mass placed
};

class ParticleFactory {
 public:
  explicit ParticleFactory(FactorySetup setup);

  /// Inserts what is owed for a call covering `interval_s` (Budget::debt)
  /// or up to simulated time `until_s` (Budget::catch_up).  Returns false
  /// when a catch-up call could not place all it owed (the box was too
  /// crowded); true otherwise.
  bool feed(System& sys, double interval_s, double until_s);

  const FactorySetup& setup() const { return setup_; }
  const FactoryState& state() const { return state_; }
  FactoryState& state() { return state_; }

 private:
  struct Near {
    Vec3 x;
    double r;
  };
  std::vector<Near> nearby(const System& sys, double margin) const;
  Vec3 position(double r, std::mt19937_64& rng, std::uniform_real_distribution<double>& u) const;
  double cost(double r, double density) const;

  FactorySetup setup_;
  FactoryState state_;
  std::vector<double> weights_;
  double rmax_ = 0;
  std::optional<std::mt19937_64> rng_;
};

}  // namespace bionicwear::dem
