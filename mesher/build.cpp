// Design -> wall mesh / closed solid (no CGAL here; the triangulation is in
// cdt.cpp, the checks in checks.cpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <unordered_map>

#include <fmt/format.h>

#include "util/error.hpp"
#include "mesher/mesh_metrics.hpp"
#include "mesher/mesher.hpp"

namespace bionicwear::mesher {
namespace {
using design::Bump;
using design::Design;
using design::Zone;
constexpr double kPi = std::numbers::pi;
/// The most triangles one mesh may have (~3 GB in the triangulation).
constexpr double kMaxTriangles = 1e7;

/// Triangulation of the (s, w) plane with a height per vertex.
struct ParamMesh {
  std::vector<std::array<double, 2>> sw;
  std::vector<double> h;
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<ZoneId> zone;
  double half_bottom = 0;
};

class Builder {
 public:
  Builder(const Design& d, const MeshOptions& o) : d_(d), S_(d.surface), T_(d.texture) {
    dg_ = o.max_edge_m > 0 ? o.max_edge_m : d.params.mesh.max_edge_m;
    eps_ = o.chord_error_m > 0 ? o.chord_error_m : d.params.mesh.chord_error_m;
    require(std::isfinite(dg_) && dg_ > 0, "max_edge", dg_ * 1e3, "rule: must be > 0 mm");
    require(std::isfinite(eps_) && eps_ > 0, "chord_error", eps_ * 1e3, "rule: must be > 0 mm");
    coarse_ = o.thesis_like_coarse;
    hb_ = S_.half_bottom();
    slice_ = o.slice_width_m > 0;
    sides_ = o.include_sides && !slice_ && !S_.is_flat() && S_.side_slant() > 0;
    S0_ = S_.s_min();
    S1_ = S_.s_max();
    if (o.texture_region_only && !T_.empty()) S0_ = T_.region().s0, S1_ = T_.region().s1;
    if (std::isfinite(o.s_begin_m)) S0_ = std::max(S0_, o.s_begin_m);
    if (std::isfinite(o.s_end_m)) S1_ = std::min(S1_, o.s_end_m);
    require(S1_ > S0_, "s range", fmt::format("{:g} .. {:g} mm", S0_ * 1e3, S1_ * 1e3), "rule: must be non-empty");
    if (slice_) {
      require(0.5 * o.slice_width_m <= hb_ + 1e-12, "slice_width", o.slice_width_m * 1e3,
              fmt::format("rule: <= bottom width ({:g} mm)", 2e3 * hb_));
      W0_ = -0.5 * o.slice_width_m;
      W1_ = 0.5 * o.slice_width_m;
    } else {
      W0_ = sides_ ? -S_.w_max() : -hb_;
      W1_ = sides_ ? S_.w_max() : hb_;
    }
    const double est = estimated_triangles();
    if (!(est <= kMaxTriangles))
      throw InputError(fmt::format("max_edge = {:g} mm, chord_error = {:g} mm: the mesh would have about {:.3g} "
                                   "triangles (rule: at most {:.0e}; coarsen max_edge / chord_error or mesh a slice)",
                                   dg_ * 1e3, eps_ * 1e3, est, kMaxTriangles));
  }

  /// Triangles the mesh will have, estimated from the parameter-plane area
  /// and every bump's rings before anything is allocated (within ~2x).
  double estimated_triangles() const {
    double n = 2.31 * (S1_ - S0_) * (W1_ - W0_) / (dg_ * dg_);
    for (const auto& b : T_.bumps()) {
      double s0, s1, w0, w1;
      b.bounds(s0, s1, w0, w1);
      if (s1 <= S0_ || s0 >= S1_) continue;
      const double K = coarse_ ? 1.0 : std::max(1.0, 0.5 * kPi / std::sqrt(8 * eps_ / std::max({b.a, b.b, b.c})));
      double N = coarse_ ? 4.0 : std::max(8.0, 2 * kPi / std::sqrt(8 * eps_ / std::max(b.a, b.b)));
      N = std::max(N, 2 * kPi * std::sqrt(0.5 * (b.a * b.a + b.b * b.b)) / (0.9 * dg_));
      if (b.shape == Bump::Shape::ridge) N = std::max(N, 4 * b.b / dg_);
      n += 2 * K * N;
    }
    return n;
  }

  ParamMesh run() {
    if (S_.is_disk()) disk_lattice();
    else lattice();
    for (const auto& b : T_.bumps()) add_bump(b);
    std::vector<std::uint32_t> alias;
    auto tris = triangulate_2d(pts_, cons_, dg_, &alias);
    ParamMesh m;
    m.half_bottom = hb_;
    // heights of the points added by the triangulation
    for (std::size_t i = h_.size(); i < pts_.size(); ++i) {
      const auto& p = pts_[i];
      h_.push_back(std::abs(p[1]) <= hb_ + 1e-12 ? T_.height(p[0], p[1]) : 0.0);
    }
    // compact: drop unreferenced points
    std::vector<std::uint32_t> map(pts_.size(), 0xffffffffu);
    for (auto& t : tris)
      for (auto& v : t) {
        if (map[v] == 0xffffffffu) {
          map[v] = static_cast<std::uint32_t>(m.sw.size());
          m.sw.push_back(pts_[v]);
          m.h.push_back(h_[v]);
        }
        v = map[v];
      }
    m.tris = std::move(tris);
    m.zone.resize(m.tris.size());
    for (std::size_t f = 0; f < m.tris.size(); ++f) {
      const auto& t = m.tris[f];
      const double cs = (m.sw[t[0]][0] + m.sw[t[1]][0] + m.sw[t[2]][0]) / 3;
      const double cw = (m.sw[t[0]][1] + m.sw[t[1]][1] + m.sw[t[2]][1]) / 3;
      const double mh = std::max({m.h[t[0]], m.h[t[1]], m.h[t[2]]});
      Zone z;
      if (std::abs(cw) <= hb_ && (mh > 0 || T_.bump_near(cs, cw, 0.0) >= 0)) z = Zone::texture;
      else z = S_.zone_at(cs, cw);
      m.zone[f] = static_cast<ZoneId>(z);
    }
    return m;
  }

 private:
  std::uint32_t add(double s, double w, double h) {
    pts_.push_back({s, w});
    h_.push_back(h);
    return static_cast<std::uint32_t>(pts_.size() - 1);
  }
  void con(std::uint32_t a, std::uint32_t b) { cons_.push_back({a, b}); }
  bool near_bump(double s, double w) const {
    return std::abs(w) <= hb_ + 1e-12 && T_.bump_near(s, w, 0.4 * dg_) >= 0;
  }

  void lattice() {
    const double hw = 0.97 * dg_, hs = hw * std::sqrt(3.0) / 2;
    std::vector<double> sbreak{S0_};
    if (!S_.is_flat())
      for (const auto& z : S_.zones())
        if (z.s_end > S0_ + 1e-9 && z.s_end < S1_ - 1e-9) sbreak.push_back(z.s_end);
    sbreak.push_back(S1_);
    std::vector<double> wbreak{W0_};
    if (sides_) wbreak.push_back(-hb_), wbreak.push_back(hb_);
    wbreak.push_back(W1_);
    struct Col {
      double s;
      bool brk;
      bool shifted;
    };
    std::vector<Col> cols;
    for (std::size_t i = 0; i + 1 < sbreak.size(); ++i) {
      const double len = sbreak[i + 1] - sbreak[i];
      const long n = std::max(1L, static_cast<long>(std::ceil(len / hs - 1e-9)));
      for (long j = (i == 0 ? 0 : 1); j <= n; ++j) {
        const bool brk = j == 0 || j == n;
        cols.push_back({j == n ? sbreak[i + 1] : sbreak[i] + len * static_cast<double>(j) / static_cast<double>(n), brk,
                        !brk && (j % 2 == 1)});
      }
    }
    std::vector<std::uint32_t> fold_lo, fold_hi;  // along s
    std::vector<bool> fold_lo_ok, fold_hi_ok;
    for (const auto& c : cols) {
      std::vector<std::uint32_t> colpts;  // for break columns: kNone = gap
      const std::uint32_t gap = 0xffffffffu;
      for (std::size_t p = 0; p + 1 < wbreak.size(); ++p) {
        const double a = wbreak[p], b = wbreak[p + 1];
        const long m = std::max(1L, static_cast<long>(std::ceil((b - a) / hw - 1e-9)));
        const double dw = (b - a) / static_cast<double>(m);
        std::vector<double> ws;
        if (p == 0) ws.push_back(a);
        if (c.shifted)
          for (long k = 0; k < m; ++k) ws.push_back(a + (static_cast<double>(k) + 0.5) * dw);
        else
          for (long k = 1; k < m; ++k) ws.push_back(a + static_cast<double>(k) * dw);
        ws.push_back(b);
        for (double w : ws) {
          std::uint32_t id = gap;
          if (!near_bump(c.s, w)) id = add(c.s, w, 0.0);
          colpts.push_back(id);
          if (sides_ && w == -hb_) fold_lo.push_back(id);
          if (sides_ && w == hb_) fold_hi.push_back(id);
        }
      }
      if (c.brk)
        for (std::size_t k = 0; k + 1 < colpts.size(); ++k)
          if (colpts[k] != gap && colpts[k + 1] != gap) con(colpts[k], colpts[k + 1]);
    }
    for (auto* f : {&fold_lo, &fold_hi})
      for (std::size_t k = 0; k + 1 < f->size(); ++k)
        if ((*f)[k] != 0xffffffffu && (*f)[k + 1] != 0xffffffffu) con((*f)[k], (*f)[k + 1]);
  }

  void disk_lattice() {
    const double R = S_.params().disk_radius_m;
    const long N = std::max(16L, static_cast<long>(std::ceil(2 * kPi * R / (0.97 * dg_))));
    for (long k = 0; k < N; ++k) {
      const double ph = 2 * kPi * static_cast<double>(k) / static_cast<double>(N);
      add(R * std::cos(ph), R * std::sin(ph), 0.0);
    }
    const double rin = R * std::cos(kPi / static_cast<double>(N)) - 0.3 * dg_;
    const double hw = 0.97 * dg_, hs = hw * std::sqrt(3.0) / 2;
    const long ns = static_cast<long>(std::ceil(R / hs));
    for (long i = -ns; i <= ns; ++i) {
      const double s = static_cast<double>(i) * hs;
      const double off = (i % 2) ? 0.5 * hw : 0.0;
      const long nw = static_cast<long>(std::ceil(R / hw)) + 1;
      for (long j = -nw; j <= nw; ++j) {
        const double w = static_cast<double>(j) * hw + off;
        if (std::hypot(s, w) < rin && !near_bump(s, w)) add(s, w, 0.0);
      }
    }
  }

  // Rings of a bump: number of profile steps and of segments on a ring.
  int profile_steps(double rho) const {
    if (coarse_) return 1;
    const double dt = std::sqrt(8 * eps_ / rho);
    return std::max(1, static_cast<int>(std::ceil(0.5 * kPi / dt - 1e-9)));
  }
  int ring_segments(double rmax, double perimeter) const {
    int n;
    if (coarse_) n = 4;
    else n = std::max(8, static_cast<int>(std::ceil(2 * kPi / std::sqrt(8 * eps_ / rmax))));
    n = std::max(n, static_cast<int>(std::ceil(perimeter / (0.9 * dg_))));
    return n + (n % 2);
  }

  void check_inside(const Bump& b) const {
    double s0, s1, w0, w1;
    b.bounds(s0, s1, w0, w1);
    if (s1 <= S0_ || s0 >= S1_) return;
    if (s0 < S0_ - 1e-12 || s1 > S1_ + 1e-12)
      throw InputError(fmt::format("mesh s range {:g} .. {:g} mm cuts the bump at s = {:g} mm: rule a bump must lie "
                                   "wholly inside or outside the meshed range",
                                   S0_ * 1e3, S1_ * 1e3, b.s * 1e3));
  }

  std::uint32_t add_local(const Bump& b, double u, double v, double h) {
    double s, w;
    b.global(u, v, s, w);
    if (!b.capped) w = std::clamp(w, W0_, W1_);
    return add(s, w, h);
  }

  void add_bump(const Bump& b) {
    double s0, s1, w0, w1;
    b.bounds(s0, s1, w0, w1);
    check_inside(b);
    if (s1 <= S0_ || s0 >= S1_) return;
    if (b.shape == Bump::Shape::ridge) return add_ridge(b);
    const bool cone = b.shape == Bump::Shape::cone;
    const int K = cone ? 1 : profile_steps(std::max({b.a, b.b, b.c}));
    const double dt = 0.5 * kPi / K;
    const double comp = 1 + 2.0 / 3.0 * (1 - std::cos(0.5 * dt));  // secant correction of the profile
    add_local(b, 0, 0, b.c);
    for (int k = 1; k <= K; ++k) {
      const double t = k * dt;
      const double sr = k == K ? 1.0 : std::sin(t) * comp;
      const double hr = k == K ? 0.0 : b.c * std::cos(t) * comp;
      const int N = ring_segments(std::max(b.a, b.b) * sr, 2 * kPi * std::sqrt(0.5 * (b.a * b.a + b.b * b.b)) * sr);
      const double th = 2 * kPi / N;
      // ring polygon area = ellipse area (fine mode); inscribed like the thesis's meshes when coarse
      const double fN = coarse_ ? 1.0 : std::sqrt(th / std::sin(th));
      const double ph0 = (k % 2) ? 0.0 : 0.5 * th;
      const std::uint32_t first = static_cast<std::uint32_t>(pts_.size());
      for (int j = 0; j < N; ++j) {
        const double ph = ph0 + j * th;
        add_local(b, b.a * sr * fN * std::cos(ph), b.b * sr * fN * std::sin(ph), hr);
      }
      for (int j = 0; j < N; ++j) con(first + j, first + (j + 1) % N);
    }
  }

  void add_ridge(const Bump& b) {
    const int K = profile_steps(std::max(b.a, b.c));
    const double dt = 0.5 * kPi / K;
    const double comp = 1 + 2.0 / 3.0 * (1 - std::cos(0.5 * dt));
    const int nL = std::max(1, static_cast<int>(std::ceil(2 * b.b / (0.9 * dg_))));
    std::vector<double> vs(nL + 1);
    for (int j = 0; j <= nL; ++j) vs[j] = -b.b + 2 * b.b * j / nL;
    vs.back() = b.b;
    // axis line
    std::uint32_t prev = add_local(b, 0, vs[0], b.c);
    for (int j = 1; j <= nL; ++j) {
      std::uint32_t id = add_local(b, 0, vs[j], b.c);
      con(prev, id);
      prev = id;
    }
    for (int k = 1; k <= K; ++k) {
      const double t = k * dt;
      const double d = b.a * (k == K ? 1.0 : std::sin(t) * comp);
      const double hr = k == K ? 0.0 : b.c * std::cos(t) * comp;
      std::vector<std::uint32_t> loop;
      for (int j = 0; j <= nL; ++j) loop.push_back(add_local(b, d, vs[j], hr));  // right, -b -> +b
      const int Nc = b.capped ? std::max(2, ring_segments(d, 2 * kPi * d) / 2) : 0;
      for (int i = 1; i < Nc; ++i) {
        const double ph = kPi * i / Nc;
        loop.push_back(add_local(b, d * std::cos(ph), b.b + d * std::sin(ph), hr));
      }
      const std::size_t left_start = loop.size();
      for (int j = nL; j >= 0; --j) loop.push_back(add_local(b, -d, vs[j], hr));  // left, +b -> -b
      for (int i = 1; i < Nc; ++i) {
        const double ph = kPi + kPi * i / Nc;
        loop.push_back(add_local(b, d * std::cos(ph), -b.b + d * std::sin(ph), hr));
      }
      if (b.capped) {
        for (std::size_t j = 0; j < loop.size(); ++j) con(loop[j], loop[(j + 1) % loop.size()]);
      } else {
        for (std::size_t j = 0; j + 1 < left_start; ++j) con(loop[j], loop[j + 1]);
        for (std::size_t j = left_start; j + 1 < loop.size(); ++j) con(loop[j], loop[j + 1]);
      }
    }
  }

  const Design& d_;
  const design::ChuteSurface& S_;
  const design::Texture& T_;
  double dg_ = 0, eps_ = 0, hb_ = 0, S0_ = 0, S1_ = 0, W0_ = 0, W1_ = 0;
  bool coarse_ = false, slice_ = false, sides_ = false;
  std::vector<std::array<double, 2>> pts_;
  std::vector<double> h_;
  std::vector<std::array<std::uint32_t, 2>> cons_;
};

/// The design actually meshed: a periodic re-layout for slices.
Design meshed_design(const Design& d, const MeshOptions& o) {
  if (o.slice_width_m <= 0 || d.params.texture.model == design::TextureModel::none) return d;
  design::Region r = design::texture_region(d.params, d.surface);
  r.w0 = -0.5 * o.slice_width_m;
  r.w1 = 0.5 * o.slice_width_m;
  r.periodic_w = true;
  return design::build_design(d.params, &r);
}

WallMesh lift(const Design& d, const ParamMesh& m) {
  WallMesh w;
  w.zone_names = design::zone_names();
  w.vertices.reserve(m.sw.size());
  w.surface_coords.reserve(m.sw.size());
  for (std::size_t i = 0; i < m.sw.size(); ++i) {
    w.vertices.push_back(d.surface.point(m.sw[i][0], m.sw[i][1], m.h[i]));
    w.surface_coords.push_back({m.sw[i][0], m.sw[i][1], m.h[i]});
  }
  w.triangles = m.tris;
  w.zone = m.zone;
  return w;
}

void fill_report(const Design& d, const ParamMesh& m, const WallMesh& w, MeshReport& r) {
  r.triangles = w.num_triangles();
  r.vertices = w.num_vertices();
  r.area_m2 = mesh_area(w);
  r.added_volume_m3 = 0;
  r.max_height_m = 0;
  for (const auto& t : m.tris) {
    const auto &a = m.sw[t[0]], &b = m.sw[t[1]], &c = m.sw[t[2]];
    const double A = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
    r.added_volume_m3 += A * (m.h[t[0]] + m.h[t[1]] + m.h[t[2]]) / 3;
  }
  for (double h : m.h) r.max_height_m = std::max(r.max_height_m, h);
  // bumps actually meshed
  double s_lo = 1e300, s_hi = -1e300, w_lo = 1e300, w_hi = -1e300;
  for (const auto& p : m.sw) s_lo = std::min(s_lo, p[0]), s_hi = std::max(s_hi, p[0]), w_lo = std::min(w_lo, p[1]),
                             w_hi = std::max(w_hi, p[1]);
  r.bumps = 0;
  r.exact_bump_volume_m3 = 0;
  for (const auto& b : d.texture.bumps()) {
    double s0, s1, w0, w1;
    b.bounds(s0, s1, w0, w1);
    if (s0 >= s_lo - 1e-12 && s1 <= s_hi + 1e-12) {
      ++r.bumps;
      r.exact_bump_volume_m3 += b.volume();
    }
  }
  r.max_edge_m = edge_stats(w).max_edge_m;
}

}  // namespace

WallMesh build_wall_mesh(const Design& design_in, const MeshOptions& options, MeshReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  const Design d = meshed_design(design_in, options);
  ParamMesh m = Builder(d, options).run();
  WallMesh w = lift(d, m);
  if (report) {
    fill_report(d, m, w, *report);
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return w;
}

WallMesh build_solid(const Design& design_in, MeshOptions options, MeshReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  options.include_sides = options.solid_include_sides;
  const Design d = meshed_design(design_in, options);
  ParamMesh m = Builder(d, options).run();
  WallMesh w = lift(d, m);
  MeshReport front;
  if (report) fill_report(d, m, w, front);
  const double t = d.params.chute.thickness_m;
  const auto nv = static_cast<std::uint32_t>(m.sw.size());
  for (std::uint32_t i = 0; i < nv; ++i) {
    w.vertices.push_back(d.surface.point(m.sw[i][0], m.sw[i][1], -t));
    w.surface_coords.push_back({m.sw[i][0], m.sw[i][1], -t});
  }
  const std::size_t nf = m.tris.size();
  std::unordered_map<std::uint64_t, int> edges;  // directed edge -> count
  auto key = [](std::uint32_t a, std::uint32_t b) { return (static_cast<std::uint64_t>(a) << 32) | b; };
  edges.reserve(3 * nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto tr = m.tris[f];
    w.triangles.push_back({tr[0] + nv, tr[2] + nv, tr[1] + nv});
    w.zone.push_back(static_cast<ZoneId>(Zone::back));
    for (int k = 0; k < 3; ++k) edges[key(tr[k], tr[(k + 1) % 3])]++;
  }
  std::vector<std::uint64_t> border;
  for (const auto& [e, c] : edges) {
    const auto a = static_cast<std::uint32_t>(e >> 32), b = static_cast<std::uint32_t>(e & 0xffffffffu);
    if (!edges.count(key(b, a))) border.push_back(e);
  }
  std::sort(border.begin(), border.end());  // deterministic output
  for (std::uint64_t e : border) {
    const auto a = static_cast<std::uint32_t>(e >> 32), b = static_cast<std::uint32_t>(e & 0xffffffffu);
    w.triangles.push_back({b, a, a + nv});
    w.triangles.push_back({b, a + nv, b + nv});
    w.zone.push_back(static_cast<ZoneId>(Zone::rim));
    w.zone.push_back(static_cast<ZoneId>(Zone::rim));
  }
  if (report) {
    *report = front;
    report->triangles = w.num_triangles();
    report->vertices = w.num_vertices();
    report->area_m2 = mesh_area(w);
    report->volume_m3 = mesh_signed_volume(w);
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return w;
}

}  // namespace bionicwear::mesher
