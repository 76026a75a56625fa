#include "dem/core/contact_forces.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "dem/contact/registry.hpp"
#include "dem/core/integrator.hpp"
#if defined(__SSE2__)
#include "dem/core/pair_law_x2.hpp"
#endif
#include "dem/core/threading.hpp"

namespace bionicwear::dem {

namespace {
// The threads' shares weigh each block of particles by the last step's
// touching pairs and wall contacts (a dense sliding layer costs several
// times a stream in flight); blocks keep the weighing pass short.
constexpr size_t kBlock = 64;
}  // namespace

void ContactForces::prepare(size_t n, int nt) {
  wear_.clear(nt);
  if (thread_touch_.size() < static_cast<size_t>(nt)) thread_touch_.resize(static_cast<size_t>(nt));
  out_base_.assign(static_cast<size_t>(nt) + 1, 0);
  own_first_.resize(n + 1);
  const size_t nblk = (n + kBlock - 1) / kBlock;
  cost_.resize(nblk + 1);
}

// Inside the parallel region (several threads): cost prefixes of the blocks
// for the pair loop and the gather together, then this thread's
// share (one range for both).
ContactForces::Share ContactForces::weigh_shares(int tid, int nth, const ForceContext& c) {
  const PairList& L = c.pairs;
  const WallContacts& W = c.wc;
  const size_t n = c.P.size();
  const size_t nblk = (n + kBlock - 1) / kBlock;
#pragma omp for schedule(static)
  for (size_t b = 0; b < nblk; ++b) {
    const size_t s = b * kBlock, e = std::min(n, s + kBlock);
    // the last step's touching pairs from its slot offsets (a stale hint
    // after a re-sort; new particles' offsets are 0)
    const double touch = own_first_[e] > own_first_[s] ? own_first_[e] - own_first_[s] : 0;
    double walls = 0;
    for (size_t i = s; i < e; ++i) walls += W.ns[i];
    // pair loop: entries and touching pairs; gather: particles, wall
    // candidates and contacts, touching pairs from both sides
    const double nb = L.nb_start[e] - L.nb_start[s];
    cost_[b + 1] = 6.0 * static_cast<double>(e - s) + nb + 12 * touch + 3.0 * (W.wc_start[e] - W.wc_start[s]) +
                   20 * walls;
  }
#pragma omp single
  {
    cost_[0] = 0;
    for (size_t b = 0; b < nblk; ++b) cost_[b + 1] += cost_[b];
    adapt_split(split_, time_, nth);
    bounds_.assign(static_cast<size_t>(nth) + 1, 0);
  }
  // One share for the pair loop and the gather (and the drift:
  // kick_and_drift takes the same bounds), so that a particle's data stays
  // on one core through the step; moving it between cores cost more than
  // balancing the loops apart gained.
  const auto r = thread_range(nblk, tid, nth, [&](size_t b) { return cost_[b]; }, split_.data());
  const Share sh{std::min(n, r.first * kBlock), std::min(n, r.second * kBlock)};
  bounds_[static_cast<size_t>(tid) + 1] = sh.hi;
  return sh;
}

// New split points from the last step's times: each thread's share of
// the cost over its time is its speed; the split moves a quarter of the
// way towards shares proportional to the speeds (the times are noisy),
// each share kept above 1 / (4 nt).
void ContactForces::adapt_split(std::vector<double>& split, std::vector<double>& time, int nth) {
  const size_t nt = static_cast<size_t>(nth);
  if (split.size() != nt + 1 || time.size() != nt) {
    split.resize(nt + 1);
    for (size_t t = 0; t <= nt; ++t) split[t] = static_cast<double>(t) / static_cast<double>(nt);
    time.assign(nt, 0.0);
    return;
  }
  for (size_t t = 0; t < nt; ++t)
    if (!(time[t] > 0)) return;  // no timing yet
  // `time` becomes each thread's speed, then its new width (no allocation
  // on the step's path); it is cleared for the next step's times below.
  double sum = 0;
  for (size_t t = 0; t < nt; ++t) {
    time[t] = (split[t + 1] - split[t]) / time[t];
    sum += time[t];
  }
  const double floor = 0.25 / static_cast<double>(nt);
  double wsum = 0;
  for (size_t t = 0; t < nt; ++t) {
    time[t] = std::max(floor, 0.75 * (split[t + 1] - split[t]) + 0.25 * time[t] / sum);
    wsum += time[t];
  }
  split[0] = 0;
  for (size_t t = 0; t < nt; ++t) split[t + 1] = split[t] + time[t] / wsum;
  split[nt] = 1;
  std::fill(time.begin(), time.end(), 0.0);
}

// The touching entries of particles [lo, hi), in entry order: a pair
// that has separated loses its history, a touching one is flagged and
// listed.  Particle i's own slots start at own_first_[i] (counted from the
// thread's first; place_slots adds the thread's base).  Returns the
// touching pairs.
int64_t ContactForces::find_touching(const Share& sh, const ForceContext& c, std::vector<Touch>& my_touch) {
  const Particles& P = c.P;
  PairList& L = c.pairs;
  const Periodic per(c.prm);
  const Vec3* x = P.x.data();
  const double* r = P.r.data();
  const uint32_t* nb_j = L.nb_j.data();
  uint8_t* touch = L.nb_touch.data();
  my_touch.clear();
  for (size_t i = sh.lo; i < sh.hi; ++i) {
    const Vec3 xi = x[i];
    const double ri = r[i];
    own_first_[i] = static_cast<uint32_t>(my_touch.size());
    for (uint32_t k = L.nb_start[i]; k < L.nb_start[i + 1]; ++k) {
      const uint32_t j = nb_j[k];
      const double rs = ri + r[j];
      // (not "<": a non-finite distance counts as touching and reaches the
      // law, whose forces then flag the blow-up)
      if (!(norm2(per.min_image(xi - x[j])) >= rs * rs)) {
        touch[k] = 1;
        my_touch.push_back({static_cast<uint32_t>(i), k});
      } else if (touch[k]) {
        touch[k] = 0;
        L.nb_xi[k] = Vec3{};
      }
    }
  }
  return static_cast<int64_t>(my_touch.size());
}

// The default law two pairs at a time (pair_law_x2.hpp), the same to the
// last bit as the scalar loop below; returns the pairs done (an even
// number: an odd last one is left to the scalar loop).
size_t ContactForces::pair_forces_x2(const ForceContext& c, const std::vector<Touch>& my_touch, PairOut* out,
                                     uint32_t* out_j) {
#if !defined(__SSE2__)
  (void)c, (void)my_touch, (void)out, (void)out_j;
  return 0;  // no SSE2 (not x86-64): the scalar loop does every pair
#else
  Particles& P = c.P;
  PairList& L = c.pairs;
  const Periodic per(c.prm);
  const double ovl = c.prm.max_overlap_fraction;
  const size_t n2 = my_touch.size() & ~size_t{1};
  for (size_t s = 0; s < n2; s += 2) {
    const uint32_t i0 = my_touch[s].i, k0 = my_touch[s].k, i1 = my_touch[s + 1].i, k1 = my_touch[s + 1].k;
    const uint32_t j0 = L.nb_j[k0], j1 = L.nb_j[k1];
    const PairCoeffs& c0 = c.mats.coeffs(P.mat[i0], P.mat[j0]);
    const PairCoeffs& c1 = c.mats.coeffs(P.mat[i1], P.mat[j1]);
    x2::PairIn in{x2::load(per.min_image(P.x[i0] - P.x[j0]), per.min_image(P.x[i1] - P.x[j1])),
                  x2::load(P.r[i0], P.r[i1]),
                  x2::load(P.r[j0], P.r[j1]),
                  x2::load(P.m[i0], P.m[i1]),
                  x2::load(P.m[j0], P.m[j1]),
                  x2::load(P.v[i0], P.v[i1]),
                  x2::load(P.v[j0], P.v[j1]),
                  x2::load(P.w[i0], P.w[i1]),
                  x2::load(P.w[j0], P.w[j1]),
                  x2::load(c0.e_star, c1.e_star),
                  x2::load(c0.g_star, c1.g_star),
                  x2::load(c0.damp_factor, c1.damp_factor),
                  x2::load(c0.mu_s, c1.mu_s),
                  x2::load(c0.mu_r, c1.mu_r),
                  x2::load(L.nb_xi[k0], L.nb_xi[k1])};
    const x2::PairOut2 o = x2::law(in, c.prm.dt);
    L.nb_xi[k0] = x2::lane0(in.xi);
    L.nb_xi[k1] = x2::lane1(in.xi);
    out[s] = {x2::lane0(o.f), x2::lane0(o.ti), x2::lane0(o.tj)};
    out[s + 1] = {x2::lane1(o.f), x2::lane1(o.ti), x2::lane1(o.tj)};
    out_j[s] = j0;
    out_j[s + 1] = j1;
    if (x2::lane0(o.delta) > ovl * std::min(P.r[i0], P.r[j0])) P.blowup[i0] = kBlowupOverlap;
    if (x2::lane1(o.delta) > ovl * std::min(P.r[i1], P.r[j1])) P.blowup[i1] = kBlowupOverlap;
  }
  return n2;
#endif
}

// The contact law on the touching entries (in their order): one slot of
// `out` each, its second particle in `out_j`.
void ContactForces::pair_forces(const ForceContext& c, const std::vector<Touch>& my_touch, PairOut* out,
                                uint32_t* out_j) {
  Particles& P = c.P;
  PairList& L = c.pairs;
  const Periodic per(c.prm);
  const double dt = c.prm.dt;
  const ContactModel& model = c.prm.model;
  const double ovl = c.prm.max_overlap_fraction;
  const bool default_law = model.is_default_law();
  for (size_t s = default_law ? pair_forces_x2(c, my_touch, out, out_j) : 0; s < my_touch.size(); ++s) {
    const uint32_t i = my_touch[s].i, k = my_touch[s].k;
    const uint32_t j = L.nb_j[k];
    const double ri = P.r[i], rj = P.r[j];
    const Vec3 d = per.min_image(P.x[i] - P.x[j]);
    const double rs = ri + rj;
    const double dist = std::sqrt(norm2(d));
    const Vec3 nrm = d / dist;
    const double delta = rs - dist;
    if (delta > ovl * std::min(ri, rj)) P.blowup[i] = kBlowupOverlap;
    const double ai = ri - 0.5 * delta, aj = rj - 0.5 * delta;
    ContactGeometry geo;
    geo.n = nrm;
    geo.overlap = delta;
    geo.r_eff = ri * rj / rs;
    geo.m_eff = P.m[i] * P.m[j] / (P.m[i] + P.m[j]);
    const double Ii = 0.4 * P.m[i] * ri * ri, Ij = 0.4 * P.m[j] * rj * rj;
    geo.inertia_eff = Ii * Ij / (Ii + Ij);
    geo.v_rel = (P.v[i] - cross(P.w[i], nrm) * ai) - (P.v[j] + cross(P.w[j], nrm) * aj);
    geo.w_rel = P.w[i] - P.w[j];
    const PairCoeffs& pc = c.mats.coeffs(P.mat[i], P.mat[j]);
    const ContactForce cf = evaluate_contact(model, geo, pc, L.nb_xi[k], dt);
    // torque on i: (-ai n) x F + M_r ; on j: (aj n) x (-F) - M_r
    const Vec3 nxf = cross(nrm, cf.force);
    out[s] = {cf.force, nxf * (-ai) + cf.roll_torque, nxf * (-aj) - cf.roll_torque};
    out_j[s] = j;
  }
}

// Every thread's first slot (its touching entries follow the earlier
// threads'), the slot arrays sized, and its particles' first slots offset
// to match.  Ends with a barrier.
void ContactForces::place_slots(int tid, int nt, const Share& sh) {
#pragma omp barrier
#pragma omp single
  {
    for (int t = 0; t < nt; ++t) out_base_[t + 1] = out_base_[t] + thread_touch_[static_cast<size_t>(t)].size();
    out_.resize(out_base_[static_cast<size_t>(nt)]);
    out_j_.resize(out_.size());
  }
  const size_t base = out_base_[static_cast<size_t>(tid)];
  for (size_t i = sh.lo; i < sh.hi; ++i) own_first_[i] += static_cast<uint32_t>(base);
}

// The reverse touch index from the slots' second particles (slots are in
// ascending first particle, so each particle's reverse slots are too), and
// own_first_[n] closing the own slots.
void ContactForces::build_reverse_touch(size_t n, const uint32_t* slot_j, size_t nslots) {
  own_first_[n] = static_cast<uint32_t>(nslots);
  rev_first_.assign(n + 1, 0);
  for (size_t s = 0; s < nslots; ++s) ++rev_first_[slot_j[s] + 1];
  for (size_t i = 0; i < n; ++i) rev_first_[i + 1] += rev_first_[i];
  rev_slot_.resize(nslots);
  for (size_t s = 0; s < nslots; ++s) rev_slot_[rev_first_[slot_j[s]]++] = static_cast<uint32_t>(s);
  // the fill moved each start to the next's; shift back
  for (size_t i = n; i > 0; --i) rev_first_[i] = rev_first_[i - 1];
  rev_first_[0] = 0;
}

// Each particle of [lo, hi): gravity and body force, own pairs, reverse
// pairs, wall contacts; the force and torque stored, with `kick` the second
// half kick and the speed bound.  Returns nonzero when a particle is flagged.
int ContactForces::gather(const Share& sh, bool kick, const PairOut* outp, const ForceContext& c,
                          std::vector<WearRecord>& rec, int64_t& my_walls) {
  Particles& P = c.P;
  WallContacts& W = c.wc;
  const Vec3 g = c.prm.gravity;
  const double hdt = 0.5 * c.prm.dt;
  const double vmax2 = c.prm.max_speed * c.prm.max_speed;
  int my_bad = 0;
  for (size_t i = sh.lo; i < sh.hi; ++i) {
    Vec3 F = g * P.m[i] + P.bf[i];
    Vec3 T;
    for (uint32_t s = own_first_[i]; s < own_first_[i + 1]; ++s) {
      const PairOut& o = outp[s];
      F += o.f;
      T += o.ti;
    }
    for (uint32_t q = rev_first_[i]; q < rev_first_[i + 1]; ++q) {
      const PairOut& o = outp[rev_slot_[q]];
      F -= o.f;
      T += o.tj;
    }
    if (W.wc_start[i] != W.wc_start[i + 1]) W.resolve(i, P, c.walls, c.mats, c.prm, rec, my_walls, F, T);
    else W.ns[i] = 0;
    P.f[i] = F;
    P.t[i] = P.inv_i[i] > 0 ? T : Vec3{};
    if (kick) {
      // second half kick of velocity Verlet, fused into the gather
      const Vec3 v = half_kick(P, i, F, T, hdt);
      const double v2 = norm2(v);
      if (!(v2 <= vmax2)) {
        P.blowup[i] = std::isfinite(v2) && finite(F) ? kBlowupSpeed : kBlowupNonFinite;
        my_bad = 1;
      } else if (P.blowup[i]) {
        my_bad = 1;
      }
    } else if (P.blowup[i]) {
      my_bad = 1;
    }
  }
  return my_bad;
}

int ContactForces::compute(bool kick, const ForceContext& c, StepTotals& totals) {
  const size_t n = c.P.size();
  int bad = 0;
  int64_t pair_contacts = 0, wall_contacts = 0;
  const int nt = omp_get_max_threads();
  prepare(n, nt);
#pragma omp parallel if (n >= c.prm.parallel_min)
  {
    const int tid = thread_id();
    const int nth = omp_get_num_threads();
    const bool several = nth > 1;
    std::vector<Touch>& my_touch = thread_touch_[static_cast<size_t>(tid)];
    const Share sh = several ? weigh_shares(tid, nth, c) : Share{0, n};
    const double t0 = omp_get_wtime();
    const int64_t my_contacts = find_touching(sh, c, my_touch);
    const double t1 = omp_get_wtime();
#pragma omp atomic
    pair_contacts += my_contacts;
    if (several) {
      place_slots(tid, nt, sh);
    } else {
      out_.resize(my_touch.size());
      out_j_.resize(my_touch.size());
    }
    const size_t base = out_base_[static_cast<size_t>(tid)];
    const double t2 = omp_get_wtime();
    pair_forces(c, my_touch, out_.data() + base, out_j_.data() + base);
    if (several) time_[static_cast<size_t>(tid)] = (t1 - t0) + (omp_get_wtime() - t2);
    // (the single's barrier: every slot is written before the gather reads)
#pragma omp barrier
#pragma omp single
    build_reverse_touch(n, out_j_.data(), out_j_.size());
    const PairOut* outp = out_.data();
    int64_t my_walls = 0;
    const double t4 = omp_get_wtime();
    const int my_bad = gather(sh, kick, outp, c, wear_.thread_rec[static_cast<size_t>(tid)], my_walls);
    if (several) time_[static_cast<size_t>(tid)] += omp_get_wtime() - t4;
#pragma omp atomic
    wall_contacts += my_walls;
    if (my_bad) {
#pragma omp atomic write
      bad = 1;
    }
  }
  // Book wear in particle order (thread chunks are contiguous and ordered).
  totals = StepTotals{};
  totals.pair_contacts = pair_contacts;
  totals.wall_contacts = wall_contacts;
  wear_.book(nt, c.walls, totals);
  return bad;
}

size_t ContactForces::memory_bytes() const {
  auto b = [](const auto& q) { return q.capacity() * sizeof(q[0]); };
  size_t bytes = b(own_first_) + b(rev_first_) + b(rev_slot_) + b(out_) + b(out_j_);
  for (const auto& v : thread_touch_) bytes += b(v);
  return bytes;
}

}  // namespace bionicwear::dem
