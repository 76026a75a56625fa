#include "design/texture.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include "util/error.hpp"

namespace bionicwear::design {
namespace {
constexpr double kPi = std::numbers::pi;

/// "2.0 mm", "1.25 mm": metres shown in mm with at least one decimal.
std::string mm(double m) {
  std::string s = fmt::format("{:.4f}", m * 1000.0);
  while (s.size() > 1 && s.back() == '0' && s[s.size() - 2] != '.') s.pop_back();
  return s + " mm";
}
}  // namespace

std::string to_string(TextureModel m) {
  switch (m) {
    case TextureModel::none: return "none";
    case TextureModel::abrasive: return "abrasive";
    case TextureModel::erosive: return "erosive";
  }
  return "?";
}

// ---------------------------------------------------------------- Bump ----

void Bump::local(double s_, double w_, double& u, double& v) const {
  const double ds = s_ - s, dw = w_ - w, ca = std::cos(angle_rad), sa = std::sin(angle_rad);
  u = ds * ca + dw * sa;
  v = -ds * sa + dw * ca;
}

void Bump::global(double u, double v, double& s_, double& w_) const {
  const double ca = std::cos(angle_rad), sa = std::sin(angle_rad);
  s_ = s + u * ca - v * sa;
  w_ = w + u * sa + v * ca;
}

double Bump::height(double s_, double w_) const {
  double u, v;
  local(s_, w_, u, v);
  double d2;
  switch (shape) {
    case Shape::ellipsoid:
      d2 = (u / a) * (u / a) + (v / b) * (v / b);
      return d2 < 1 ? c * std::sqrt(1 - d2) : 0.0;
    case Shape::cone:
      d2 = (u / a) * (u / a) + (v / b) * (v / b);
      return d2 < 1 ? c * (1 - std::sqrt(d2)) : 0.0;
    case Shape::ridge: {
      const double av = std::abs(v);
      if (av <= b) d2 = (u / a) * (u / a);
      else if (capped) d2 = (u * u + (av - b) * (av - b)) / (a * a);
      else return 0.0;
      return d2 < 1 ? c * std::sqrt(1 - d2) : 0.0;
    }
  }
  return 0.0;
}

double Bump::volume() const {
  switch (shape) {
    case Shape::ellipsoid: return 2.0 / 3.0 * kPi * a * b * c;
    case Shape::cone: return kPi * a * b * c / 3.0;
    case Shape::ridge: return 0.5 * kPi * a * c * 2 * b + (capped ? 2.0 / 3.0 * kPi * a * a * c : 0.0);
  }
  return 0;
}

double Bump::footprint_area() const {
  if (shape == Shape::ridge) return 4 * a * b + (capped ? kPi * a * a : 0.0);
  return kPi * a * b;
}

void Bump::bounds(double& s_lo, double& s_hi, double& w_lo, double& w_hi) const {
  const double ca = std::abs(std::cos(angle_rad)), sa = std::abs(std::sin(angle_rad));
  double es, ew;
  if (shape == Shape::ridge && capped) {  // segment of half-length b along v, dilated by a
    es = b * sa + a;
    ew = b * ca + a;
  } else if (shape == Shape::ridge) {  // rectangle 2a x 2b
    es = a * ca + b * sa;
    ew = a * sa + b * ca;
  } else {
    es = std::hypot(a * ca, b * sa);
    ew = std::hypot(a * sa, b * ca);
  }
  s_lo = s - es;
  s_hi = s + es;
  w_lo = w - ew;
  w_hi = w + ew;
}

bool Bump::near(double s_, double w_, double m) const {
  double u, v;
  local(s_, w_, u, v);
  if (shape == Shape::ridge) {
    const double av = std::abs(v);
    if (av <= b) return std::abs(u) < a + m;
    if (!capped) return av < b + m && std::abs(u) < a + m;
    return std::hypot(u, av - b) < a + m;
  }
  const double A = a + m, B = b + m;
  return (u / A) * (u / A) + (v / B) * (v / B) < 1;
}

// -------------------------------------------------------- design rules ----
namespace {

/// coef x name, name a parameter (parameter_names(), file units).
struct Term {
  double coef;
  std::string name;
};

/// A rule as written: lhs OP rhs, both sides sums of terms plus a constant.
struct RuleSpec {
  std::string name;
  std::vector<Term> lhs;
  std::string op;
  std::vector<Term> rhs;
  double rhs_constant = 0;
};

/// A texture parameter in file units (mm), as design::get_parameter gives it.
double parameter_mm(const TextureParams& p, const std::string& n) {
  const auto& a = p.abrasive;
  const auto& e = p.erosive;
  const std::map<std::string, double> m{{"a0", a.a0_m},  {"b0", a.b0_m},   {"c0", a.c0_m},
                                        {"d0", a.d0_m},  {"height", a.height_m}, {"e0", e.e0_m},
                                        {"f0", e.f0_m},  {"g0", e.g0_m},   {"h0", e.h0_m},
                                        {"i0", e.i0_m},  {"j0", e.j0_m},   {"spike_height", e.spike_height_m},
                                        {"d50", p.d50_m}};
  return m.at(n) / 1e-3;
}

/// The SPEC §2 rules validate() checks, in its order.  The convex height is
/// height_mm when given (or varied), else b0; the spike height likewise
/// spike_height_mm, else e0.
std::vector<RuleSpec> rule_specs(const TextureParams& p, const std::vector<std::string>& vars) {
  auto varies = [&](const char* n) { return std::find(vars.begin(), vars.end(), n) != vars.end(); };
  if (p.model == TextureModel::abrasive) {
    const std::string h = varies("height") || p.abrasive.height_m > 0 ? "height" : "b0";
    return {{"a0 >= b0 (particles can pass)", {{1, "a0"}}, ">=", {{1, "b0"}}},
            {"convex height <= d50 (particles can roll over)", {{1, h}}, "<=", {{1, "d50"}}},
            {"c0 > 2 a0 (rows spaced wider than the convex)", {{1, "c0"}}, ">", {{2, "a0"}}},
            {"d0 > 2 b0 (convexes spaced wider than the convex)", {{1, "d0"}}, ">", {{2, "b0"}}}};
  }
  if (p.model == TextureModel::erosive) {
    const std::string sh = varies("spike_height") || p.erosive.spike_height_m > 0 ? "spike_height" : "e0";
    return {{"j0 > spike height (ridges shield the spikes)", {{1, "j0"}}, ">", {{1, sh}}},
            {"e0 <= d50/2 + 0.5 mm (particles roll after impact)", {{1, "e0"}}, "<=", {{0.5, "d50"}}, 0.5},
            {"h0 - i0 >= 2 e0 (a spike row fits between ridges)", {{1, "h0"}, {-1, "i0"}}, ">=", {{2, "e0"}}},
            {"f0 <= 4 d50 (spike spacing of the order of a particle size)", {{1, "f0"}}, "<=", {{4, "d50"}}},
            {"g0 <= 4 d50 (spike spacing of the order of a particle size)", {{1, "g0"}}, "<=", {{4, "d50"}}}};
  }
  return {};
}

/// "h0 - i0", "2*a0", "3": the varied terms of one side, then its constant.
std::string side_text(const std::vector<Term>& terms, double constant) {
  std::string o;
  for (const auto& t : terms) {
    const double c = std::abs(t.coef);
    const std::string term = c == 1 ? t.name : fmt::format("{}*{}", c, t.name);
    if (o.empty()) o = (t.coef < 0 ? "-" : "") + term;
    else o += (t.coef < 0 ? " - " : " + ") + term;
  }
  if (o.empty()) return fmt::format("{}", constant);
  if (constant != 0) o += fmt::format(" {} {}", constant < 0 ? "-" : "+", std::abs(constant));
  return o;
}

}  // namespace

bool DesignRule::holds(const std::map<std::string, double>& x) const {
  double v = 0;
  for (const auto& [n, c] : coef) v += c * x.at(n);
  if (op == ">=") return v >= constant;
  if (op == ">") return v > constant;
  if (op == "<=") return v <= constant;
  return v < constant;
}

std::vector<DesignRule> texture_rules(const TextureParams& p, const std::vector<std::string>& variables) {
  std::vector<DesignRule> out;
  if (!p.enforce_rules) return out;
  auto varies = [&](const std::string& n) { return std::find(variables.begin(), variables.end(), n) != variables.end(); };
  for (const RuleSpec& r : rule_specs(p, variables)) {
    // Fixed parameters become constants of their side.
    std::vector<Term> lhs, rhs;
    double lc = 0, rc = r.rhs_constant;
    for (const auto& t : r.lhs) varies(t.name) ? lhs.push_back(t) : void(lc += t.coef * parameter_mm(p, t.name));
    for (const auto& t : r.rhs) varies(t.name) ? rhs.push_back(t) : void(rc += t.coef * parameter_mm(p, t.name));
    if (lhs.empty() && rhs.empty()) continue;
    std::map<std::string, double> coef;
    for (const auto& t : lhs) coef[t.name] += t.coef;
    for (const auto& t : rhs) coef[t.name] -= t.coef;
    out.push_back({r.name, side_text(lhs, lc) + " " + r.op + " " + side_text(rhs, rc), std::move(coef), r.op, rc - lc});
  }
  return out;
}

// ------------------------------------------------------------ validate ----

void validate(const TextureParams& p) {
  auto pos = [](double v, const char* key) {
    require(std::isfinite(v) && v > 0, key, mm(v), "rule: must be > 0");
  };
  require(std::isfinite(p.margin_m) && p.margin_m >= 0, "margin_mm", mm(p.margin_m), "rule: must be >= 0");
  pos(p.d50_m, "d50_mm");
  if (p.model == TextureModel::abrasive) {
    const auto& q = p.abrasive;
    pos(q.a0_m, "a0");
    pos(q.b0_m, "b0");
    pos(q.c0_m, "c0");
    pos(q.d0_m, "d0");
    require(std::isfinite(q.height_m) && q.height_m >= 0, "height_mm", mm(q.height_m), "rule: must be >= 0 (0 = b0)");
    require(std::isfinite(q.angle_deg) && std::abs(q.angle_deg) <= 90, "angle_deg", q.angle_deg,
            "rule: -90 <= angle_deg <= 90");
    if (p.enforce_rules) {
      require(q.a0_m >= q.b0_m, "a0", mm(q.a0_m), fmt::format("rule a0 >= b0 (b0 = {}) so particles can pass", mm(q.b0_m)));
      require(q.height() <= p.d50_m, q.height_m > 0 ? "height_mm" : "b0", mm(q.height()),
              fmt::format("rule convex height <= d50 (d50 = {}) so particles can roll over", mm(p.d50_m)));
      require(q.c0_m > 2 * q.a0_m, "c0", mm(q.c0_m),
              fmt::format("rule c0 > 2 a0 (2 a0 = {}): rows spaced wider than the convex", mm(2 * q.a0_m)));
      require(q.d0_m > 2 * q.b0_m, "d0", mm(q.d0_m),
              fmt::format("rule d0 > 2 b0 (2 b0 = {}): convexes spaced wider than the convex", mm(2 * q.b0_m)));
    }
  } else if (p.model == TextureModel::erosive) {
    const auto& q = p.erosive;
    pos(q.e0_m, "e0");
    pos(q.f0_m, "f0");
    pos(q.g0_m, "g0");
    pos(q.h0_m, "h0");
    pos(q.i0_m, "i0");
    pos(q.j0_m, "j0");
    require(std::isfinite(q.spike_height_m) && q.spike_height_m >= 0, "spike_height_mm", mm(q.spike_height_m),
            "rule: must be >= 0 (0 = e0)");
    require(std::isfinite(q.ridge_angle_deg) && std::abs(q.ridge_angle_deg) <= 60, "ridge_angle_deg",
            q.ridge_angle_deg, "rule: -60 <= ridge_angle_deg <= 60");
    if (p.enforce_rules) {
      require(q.j0_m > q.spike_height(), "j0", mm(q.j0_m),
              fmt::format("rule j0 > e0 (e0 = {}): ridges shield the spikes", mm(q.spike_height())));
      require(q.e0_m <= p.d50_m / 2 + 0.0005 + 1e-12, "e0", mm(q.e0_m),
              fmt::format("rule e0 <= d50/2 + 0.5 mm (= {}) so particles roll after impact", mm(p.d50_m / 2 + 0.0005)));
      require(q.h0_m - q.i0_m >= 2 * q.e0_m, "h0", mm(q.h0_m),
              fmt::format("rule h0 - i0 >= 2 e0 (i0 = {}, e0 = {}): a spike row fits between ridges", mm(q.i0_m),
                          mm(q.e0_m)));
      require(q.f0_m <= 4 * p.d50_m, "f0", mm(q.f0_m),
              fmt::format("rule f0 <= 4 d50 (= {}): spike spacing of the order of a particle size", mm(4 * p.d50_m)));
      require(q.g0_m <= 4 * p.d50_m, "g0", mm(q.g0_m),
              fmt::format("rule g0 <= 4 d50 (= {}): spike spacing of the order of a particle size", mm(4 * p.d50_m)));
    }
  }
  if (!p.allow_overlap) {
    if (p.model == TextureModel::abrasive) {
      const auto& q = p.abrasive;
      // Rotated convex: extents along s and w.
      const double ar = q.angle_deg * kPi / 180, ca = std::abs(std::cos(ar)), sa = std::abs(std::sin(ar));
      const double es = std::hypot(q.a0_m * ca, q.b0_m * sa), ew = std::hypot(q.a0_m * sa, q.b0_m * ca);
      // Adjacent rows are clear of each other along s (c0 >= 2 es) or, when
      // staggered, across (d0/2 >= 2 ew) with every second row clear along s.
      require(q.c0_m >= 2 * es || (q.staggered && q.d0_m >= 4 * ew && 2 * q.c0_m >= 2 * es), "c0", mm(q.c0_m),
              fmt::format("rule c0 >= convex length along the flow ({}) or convexes overlap (allow_overlap = true "
                          "to permit)",
                          mm(2 * es)));
      require(q.d0_m >= 2 * ew, "d0", mm(q.d0_m),
              fmt::format("rule d0 >= convex width across the flow ({}) or convexes overlap (allow_overlap = true "
                          "to permit)",
                          mm(2 * ew)));
    } else if (p.model == TextureModel::erosive) {
      const auto& q = p.erosive;
      require(q.f0_m >= 2 * q.e0_m, "f0", mm(q.f0_m),
              fmt::format("rule f0 >= 2 e0 ({}) or spikes overlap (allow_overlap = true to permit)", mm(2 * q.e0_m)));
      require(q.g0_m >= 2 * q.e0_m, "g0", mm(q.g0_m),
              fmt::format("rule g0 >= 2 e0 ({}) or spikes overlap (allow_overlap = true to permit)", mm(2 * q.e0_m)));
      require(q.h0_m > q.i0_m, "h0", mm(q.h0_m),
              fmt::format("rule h0 > i0 ({}) or ridges overlap (allow_overlap = true to permit)", mm(q.i0_m)));
    }
  }
}

// ------------------------------------------------------------- Texture ----

Texture::Texture(std::vector<Bump> bumps, Region region) : bumps_(std::move(bumps)), region_(region) {
  double ext = 0;
  for (const auto& b : bumps_) {
    double s0, s1, w0, w1;
    b.bounds(s0, s1, w0, w1);
    ext = std::max(ext, std::min(s1 - s0, w1 - w0));
  }
  cell_ = std::max(ext, 1e-4);
  for (std::size_t i = 0; i < bumps_.size(); ++i) {
    double s0, s1, w0, w1;
    bumps_[i].bounds(s0, s1, w0, w1);
    for (long a = static_cast<long>(std::floor(s0 / cell_)); a <= static_cast<long>(std::floor(s1 / cell_)); ++a)
      for (long c = static_cast<long>(std::floor(w0 / cell_)); c <= static_cast<long>(std::floor(w1 / cell_)); ++c)
        grid_[key(a, c)].push_back(i);
  }
}

double Texture::height(double s, double w) const {
  if (bumps_.empty()) return 0.0;
  auto it = grid_.find(key(static_cast<long>(std::floor(s / cell_)), static_cast<long>(std::floor(w / cell_))));
  if (it == grid_.end()) return 0.0;
  double h = 0;
  for (std::size_t i : it->second) h = std::max(h, bumps_[i].height(s, w));
  return h;
}

long Texture::bump_near(double s, double w, double margin) const {
  if (bumps_.empty()) return -1;
  const long a0 = static_cast<long>(std::floor((s - margin) / cell_)), a1 = static_cast<long>(std::floor((s + margin) / cell_));
  const long c0 = static_cast<long>(std::floor((w - margin) / cell_)), c1 = static_cast<long>(std::floor((w + margin) / cell_));
  for (long a = a0; a <= a1; ++a)
    for (long c = c0; c <= c1; ++c) {
      auto it = grid_.find(key(a, c));
      if (it == grid_.end()) continue;
      for (std::size_t i : it->second)
        if (bumps_[i].near(s, w, margin)) return static_cast<long>(i);
    }
  return -1;
}

const std::vector<std::size_t>& Texture::candidates(double s, double w) const {
  static const std::vector<std::size_t> none;
  auto it = grid_.find(key(static_cast<long>(std::floor(s / cell_)), static_cast<long>(std::floor(w / cell_))));
  return it == grid_.end() ? none : it->second;
}

std::vector<std::size_t> Texture::bumps_in(double s_lo, double s_hi, double w_lo, double w_hi) const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < bumps_.size(); ++i) {
    double s0, s1, w0, w1;
    bumps_[i].bounds(s0, s1, w0, w1);
    if (s1 >= s_lo && s0 <= s_hi && w1 >= w_lo && w0 <= w_hi) out.push_back(i);
  }
  return out;
}

TextureStats Texture::stats() const {
  TextureStats st;
  st.bumps = bumps_.size();
  st.region_area_m2 = region_.area();
  for (const auto& b : bumps_) {
    st.textured_area_m2 += b.footprint_area();
    st.added_volume_m3 += b.volume();
    st.max_height_m = std::max(st.max_height_m, b.c);
    if (b.shape == Bump::Shape::ridge) ++st.ridges;
    else if (b.shape == Bump::Shape::cone) ++st.spikes;
    else ++st.convexes;
  }
  st.area_fraction = st.region_area_m2 > 0 ? st.textured_area_m2 / st.region_area_m2 : 0;
  return st;
}

// -------------------------------------------------------------- layout ----
namespace {

/// Centred positions x0 + k*step, k = 0..n-1, covering [lo, hi].
std::vector<double> centred(double lo, double hi, double step) {
  std::vector<double> out;
  if (hi < lo - 1e-12) return out;
  const long n = static_cast<long>(std::floor((hi - lo) / step + 1e-9)) + 1;
  const double first = 0.5 * (lo + hi) - 0.5 * static_cast<double>(n - 1) * step;
  for (long k = 0; k < n; ++k) out.push_back(first + static_cast<double>(k) * step);
  return out;
}

bool inside(const Bump& b, double S0, double S1, double W0, double W1) {
  double s0, s1, w0, w1;
  b.bounds(s0, s1, w0, w1);
  const double eps = 1e-12;
  return s0 >= S0 - eps && s1 <= S1 + eps && w0 >= W0 - eps && w1 <= W1 + eps;
}

void check_overlaps(const std::vector<Bump>& bumps) {
  Texture t(bumps, {});
  for (std::size_t i = 0; i < bumps.size(); ++i) {
    const auto& b = bumps[i];
    // Sample the outline of b; any sample inside another bump = overlap.
    const int n = 48;
    for (int k = 0; k < n; ++k) {
      const double ph = 2 * kPi * k / n;
      double u, v;
      if (b.shape == Bump::Shape::ridge) {
        const double len = b.b;
        u = b.a * std::cos(ph);
        v = (std::sin(ph) >= 0 ? 1 : -1) * len + b.a * std::sin(ph) * (b.capped ? 1 : 0);
      } else {
        u = 0.999 * b.a * std::cos(ph);
        v = 0.999 * b.b * std::sin(ph);
      }
      double s, w;
      b.global(u * 0.999, v * 0.999, s, w);
      for (std::size_t j : t.candidates(s, w))
        if (j != i && bumps[j].near(s, w, 0.0))
          throw InputError(fmt::format(
              "texture: bumps {} (s = {}, w = {}) and {} (s = {}, w = {}) overlap: rule bumps must not overlap "
              "(allow_overlap = true to permit)",
              i, mm(b.s), mm(b.w), j, mm(bumps[j].s), mm(bumps[j].w)));
    }
  }
}

std::vector<Bump> abrasive_layout(const TextureParams& tp, const Region& r) {
  const auto& p = tp.abrasive;
  std::vector<Bump> out;
  Bump proto;
  proto.shape = Bump::Shape::ellipsoid;
  proto.a = p.a0_m;
  proto.b = p.b0_m;
  proto.c = p.height();
  proto.angle_rad = p.angle_deg * kPi / 180;
  double s0, s1, w0, w1;
  proto.bounds(s0, s1, w0, w1);
  const double es = 0.5 * (s1 - s0), ew = 0.5 * (w1 - w0), m = tp.margin_m;
  const double S0 = r.s0 + m, S1 = r.s1 - m;
  const double W0 = r.periodic_w ? r.w0 : r.w0 + m, W1 = r.periodic_w ? r.w1 : r.w1 - m;
  const auto rows = centred(S0 + es, S1 - es, p.c0_m);
  if (r.periodic_w) {
    const double k = (r.w1 - r.w0) / p.d0_m;
    require(std::abs(k - std::round(k)) < 1e-6 && std::round(k) >= 1, "slice width", mm(r.w1 - r.w0),
            fmt::format("rule slice width = k * d0 (d0 = {})", mm(p.d0_m)));
    require(p.d0_m / 4 >= ew, "d0", mm(p.d0_m),
            fmt::format("rule d0/4 >= convex half-width ({}) for a periodic slice: a convex would straddle the border",
                        mm(ew)));
  }
  for (std::size_t ri = 0; ri < rows.size(); ++ri) {
    const bool shifted = p.staggered && (ri % 2 == 1);
    std::vector<double> ws;
    if (r.periodic_w) {
      const double phase = shifted ? 0.75 : 0.25;
      for (double wv = r.w0 + phase * p.d0_m; wv < r.w1; wv += p.d0_m) ws.push_back(wv);
    } else {
      const double wc = 0.5 * (W0 + W1) + (shifted ? 0.5 * p.d0_m : 0.0);
      const double half = 0.5 * (W1 - W0) - ew;
      if (half < 0) continue;
      const long kmax = static_cast<long>(std::ceil((half + p.d0_m) / p.d0_m)) + 1;
      for (long k = -kmax; k <= kmax; ++k) ws.push_back(wc + static_cast<double>(k) * p.d0_m);
    }
    for (double wv : ws) {
      Bump b = proto;
      b.s = rows[ri];
      b.w = wv;
      if (inside(b, S0, S1, W0, W1)) out.push_back(b);
    }
  }
  return out;
}

std::vector<Bump> erosive_layout(const TextureParams& tp, const Region& r) {
  const auto& p = tp.erosive;
  std::vector<Bump> out;
  const double m = tp.margin_m;
  const double S0 = r.s0 + m, S1 = r.s1 - m;
  const double W0 = r.periodic_w ? r.w0 : r.w0 + m, W1 = r.periodic_w ? r.w1 : r.w1 - m;
  const double psi = p.ridge_angle_deg * kPi / 180;
  const double a = 0.5 * p.i0_m;
  if (r.periodic_w) {
    require(psi == 0, "ridge_angle_deg", p.ridge_angle_deg, "rule: must be 0 for a periodic slice");
    const double k = (r.w1 - r.w0) / p.f0_m;
    require(std::abs(k - std::round(k)) < 1e-6 && std::round(k) >= 1, "slice width", mm(r.w1 - r.w0),
            fmt::format("rule slice width = k * f0 (f0 = {})", mm(p.f0_m)));
  }
  const double sc = 0.5 * (S0 + S1), wc = 0.5 * (W0 + W1);
  const double cp = std::cos(psi), sp = std::sin(psi);
  // (u, v) frame: u across the ridges (~ s), v along them (~ w).
  auto to_sw = [&](double u, double v, double& s, double& w) {
    s = sc + u * cp + v * sp;
    w = wc - u * sp + v * cp;
  };
  // Extent of the region in u.
  double umin = 1e300, umax = -1e300;
  for (double s : {S0, S1})
    for (double w : {W0, W1}) {
      const double u = (s - sc) * cp - (w - wc) * sp;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
    }
  // v-interval of the line u = const inside [S0+e, S1-e] x [W0+e, W1-e].
  auto v_range = [&](double u, double e, double& vlo, double& vhi) {
    vlo = -1e300;
    vhi = 1e300;
    auto clip = [&](double base, double dir, double lo, double hi) {
      if (std::abs(dir) < 1e-15) {
        if (base < lo || base > hi) vlo = 1e300, vhi = -1e300;
        return;
      }
      double t0 = (lo - base) / dir, t1 = (hi - base) / dir;
      if (t0 > t1) std::swap(t0, t1);
      vlo = std::max(vlo, t0);
      vhi = std::min(vhi, t1);
    };
    clip(sc + u * cp, sp, S0 + e, S1 - e);
    clip(wc - u * sp, cp, W0 + e, W1 - e);
  };
  const auto ridges = centred(umin + a, umax - a, p.h0_m);
  std::vector<double> ridge_u;
  for (double u : ridges) {
    Bump b;
    b.shape = Bump::Shape::ridge;
    b.a = a;
    b.c = p.j0_m;
    b.angle_rad = -psi;
    if (r.periodic_w) {
      b.capped = false;
      b.b = 0.5 * (W1 - W0);
      to_sw(u, 0.0, b.s, b.w);
    } else {
      double vlo, vhi;
      v_range(u, a, vlo, vhi);
      if (vhi - vlo <= 0) continue;
      b.b = 0.5 * (vhi - vlo);
      to_sw(u, 0.5 * (vlo + vhi), b.s, b.w);
    }
    if (!inside(b, S0, S1, W0, W1)) continue;
    out.push_back(b);
    ridge_u.push_back(u);
  }
  Bump spike;
  spike.shape = p.spike_shape == ErosiveParams::SpikeShape::cone ? Bump::Shape::cone : Bump::Shape::ellipsoid;
  spike.a = spike.b = p.e0_m;
  spike.c = p.spike_height();
  const double e = p.e0_m;
  for (std::size_t k = 0; k + 1 < ridge_u.size(); ++k) {
    const auto rows = centred(ridge_u[k] + a + m + e, ridge_u[k + 1] - a - m - e, p.g0_m);
    for (double u : rows) {
      std::vector<double> vs;
      if (r.periodic_w) {
        for (double wv = r.w0 + 0.5 * p.f0_m; wv < r.w1; wv += p.f0_m) vs.push_back(wv - wc);
      } else {
        double vlo, vhi;
        v_range(u, e, vlo, vhi);
        if (vhi < vlo) continue;
        const long kmax = static_cast<long>(std::ceil(std::max(std::abs(vlo), std::abs(vhi)) / p.f0_m)) + 1;
        for (long j = -kmax; j <= kmax; ++j) vs.push_back(static_cast<double>(j) * p.f0_m);
      }
      for (double v : vs) {
        Bump b = spike;
        to_sw(u, v, b.s, b.w);
        if (inside(b, S0, S1, W0, W1)) out.push_back(b);
      }
    }
  }
  return out;
}

}  // namespace

Texture layout_texture(const TextureParams& p, const Region& region) {
  validate(p);
  std::vector<Bump> bumps;
  if (p.model == TextureModel::abrasive) bumps = abrasive_layout(p, region);
  else if (p.model == TextureModel::erosive) bumps = erosive_layout(p, region);
  if (!p.allow_overlap && !bumps.empty()) check_overlaps(bumps);
  return Texture(std::move(bumps), region);
}

}  // namespace bionicwear::design
