#include "dem/core/pair_list.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "dem/core/threading.hpp"
#include "util/error.hpp"

namespace bionicwear::dem {

// ---------------------------------------------------------------------------
// Full build.
void PairList::build(const Particles& P, const SimParams& prm, double rmax) {
  const size_t n = P.size();
  const Periodic per(prm);
  ++rebuilds;
  std::vector<uint32_t> old_start, old_j;
  std::vector<Vec3> old_xi;
  old_start.swap(nb_start);
  old_j.swap(nb_j);
  old_xi.swap(nb_xi);
  if (old_start.size() != n + 1) old_start.clear();

  bin_cells(P.x, P.r, rmax, prm);
  const int nthr = omp_get_max_threads();
  std::vector<std::vector<uint32_t>>& tj = thread_nb;  // kept between rebuilds (capacity)
  if (tj.size() < static_cast<size_t>(nthr)) tj.resize(static_cast<size_t>(nthr));
  for (auto& b : tj) b.clear();
  std::vector<size_t> tfirst(static_cast<size_t>(nthr), n);
  nb_start.assign(n + 1, 0);
#pragma omp parallel if (n >= prm.parallel_min)
  {
    const int tid = thread_id();
    auto& buf = tj[static_cast<size_t>(tid)];
#pragma omp for schedule(static)
    for (size_t i = 0; i < n; ++i) {
      if (tfirst[static_cast<size_t>(tid)] == n) tfirst[static_cast<size_t>(tid)] = i;
      nb_start[i + 1] = scan_cells(P.x[i], P.r[i], rmax, i + 1, buf, per);
    }
  }
  for (size_t i = 0; i < n; ++i) nb_start[i + 1] += nb_start[i];
  const size_t np = nb_start[n];
  nb_j.resize(np);
  for (int t = 0; t < nthr; ++t)
    if (!tj[static_cast<size_t>(t)].empty())
      std::copy(tj[static_cast<size_t>(t)].begin(), tj[static_cast<size_t>(t)].end(),
                nb_j.begin() + nb_start[tfirst[static_cast<size_t>(t)]]);
  nb_xi.assign(np, Vec3{});
  // Import history from the old list (same indices).  A pair that carries
  // tangential history was touching at the last step: it is flagged, so
  // that the force loop clears the history if it has separated now.
  // (Unflagged, a pair that separated right at a rebuild kept its spring
  // and met again with it: results depended on the rebuild timing.)
  nb_touch.assign(np, 0);
  if (!old_start.empty()) {
#pragma omp parallel for schedule(static) if (n >= prm.parallel_min)
    for (size_t i = 0; i < n; ++i) {
      if (old_start[i] == old_start[i + 1]) continue;
      const uint32_t* ob = old_j.data() + old_start[i];
      const uint32_t* oe = old_j.data() + old_start[i + 1];
      for (uint32_t k = nb_start[i]; k < nb_start[i + 1]; ++k) {
        const uint32_t* it = std::lower_bound(ob, oe, nb_j[k]);
        if (it == oe || *it != nb_j[k]) continue;
        const Vec3 xi = old_xi[static_cast<size_t>(it - old_j.data())];
        nb_xi[k] = xi;
        nb_touch[k] = xi.x != 0 || xi.y != 0 || xi.z != 0;
      }
    }
  }
  x0 = P.x;
  shift_u = Vec3{};
  listed_n = n;
  list_rmax = n ? rmax : 0;
}

// ---------------------------------------------------------------------------
// Cell grid of the pair search.  Cells of half the largest cutoff (2 rmax +
// skin); each particle visits the cells its own cutoff r_i + rmax + skin
// reaches, so a small particle in a polydisperse bed scans a much smaller
// volume than a 27-cell stencil of the largest cutoff.  The grid spans the
// positions' bounding box; along a periodic axis it spans the period and
// wraps.  A sparse stream (a chute) fills few of the cells, so the cap is
// generous.
void PairList::bin_cells(const std::vector<Vec3>& pos, const std::vector<double>& r, double rmax,
                         const SimParams& prm) {
  const Periodic per(prm);
  const size_t n = pos.size();
  const double cut_max = 2 * rmax + skin;
  double cs = 0.5 * cut_max;
  CellGrid& G = grid;
  const bool par = n >= prm.parallel_min;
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
  const int pa = prm.periodic_axis;
  const double plen = pa >= 0 ? prm.periodic_hi - prm.periodic_lo : 0;
  // Minimum image: a pair may meet through one image only.
  if (pa >= 0 && n > 0 && plen < 2 * cut_max)
    throw InputError(fmt::format("periodic: the period {:.4g} m is shorter than twice the largest pair cutoff "
                                 "2 (2 r_max + skin) = {:.4g} m (r_max {:.4g} m, skin {:.4g} m); widen the slice",
                                 plen, 2 * cut_max, rmax, skin));
  for (;;) {
    double cells = 1;
    for (int k = 0; k < 3; ++k) {
      if (k == pa) {
        G.dims[k] = std::max(1, static_cast<int>(std::floor(plen / cs)));
        lo[k] = prm.periodic_lo;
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
  cell_of.resize(n);
  cell_start.assign(ncell + 1, 0);
#pragma omp parallel for schedule(static) if (par)
  for (size_t i = 0; i < n; ++i)
    cell_of[i] = static_cast<uint32_t>(
        (static_cast<size_t>(cell_coord(pos[i][2], 2, per)) * G.dims[1] + cell_coord(pos[i][1], 1, per)) * G.dims[0] +
        cell_coord(pos[i][0], 0, per));
  for (size_t i = 0; i < n; ++i) ++cell_start[cell_of[i] + 1];
  for (size_t c = 0; c < ncell; ++c) cell_start[c + 1] += cell_start[c];
  cell_items.resize(n);
  // Packed copy in cell order (position, radius) for streaming scans.
  packed.resize(n);
  std::vector<uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t s = fill[cell_of[i]]++;
    cell_items[s] = static_cast<uint32_t>(i);
    packed[s] = {pos[i], r[i]};
  }
}

// cell coordinate along k of a coordinate (wrapped into the period)
int PairList::cell_coord(double x, int k, const Periodic& per) const {
  const CellGrid& G = grid;
  if (k == per.axis) return std::min(static_cast<int>(per.in_period(x) / G.h[k]), G.dims[k] - 1);
  return std::clamp(static_cast<int>(std::floor((x - G.lo[k]) / G.h[k])), 0, G.dims[k] - 1);
}

uint32_t PairList::scan_cells(const Vec3& xi, double ri, double rmax, size_t jfrom, std::vector<uint32_t>& out,
                              const Periodic& per, size_t self) const {
  const CellGrid& G = grid;
  const int pa = per.axis;
  const size_t first = out.size();
  const double ci = ri + rmax + skin;
  // Cell range along k: [a, b]; along the periodic axis a range as long as
  // the period visits every cell once (min image decides).
  int a[3], b[3];
  for (int k = 0; k < 3; ++k) {
    if (k == pa) {
      const double x = per.in_period(xi[k]);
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
        for (uint32_t s = cell_start[c0]; s < cell_start[c1 + 1]; ++s) {
          const PackedParticle& P = packed[s];
          const double cut = ri + P.r + skin;
          if (norm2(per.min_image(xi - P.x)) < cut * cut) {
            const uint32_t j = cell_items[s];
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

// A particle added since the last list build has its reference position x0
// at its insertion position less the common shift.  The pair bound (a pair
// not listed was at least skin apart in the reference positions; distances
// change by at most 2 max |x - x0 - u|) then holds for it as for the others
// if every particle within r_i + r_j + skin of it in the reference
// positions is listed with it.  It has the largest index, so its pairs go
// to the end of the other particles' (ascending) lists: the lists, and with
// them the force sums, are what a rebuild would give, less pairs that do
// not touch.
void PairList::insert_new(const Particles& P, const SimParams& prm, size_t n0) {
  const size_t n = P.size();
  ++inserts;
  const Periodic per(prm);
  const int pa = per.axis;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (size_t k = n0; k < n; ++k)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], x0[k][a]);
      hi[a] = std::max(hi[a], x0[k][a]);
    }
  const double reach = 2 * list_rmax + skin;  // no particle is larger than list_rmax
  std::vector<std::pair<uint32_t, uint32_t>> add;  // (j, k), j < k, ascending
  for (size_t j = 0; j < n; ++j) {
    const Vec3& xj = x0[j];
    bool near = true;
    for (int a = 0; a < 3; ++a)
      if (a != pa && (xj[a] < lo[a] - reach || xj[a] > hi[a] + reach)) near = false;
    if (!near) continue;
    for (size_t k = std::max(n0, j + 1); k < n; ++k) {
      const double cut = P.r[j] + P.r[k] + skin;
      if (norm2(per.min_image(x0[k] - xj)) < cut * cut)
        add.emplace_back(static_cast<uint32_t>(j), static_cast<uint32_t>(k));
    }
  }
  std::vector<uint32_t> start(n + 1, 0);
  for (size_t i = 0; i < n; ++i) start[i + 1] = nb_start[i + 1] - nb_start[i];
  for (const auto& p : add) ++start[p.first + 1];
  for (size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  const size_t np = start[n];
  std::vector<uint32_t> nj(np);
  std::vector<Vec3> nxi(np);
  std::vector<uint8_t> ntouch(np, 0);
  size_t q = 0;
  for (size_t i = 0; i < n; ++i) {
    uint32_t o = start[i];
    for (uint32_t k = nb_start[i]; k < nb_start[i + 1]; ++k, ++o) {
      nj[o] = nb_j[k];
      nxi[o] = nb_xi[k];
      ntouch[o] = nb_touch[k];
    }
    for (; q < add.size() && add[q].first == i; ++q, ++o) nj[o] = add[q].second;
  }
  nb_start = std::move(start);
  nb_j = std::move(nj);
  nb_xi = std::move(nxi);
  nb_touch = std::move(ntouch);
  listed_n = n;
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
bool PairList::relist_movers(const Particles& P, const SimParams& prm, const Vec3& u, double limit) {
  const size_t n = P.size();
  const Periodic per(prm);
  if (listed_n != n || nb_start.size() != n + 1) return false;
  const bool par = n >= prm.parallel_min;
  std::vector<char> mv(n, 0);
  const double lim2 = limit * limit;
  size_t nmov = 0;
#pragma omp parallel for schedule(static) reduction(+ : nmov) if (par)
  for (size_t i = 0; i < n; ++i)
    if (norm2(P.x[i] - x0[i] - u) > lim2) {
      mv[i] = 1;
      ++nmov;
    }
  if (2 * nmov > n) return false;  // a rebuild is cheaper
  std::vector<uint32_t> movers;
  movers.reserve(nmov);
  for (size_t i = 0; i < n; ++i)
    if (mv[i]) movers.push_back(static_cast<uint32_t>(i));
  ++relists;
  relisted += static_cast<int64_t>(movers.size());
  for (uint32_t i : movers) x0[i] = P.x[i] - u;
  bin_cells(x0, P.r, list_rmax, prm);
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
      scan_cells(x0[i], P.r[i], list_rmax, 0, buf, per, i);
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
      for (uint32_t k = nb_start[i]; k < nb_start[i + 1]; ++k) kept += !mv[nb_j[k]];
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
    uint32_t k = nb_start[i];
    const uint32_t ke = nb_start[i + 1];
    const bool mi = mv[i];
    auto keep = [&](uint32_t kk) {
      nj[o] = nb_j[kk];
      nxi[o] = nb_xi[kk];
      ntouch[o] = nb_touch[kk];
      ++o;
    };
    for (uint32_t q = afirst[i]; q < afirst[i + 1]; ++q) {
      const uint32_t b = asecond[q];
      for (; k < ke && nb_j[k] < b; ++k)
        if (!mi && !mv[nb_j[k]]) keep(k);
      nj[o] = b;
      if (k < ke && nb_j[k] == b) {
        nxi[o] = nb_xi[k];
        ntouch[o] = nb_touch[k];
        ++k;
      } else {
        nxi[o] = Vec3{};
        ntouch[o] = 0;
      }
      ++o;
    }
    for (; k < ke; ++k)
      if (!mi && !mv[nb_j[k]]) keep(k);
  }
  nb_start = std::move(start);
  nb_j = std::move(nj);
  nb_xi = std::move(nxi);
  nb_touch = std::move(ntouch);
  return true;
}

// ---------------------------------------------------------------------------
// Removal (stable): the entries between kept particles, translated.
void PairList::remove(const std::vector<uint32_t>& new2old, const std::vector<uint32_t>& old2new) {
  // Old neighbour history keyed by old indices (kept for the import).
  std::vector<uint32_t> old_start = nb_start, old_j = nb_j;
  std::vector<Vec3> old_xi = nb_xi;
  std::vector<uint8_t> old_touch = nb_touch;
  if (old_touch.size() != old_j.size()) old_touch.assign(old_j.size(), 0);
  compact_by(x0, new2old);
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
    nb_start = std::move(ns);
    nb_j = std::move(nj);
    nb_xi = std::move(nxi);
    nb_touch = std::move(ntouch);
  }
}

// Spatial re-sort.  The neighbour history is carried over (a pair whose
// order flips gets its tangential history negated, as it is stored for the
// lower index); the next build imports it.
void PairList::permute(const std::vector<uint32_t>& new2old, const std::vector<uint32_t>& old2new) {
  const size_t n = new2old.size();
  permute_by(x0, new2old);
  if (nb_start.size() == n + 1) {
    struct P { uint32_t a, b; Vec3 xi; };
    std::vector<P> pairs;
    for (size_t i = 0; i < n; ++i)
      for (uint32_t k = nb_start[i]; k < nb_start[i + 1]; ++k) {
        if (nb_xi[k] == Vec3{}) continue;
        uint32_t a = old2new[i], b = old2new[nb_j[k]];
        Vec3 xi = nb_xi[k];
        if (a > b) {
          std::swap(a, b);
          xi = -xi;
        }
        pairs.push_back({a, b, xi});
      }
    std::sort(pairs.begin(), pairs.end(), [](const P& p, const P& q) { return p.a != q.a ? p.a < q.a : p.b < q.b; });
    nb_start.assign(n + 1, 0);
    nb_j.resize(pairs.size());
    nb_xi.resize(pairs.size());
    for (size_t k = 0; k < pairs.size(); ++k) {
      ++nb_start[pairs[k].a + 1];
      nb_j[k] = pairs[k].b;
      nb_xi[k] = pairs[k].xi;
    }
    for (size_t i = 0; i < n; ++i) nb_start[i + 1] += nb_start[i];
  }
}

std::vector<std::pair<uint32_t, uint32_t>> PairList::pairs() const {
  std::vector<std::pair<uint32_t, uint32_t>> p;
  for (size_t i = 0; i + 1 < nb_start.size(); ++i)
    for (uint32_t k = nb_start[i]; k < nb_start[i + 1]; ++k) p.emplace_back(static_cast<uint32_t>(i), nb_j[k]);
  return p;
}

size_t PairList::memory_bytes() const {
  auto b = [](const auto& q) { return q.capacity() * sizeof(q[0]); };
  return b(x0) + b(nb_start) + b(nb_j) + b(nb_xi) + b(nb_touch) + b(cell_start) +
         b(cell_items) + b(cell_of) + b(packed);
}

}  // namespace bionicwear::dem
