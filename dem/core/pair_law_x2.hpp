#pragma once
// The default contact law (Hertz, restitution damping, Mindlin with
// history and Coulomb cap, constant directional rolling friction) on two
// particle pairs at once, one per lane of an SSE2 register.  Every lane
// performs the scalar code's operations (dem/contact/parts.hpp,
// registry.hpp evaluate_contact, ContactForces::pair_forces) in the same
// order, and its branches as selects, so that each pair's force, torques
// and history are those of the scalar code to the last bit
// (tests/regression).  Square roots and divisions, which the law waits on,
// then run two at a time.
#include <emmintrin.h>

#include <cstdint>

#include "dem/contact/material.hpp"
#include "dem/core/vec3.hpp"

namespace bionicwear::dem::x2 {

/// Two doubles, lane 0 and lane 1.
struct D2 {
  __m128d v;
};
inline D2 load(double a, double b) { return {_mm_setr_pd(a, b)}; }
inline D2 splat(double a) { return {_mm_set1_pd(a)}; }
inline D2 operator+(D2 a, D2 b) { return {_mm_add_pd(a.v, b.v)}; }
inline D2 operator-(D2 a, D2 b) { return {_mm_sub_pd(a.v, b.v)}; }
inline D2 operator*(D2 a, D2 b) { return {_mm_mul_pd(a.v, b.v)}; }
inline D2 operator/(D2 a, D2 b) { return {_mm_div_pd(a.v, b.v)}; }
inline D2 operator-(D2 a) { return {_mm_xor_pd(a.v, _mm_set1_pd(-0.0))}; }  // exact, as the scalar negation
inline D2 sqrt(D2 a) { return {_mm_sqrt_pd(a.v)}; }
inline D2 gt(D2 a, D2 b) { return {_mm_cmpgt_pd(a.v, b.v)}; }
inline D2 le(D2 a, D2 b) { return {_mm_cmple_pd(a.v, b.v)}; }
inline D2 lt(D2 a, D2 b) { return {_mm_cmplt_pd(a.v, b.v)}; }
inline D2 ne(D2 a, D2 b) { return {_mm_cmpneq_pd(a.v, b.v)}; }
inline D2 operator|(D2 a, D2 b) { return {_mm_or_pd(a.v, b.v)}; }
/// m ? a : b, lane by lane (m all ones or all zeros).
inline D2 select(D2 m, D2 a, D2 b) { return {_mm_or_pd(_mm_and_pd(m.v, a.v), _mm_andnot_pd(m.v, b.v))}; }
inline double lane0(D2 a) { return _mm_cvtsd_f64(a.v); }
inline double lane1(D2 a) { return _mm_cvtsd_f64(_mm_unpackhi_pd(a.v, a.v)); }

/// Two Vec3, lane 0 and lane 1.
struct V2 {
  D2 x, y, z;
};
inline V2 load(const Vec3& a, const Vec3& b) { return {load(a.x, b.x), load(a.y, b.y), load(a.z, b.z)}; }
inline V2 operator+(const V2& a, const V2& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V2 operator-(const V2& a, const V2& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V2 operator*(const V2& a, D2 s) { return {a.x * s, a.y * s, a.z * s}; }
inline V2 operator/(const V2& a, D2 s) { return {a.x / s, a.y / s, a.z / s}; }
inline D2 dot(const V2& a, const V2& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V2 cross(const V2& a, const V2& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline V2 select(D2 m, const V2& a, const V2& b) { return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)}; }
inline Vec3 lane0(const V2& a) { return {lane0(a.x), lane0(a.y), lane0(a.z)}; }
inline Vec3 lane1(const V2& a) { return {lane1(a.x), lane1(a.y), lane1(a.z)}; }

/// The two pairs' inputs: relative position (minimum image), radii,
/// masses, velocities, spins, coefficients, histories.
struct PairIn {
  V2 d;
  D2 ri, rj, mi, mj;
  V2 vi, vj, wi, wj;
  D2 e_star, g_star, damp, mu_s, mu_r;
  V2 xi;  ///< tangential history, updated in place by law()
};

/// The two pairs' results: force on i, torques on i and j; overlap and
/// the smaller radius (for the blow-up check).
struct PairOut2 {
  V2 f, ti, tj;
  D2 delta;
};

inline PairOut2 law(PairIn& in, double dt_s) {
  const D2 zero = splat(0.0), half = splat(0.5), dt = splat(dt_s);
  // geometry (ContactForces::pair_forces)
  const D2 rs = in.ri + in.rj;
  const D2 dist = sqrt(dot(in.d, in.d));
  const V2 n = in.d / dist;
  const D2 delta = rs - dist;
  const D2 ai = in.ri - half * delta, aj = in.rj - half * delta;
  const D2 r_eff = in.ri * in.rj / rs;
  const D2 m_eff = in.mi * in.mj / (in.mi + in.mj);
  const D2 c04 = splat(0.4);
  const D2 Ii = c04 * in.mi * in.ri * in.ri, Ij = c04 * in.mj * in.rj * in.rj;
  const D2 inertia_eff = Ii * Ij / (Ii + Ij);
  const V2 v_rel = (in.vi - cross(in.wi, n) * ai) - (in.vj + cross(in.wj, n) * aj);
  const V2 w_rel = in.wi - in.wj;
  // normal: Hertz spring, restitution damping (NormalHertz, DampingHertz)
  const D2 sq = sqrt(r_eff * delta);
  const D2 s_n = splat(2.0) * in.e_star * sq;
  const D2 vn = dot(v_rel, n);
  D2 fn = splat(2.0 / 3.0) * s_n * delta;
  fn = fn - in.damp * sqrt(s_n * m_eff) * vn;
  // tangential (TangentialMindlin): history into the tangent plane, spring,
  // Coulomb cap on the spring (history rescaled) and on the total
  V2 xi = in.xi;
  const D2 xn = dot(xi, n);
  {
    const D2 l0 = dot(xi, xi);
    const V2 xr = xi - n * xn;
    const D2 l1 = dot(xr, xr);
    const V2 xs = select(gt(l1, zero), xr * sqrt(l0 / l1), xr);
    xi = select(ne(xn, zero), xs, xi);
  }
  const V2 vt = v_rel - n * dot(v_rel, n);
  xi = xi + vt * dt;
  const D2 s_t = splat(8.0) * in.g_star * sqrt(r_eff * delta);
  const D2 d_t = in.damp * sqrt(s_t * m_eff);
  const D2 cap = in.mu_s * select(gt(fn, zero), fn, zero);
  const D2 cap2 = cap * cap;
  V2 fs = xi * (-s_t);
  const D2 fs2 = dot(fs, fs);
  {
    const D2 slide = gt(fs2, cap2);
    const D2 k = cap / sqrt(fs2);
    xi = select(slide, xi * k, xi);
    fs = select(slide, fs * k, fs);
  }
  V2 ft = fs + vt * (-d_t);
  {
    const D2 f2 = dot(ft, ft);
    ft = select(gt(f2, cap2), ft * (cap / sqrt(f2)), ft);
  }
  in.xi = xi;
  const V2 force = n * fn + ft;
  // rolling (RollingConstantDirectional): nothing without spin, friction
  // or compression
  const D2 w = sqrt(dot(w_rel, w_rel));
  D2 m = in.mu_r * fn * r_eff;
  const D2 lim = inertia_eff * w / dt;
  m = select(gt(m, lim), lim, m);
  const D2 none = le(w, zero) | le(in.mu_r, zero) | le(fn, zero);
  const V2 zero3{zero, zero, zero};
  const V2 roll = select(none, zero3, w_rel * ((-m) / w));
  // torque on i: (-ai n) x F + M_r ; on j: (aj n) x (-F) - M_r
  const V2 nxf = cross(n, force);
  return {force, nxf * (-ai) + roll, nxf * (-aj) - roll, delta};
}

}  // namespace bionicwear::dem::x2
