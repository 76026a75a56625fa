#include "dem/core/system.hpp"

#include "dem/core/binary_io.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>
#include <sstream>

#include <fmt/format.h>

#include "dem/wear/wear.hpp"
#include "dem/walls/triangle.hpp"
#include "util/error.hpp"

namespace bionicwear::dem {

namespace {

inline int thread_id() { return omp_get_thread_num(); }

// Thread t's share [lo, hi) of the particles 0 .. n-1 when the loop's cost
// is uneven (a chute's near-wall particles sit together after a re-sort):
// contiguous and in thread order, so that per-thread buffers joined in
// thread order are in particle order (the wear booking, the candidate
// lists), split where the cost `cum(i)` of particles 0 .. i-1 (non-
// decreasing) reaches t / nt of the total.  Every thread computes the same
// boundaries, so neighbours' shares meet exactly.
template <class Cum>
std::pair<size_t, size_t> thread_range(size_t n, int t, int nt, const Cum& cum) {
  if (nt <= 1) return {0, n};
  const double total = cum(n);
  auto split = [&](int s) -> size_t {
    if (s <= 0) return 0;
    if (s >= nt) return n;
    const double target = total * s / nt;
    size_t a = 0, b = n;  // the first i with cum(i) >= target
    while (a < b) {
      const size_t m = a + (b - a) / 2;
      if (cum(m) < target)
        a = m + 1;
      else
        b = m;
    }
    return a;
  };
  return {split(t), split(t + 1)};
}
}  // namespace

System::System(MaterialTable materials, SimParams params) : mats_(std::move(materials)), params_(params) {
  mats_.finalize();
  require(params_.dt > 0 && std::isfinite(params_.dt), "time.dt", params_.dt, "must be > 0 (s)");
  if (params_.periodic_axis >= 0) {
    require(params_.periodic_axis <= 2, "periodic.axis", params_.periodic_axis, "must be x, y or z");
    require(params_.periodic_hi > params_.periodic_lo, "periodic.max", params_.periodic_hi,
            "must exceed periodic.min");
  }
  require(params_.merge_angle_deg >= 0 && params_.merge_angle_deg < 90, "walls.merge_angle_deg",
          params_.merge_angle_deg, "must lie in [0, 90)");
  require(params_.max_overlap_fraction > 0, "blowup.max_overlap_fraction", params_.max_overlap_fraction,
          "must be > 0");
  require(params_.max_speed > 0, "blowup.max_speed", params_.max_speed, "must be > 0 (m/s)");
}

int System::add_wall(Wall w) {
  require(w.material() >= 0 && w.material() < mats_.size(), "walls." + w.name() + ".material", w.material(),
          "unknown material");
  walls_.push_back(std::move(w));
  walls_.back().set_time(time_);
  need_rebuild_ = true;
  bins_reach_ = 0;  // bins of the new wall are built at the next rebuild
  return static_cast<int>(walls_.size() - 1);
}

size_t System::add_particle(const ParticleInit& p) {
  require(p.radius > 0 && std::isfinite(p.radius), "particle.radius", p.radius, "must be > 0 (m)");
  require(p.material >= 0 && p.material < mats_.size(), "particle.material", p.material, "unknown material");
  const Material& M = mats_[p.material];
  const double m = M.density_kg_m3 * 4.0 / 3.0 * M_PI * p.radius * p.radius * p.radius;
  x_.push_back(p.position);
  v_.push_back(p.velocity);
  w_.push_back((p.flags & kNoRotation) ? Vec3{} : p.omega);
  f_.push_back(params_.gravity * m + p.body_force);
  t_.push_back({});
  x0_.push_back(p.position);
  xw0_.push_back(p.position);
  bf_.push_back(p.body_force);
  r_.push_back(p.radius);
  m_.push_back(m);
  inv_m_.push_back(1.0 / m);
  inv_i_.push_back((p.flags & kNoRotation) ? 0.0 : 1.0 / (0.4 * m * p.radius * p.radius));
  mat_.push_back(p.material);
  id_.push_back(next_id_++);
  flags_.push_back(p.flags);
  slots_.resize(slots_.size() + kMaxWallContacts);
  ns_.push_back(0);
  flag_.push_back(0);
  // Keep the pair history valid for the next rebuild: the new particle gets
  // an empty list (otherwise the size mismatch dropped every tangential
  // spring each time a factory inserted particles).
  if (nb_start_.size() == x_.size()) nb_start_.push_back(nb_start_.back());
  // While the lists are otherwise valid, the particle is listed at the end
  // of the next step without a rebuild (list_new_particles), at a reference
  // position that puts its displacement at the common shift; a particle
  // larger than any at the last rebuild needs new cells and wall bins.
  if (need_rebuild_ || nb_start_.size() != x_.size() + 1 || p.radius > list_rmax_)
    need_rebuild_ = true;
  else
    x0_.back() = p.position - shift_u_;
  return x_.size() - 1;
}

void System::reserve(size_t n) {
  for (auto* v : {&x_, &v_, &w_, &f_, &t_, &x0_, &xw0_, &bf_}) v->reserve(n);
  for (auto* v : {&r_, &m_, &inv_m_, &inv_i_}) v->reserve(n);
  mat_.reserve(n);
  id_.reserve(n);
  flags_.reserve(n);
  ns_.reserve(n);
  flag_.reserve(n);
  slots_.reserve(n * kMaxWallContacts);
}

double System::max_radius() const {
  double r = 0;
  for (double q : r_) r = std::max(r, q);
  return r;
}

double System::kinetic_energy() const {
  double e = 0;
  for (size_t i = 0; i < size(); ++i) {
    e += 0.5 * m_[i] * norm2(v_[i]);
    if (inv_i_[i] > 0) e += 0.5 * norm2(w_[i]) / inv_i_[i];
  }
  return e;
}

int System::add_plane_sensor(const Vec3& p, const Vec3& n) {
  require(norm2(n) > 0, "sensors.normal", "(0,0,0)", "must be non-zero");
  require(sensor_p_.size() < 8, "sensors", sensor_p_.size() + 1, "at most 8 plane sensors");
  sensor_p_.push_back(p);
  sensor_n_.push_back(normalized(n));
  sensor_fixed_.push_back(0);
  sensor_count_.push_back(0);
  return static_cast<int>(sensor_p_.size() - 1);
}

Vec3 System::min_image(Vec3 d) const {
  if (params_.periodic_axis >= 0) {
    const double L = params_.periodic_hi - params_.periodic_lo;
    double& c = d[params_.periodic_axis];
    if (c > 0.5 * L) c -= L;
    else if (c < -0.5 * L) c += L;
  }
  return d;
}

// ---------------------------------------------------------------------------
// Removal (stable) with history remap.
void System::remove_particles(const std::vector<char>& remove) {
  const size_t n = size();
  std::vector<uint32_t> new2old;
  new2old.reserve(n);
  for (size_t i = 0; i < n; ++i)
    if (!remove[i]) new2old.push_back(static_cast<uint32_t>(i));
  if (new2old.size() == n) return;
  // With valid lists the remaining particles keep them (dropping a particle
  // leaves every other pair's bound intact): translated, no rebuild.
  const bool keep = !need_rebuild_ && listed_n_ == n && nb_start_.size() == n + 1 && wc_start_.size() == n + 1 &&
                    nb_touch_.size() == nb_j_.size() && wrap_.size() == n;
  // Old neighbour history keyed by old indices (kept for the import).
  std::vector<uint32_t> old_start = nb_start_, old_j = nb_j_;
  std::vector<Vec3> old_xi = nb_xi_;
  std::vector<uint8_t> old_touch = nb_touch_;
  if (old_touch.size() != old_j.size()) old_touch.assign(old_j.size(), 0);
  std::vector<uint32_t> old2new(n, UINT32_MAX);
  for (size_t k = 0; k < new2old.size(); ++k) old2new[new2old[k]] = static_cast<uint32_t>(k);
  auto compact = [&](auto& vec) {
    for (size_t k = 0; k < new2old.size(); ++k) vec[k] = vec[new2old[k]];
    vec.resize(new2old.size());
  };
  compact(x_); compact(v_); compact(w_); compact(f_); compact(t_); compact(x0_); compact(xw0_); compact(bf_);
  compact(r_); compact(m_); compact(inv_m_); compact(inv_i_); compact(mat_); compact(id_); compact(flags_);
  compact(ns_); compact(flag_);
  for (size_t k = 0; k < new2old.size(); ++k)
    for (int s = 0; s < kMaxWallContacts; ++s)
      slots_[k * kMaxWallContacts + s] = slots_[new2old[k] * kMaxWallContacts + s];
  slots_.resize(new2old.size() * kMaxWallContacts);
  // Translate the old list to new indices, dropping removed particles.
  std::vector<uint32_t> ns(new2old.size() + 1, 0), nj;
  std::vector<Vec3> nxi;
  std::vector<uint8_t> ntouch;
  if (!old_start.empty()) {
    for (size_t k = 0; k < new2old.size(); ++k) {
      const uint32_t oi = new2old[k];
      for (uint32_t q = old_start[oi]; q < old_start[oi + 1]; ++q) {
        const uint32_t nj_ = old2new[old_j[q]];
        if (nj_ == UINT32_MAX) continue;
        nj.push_back(nj_);
        nxi.push_back(old_xi[q]);
        ntouch.push_back(old_touch[q]);
      }
      ns[k + 1] = static_cast<uint32_t>(nj.size());
    }
    nb_start_ = std::move(ns);
    nb_j_ = std::move(nj);
    nb_xi_ = std::move(nxi);
    nb_touch_ = std::move(ntouch);
  }
  if (!keep) {
    need_rebuild_ = true;
    return;
  }
  const size_t m = new2old.size();
  build_reverse_index();
  std::vector<uint32_t> ws(m + 1, 0), wt;
  std::vector<uint16_t> ww;
  std::vector<int8_t> wsh;
  wt.reserve(wc_tri_.size());
  ww.reserve(wc_tri_.size());
  wsh.reserve(wc_tri_.size());
  for (size_t k = 0; k < m; ++k) {
    const uint32_t oi = new2old[k];
    for (uint32_t q = wc_start_[oi]; q < wc_start_[oi + 1]; ++q) {
      wt.push_back(wc_tri_[q]);
      ww.push_back(wc_wall_[q]);
      wsh.push_back(wc_shift_[q]);
    }
    ws[k + 1] = static_cast<uint32_t>(wt.size());
  }
  wc_start_ = std::move(ws);
  wc_tri_ = std::move(wt);
  wc_wall_ = std::move(ww);
  wc_shift_ = std::move(wsh);
  compact(wrap_);
  listed_n_ = m;
}

// Spatial re-sort: particle k of the new order is new2old[k] of the old.
// The neighbour history is carried over (a pair whose order flips gets its
// tangential history negated, as it is stored for the lower index).
void System::permute(const std::vector<uint32_t>& new2old) {
  const size_t n = size();
  std::vector<uint32_t> old2new(n);
  for (size_t k = 0; k < n; ++k) old2new[new2old[k]] = static_cast<uint32_t>(k);
  auto perm = [&](auto& vec) {
    auto tmp = vec;
    for (size_t k = 0; k < n; ++k) vec[k] = tmp[new2old[k]];
  };
  perm(x_); perm(v_); perm(w_); perm(f_); perm(t_); perm(x0_); perm(xw0_); perm(bf_);
  perm(r_); perm(m_); perm(inv_m_); perm(inv_i_); perm(mat_); perm(id_); perm(flags_);
  perm(ns_); perm(flag_);
  {
    auto tmp = slots_;
    for (size_t k = 0; k < n; ++k)
      for (int s = 0; s < kMaxWallContacts; ++s)
        slots_[k * kMaxWallContacts + s] = tmp[new2old[k] * kMaxWallContacts + s];
  }
  if (nb_start_.size() == n + 1) {
    struct P { uint32_t a, b; Vec3 xi; };
    std::vector<P> pairs;
    for (size_t i = 0; i < n; ++i)
      for (uint32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k) {
        if (nb_xi_[k] == Vec3{}) continue;
        uint32_t a = old2new[i], b = old2new[nb_j_[k]];
        Vec3 xi = nb_xi_[k];
        if (a > b) {
          std::swap(a, b);
          xi = -xi;
        }
        pairs.push_back({a, b, xi});
      }
    std::sort(pairs.begin(), pairs.end(), [](const P& p, const P& q) { return p.a != q.a ? p.a < q.a : p.b < q.b; });
    nb_start_.assign(n + 1, 0);
    nb_j_.resize(pairs.size());
    nb_xi_.resize(pairs.size());
    for (size_t k = 0; k < pairs.size(); ++k) {
      ++nb_start_[pairs[k].a + 1];
      nb_j_[k] = pairs[k].b;
      nb_xi_[k] = pairs[k].xi;
    }
    for (size_t i = 0; i < n; ++i) nb_start_[i + 1] += nb_start_[i];
  }
}

// ---------------------------------------------------------------------------
// Neighbour list, wall candidates.
void System::rebuild(bool reorder, bool walls) {
  if (reorder && !walls) throw std::logic_error("System::rebuild: a re-sort needs the wall candidates rebuilt");
  const size_t n = size();
  if (wc_start_.size() != n + 1) walls = true;  // particles added since the last refresh have none
  const double rmax = std::max(max_radius(), 1e-12);
  if (skin_ <= 0 && (params_.skin > 0 || n > 0)) skin_ = params_.skin > 0 ? params_.skin : 0.4 * rmax;
  if (wall_skin_ <= 0) wall_skin_ = params_.wall_skin > 0 ? params_.wall_skin : skin_;
  // Triangle bins sized for the largest query reach; rebuilt when a larger
  // particle arrives (a factory starts from an empty system).
  if (rmax + wall_skin_ > bins_reach_) {
    bins_reach_ = rmax + wall_skin_;
    for (auto& w : walls_) w.build_bins(bins_reach_);
  }
  ++rebuilds_;
  if (reorder && size() > 1) {
    // Sort by a coarse cell key (cells of 4 max diameters, z-y-x order) so
    // that neighbours sit close in memory.  Deterministic: depends only on
    // the positions and radii (not on the skin, so that the skin stays a
    // speed setting: results are the same to the last bit for any skin).
    Vec3 lo{1e300, 1e300, 1e300};
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], x_[i][k]);
    const double h = 8 * rmax;
    std::vector<std::pair<uint64_t, uint32_t>> key(n);
    for (size_t i = 0; i < n; ++i) {
      const uint64_t cx = static_cast<uint64_t>((x_[i].x - lo.x) / h), cy = static_cast<uint64_t>((x_[i].y - lo.y) / h),
                     cz = static_cast<uint64_t>((x_[i].z - lo.z) / h);
      key[i] = {(std::min<uint64_t>(cz, 0x1fffff) << 42) | (std::min<uint64_t>(cy, 0x1fffff) << 21) | std::min<uint64_t>(cx, 0x1fffff),
                static_cast<uint32_t>(i)};
    }
    std::sort(key.begin(), key.end());
    std::vector<uint32_t> new2old(n);
    for (size_t k = 0; k < n; ++k) new2old[k] = key[k].second;
    permute(new2old);
  }

  std::vector<uint32_t> old_start, old_j;
  std::vector<Vec3> old_xi;
  old_start.swap(nb_start_);
  old_j.swap(nb_j_);
  old_xi.swap(nb_xi_);
  if (old_start.size() != n + 1) old_start.clear();

  bin_cells(x_, rmax);
  const int nthr = omp_get_max_threads();
  std::vector<std::vector<uint32_t>>& tj = thread_nb_;  // kept between rebuilds (capacity)
  if (tj.size() < static_cast<size_t>(nthr)) tj.resize(static_cast<size_t>(nthr));
  for (auto& b : tj) b.clear();
  std::vector<size_t> tfirst(static_cast<size_t>(nthr), n);
  nb_start_.assign(n + 1, 0);
#pragma omp parallel if (n >= params_.parallel_min)
  {
    const int tid = thread_id();
    auto& buf = tj[static_cast<size_t>(tid)];
#pragma omp for schedule(static)
    for (size_t i = 0; i < n; ++i) {
      if (tfirst[static_cast<size_t>(tid)] == n) tfirst[static_cast<size_t>(tid)] = i;
      nb_start_[i + 1] = scan_cells(x_[i], r_[i], rmax, i + 1, buf);
    }
  }
  for (size_t i = 0; i < n; ++i) nb_start_[i + 1] += nb_start_[i];
  const size_t np = nb_start_[n];
  nb_j_.resize(np);
  for (int t = 0; t < nthr; ++t)
    if (!tj[static_cast<size_t>(t)].empty())
      std::copy(tj[static_cast<size_t>(t)].begin(), tj[static_cast<size_t>(t)].end(),
                nb_j_.begin() + nb_start_[tfirst[static_cast<size_t>(t)]]);
  nb_xi_.assign(np, Vec3{});
  // Import history from the old list (same indices).  A pair that carries
  // tangential history was touching at the last step: it is flagged, so
  // that compute_forces clears the history if it has separated now.
  // (Unflagged, a pair that separated right at a rebuild kept its spring
  // and met again with it: results depended on the rebuild timing.)
  nb_touch_.assign(np, 0);
  if (!old_start.empty()) {
#pragma omp parallel for schedule(static) if (n >= params_.parallel_min)
    for (size_t i = 0; i < n; ++i) {
      if (old_start[i] == old_start[i + 1]) continue;
      const uint32_t* ob = old_j.data() + old_start[i];
      const uint32_t* oe = old_j.data() + old_start[i + 1];
      for (uint32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k) {
        const uint32_t* it = std::lower_bound(ob, oe, nb_j_[k]);
        if (it == oe || *it != nb_j_[k]) continue;
        const Vec3 xi = old_xi[static_cast<size_t>(it - old_j.data())];
        nb_xi_[k] = xi;
        nb_touch_[k] = xi.x != 0 || xi.y != 0 || xi.z != 0;
      }
    }
  }
  build_reverse_index();

  if (walls) refresh_wall_candidates();
  x0_ = x_;
  shift_u_ = Vec3{};
  need_rebuild_ = false;
  listed_n_ = n;
  list_rmax_ = n ? rmax : 0;
}

// ---------------------------------------------------------------------------
// Cell grid of the pair search.  Cells of half the largest cutoff (2 rmax +
// skin); each particle visits the cells its own cutoff r_i + rmax + skin
// reaches, so a small particle in a polydisperse bed scans a much smaller
// volume than a 27-cell stencil of the largest cutoff.  The grid spans the
// positions' bounding box; along a periodic axis it spans the period and
// wraps.  A sparse stream (a chute) fills few of the cells, so the cap is
// generous.
void System::bin_cells(const std::vector<Vec3>& pos, double rmax) {
  const size_t n = pos.size();
  const double cut_max = 2 * rmax + skin_;
  double cs = 0.5 * cut_max;
  CellGrid& G = grid_;
  const bool par = n >= params_.parallel_min;
  double lx = 1e300, ly = 1e300, lz = 1e300, hx = -1e300, hy = -1e300, hz = -1e300;
#pragma omp parallel for schedule(static) reduction(min : lx, ly, lz) reduction(max : hx, hy, hz) if (par)
  for (size_t i = 0; i < n; ++i) {
    lx = std::min(lx, pos[i].x);
    ly = std::min(ly, pos[i].y);
    lz = std::min(lz, pos[i].z);
    hx = std::max(hx, pos[i].x);
    hy = std::max(hy, pos[i].y);
    hz = std::max(hz, pos[i].z);
  }
  Vec3 lo{lx, ly, lz}, hi{hx, hy, hz};
  const int pa = params_.periodic_axis;
  const double plen = pa >= 0 ? params_.periodic_hi - params_.periodic_lo : 0;
  // Minimum image: a pair may meet through one image only.
  if (pa >= 0 && n > 0 && plen < 2 * cut_max)
    throw InputError(fmt::format("periodic: the period {:.4g} m is shorter than twice the largest pair cutoff "
                                 "2 (2 r_max + skin) = {:.4g} m (r_max {:.4g} m, skin {:.4g} m); widen the slice",
                                 plen, 2 * cut_max, rmax, skin_));
  for (;;) {
    double cells = 1;
    for (int k = 0; k < 3; ++k) {
      if (k == pa) {
        G.dims[k] = std::max(1, static_cast<int>(std::floor(plen / cs)));
        lo[k] = params_.periodic_lo;
        G.h[k] = plen / G.dims[k];
      } else {
        G.dims[k] = n ? std::max(1, static_cast<int>((hi[k] - lo[k]) / cs) + 1) : 1;
        G.h[k] = cs;
      }
      cells *= G.dims[k];
    }
    if (cells <= 16.0 * static_cast<double>(n) + 4096) break;
    cs *= 1.25;
  }
  G.lo = lo;
  const size_t ncell = static_cast<size_t>(G.dims[0]) * G.dims[1] * G.dims[2];
  cell_of_.resize(n);
  cell_start_.assign(ncell + 1, 0);
#pragma omp parallel for schedule(static) if (par)
  for (size_t i = 0; i < n; ++i)
    cell_of_[i] = static_cast<uint32_t>(
        (static_cast<size_t>(cell_coord(pos[i][2], 2)) * G.dims[1] + cell_coord(pos[i][1], 1)) * G.dims[0] +
        cell_coord(pos[i][0], 0));
  for (size_t i = 0; i < n; ++i) ++cell_start_[cell_of_[i] + 1];
  for (size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(n);
  // Packed copy in cell order (position, radius) for streaming scans.
  packed_.resize(n);
  std::vector<uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t s = fill[cell_of_[i]]++;
    cell_items_[s] = static_cast<uint32_t>(i);
    packed_[s] = {pos[i], r_[i]};
  }
}

// offset of a coordinate along the periodic axis into [0, period)
double System::in_period(double x) const {
  const double plen = params_.periodic_hi - params_.periodic_lo;
  x -= params_.periodic_lo;
  return x - plen * std::floor(x / plen);
}

// cell coordinate along k of a coordinate (wrapped into the period)
int System::cell_coord(double x, int k) const {
  const CellGrid& G = grid_;
  if (k == params_.periodic_axis) return std::min(static_cast<int>(in_period(x) / G.h[k]), G.dims[k] - 1);
  return std::clamp(static_cast<int>(std::floor((x - G.lo[k]) / G.h[k])), 0, G.dims[k] - 1);
}

uint32_t System::scan_cells(const Vec3& xi, double ri, double rmax, size_t jfrom, std::vector<uint32_t>& out,
                            size_t self) const {
  const CellGrid& G = grid_;
  const int pa = params_.periodic_axis;
  const size_t first = out.size();
  const double ci = ri + rmax + skin_;
  // Cell range along k: [a, b]; along the periodic axis a range as long as
  // the period visits every cell once (min image decides).
  int a[3], b[3];
  for (int k = 0; k < 3; ++k) {
    if (k == pa) {
      const double x = in_period(xi[k]);
      a[k] = static_cast<int>(std::floor((x - ci) / G.h[k]));
      b[k] = static_cast<int>(std::floor((x + ci) / G.h[k]));
      if (b[k] - a[k] + 1 >= G.dims[k]) {
        a[k] = 0;
        b[k] = G.dims[k] - 1;
      }
      continue;
    }
    a[k] = std::max(0, static_cast<int>(std::floor((xi[k] - ci - G.lo[k]) / G.h[k])));
    b[k] = std::min(G.dims[k] - 1, static_cast<int>(std::floor((xi[k] + ci - G.lo[k]) / G.h[k])));
  }
  auto wrapc = [&](int q, int k) { return k == pa ? ((q % G.dims[k]) + G.dims[k]) % G.dims[k] : q; };
  for (int z = a[2]; z <= b[2]; ++z) {
    const size_t cz = static_cast<size_t>(wrapc(z, 2));
    for (int y = a[1]; y <= b[1]; ++y) {
      const size_t cy = static_cast<size_t>(wrapc(y, 1));
      auto run = [&](int x0, int x1) {
        const size_t c0 = (cz * G.dims[1] + cy) * G.dims[0] + static_cast<size_t>(x0);
        const size_t c1 = (cz * G.dims[1] + cy) * G.dims[0] + static_cast<size_t>(x1);
        for (uint32_t s = cell_start_[c0]; s < cell_start_[c1 + 1]; ++s) {
          const PackedParticle& P = packed_[s];
          const double cut = ri + P.r + skin_;
          if (norm2(min_image(xi - P.x)) < cut * cut) {
            const uint32_t j = cell_items_[s];
            if (j >= jfrom && j != self) out.push_back(j);
          }
        }
      };
      if (pa == 0 && (a[0] < 0 || b[0] >= G.dims[0])) {
        for (int x = a[0]; x <= b[0]; ++x) run(wrapc(x, 0), wrapc(x, 0));
      } else {
        run(a[0], b[0]);
      }
    }
  }
  std::sort(out.begin() + static_cast<long>(first), out.end());
  return static_cast<uint32_t>(out.size() - first);
}

// Reverse list: for each j, the pair indices k with nb_j_[k] == j, ascending i.
void System::build_reverse_index() {
  const size_t n = size();
  const size_t np = nb_j_.size();
  rev_start_.assign(n + 1, 0);
  for (size_t k = 0; k < np; ++k) ++rev_start_[nb_j_[k] + 1];
  for (size_t i = 0; i < n; ++i) rev_start_[i + 1] += rev_start_[i];
  rev_k_.resize(np);
  std::vector<uint32_t> fill(rev_start_.begin(), rev_start_.end() - 1);
  for (size_t i = 0; i < n; ++i)
    for (uint32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k) rev_k_[fill[nb_j_[k]]++] = k;
}

// A particle added since the last list build has its reference position x0
// at its insertion position less the common shift.  The pair bound (a pair
// not listed was at least skin apart in the reference positions; distances
// change by at most 2 max |x - x0 - u|) then holds for it as for the others
// if every particle within r_i + r_j + skin of it in the reference
// positions is listed with it.  It has the largest index, so its pairs go
// to the end of the other particles' (ascending) lists: the lists, and with
// them the force sums, are what a rebuild would give, less pairs that do
// not touch.
void System::list_new_particles(bool walls) {
  const size_t n = size(), n0 = listed_n_;
  if (n0 >= n) return;
  ++list_inserts_;
  const int pa = params_.periodic_axis;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (size_t k = n0; k < n; ++k)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], x0_[k][a]);
      hi[a] = std::max(hi[a], x0_[k][a]);
    }
  const double reach = 2 * list_rmax_ + skin_;  // no particle is larger than list_rmax_
  std::vector<std::pair<uint32_t, uint32_t>> add;  // (j, k), j < k, ascending
  for (size_t j = 0; j < n; ++j) {
    const Vec3& xj = x0_[j];
    bool near = true;
    for (int a = 0; a < 3; ++a)
      if (a != pa && (xj[a] < lo[a] - reach || xj[a] > hi[a] + reach)) near = false;
    if (!near) continue;
    for (size_t k = std::max(n0, j + 1); k < n; ++k) {
      const double cut = r_[j] + r_[k] + skin_;
      if (norm2(min_image(x0_[k] - xj)) < cut * cut)
        add.emplace_back(static_cast<uint32_t>(j), static_cast<uint32_t>(k));
    }
  }
  std::vector<uint32_t> start(n + 1, 0);
  for (size_t i = 0; i < n; ++i) start[i + 1] = nb_start_[i + 1] - nb_start_[i];
  for (const auto& p : add) ++start[p.first + 1];
  for (size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  const size_t np = start[n];
  std::vector<uint32_t> nj(np);
  std::vector<Vec3> nxi(np);
  std::vector<uint8_t> ntouch(np, 0);
  size_t q = 0;
  for (size_t i = 0; i < n; ++i) {
    uint32_t o = start[i];
    for (uint32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k, ++o) {
      nj[o] = nb_j_[k];
      nxi[o] = nb_xi_[k];
      ntouch[o] = nb_touch_[k];
    }
    for (; q < add.size() && add[q].first == i; ++q, ++o) nj[o] = add[q].second;
  }
  nb_start_ = std::move(start);
  nb_j_ = std::move(nj);
  nb_xi_ = std::move(nxi);
  nb_touch_ = std::move(ntouch);
  build_reverse_index();
  if (walls) {  // the candidates cover particles 0 .. n0-1 (wc_start_ has n0 + 1 entries)
    std::vector<uint32_t> tmp;
    for (size_t k = n0; k < n; ++k) {
      xw0_[k] = x_[k];
      const uint32_t c = wall_candidates_of(k, tmp, wc_tri_, wc_wall_, wc_shift_);
      wc_start_.push_back(wc_start_.back() + c);
    }
    wrap_.resize(n, 0);
  }
  listed_n_ = n;
}

// Relisting the movers (docs/dem.md).  The lists hold every pair within
// r_i + r_j + skin in the reference positions x0, and a pair's distance is
// at least its reference distance less |x_i - x0_i - u| + |x_j - x0_j - u|,
// for any u common to both: the bound needs every particle within skin/2
// of its own reference (shifted by u), not one time of reference for all.
// So when a few particles reach skin/2 -- a stream falling onto a sliding
// bed -- only those that moved more than `limit` get a new reference
// x0 = x - u and their pairs found again (by reference distance, with the
// history of the pairs that stay listed); the pairs of two others stay as
// they are.  Every list stays sorted, so the force sums are a rebuild's.
bool System::relist_movers(const Vec3& u, double limit) {
  const size_t n = size();
  if (listed_n_ != n || nb_start_.size() != n + 1) return false;
  const bool par = n >= params_.parallel_min;
  std::vector<char> mv(n, 0);
  const double lim2 = limit * limit;
  size_t nmov = 0;
#pragma omp parallel for schedule(static) reduction(+ : nmov) if (par)
  for (size_t i = 0; i < n; ++i)
    if (norm2(x_[i] - x0_[i] - u) > lim2) {
      mv[i] = 1;
      ++nmov;
    }
  if (2 * nmov > n) return false;  // a rebuild is cheaper
  std::vector<uint32_t> movers;
  movers.reserve(nmov);
  for (size_t i = 0; i < n; ++i)
    if (mv[i]) movers.push_back(static_cast<uint32_t>(i));
  ++relists_;
  relisted_ += static_cast<int64_t>(movers.size());
  for (uint32_t i : movers) x0_[i] = x_[i] - u;
  bin_cells(x0_, list_rmax_);
  // The movers' pairs (a < b), each once: found from the mover's side, on
  // the threads in any order, then bucketed by a and sorted per bucket.
  const int nthr = omp_get_max_threads();
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> tadd(static_cast<size_t>(nthr));
  std::vector<uint32_t> afirst(n + 1, 0);
#pragma omp parallel if (par)
  {
    auto& add = tadd[static_cast<size_t>(thread_id())];
    std::vector<uint32_t> buf;
#pragma omp for schedule(dynamic, 16)
    for (size_t m = 0; m < movers.size(); ++m) {
      const uint32_t i = movers[m];
      buf.clear();
      scan_cells(x0_[i], r_[i], list_rmax_, 0, buf, i);
      for (uint32_t j : buf) {
        if (!mv[j])
          add.emplace_back(std::min(i, j), std::max(i, j));
        else if (i < j)
          add.emplace_back(i, j);
      }
    }
  }
  for (const auto& add : tadd)
    for (const auto& p : add) ++afirst[p.first + 1];
  for (size_t i = 0; i < n; ++i) afirst[i + 1] += afirst[i];
  std::vector<uint32_t> asecond(afirst[n]);
  {
    std::vector<uint32_t> fill(afirst.begin(), afirst.end() - 1);
    for (const auto& add : tadd)
      for (const auto& p : add) asecond[fill[p.first]++] = p.second;
  }
  // Merge: a particle's kept pairs (neither end moved) and its found pairs,
  // ascending; a found pair that was listed keeps its history and flag.
  // Two passes over the particles (lengths, then entries), both parallel.
  std::vector<uint32_t> start(n + 1, 0);
#pragma omp parallel for schedule(static) if (par)
  for (size_t i = 0; i < n; ++i) {
    std::sort(asecond.begin() + afirst[i], asecond.begin() + afirst[i + 1]);
    uint32_t kept = 0;
    if (!mv[i])
      for (uint32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k) kept += !mv[nb_j_[k]];
    start[i + 1] = kept + (afirst[i + 1] - afirst[i]);
  }
  for (size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  const size_t np = start[n];
  std::vector<uint32_t> nj(np);
  std::vector<Vec3> nxi(np);
  std::vector<uint8_t> ntouch(np);
#pragma omp parallel for schedule(static) if (par)
  for (size_t i = 0; i < n; ++i) {
    uint32_t o = start[i];
    uint32_t k = nb_start_[i];
    const uint32_t ke = nb_start_[i + 1];
    const bool mi = mv[i];
    auto keep = [&](uint32_t kk) {
      nj[o] = nb_j_[kk];
      nxi[o] = nb_xi_[kk];
      ntouch[o] = nb_touch_[kk];
      ++o;
    };
    for (uint32_t q = afirst[i]; q < afirst[i + 1]; ++q) {
      const uint32_t b = asecond[q];
      for (; k < ke && nb_j_[k] < b; ++k)
        if (!mi && !mv[nb_j_[k]]) keep(k);
      nj[o] = b;
      if (k < ke && nb_j_[k] == b) {
        nxi[o] = nb_xi_[k];
        ntouch[o] = nb_touch_[k];
        ++k;
      } else {
        nxi[o] = Vec3{};
        ntouch[o] = 0;
      }
      ++o;
    }
    for (; k < ke; ++k)
      if (!mi && !mv[nb_j_[k]]) keep(k);
  }
  nb_start_ = std::move(start);
  nb_j_ = std::move(nj);
  nb_xi_ = std::move(nxi);
  nb_touch_ = std::move(ntouch);
  build_reverse_index();
  return true;
}

void System::refresh_wall_candidates() {
  const size_t n = size();
  ++wall_refreshes_;
  // The last refresh's candidate counts weigh the threads' shares: a
  // particle near the hood queries tens of triangles, one in flight none.
  std::vector<uint32_t> old_start;
  old_start.swap(wc_start_);
  wc_start_.assign(n + 1, 0);
  wc_tri_.clear();
  wc_wall_.clear();
  wc_shift_.clear();
  wrap_.assign(n, 0);
  if (!walls_.empty()) {
    const int nt = omp_get_max_threads();
    std::vector<std::vector<uint32_t>> ttri(static_cast<size_t>(nt));
    std::vector<std::vector<uint16_t>> twall(static_cast<size_t>(nt));
    std::vector<std::vector<int8_t>> tshift(static_cast<size_t>(nt));
    const size_t m = old_start.empty() ? 0 : old_start.size() - 1;
    auto cum = [&](size_t i) {
      return static_cast<double>(i) + (m ? 4.0 * old_start[std::min(i, m)] : 0.0);
    };
#pragma omp parallel if (n >= params_.parallel_min)
    {
      const int tid = thread_id();
      auto& tt = ttri[static_cast<size_t>(tid)];
      auto& tw = twall[static_cast<size_t>(tid)];
      auto& ts = tshift[static_cast<size_t>(tid)];
      std::vector<uint32_t> tmp;
      const auto [lo, hi] = thread_range(n, tid, omp_get_num_threads(), cum);
      for (size_t i = lo; i < hi; ++i) wc_start_[i + 1] = wall_candidates_of(i, tmp, tt, tw, ts);
    }
    for (size_t i = 0; i < n; ++i) wc_start_[i + 1] += wc_start_[i];
    for (int t = 0; t < nt; ++t) {
      wc_tri_.insert(wc_tri_.end(), ttri[static_cast<size_t>(t)].begin(), ttri[static_cast<size_t>(t)].end());
      wc_wall_.insert(wc_wall_.end(), twall[static_cast<size_t>(t)].begin(), twall[static_cast<size_t>(t)].end());
      wc_shift_.insert(wc_shift_.end(), tshift[static_cast<size_t>(t)].begin(), tshift[static_cast<size_t>(t)].end());
    }
  }
  xw0_ = x_;
  wall_travel_ = 0;
}

uint32_t System::wall_candidates_of(size_t i, std::vector<uint32_t>& tmp, std::vector<uint32_t>& tri,
                                    std::vector<uint16_t>& wall, std::vector<int8_t>& shift) const {
  const int pa = params_.periodic_axis;
  const double plo = params_.periodic_lo, phi = params_.periodic_hi, L = phi - plo;
  uint32_t c = 0;
  const double reach = r_[i] + wall_skin_;
  // A particle within reach of a periodic boundary also meets the walls on
  // the far side: query them from its image (docs/dem.md).
  int8_t shifts[3] = {0, 0, 0};
  int ns = 1;
  if (pa >= 0) {
    if (x_[i][pa] - plo < reach) shifts[ns++] = 1;
    if (phi - x_[i][pa] < reach) shifts[ns++] = -1;
  }
  for (size_t w = 0; w < walls_.size(); ++w)
    for (int k = 0; k < ns; ++k) {
      Vec3 p = x_[i];
      if (shifts[k] != 0) p[pa] += shifts[k] * L;
      tmp.clear();
      walls_[w].query(walls_[w].to_body(p), reach, tmp);
      for (uint32_t t : tmp) {
        tri.push_back(t);
        wall.push_back(static_cast<uint16_t>(w));
        shift.push_back(shifts[k]);
      }
      c += static_cast<uint32_t>(tmp.size());
    }
  return c;
}

std::vector<std::pair<uint32_t, uint32_t>> System::neighbor_pairs() {
  if (need_rebuild_) rebuild();
  else if (listed_n_ < size()) list_new_particles(true);
  std::vector<std::pair<uint32_t, uint32_t>> p;
  for (size_t i = 0; i < size(); ++i)
    for (uint32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k) p.emplace_back(static_cast<uint32_t>(i), nb_j_[k]);
  return p;
}

// ---------------------------------------------------------------------------
// Wall contacts of one particle.
namespace {
struct Candidate {
  Vec3 point, normal;  // body frame
  double dist;
  uint32_t tri;
  uint16_t wall;
  int8_t shift;  // periodic image the contact was found from (periods along the axis)
  Feature feature;
  bool accepted;
};
}  // namespace

void System::wall_contacts_of(size_t i, std::vector<WearRecord>& rec, int64_t& contacts, Vec3& F, Vec3& T) {
  const uint32_t b = wc_start_[i], e = wc_start_[i + 1];
  WallSlot* slots = &slots_[i * kMaxWallContacts];
  const int nprev = ns_[i];
  if (b == e) {
    ns_[i] = 0;
    return;
  }
  constexpr int kMaxCand = 32;
  Candidate cand[kMaxCand];
  int nc = 0;
  const double r = r_[i];
  const double r2 = r * r;
  int cur_wall = -1, cur_shift = 0;
  Vec3 q;
  const int pa = params_.periodic_axis;
  const double period = params_.periodic_hi - params_.periodic_lo;
  for (uint32_t k = b; k < e && nc < kMaxCand; ++k) {
    const int w = wc_wall_[k];
    const Wall& W = walls_[static_cast<size_t>(w)];
    // the image of the particle this candidate was found from, followed
    // across any wrap since the rebuild
    const int shift = pa >= 0 ? wc_shift_[k] + wrap_[i] : 0;
    if (w != cur_wall || shift != cur_shift) {
      Vec3 p = x_[i];
      if (shift != 0) p[pa] += shift * period;
      q = W.to_body(p);
      cur_wall = w;
      cur_shift = shift;
    }
    const uint32_t t = wc_tri_[k];
    // The closest point lies in the triangle's plane, so (q - cp).n is the
    // plane distance: behind the plane or a radius away means no contact.
    const double pd = dot(q - W.plane_point(t), W.normal(t));
    if (pd <= 0 || pd >= r) continue;
    const ClosestPoint cp = closest_point_on_triangle(q, W.v0(t), W.v1(t), W.v2(t));
    const Vec3 d = q - cp.point;
    const double d2 = norm2(d);
    if (d2 >= r2 || d2 <= 0) continue;
    if (dot(d, W.normal(t)) <= 0) continue;  // behind this triangle (rounding)
    const double dist = std::sqrt(d2);
    cand[nc++] = {cp.point, d / dist, dist, t, static_cast<uint16_t>(w), static_cast<int8_t>(shift), cp.feature, false};
  }
  if (nc == 0) {
    ns_[i] = 0;
    return;
  }
  // Order: faces, then edges, then vertices; deeper first; then by triangle.
  std::sort(cand, cand + nc, [](const Candidate& a, const Candidate& c) {
    if (a.feature != c.feature) return a.feature < c.feature;
    if (a.wall != c.wall) return a.wall < c.wall;
    if (a.dist != c.dist) return a.dist < c.dist;
    return a.tri < c.tri;
  });
  const double tol = 1e-9 + 1e-6 * r;
  // C's closest point seen from A's periodic image, in A's wall frame: the
  // same physical feature met through two images must compare equal.
  auto point_seen_from = [&](const Candidate& C, const Candidate& A) {
    if (C.wall == A.wall && C.shift == A.shift) return C.point;
    Vec3 p = walls_[C.wall].to_lab(C.point);
    if (C.shift != A.shift) p[pa] += (A.shift - C.shift) * period;
    return walls_[A.wall].to_body(p);
  };
  const double cos_merge = std::cos(params_.merge_angle_deg * M_PI / 180.0);
  int acc[kMaxCand];
  int na = 0;
  for (int c = 0; c < nc; ++c) {
    const Candidate& C = cand[c];
    bool drop = false;
    for (int a = 0; a < na && !drop; ++a) {
      const Candidate& A = cand[acc[a]];
      // walls may move differently: compare in the lab frame
      const Vec3 na = walls_[A.wall].dir_to_lab(A.normal), nc2 = walls_[C.wall].dir_to_lab(C.normal);
      if (dot(na, nc2) > cos_merge) drop = true;  // same physical contact
      else if (C.feature != Feature::Face && A.wall == C.wall) {
        const Wall& W = walls_[C.wall];
        const Vec3 cp = point_seen_from(C, A);
        const ClosestPoint on = closest_point_on_triangle(cp, W.v0(A.tri), W.v1(A.tri), W.v2(A.tri));
        if (norm2(on.point - cp) < tol * tol) drop = true;  // lies on an accepted triangle
      }
    }
    if (!drop) {
      cand[c].accepted = true;
      acc[na++] = c;
    }
  }
  if (na > kMaxWallContacts) na = kMaxWallContacts;
  // Match accepted contacts to last step's slots to carry the history.
  WallSlot prev[kMaxWallContacts];
  for (int s = 0; s < nprev; ++s) prev[s] = slots[s];
  bool used[kMaxWallContacts] = {};
  const double dt = params_.dt;
  const Vec3 xi_pos = x_[i];
  struct Pending {
    Vec3 n, arm, v_rel, ft;
    double fn;
    bool is_new;
    int cand;
  };
  Pending pend[kMaxWallContacts];
  for (int a = 0; a < na; ++a) {
    const Candidate& A = cand[acc[a]];
    const Wall& W = walls_[A.wall];
    const Vec3 n = W.dir_to_lab(A.normal);
    int best = -1;
    double bestdot = 0.5;
    for (int s = 0; s < nprev; ++s) {
      if (used[s] || prev[s].wall != A.wall) continue;
      const double dd = dot(prev[s].normal, n);
      if (dd > bestdot) {
        bestdot = dd;
        best = s;
      }
    }
    Vec3 xi;
    bool is_new = true;
    if (best >= 0) {
      used[best] = true;
      xi = prev[best].xi;
      is_new = false;
    }
    const double delta = r - A.dist;
    if (delta > params_.max_overlap_fraction * r) flag_[i] = 2;
    const double lever = r - 0.5 * delta;
    const Vec3 arm = n * (-lever);
    Vec3 cpt = xi_pos + arm;  // on the wall, at the image the contact was found from
    if (A.shift != 0) cpt[pa] += A.shift * period;
    ContactGeometry g;
    g.n = n;
    g.overlap = delta;
    g.r_eff = r;
    g.m_eff = m_[i];
    g.inertia_eff = 0.4 * m_[i] * r * r;
    g.v_rel = v_[i] + cross(w_[i], arm) - W.velocity_at(cpt);
    g.w_rel = w_[i] - W.angular_velocity();
    const PairCoeffs& pc = mats_.coeffs(mat_[i], W.material());
    const ContactForce cf = evaluate_contact(params_.model, g, pc, xi, dt);
    F += cf.force;
    if (inv_i_[i] > 0) T += cross(arm, cf.force) + cf.roll_torque;
    slots[a] = {n, xi, A.tri, A.wall};
    Pending& P = pend[a];
    P.n = n;
    P.arm = arm;
    P.v_rel = g.v_rel;
    P.ft = cf.ft;
    P.fn = cf.fn;
    P.is_new = is_new;
    P.cand = acc[a];
  }
  // Wear and impulses are booked with force and velocity at the same time
  // level (the end of the step): v(t+dt) = v(t+dt/2) + F/m dt/2 with the
  // particle's final force, so that sum F.v dt is a consistent quadrature
  // of the work integrals of Eq. 5.19 (see docs/dem.md).
  Vec3 dv = F * (inv_m_[i] * 0.5 * dt);
  const uint8_t fl = flags_[i];
  if (fl & kLockX) dv.x = 0;
  if (fl & kLockY) dv.y = 0;
  if (fl & kLockZ) dv.z = 0;
  const Vec3 dw = inv_i_[i] > 0 ? T * (inv_i_[i] * 0.5 * dt) : Vec3{};
  for (int a = 0; a < na; ++a) {
    const Pending& P = pend[a];
    const Candidate& A = cand[P.cand];
    const Wall& W = walls_[A.wall];
    const Vec3 vr = P.v_rel + dv + cross(dw, P.arm);
    const Vec3 n = P.n;
    const double vn = dot(vr, n);
    const Vec3 vt = vr - n * vn;
    const double vt_abs = norm(vt);
    const double fnp = P.fn > 0 ? P.fn : 0.0;
    const double ftm = norm(P.ft);
    uint32_t book[kMaxCand];
    uint16_t bookw[kMaxCand];
    int nb = 0;
    book[nb] = A.tri;
    bookw[nb++] = A.wall;
    if (A.feature != Feature::Face) {
      for (int c = 0; c < nc; ++c) {
        const Candidate& C = cand[c];
        if (C.accepted || C.feature == Feature::Face) continue;
        if (norm2(point_seen_from(C, A) - A.point) >= tol * tol) continue;
        bool dup = false;
        for (int q2 = 0; q2 < nb; ++q2) dup |= (book[q2] == C.tri && bookw[q2] == C.wall);
        if (!dup) {
          book[nb] = C.tri;
          bookw[nb++] = C.wall;
        }
      }
    }
    const double share = 1.0 / nb;
    const double alpha = mats_[W.material()].archard_alpha_m2_n;
    WearRecord R;
    R.wall = A.wall;
    R.share = static_cast<float>(share);
    R.archard = ArchardWear::volume(alpha, fnp, vt_abs, dt) * share;
    R.ec = ImpactEnergyWear::cutting(P.ft, vt, dt) * share;
    R.ed = ImpactEnergyWear::deformation(P.fn, vn, dt) * share;
    R.in = P.fn * dt * share;
    R.it = ftm * dt * share;
    R.count = P.is_new ? share : 0.0;
    for (int q2 = 0; q2 < nb; ++q2) {
      R.tri = book[q2];
      R.wall = bookw[q2];
      // The contact's whole force, on its first record only: compute_forces
      // sums them over the records in particle order, so the step totals do
      // not depend on the thread split (adding the zeros is exact).
      R.fn = q2 == 0 ? P.fn : 0.0;
      R.ft = q2 == 0 ? ftm : 0.0;
      rec.push_back(R);
    }
    ++contacts;
  }
  ns_[i] = static_cast<uint8_t>(na);
}

// ---------------------------------------------------------------------------
int System::compute_forces(bool kick) {
  const size_t n = size();
  const double hdt = 0.5 * params_.dt;
  const double vmax2 = params_.max_speed * params_.max_speed;
  int bad = 0;
  const double dt = params_.dt;
  const ContactModel& model = params_.model;
  const double ovl = params_.max_overlap_fraction;
  int64_t pair_contacts = 0, wall_contacts = 0;
  const int nt = omp_get_max_threads();
  if (thread_rec_.size() < static_cast<size_t>(nt)) thread_rec_.resize(static_cast<size_t>(nt));
  for (auto& v : thread_rec_) v.clear();
  const Vec3 g = params_.gravity;
  if (nb_out_.size() < nb_j_.size()) nb_out_.resize(nb_j_.size());
  if (thread_out_.size() < static_cast<size_t>(nt)) {
    thread_out_.resize(static_cast<size_t>(nt));
    thread_out_k_.resize(static_cast<size_t>(nt));
  }
  std::vector<size_t>& out_base = out_base_;
  out_base.assign(static_cast<size_t>(nt) + 1, 0);
  const PairOut* outp = nullptr;
  if (touch_n_.size() != n) touch_n_.resize(n, 0);
  // The threads' shares weigh each block of particles by the last step's
  // touching pairs and wall contacts (a dense sliding layer costs several
  // times a stream in flight); blocks keep the weighing pass short.
  constexpr size_t kBlock = 64;
  const size_t nblk = (n + kBlock - 1) / kBlock;
  cost1_.resize(nblk + 1);
  cost2_.resize(nblk + 1);
#pragma omp parallel if (n >= params_.parallel_min)
  {
    const int tid = thread_id();
    const int nth = omp_get_num_threads();
    const bool several = nth > 1;
    std::vector<PairOut>& my_out = thread_out_[static_cast<size_t>(tid)];
    std::vector<uint32_t>& my_k = thread_out_k_[static_cast<size_t>(tid)];
    my_out.clear();
    my_k.clear();
    size_t lo1 = 0, hi1 = n, lo2 = 0, hi2 = n;
    if (several) {
#pragma omp for schedule(static)
      for (size_t b = 0; b < nblk; ++b) {
        const size_t s = b * kBlock, e = std::min(n, s + kBlock);
        double touch = 0, walls = 0;
        for (size_t i = s; i < e; ++i) {
          touch += touch_n_[i];
          walls += ns_[i];
        }
        const double nb = nb_start_[e] - nb_start_[s];
        cost1_[b + 1] = 2.0 * static_cast<double>(e - s) + nb + 8 * touch;
        cost2_[b + 1] = 4.0 * static_cast<double>(e - s) + nb + (rev_start_[e] - rev_start_[s]) +
                        3.0 * (wc_start_[e] - wc_start_[s]) + 2 * touch + 20 * walls;
      }
#pragma omp single
      {
        cost1_[0] = cost2_[0] = 0;
        for (size_t b = 0; b < nblk; ++b) {
          cost1_[b + 1] += cost1_[b];
          cost2_[b + 1] += cost2_[b];
        }
      }
      const auto r1 = thread_range(nblk, tid, nth, [&](size_t b) { return cost1_[b]; });
      const auto r2 = thread_range(nblk, tid, nth, [&](size_t b) { return cost2_[b]; });
      lo1 = std::min(n, r1.first * kBlock);
      hi1 = std::min(n, r1.second * kBlock);
      lo2 = std::min(n, r2.first * kBlock);
      hi2 = std::min(n, r2.second * kBlock);
    }
    int64_t my_contacts = 0;
    for (size_t i = lo1; i < hi1; ++i) {
      const Vec3 xi = x_[i];
      const double ri = r_[i];
      uint32_t touching = 0;
      for (uint32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k) {
        const uint32_t j = nb_j_[k];
        const Vec3 d = min_image(xi - x_[j]);
        const double rs = ri + r_[j];
        const double d2 = norm2(d);
        if (d2 >= rs * rs) {
          if (nb_touch_[k]) {
            nb_touch_[k] = 0;
            nb_xi_[k] = Vec3{};
          }
          continue;
        }
        ++touching;
        nb_touch_[k] = 1;
        const double dist = std::sqrt(d2);
        const Vec3 nrm = d / dist;
        const double delta = rs - dist;
        if (delta > ovl * std::min(ri, r_[j])) flag_[i] = 2;
        const double ai = ri - 0.5 * delta, aj = r_[j] - 0.5 * delta;
        ContactGeometry geo;
        geo.n = nrm;
        geo.overlap = delta;
        geo.r_eff = ri * r_[j] / rs;
        geo.m_eff = m_[i] * m_[j] / (m_[i] + m_[j]);
        const double Ii = 0.4 * m_[i] * ri * ri, Ij = 0.4 * m_[j] * r_[j] * r_[j];
        geo.inertia_eff = Ii * Ij / (Ii + Ij);
        geo.v_rel = (v_[i] - cross(w_[i], nrm) * ai) - (v_[j] + cross(w_[j], nrm) * aj);
        geo.w_rel = w_[i] - w_[j];
        const PairCoeffs& pc = mats_.coeffs(mat_[i], mat_[j]);
        const ContactForce cf = evaluate_contact(model, geo, pc, nb_xi_[k], dt);
        // torque on i: (-ai n) x F + M_r ; on j: (aj n) x (-F) - M_r
        const Vec3 nxf = cross(nrm, cf.force);
        nb_out_[k] = static_cast<uint32_t>(my_out.size());
        my_out.push_back({cf.force, nxf * (-ai) + cf.roll_torque, nxf * (-aj) - cf.roll_torque});
        if (several) my_k.push_back(k);
      }
      touch_n_[i] = static_cast<uint16_t>(std::min<uint32_t>(touching, 0xffff));
      my_contacts += touching;
    }
#pragma omp atomic
    pair_contacts += my_contacts;
    // Several threads: pack their slots into one array, in thread order.
    if (several) {
#pragma omp barrier
#pragma omp single
      {
        for (int t = 0; t < nt; ++t) out_base[t + 1] = out_base[t] + thread_out_[static_cast<size_t>(t)].size();
        out_.resize(out_base[static_cast<size_t>(nt)]);
        outp = out_.data();
      }
      const size_t base = out_base[static_cast<size_t>(tid)];
      std::copy(my_out.begin(), my_out.end(), out_.begin() + static_cast<std::ptrdiff_t>(base));
      for (uint32_t k : my_k) nb_out_[k] += static_cast<uint32_t>(base);
#pragma omp barrier
    } else {
      outp = my_out.data();
    }
    std::vector<WearRecord>& rec = thread_rec_[static_cast<size_t>(tid)];
    int64_t my_walls = 0;
    int my_bad = 0;
    for (size_t i = lo2; i < hi2; ++i) {
      Vec3 F = g * m_[i] + bf_[i];
      Vec3 T;
      for (uint32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k) {
        if (!nb_touch_[k]) continue;
        const PairOut& o = outp[nb_out_[k]];
        F += o.f;
        T += o.ti;
      }
      for (uint32_t q = rev_start_[i]; q < rev_start_[i + 1]; ++q) {
        const uint32_t k = rev_k_[q];
        if (!nb_touch_[k]) continue;
        const PairOut& o = outp[nb_out_[k]];
        F -= o.f;
        T += o.tj;
      }
      if (wc_start_[i] != wc_start_[i + 1]) wall_contacts_of(i, rec, my_walls, F, T);
      else ns_[i] = 0;
      f_[i] = F;
      t_[i] = inv_i_[i] > 0 ? T : Vec3{};
      if (kick) {
        // second half kick of velocity Verlet, fused into the gather
        Vec3 v = v_[i] + F * (inv_m_[i] * hdt);
        const uint8_t fl = flags_[i];
        if (fl & kLockX) v.x = 0;
        if (fl & kLockY) v.y = 0;
        if (fl & kLockZ) v.z = 0;
        v_[i] = v;
        if (inv_i_[i] > 0) w_[i] += T * (inv_i_[i] * hdt);
        const double v2 = norm2(v);
        if (!(v2 <= vmax2)) {
          flag_[i] = std::isfinite(v2) && finite(F) ? 3 : 1;
          my_bad = 1;
        } else if (flag_[i]) {
          my_bad = 1;
        }
      } else if (flag_[i]) {
        my_bad = 1;
      }
    }
#pragma omp atomic
    wall_contacts += my_walls;
    if (my_bad) {
#pragma omp atomic write
      bad = 1;
    }
  }
  // Book wear in particle order (thread chunks are contiguous and ordered).
  totals_ = StepTotals{};
  totals_.pair_contacts = pair_contacts;
  totals_.wall_contacts = wall_contacts;
  for (int t = 0; t < nt; ++t) {
    for (const WearRecord& R : thread_rec_[static_cast<size_t>(t)]) {
      TriangleWear& W = walls_[R.wall].wear;
      W.archard_m3[R.tri] += R.archard;
      W.cutting_j[R.tri] += R.ec;
      W.deformation_j[R.tri] += R.ed;
      W.impulse_n_ns[R.tri] += R.in;
      W.impulse_t_ns[R.tri] += R.it;
      W.contacts[R.tri] += R.count;
      totals_.fn += R.fn;
      totals_.ft += R.ft;
    }
  }
  return bad;
}

void System::check_blowup() {
  const size_t n = size();
  for (size_t i = 0; i < n; ++i) {
    if (!flag_[i]) continue;
    const int code = flag_[i];
    std::string cause;
    if (code == 1)
      cause = "non-finite position, velocity or force (numerical blow-up: time step too large for the "
              "stiffness, or particles inserted overlapping)";
    else if (code == 2)
      cause = fmt::format("overlap above {} of the radius (time step too large, particles inserted "
                          "overlapping, or a wall moving into particles)",
                          params_.max_overlap_fraction);
    else
      cause = fmt::format("speed {:.4g} m/s above the bound {} m/s (blow-up: time step too large, "
                          "overlapping insertion, or a too strong body force)",
                          norm(v_[i]), params_.max_speed);
    throw SimulationError(fmt::format("particle id {} (index {}) at t = {:.6g} s, step {}, position ({:.6g}, "
                                      "{:.6g}, {:.6g}) m: {}",
                                      id_[i], i, time_, step_, x_[i].x, x_[i].y, x_[i].z, cause));
  }
}

void System::run_steps(int64_t nsteps) {
  const size_t n0 = size();
  (void)n0;
  if (!forces_valid_) {
    for (auto& w : walls_) w.set_time(time_);
    rebuild();
    if (compute_forces(false)) check_blowup();
    forces_valid_ = true;
  }
  const double dt = params_.dt;
  const double hdt = 0.5 * dt;
  const int pa = params_.periodic_axis;
  const double plo = params_.periodic_lo, phi = params_.periodic_hi, L = phi - plo;
  const int nsens = static_cast<int>(sensor_p_.size());
  double wall_speed = 0;
  for (const auto& w : walls_) wall_speed = std::max(wall_speed, w.max_point_speed());
  for (int64_t s = 0; s < nsteps; ++s) {
    const size_t n = size();
    // maxd2: displacement relative to the common shift (pair list);
    // maxw2: absolute displacement (wall candidates); lo/hi: the box of
    // the displacements, whose centre is the next step's shift estimate.
    double maxd2 = 0, maxw2 = 0;
    double lx = 1e300, ly = 1e300, lz = 1e300, hx = -1e300, hy = -1e300, hz = -1e300;
    const Vec3 u = shift_u_;
    int bad = 0;
    int64_t sfix[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    int64_t scnt[8] = {0, 0, 0, 0, 0, 0, 0, 0};
#pragma omp parallel for schedule(static) reduction(max : maxd2, maxw2, bad, hx, hy, hz) \
    reduction(min : lx, ly, lz) if (n >= params_.parallel_min)
    for (size_t i = 0; i < n; ++i) {
      Vec3 v = v_[i] + f_[i] * (inv_m_[i] * hdt);
      const uint8_t fl = flags_[i];
      if (fl & kLockX) v.x = 0;
      if (fl & kLockY) v.y = 0;
      if (fl & kLockZ) v.z = 0;
      v_[i] = v;
      if (inv_i_[i] > 0) w_[i] += t_[i] * (inv_i_[i] * hdt);
      const Vec3 xold = x_[i];
      Vec3 x = xold + v * dt;
      for (int k = 0; k < nsens; ++k) {
        const double s0 = dot(xold - sensor_p_[static_cast<size_t>(k)], sensor_n_[static_cast<size_t>(k)]);
        const double s1 = dot(x - sensor_p_[static_cast<size_t>(k)], sensor_n_[static_cast<size_t>(k)]);
        if ((s0 < 0) != (s1 < 0)) {
          const int64_t mf = std::llround(m_[i] * 1e15);
          const int sign = s1 >= 0 ? 1 : -1;
#pragma omp atomic
          sfix[k] += sign * mf;
#pragma omp atomic
          scnt[k] += sign;
        }
      }
      if (pa >= 0) {
        if (x[pa] < plo) {
          x[pa] += L;
          x0_[i][pa] += L;
          xw0_[i][pa] += L;
          if (i < wrap_.size()) --wrap_[i];
        } else if (x[pa] >= phi) {
          x[pa] -= L;
          x0_[i][pa] -= L;
          xw0_[i][pa] -= L;
          if (i < wrap_.size()) ++wrap_[i];
        }
      }
      x_[i] = x;
      const Vec3 dx = x - x0_[i];
      const double d2 = norm2(dx - u);
      if (d2 > maxd2) maxd2 = d2;
      lx = std::min(lx, dx.x);
      ly = std::min(ly, dx.y);
      lz = std::min(lz, dx.z);
      hx = std::max(hx, dx.x);
      hy = std::max(hy, dx.y);
      hz = std::max(hz, dx.z);
      const double w2 = norm2(x - xw0_[i]);
      if (w2 > maxw2) maxw2 = w2;
      if (!(w2 < 1e300) || !(d2 < 1e300)) {  // NaN
        flag_[i] = 1;
        bad = 1;
      }
    }
    for (int k = 0; k < nsens; ++k) {
      sensor_fixed_[static_cast<size_t>(k)] += sfix[k];
      sensor_count_[static_cast<size_t>(k)] += scnt[k];
    }
    time_ += dt;
    ++step_;
    bool wall_moving = false;
    for (auto& w : walls_) {
      w.set_time(time_);
      wall_moving |= w.moving_now();
    }
    if (wall_moving) wall_travel_ += wall_speed * dt;
    if (bad) check_blowup();
    const bool reorder = params_.reorder_every > 0 && step_ % params_.reorder_every == 0;
    if (n > 0) shift_u_ = Vec3{0.5 * (lx + hx), 0.5 * (ly + hy), 0.5 * (lz + hz)};
    // A pair not in the list was at least skin apart (surface to surface)
    // and its distance has shrunk by at most |dx_i - dx_j| <= 2 max |dx - u|;
    // a triangle not among a particle's candidates was at least the wall skin away
    // and has come closer by at most |x - xw0| + the wall's travel.
    const bool full = reorder || need_rebuild_;
    const bool pairs = full || 2 * std::sqrt(maxd2) > skin_;
    const bool walls = full || std::sqrt(maxw2) + wall_travel_ > wall_skin_;
    // Only the particles that moved most are relisted, unless so many did
    // that a rebuild is cheaper (relist_movers).
    bool relisted = false;
    if (pairs && !full && params_.relist_above > 0) {
      if (listed_n_ < n) list_new_particles(!walls);
      relisted = relist_movers(u, params_.relist_above * 0.5 * skin_);
    }
    if (relisted) {
      if (walls) refresh_wall_candidates();
    } else if (pairs) {
      rebuild(reorder, walls);
    } else {
      if (listed_n_ < n) list_new_particles(!walls);
      if (walls) refresh_wall_candidates();
    }
    bad = compute_forces(true);
    if (bad) check_blowup();
  }
}

// ---------------------------------------------------------------------------
// Checkpoint (binary, native endianness, versioned).
namespace {
constexpr uint64_t kMagic = 0x42574445'4d434b32ULL;  // "BWDEMCK2" (8 wall slots per particle)
using bin::check_count;
using bin::get;
using bin::getv;
using bin::put;
using bin::putv;
}  // namespace

void System::save(std::ostream& o) const {
  put(o, kMagic);
  put(o, time_);
  put(o, step_);
  put(o, next_id_);
  put(o, skin_);
  put(o, forces_valid_);
  std::ostringstream rs;
  rs << rng_;
  const std::string rstr = rs.str();
  put<uint64_t>(o, rstr.size());
  o.write(rstr.data(), static_cast<std::streamsize>(rstr.size()));
  putv(o, x_); putv(o, v_); putv(o, w_); putv(o, f_); putv(o, t_); putv(o, bf_);
  putv(o, r_); putv(o, m_); putv(o, inv_m_); putv(o, inv_i_); putv(o, mat_); putv(o, id_); putv(o, flags_);
  putv(o, slots_); putv(o, ns_);
  // pair history (only pairs in contact carry history)
  std::vector<uint32_t> pi, pj;
  std::vector<Vec3> px;
  for (size_t i = 0; i + 1 < nb_start_.size(); ++i)
    for (uint32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k)
      if (nb_touch_[k] || !(nb_xi_[k] == Vec3{})) {
        pi.push_back(static_cast<uint32_t>(i));
        pj.push_back(nb_j_[k]);
        px.push_back(nb_xi_[k]);
      }
  putv(o, pi); putv(o, pj); putv(o, px);
  put<uint64_t>(o, walls_.size());
  for (const auto& w : walls_) {
    putv(o, w.wear.archard_m3); putv(o, w.wear.cutting_j); putv(o, w.wear.deformation_j);
    putv(o, w.wear.impulse_n_ns); putv(o, w.wear.impulse_t_ns); putv(o, w.wear.contacts);
  }
  putv(o, sensor_fixed_);
  putv(o, sensor_count_);
}

void System::load(std::istream& in) {
  uint64_t magic = 0;
  get(in, magic);
  if (magic != kMagic) throw InputError("checkpoint: not a bionicwear DEM checkpoint (bad magic)");
  get(in, time_);
  get(in, step_);
  get(in, next_id_);
  get(in, skin_);
  get(in, forces_valid_);
  uint64_t rn = 0;
  get(in, rn);
  // the text form of an mt19937_64 is 313 decimal numbers (< 7 kB)
  if (rn > 16384) throw InputError(fmt::format("checkpoint: corrupt random-state length {} (at most 16384)", rn));
  check_count(in, rn, 1, "random-state");
  std::string rstr(rn, '\0');
  in.read(rstr.data(), static_cast<std::streamsize>(rn));
  if (!in) throw InputError("checkpoint: truncated file");
  std::istringstream rs(rstr);
  rs >> rng_;
  if (!rs) throw InputError("checkpoint: corrupt random-number state");
  getv(in, x_, "particle"); getv(in, v_); getv(in, w_); getv(in, f_); getv(in, t_); getv(in, bf_);
  getv(in, r_); getv(in, m_); getv(in, inv_m_); getv(in, inv_i_); getv(in, mat_); getv(in, id_); getv(in, flags_);
  getv(in, slots_, "wall-slot"); getv(in, ns_);
  std::vector<uint32_t> pi, pj;
  std::vector<Vec3> px;
  getv(in, pi, "pair"); getv(in, pj, "pair"); getv(in, px, "pair");
  uint64_t nw = 0;
  get(in, nw);
  if (nw != walls_.size()) throw InputError(fmt::format("checkpoint: has {} walls, scenario {}", nw, walls_.size()));
  for (auto& w : walls_) {
    getv(in, w.wear.archard_m3); getv(in, w.wear.cutting_j); getv(in, w.wear.deformation_j);
    getv(in, w.wear.impulse_n_ns); getv(in, w.wear.impulse_t_ns); getv(in, w.wear.contacts);
    const size_t nt = w.num_triangles();
    if (w.wear.archard_m3.size() != nt || w.wear.cutting_j.size() != nt || w.wear.deformation_j.size() != nt ||
        w.wear.impulse_n_ns.size() != nt || w.wear.impulse_t_ns.size() != nt || w.wear.contacts.size() != nt)
      throw InputError("checkpoint: wall '" + w.name() + "' triangle count differs from the scenario");
  }
  getv(in, sensor_fixed_);
  getv(in, sensor_count_);
  if (sensor_fixed_.size() != sensor_p_.size() || sensor_count_.size() != sensor_p_.size())
    throw InputError(fmt::format("checkpoint: has {} sensors, scenario {}", sensor_fixed_.size(), sensor_p_.size()));
  const size_t n = x_.size();
  // Every per-particle array has n entries and every index points inside
  // what it indexes: a corrupt file is refused here, never dereferenced.
  for (size_t len : {v_.size(), w_.size(), f_.size(), t_.size(), bf_.size(), r_.size(), m_.size(), inv_m_.size(),
                     inv_i_.size(), mat_.size(), id_.size(), flags_.size(), ns_.size()})
    if (len != n) throw InputError(fmt::format("checkpoint: corrupt particle arrays ({} entries beside {})", len, n));
  if (slots_.size() != n * kMaxWallContacts)
    throw InputError(fmt::format("checkpoint: corrupt wall slots ({} for {} particles)", slots_.size(), n));
  if (n >= UINT32_MAX) throw InputError(fmt::format("checkpoint: corrupt particle count {}", n));
  for (size_t i = 0; i < n; ++i) {
    if (mat_[i] < 0 || mat_[i] >= mats_.size())
      throw InputError(fmt::format("checkpoint: particle {} has material {} (scenario has {})", i, mat_[i], mats_.size()));
    if (ns_[i] > kMaxWallContacts) throw InputError(fmt::format("checkpoint: particle {} has {} wall slots", i, ns_[i]));
    for (int s = 0; s < ns_[i]; ++s) {
      const WallSlot& ws = slots_[i * kMaxWallContacts + static_cast<size_t>(s)];
      if (ws.wall >= walls_.size() || ws.tri >= walls_[ws.wall].num_triangles())
        throw InputError(fmt::format("checkpoint: particle {} touches wall {} triangle {}, not in the scenario", i,
                                     ws.wall, ws.tri));
    }
  }
  if (pj.size() != pi.size() || px.size() != pi.size())
    throw InputError("checkpoint: corrupt pair history (lengths differ)");
  for (size_t k = 0; k < pi.size(); ++k)
    if (pi[k] >= n || pj[k] >= n || (k > 0 && pi[k] < pi[k - 1]))
      throw InputError(fmt::format("checkpoint: corrupt pair history entry {} ({}, {}) for {} particles", k, pi[k],
                                   pj[k], n));
  x0_ = x_;
  xw0_ = x_;
  flag_.assign(n, 0);
  // Saved history becomes the "old list" imported by the next rebuild.
  nb_start_.assign(n + 1, 0);
  for (uint32_t i : pi) ++nb_start_[i + 1];
  for (size_t i = 0; i < n; ++i) nb_start_[i + 1] += nb_start_[i];
  nb_j_ = pj;
  nb_xi_ = px;
  nb_touch_.assign(pj.size(), 1);
  for (auto& w : walls_) w.set_time(time_);
  need_rebuild_ = true;
  // Rebuild now so that the pair results exist; forces were saved.
  rebuild();
  // Pair touch flags must reflect contacts so stale pairs get cleared.
  std::fill(nb_touch_.begin(), nb_touch_.end(), 1);
}

size_t System::memory_bytes() const {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return b(x_) + b(v_) + b(w_) + b(f_) + b(t_) + b(x0_) + b(xw0_) + b(bf_) + b(r_) + b(m_) + b(inv_m_) + b(inv_i_) +
         b(mat_) + b(id_) + b(flags_) + b(slots_) + b(ns_) + b(touch_n_) + b(nb_start_) + b(nb_j_) + b(rev_start_) +
         b(rev_k_) + b(nb_xi_) + b(nb_out_) + b(out_) + b(nb_touch_) + b(wc_start_) + b(wc_tri_) +
         b(wc_wall_) + b(cell_start_) + b(cell_items_) + b(cell_of_) + b(packed_) + b(flag_);
}

}  // namespace bionicwear::dem
