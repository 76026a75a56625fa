#include "dem/core/particles.hpp"

#include <algorithm>
#include <utility>

namespace bionicwear::dem {

void Particles::add(const ParticleInit& p, double mass, const Vec3& force, uint64_t pid) {
  x.push_back(p.position);
  v.push_back(p.velocity);
  w.push_back((p.flags & kNoRotation) ? Vec3{} : p.omega);
  f.push_back(force);
  t.push_back({});
  bf.push_back(p.body_force);
  r.push_back(p.radius);
  m.push_back(mass);
  inv_m.push_back(1.0 / mass);
  inv_i.push_back((p.flags & kNoRotation) ? 0.0 : 1.0 / (0.4 * mass * p.radius * p.radius));
  mat.push_back(p.material);
  id.push_back(pid);
  flags.push_back(p.flags);
  blowup.push_back(0);
}

void Particles::reserve(size_t n) {
  for (auto* q : {&x, &v, &w, &f, &t, &bf}) q->reserve(n);
  for (auto* q : {&r, &m, &inv_m, &inv_i}) q->reserve(n);
  mat.reserve(n);
  id.reserve(n);
  flags.reserve(n);
  blowup.reserve(n);
}

void Particles::compact(const std::vector<uint32_t>& new2old) {
  compact_by(x, new2old); compact_by(v, new2old); compact_by(w, new2old); compact_by(f, new2old);
  compact_by(t, new2old); compact_by(bf, new2old);
  compact_by(r, new2old); compact_by(m, new2old); compact_by(inv_m, new2old); compact_by(inv_i, new2old);
  compact_by(mat, new2old); compact_by(id, new2old); compact_by(flags, new2old); compact_by(blowup, new2old);
}

void Particles::permute(const std::vector<uint32_t>& new2old) {
  permute_by(x, new2old); permute_by(v, new2old); permute_by(w, new2old); permute_by(f, new2old);
  permute_by(t, new2old); permute_by(bf, new2old);
  permute_by(r, new2old); permute_by(m, new2old); permute_by(inv_m, new2old); permute_by(inv_i, new2old);
  permute_by(mat, new2old); permute_by(id, new2old); permute_by(flags, new2old); permute_by(blowup, new2old);
}

double Particles::max_radius() const {
  double rm = 0;
  for (double q : r) rm = std::max(rm, q);
  return rm;
}

double Particles::kinetic_energy() const {
  double e = 0;
  for (size_t i = 0; i < size(); ++i) {
    e += 0.5 * m[i] * norm2(v[i]);
    if (inv_i[i] > 0) e += 0.5 * norm2(w[i]) / inv_i[i];
  }
  return e;
}

size_t Particles::memory_bytes() const {
  auto b = [](const auto& q) { return q.capacity() * sizeof(q[0]); };
  return b(x) + b(v) + b(w) + b(f) + b(t) + b(bf) + b(r) + b(m) + b(inv_m) + b(inv_i) + b(mat) + b(id) + b(flags) +
         b(blowup);
}

std::vector<uint32_t> spatial_order(const std::vector<Vec3>& x, double rmax) {
  const size_t n = x.size();
  Vec3 lo{1e300, 1e300, 1e300};
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], x[i][k]);
  const double h = 8 * rmax;
  std::vector<std::pair<uint64_t, uint32_t>> key(n);
  for (size_t i = 0; i < n; ++i) {
    const uint64_t cx = static_cast<uint64_t>((x[i].x - lo.x) / h), cy = static_cast<uint64_t>((x[i].y - lo.y) / h),
                   cz = static_cast<uint64_t>((x[i].z - lo.z) / h);
    key[i] = {(std::min<uint64_t>(cz, 0x1fffff) << 42) | (std::min<uint64_t>(cy, 0x1fffff) << 21) | std::min<uint64_t>(cx, 0x1fffff),
              static_cast<uint32_t>(i)};
  }
  std::sort(key.begin(), key.end());
  std::vector<uint32_t> new2old(n);
  for (size_t k = 0; k < n; ++k) new2old[k] = key[k].second;
  return new2old;
}

}  // namespace bionicwear::dem
