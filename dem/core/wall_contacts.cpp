#include "dem/core/wall_contacts.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "dem/contact/registry.hpp"
#include "dem/core/threading.hpp"
#include "dem/walls/triangle.hpp"
#include "dem/wear/wear.hpp"

namespace bionicwear::dem {

void WallContacts::add_particle(const Vec3& x) {
  xw0.push_back(x);
  slots.resize(slots.size() + kMaxWallContacts);
  ns.push_back(0);
}

void WallContacts::reserve(size_t n) {
  xw0.reserve(n);
  ns.reserve(n);
  slots.reserve(n * kMaxWallContacts);
}

void WallContacts::compact(const std::vector<uint32_t>& new2old) {
  compact_by(xw0, new2old);
  compact_by(ns, new2old);
  for (size_t k = 0; k < new2old.size(); ++k)
    for (int s = 0; s < kMaxWallContacts; ++s)
      slots[k * kMaxWallContacts + s] = slots[new2old[k] * kMaxWallContacts + s];
  slots.resize(new2old.size() * kMaxWallContacts);
}

void WallContacts::compact_candidates(const std::vector<uint32_t>& new2old) {
  const size_t m = new2old.size();
  std::vector<uint32_t> ws(m + 1, 0), wt;
  std::vector<uint16_t> ww;
  std::vector<int8_t> wsh;
  wt.reserve(wc_tri.size());
  ww.reserve(wc_tri.size());
  wsh.reserve(wc_tri.size());
  for (size_t k = 0; k < m; ++k) {
    const uint32_t oi = new2old[k];
    for (uint32_t q = wc_start[oi]; q < wc_start[oi + 1]; ++q) {
      wt.push_back(wc_tri[q]);
      ww.push_back(wc_wall[q]);
      wsh.push_back(wc_shift[q]);
    }
    ws[k + 1] = static_cast<uint32_t>(wt.size());
  }
  wc_start = std::move(ws);
  wc_tri = std::move(wt);
  wc_wall = std::move(ww);
  wc_shift = std::move(wsh);
  compact_by(wrap, new2old);
}

void WallContacts::permute(const std::vector<uint32_t>& new2old) {
  const size_t n = new2old.size();
  permute_by(xw0, new2old);
  permute_by(ns, new2old);
  auto tmp = slots;
  for (size_t k = 0; k < n; ++k)
    for (int s = 0; s < kMaxWallContacts; ++s)
      slots[k * kMaxWallContacts + s] = tmp[new2old[k] * kMaxWallContacts + s];
}

// ---------------------------------------------------------------------------
// Candidates.
void WallContacts::refresh(const Particles& P, const std::vector<Wall>& walls, const SimParams& prm) {
  const size_t n = P.size();
  ++refreshes;
  // The last refresh's candidate counts weigh the threads' shares: a
  // particle near the hood queries tens of triangles, one in flight none.
  std::vector<uint32_t> old_start;
  old_start.swap(wc_start);
  wc_start.assign(n + 1, 0);
  wc_tri.clear();
  wc_wall.clear();
  wc_shift.clear();
  wrap.assign(n, 0);
  if (!walls.empty()) {
    const int nt = omp_get_max_threads();
    std::vector<std::vector<uint32_t>> ttri(static_cast<size_t>(nt));
    std::vector<std::vector<uint16_t>> twall(static_cast<size_t>(nt));
    std::vector<std::vector<int8_t>> tshift(static_cast<size_t>(nt));
    const size_t m = old_start.empty() ? 0 : old_start.size() - 1;
    auto cum = [&](size_t i) {
      return static_cast<double>(i) + (m ? 4.0 * old_start[std::min(i, m)] : 0.0);
    };
#pragma omp parallel if (n >= prm.parallel_min)
    {
      const int tid = thread_id();
      auto& tt = ttri[static_cast<size_t>(tid)];
      auto& tw = twall[static_cast<size_t>(tid)];
      auto& ts = tshift[static_cast<size_t>(tid)];
      std::vector<uint32_t> tmp;
      const auto [lo, hi] = thread_range(n, tid, omp_get_num_threads(), cum);
      for (size_t i = lo; i < hi; ++i) wc_start[i + 1] = candidates_of(i, P, walls, prm, tmp, tt, tw, ts);
    }
    for (size_t i = 0; i < n; ++i) wc_start[i + 1] += wc_start[i];
    for (int t = 0; t < nt; ++t) {
      wc_tri.insert(wc_tri.end(), ttri[static_cast<size_t>(t)].begin(), ttri[static_cast<size_t>(t)].end());
      wc_wall.insert(wc_wall.end(), twall[static_cast<size_t>(t)].begin(), twall[static_cast<size_t>(t)].end());
      wc_shift.insert(wc_shift.end(), tshift[static_cast<size_t>(t)].begin(), tshift[static_cast<size_t>(t)].end());
    }
  }
  xw0 = P.x;
  travel = 0;
}

uint32_t WallContacts::candidates_of(size_t i, const Particles& P, const std::vector<Wall>& walls, const SimParams& prm,
                                     std::vector<uint32_t>& tmp, std::vector<uint32_t>& tri,
                                     std::vector<uint16_t>& wall, std::vector<int8_t>& shift) const {
  const int pa = prm.periodic_axis;
  const double plo = prm.periodic_lo, phi = prm.periodic_hi, L = phi - plo;
  uint32_t c = 0;
  const double reach = P.r[i] + skin;
  // A particle within reach of a periodic boundary also meets the walls on
  // the far side: query them from its image (docs/dem.md).
  int8_t shifts[3] = {0, 0, 0};
  int ns = 1;
  if (pa >= 0) {
    if (P.x[i][pa] - plo < reach) shifts[ns++] = 1;
    if (phi - P.x[i][pa] < reach) shifts[ns++] = -1;
  }
  for (size_t w = 0; w < walls.size(); ++w)
    for (int k = 0; k < ns; ++k) {
      Vec3 p = P.x[i];
      if (shifts[k] != 0) p[pa] += shifts[k] * L;
      tmp.clear();
      walls[w].query(walls[w].to_body(p), reach, tmp);
      for (uint32_t t : tmp) {
        tri.push_back(t);
        wall.push_back(static_cast<uint16_t>(w));
        shift.push_back(shifts[k]);
      }
      c += static_cast<uint32_t>(tmp.size());
    }
  return c;
}

void WallContacts::insert_new(const Particles& P, const std::vector<Wall>& walls, const SimParams& prm, size_t n0) {
  const size_t n = P.size();
  std::vector<uint32_t> tmp;
  for (size_t k = n0; k < n; ++k) {
    xw0[k] = P.x[k];
    const uint32_t c = candidates_of(k, P, walls, prm, tmp, wc_tri, wc_wall, wc_shift);
    wc_start.push_back(wc_start.back() + c);
  }
  wrap.resize(n, 0);
}

size_t WallContacts::memory_bytes() const {
  auto b = [](const auto& q) { return q.capacity() * sizeof(q[0]); };
  return b(xw0) + b(slots) + b(ns) + b(wc_start) + b(wc_tri) + b(wc_wall);
}

// ---------------------------------------------------------------------------
// Resolution of one particle's wall contacts, in four steps: the touching
// candidates, the accepted contacts (one per physical contact), their
// forces (with the history of the matching slot), their wear records.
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
constexpr int kMaxCand = 32;

/// Stack room for N entries of T left uninitialised (Vec3 members would
/// otherwise zero the whole array on every call; entries are written
/// before they are read).
template <class T, int N>
struct Scratch {
  union {
    T v[N];
  };
  Scratch() {}
};

/// An accepted contact's data for its wear record.
struct Pending {
  Vec3 n, arm, v_rel, ft;
  double fn;
  bool is_new;
  int cand;
};

/// The candidates of particle i within its radius (at most kMaxCand, in
/// candidate order); returns their number.
int touching_candidates(const WallContacts& C, size_t i, const Particles& P, const std::vector<Wall>& walls,
                        const SimParams& prm, Candidate* cand) {
  const uint32_t b = C.wc_start[i], e = C.wc_start[i + 1];
  int nc = 0;
  const double r = P.r[i];
  const double r2 = r * r;
  int cur_wall = -1, cur_shift = 0;
  Vec3 q;
  const int pa = prm.periodic_axis;
  const double period = prm.periodic_hi - prm.periodic_lo;
  for (uint32_t k = b; k < e && nc < kMaxCand; ++k) {
    const int w = C.wc_wall[k];
    const Wall& W = walls[static_cast<size_t>(w)];
    // the image of the particle this candidate was found from, followed
    // across any wrap since the rebuild
    const int shift = pa >= 0 ? C.wc_shift[k] + C.wrap[i] : 0;
    if (w != cur_wall || shift != cur_shift) {
      Vec3 p = P.x[i];
      if (shift != 0) p[pa] += shift * period;
      q = W.to_body(p);
      cur_wall = w;
      cur_shift = shift;
    }
    const uint32_t t = C.wc_tri[k];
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
  return nc;
}

/// C's closest point seen from A's periodic image, in A's wall frame: the
/// same physical feature met through two images must compare equal.
Vec3 point_seen_from(const Candidate& C, const Candidate& A, const std::vector<Wall>& walls, int pa, double period) {
  if (C.wall == A.wall && C.shift == A.shift) return C.point;
  Vec3 p = walls[C.wall].to_lab(C.point);
  if (C.shift != A.shift) p[pa] += (A.shift - C.shift) * period;
  return walls[A.wall].to_body(p);
}

/// Sorts the candidates (faces, then edges, then vertices; deeper first;
/// then by triangle) and accepts one per physical contact: a candidate
/// whose normal is within the merge angle of an accepted one, or an edge or
/// vertex lying on an accepted triangle, is the same contact.  Returns the
/// number accepted (their indices in acc, at most kMaxWallContacts).
int accept_contacts(Candidate* cand, int nc, double tol, const std::vector<Wall>& walls, const SimParams& prm,
                    int* acc) {
  const int pa = prm.periodic_axis;
  const double period = prm.periodic_hi - prm.periodic_lo;
  std::sort(cand, cand + nc, [](const Candidate& a, const Candidate& c) {
    if (a.feature != c.feature) return a.feature < c.feature;
    if (a.wall != c.wall) return a.wall < c.wall;
    if (a.dist != c.dist) return a.dist < c.dist;
    return a.tri < c.tri;
  });
  const double cos_merge = std::cos(prm.merge_angle_deg * M_PI / 180.0);
  int na = 0;
  for (int c = 0; c < nc; ++c) {
    const Candidate& C = cand[c];
    bool drop = false;
    for (int a = 0; a < na && !drop; ++a) {
      const Candidate& A = cand[acc[a]];
      // walls may move differently: compare in the lab frame
      const Vec3 na = walls[A.wall].dir_to_lab(A.normal), nc2 = walls[C.wall].dir_to_lab(C.normal);
      if (dot(na, nc2) > cos_merge) drop = true;  // same physical contact
      else if (C.feature != Feature::Face && A.wall == C.wall) {
        const Wall& W = walls[C.wall];
        const Vec3 cp = point_seen_from(C, A, walls, pa, period);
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
  return na;
}

/// Forces of the accepted contacts, added to F and T: each carries the
/// tangential history of the last step's slot on the same wall whose normal
/// is closest (within 60 degrees); the slots are then overwritten with the
/// accepted contacts.  Flags an overlap blow-up.
void accepted_forces(size_t i, const Candidate* cand, const int* acc, int na, int nprev, WallSlot* own, Particles& P,
                     const std::vector<Wall>& walls, const MaterialTable& mats, const SimParams& prm, Pending* pend,
                     Vec3& F, Vec3& T) {
  const double r = P.r[i];
  const int pa = prm.periodic_axis;
  const double period = prm.periodic_hi - prm.periodic_lo;
  // Match accepted contacts to last step's slots to carry the history.
  Scratch<WallSlot, kMaxWallContacts> prev_room;
  WallSlot* prev = prev_room.v;
  for (int s = 0; s < nprev; ++s) prev[s] = own[s];
  bool used[kMaxWallContacts] = {};
  const double dt = prm.dt;
  const Vec3 xi_pos = P.x[i];
  for (int a = 0; a < na; ++a) {
    const Candidate& A = cand[acc[a]];
    const Wall& W = walls[A.wall];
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
    if (delta > prm.max_overlap_fraction * r) P.blowup[i] = kBlowupOverlap;
    const double lever = r - 0.5 * delta;
    const Vec3 arm = n * (-lever);
    Vec3 cpt = xi_pos + arm;  // on the wall, at the image the contact was found from
    if (A.shift != 0) cpt[pa] += A.shift * period;
    ContactGeometry g;
    g.n = n;
    g.overlap = delta;
    g.r_eff = r;
    g.m_eff = P.m[i];
    g.inertia_eff = 0.4 * P.m[i] * r * r;
    g.v_rel = P.v[i] + cross(P.w[i], arm) - W.velocity_at(cpt);
    g.w_rel = P.w[i] - W.angular_velocity();
    const PairCoeffs& pc = mats.coeffs(P.mat[i], W.material());
    const ContactForce cf = evaluate_contact(prm.model, g, pc, xi, dt);
    F += cf.force;
    if (P.inv_i[i] > 0) T += cross(arm, cf.force) + cf.roll_torque;
    own[a] = {n, xi, A.tri, A.wall};
    Pending& Pd = pend[a];
    Pd.n = n;
    Pd.arm = arm;
    Pd.v_rel = g.v_rel;
    Pd.ft = cf.ft;
    Pd.fn = cf.fn;
    Pd.is_new = is_new;
    Pd.cand = acc[a];
  }
}

/// Wear records of the accepted contacts (the quantities the model's wear
/// part books; the others 0).  An edge or vertex contact is
/// shared among the triangles meeting at its point.  Wear and impulses are
/// booked with force and velocity at the same time level (the end of the
/// step): v(t+dt) = v(t+dt/2) + F/m dt/2 with the particle's final force F,
/// T, so that sum F.v dt is a consistent quadrature of the work integrals
/// of Eq. 5.19 (see docs/dem.md).
void record_wear(size_t i, const Candidate* cand, int nc, const Pending* pend, int na, double tol,
                 const Particles& P, const std::vector<Wall>& walls, const MaterialTable& mats, const SimParams& prm,
                 const Vec3& F, const Vec3& T, std::vector<WearRecord>& rec, int64_t& contacts) {
  const int pa = prm.periodic_axis;
  const double period = prm.periodic_hi - prm.periodic_lo;
  const double dt = prm.dt;
  const bool archard = prm.model.books_archard(), impact = prm.model.books_impact_energy();
  Vec3 dv = F * (P.inv_m[i] * 0.5 * dt);
  const uint8_t fl = P.flags[i];
  if (fl & kLockX) dv.x = 0;
  if (fl & kLockY) dv.y = 0;
  if (fl & kLockZ) dv.z = 0;
  const Vec3 dw = P.inv_i[i] > 0 ? T * (P.inv_i[i] * 0.5 * dt) : Vec3{};
  for (int a = 0; a < na; ++a) {
    const Pending& Pd = pend[a];
    const Candidate& A = cand[Pd.cand];
    const Wall& W = walls[A.wall];
    const Vec3 vr = Pd.v_rel + dv + cross(dw, Pd.arm);
    const Vec3 n = Pd.n;
    const double vn = dot(vr, n);
    const Vec3 vt = vr - n * vn;
    const double vt_abs = norm(vt);
    const double fnp = Pd.fn > 0 ? Pd.fn : 0.0;
    const double ftm = norm(Pd.ft);
    uint32_t book[kMaxCand];
    uint16_t bookw[kMaxCand];
    int nb = 0;
    book[nb] = A.tri;
    bookw[nb++] = A.wall;
    if (A.feature != Feature::Face) {
      for (int c = 0; c < nc; ++c) {
        const Candidate& C = cand[c];
        if (C.accepted || C.feature == Feature::Face) continue;
        if (norm2(point_seen_from(C, A, walls, pa, period) - A.point) >= tol * tol) continue;
        bool dup = false;
        for (int q2 = 0; q2 < nb; ++q2) dup |= (book[q2] == C.tri && bookw[q2] == C.wall);
        if (!dup) {
          book[nb] = C.tri;
          bookw[nb++] = C.wall;
        }
      }
    }
    const double share = 1.0 / nb;
    const double alpha = mats[W.material()].archard_alpha_m2_n;
    WearRecord R;
    R.wall = A.wall;
    R.share = static_cast<float>(share);
    R.archard = archard ? ArchardWear::volume(alpha, fnp, vt_abs, dt) * share : 0.0;
    R.ec = impact ? ImpactEnergyWear::cutting(Pd.ft, vt, dt) * share : 0.0;
    R.ed = impact ? ImpactEnergyWear::deformation(Pd.fn, vn, dt) * share : 0.0;
    R.in = Pd.fn * dt * share;
    R.it = ftm * dt * share;
    R.count = Pd.is_new ? share : 0.0;
    for (int q2 = 0; q2 < nb; ++q2) {
      R.tri = book[q2];
      R.wall = bookw[q2];
      // The contact's whole force, on its first record only: the WearBook
      // sums them over the records in particle order, so the step totals do
      // not depend on the thread split (adding the zeros is exact).
      R.fn = q2 == 0 ? Pd.fn : 0.0;
      R.ft = q2 == 0 ? ftm : 0.0;
      rec.push_back(R);
    }
    ++contacts;
  }
}
}  // namespace

void WallContacts::resolve(size_t i, Particles& P, const std::vector<Wall>& walls, const MaterialTable& mats,
                           const SimParams& prm, std::vector<WearRecord>& rec, int64_t& contacts, Vec3& F, Vec3& T) {
  const uint32_t b = wc_start[i], e = wc_start[i + 1];
  WallSlot* own = &slots[i * kMaxWallContacts];
  const int nprev = ns[i];
  if (b == e) {
    ns[i] = 0;
    return;
  }
  Scratch<Candidate, kMaxCand> cs;
  Candidate* cand = cs.v;
  const int nc = touching_candidates(*this, i, P, walls, prm, cand);
  if (nc == 0) {
    ns[i] = 0;
    return;
  }
  const double tol = 1e-9 + 1e-6 * P.r[i];
  int acc[kMaxCand];
  const int na = accept_contacts(cand, nc, tol, walls, prm, acc);
  Scratch<Pending, kMaxWallContacts> ps;
  Pending* pend = ps.v;
  accepted_forces(i, cand, acc, na, nprev, own, P, walls, mats, prm, pend, F, T);
  record_wear(i, cand, nc, pend, na, tol, P, walls, mats, prm, F, T, rec, contacts);
  ns[i] = static_cast<uint8_t>(na);
}

}  // namespace bionicwear::dem
