#pragma once
// The contact law as small swappable parts (STYLE.md practice 1).  Each
// part is a pure function of explicit geometry and parameters; the
// registry (registry.hpp) maps names to parts and ContactModel composes
// one part per slot, evaluated in a fixed order:
//   normal -> damping -> tangential (with history, Coulomb cap) -> rolling.
// Wear laws (wear.hpp) consume the resulting forces.
//
// Conventions: `n` is the unit normal pointing from the counter-body (other
// particle or wall) towards particle i; overlap > 0 in contact; v_rel is
// the velocity of i's surface point relative to the counter-body's at the
// contact point (v_n = v_rel . n > 0 means separating).  Forces are those
// acting on particle i.  SI units throughout.
#include <cmath>

#include "dem/core/vec3.hpp"

namespace bionicwear::dem {

struct ContactGeometry {
  Vec3 n;                  ///< unit normal, counter-body -> i
  double overlap = 0;      ///< delta_n [m] > 0
  double r_eff = 0;        ///< r* [m]
  double m_eff = 0;        ///< m* [kg]
  double inertia_eff = 0;  ///< reduced moment of inertia [kg m^2] (rolling limiter)
  Vec3 v_rel;              ///< contact-point velocity of i relative to counter-body [m/s]
  Vec3 w_rel;              ///< angular velocity of i relative to counter-body [rad/s]
};

struct ContactCoeffs {
  double e_star = 0;       ///< E* [Pa]
  double g_star = 0;       ///< G* [Pa]
  double damp_factor = 0;  ///< 2 sqrt(5/6) |beta| (Table 5.1), >= 0
  double mu_s = 0;         ///< static (Coulomb) friction
  double mu_r = 0;         ///< rolling friction
};

/// Normal spring, Hertz (Eq. 5.4 with Table 5.1): S_n = 2 E* sqrt(r* delta),
/// F = (2/3) S_n delta = (4/3) E* sqrt(r*) delta^(3/2).  (The printed
/// Eq. 5.4 has delta^(1/2); the Hertz law it cites has delta^1 times S_n.)
struct NormalHertz {
  static constexpr const char* name = "hertz";
  struct Result { double force, stiffness; };
  static Result eval(const ContactGeometry& g, const ContactCoeffs& c) {
    const double sq = std::sqrt(g.r_eff * g.overlap);
    const double s_n = 2.0 * c.e_star * sq;
    return {(2.0 / 3.0) * s_n * g.overlap, s_n};
  }
};

/// Viscous damping from restitution (Table 5.1):
/// F_d = -2 sqrt(5/6) |beta| sqrt(S m*) v  (opposes the relative velocity).
struct DampingHertz {
  static constexpr const char* name = "hertz_restitution";
  static double coefficient(double stiffness, const ContactGeometry& g, const ContactCoeffs& c) {
    return c.damp_factor * std::sqrt(stiffness * g.m_eff);
  }
};

/// Tangential spring with history (Mindlin no-slip, Eq. 5.5, Table 5.1):
/// S_t = 8 G* sqrt(r* delta); F_t = -S_t xi - D_t v_t, capped at mu_s F_n.
/// `xi` is the accumulated tangential displacement [m], kept in the
/// current tangent plane (its normal component is removed and its length
/// kept when the normal rotates).  On sliding the spring is rescaled to the
/// cap (LIGGGHTS convention) and the total force is capped at mu_s F_n.
struct TangentialMindlin {
  static constexpr const char* name = "mindlin_no_slip";
  static Vec3 eval(Vec3& xi, const ContactGeometry& g, const ContactCoeffs& c, double fn_cap,
                   double damp_factor, double dt, bool* sliding) {
    // Rotate the history into the current tangent plane.
    const double xn = dot(xi, g.n);
    if (xn != 0.0) {
      const double l0 = norm2(xi);
      xi -= g.n * xn;
      const double l1 = norm2(xi);
      if (l1 > 0) xi *= std::sqrt(l0 / l1);
    }
    const Vec3 vt = g.v_rel - g.n * dot(g.v_rel, g.n);
    xi += vt * dt;
    const double s_t = 8.0 * c.g_star * std::sqrt(g.r_eff * g.overlap);
    const double d_t = damp_factor * std::sqrt(s_t * g.m_eff);
    const double cap = c.mu_s * (fn_cap > 0 ? fn_cap : 0.0);
    // Spring part limited to the Coulomb cap (history rescaled), then the
    // total (spring + damping) limited as well; the history never carries
    // the damping force.
    Vec3 fs = xi * (-s_t);
    const double fs2 = norm2(fs);
    *sliding = false;
    if (fs2 > cap * cap) {
      const double k = cap / std::sqrt(fs2);
      xi *= k;
      fs *= k;
      *sliding = true;
    }
    Vec3 ft = fs + vt * (-d_t);
    const double f2 = norm2(ft);
    if (f2 > cap * cap) {
      ft *= cap / std::sqrt(f2);
      *sliding = true;
    }
    return ft;
  }
};

/// No tangential force (frictionless verification cases).
struct TangentialNone {
  static constexpr const char* name = "none";
};

/// Rolling friction, EDEM's constant directional torque:
/// M_r = -mu_r F_n r* w_rel/|w_rel|, limited so that it cannot reverse the
/// relative rotation within one step (|M_r| <= I* |w_rel| / dt).
struct RollingConstantDirectional {
  static constexpr const char* name = "constant_directional";
  static Vec3 eval(const ContactGeometry& g, const ContactCoeffs& c, double fn, double dt) {
    const double w = norm(g.w_rel);
    if (w <= 0 || c.mu_r <= 0 || fn <= 0) return {};
    double m = c.mu_r * fn * g.r_eff;
    const double lim = g.inertia_eff * w / dt;
    if (m > lim) m = lim;
    return g.w_rel * (-m / w);
  }
};

}  // namespace bionicwear::dem
