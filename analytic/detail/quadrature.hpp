#pragma once
// Adaptive Gauss-Kronrod (7/15) quadrature for smooth 1-D integrands.
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

namespace bionicwear::analytic::detail {

struct QuadratureResult {
  double value;
  double error_estimate;
  int evaluations;
};

namespace gk {
// Nodes and weights of the 15-point Kronrod rule (and the embedded 7-point Gauss rule).
inline constexpr double xk[8] = {0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                                 0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                                 0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                                 0.207784955007898467600689403773245, 0.000000000000000000000000000000000};
inline constexpr double wk[8] = {0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                                 0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                                 0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                                 0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
inline constexpr double wg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                                 0.381830050505118944950369775488975, 0.417959183673469387755102040816327};
}  // namespace gk

inline void gk15(const std::function<double(double)>& f, double a, double b, double& k, double& err) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  const double fc = f(c);
  double rk = fc * gk::wk[7], rg = fc * gk::wg[3];
  for (int j = 0; j < 7; ++j) {
    const double x = h * gk::xk[j];
    const double s = f(c - x) + f(c + x);
    rk += gk::wk[j] * s;
    if (j % 2 == 1) rg += gk::wg[j / 2] * s;
  }
  k = rk * h;
  err = std::fabs((rk - rg) * h);
}

/// Integrates f over [a, b] to |error| <= max(abs_tol, rel_tol |I|) by
/// recursive bisection of the interval.  Throws std::runtime_error if the
/// tolerance is not met within max_depth bisections, std::domain_error if
/// the integrand or an estimate is NaN or infinite.
inline QuadratureResult integrate_adaptive(const std::function<double(double)>& f, double a, double b,
                                           double rel_tol = 1e-12, double abs_tol = 0.0,
                                           int max_depth = 30) {
  QuadratureResult r{0.0, 0.0, 0};
  if (!std::isfinite(a) || !std::isfinite(b))
    throw std::domain_error("adaptive quadrature: the interval is not finite");
  double whole, whole_err;
  gk15(f, a, b, whole, whole_err);
  r.evaluations = 15;
  // A NaN or infinite estimate never meets a tolerance: bisecting it would
  // run to max_depth in every branch (2^30 subintervals).  Stop at once.
  const auto not_finite = [](double lo, double hi, double est, double err) {
    if (std::isfinite(est) && std::isfinite(err)) return;
    throw std::domain_error("adaptive quadrature: the integrand is not finite (NaN or inf) on [" + std::to_string(lo) +
                            ", " + std::to_string(hi) + "] (the inputs overflow the double range)");
  };
  not_finite(a, b, whole, whole_err);
  const double tol = std::max(abs_tol, rel_tol * std::fabs(whole));
  std::function<void(double, double, double, double, double, int)> rec =
      [&](double lo, double hi, double est, double est_err, double local_tol, int depth) {
        not_finite(lo, hi, est, est_err);
        if (est_err <= local_tol || depth >= max_depth) {
          if (est_err > local_tol) throw std::runtime_error("adaptive quadrature did not converge");
          r.value += est;
          r.error_estimate += est_err;
          return;
        }
        const double mid = 0.5 * (lo + hi);
        double k1, e1, k2, e2;
        gk15(f, lo, mid, k1, e1);
        gk15(f, mid, hi, k2, e2);
        r.evaluations += 30;
        rec(lo, mid, k1, e1, 0.5 * local_tol, depth + 1);
        rec(mid, hi, k2, e2, 0.5 * local_tol, depth + 1);
      };
  rec(a, b, whole, whole_err, tol > 0.0 ? tol : 1e-300, 0);
  return r;
}

}  // namespace bionicwear::analytic::detail
