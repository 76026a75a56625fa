#pragma once
// SimParams: the settings of a DEM run (time step, skins, contact model,
// periodic slice, blow-up bounds, speed settings), and Periodic, the view
// of the periodic slice that the parts use for minimum images.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "dem/contact/registry.hpp"
#include "dem/core/vec3.hpp"

namespace bionicwear::dem {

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

/// The periodic slice of a SimParams (axis -1: none).
struct Periodic {
  int axis = -1;
  double lo = 0, hi = 0;
  explicit Periodic(const SimParams& p) : axis(p.periodic_axis), lo(p.periodic_lo), hi(p.periodic_hi) {}
  /// Minimum image of a separation along the periodic axis.
  Vec3 min_image(Vec3 d) const {
    if (axis >= 0) {
      const double L = hi - lo;
      double& c = d[axis];
      if (c > 0.5 * L) c -= L;
      else if (c < -0.5 * L) c += L;
    }
    return d;
  }
  /// Offset of a coordinate along the periodic axis into [0, period).
  double in_period(double x) const {
    const double plen = hi - lo;
    x -= lo;
    return x - plen * std::floor(x / plen);
  }
};

}  // namespace bionicwear::dem
