#include "studies/warm_start.hpp"

#include <algorithm>
#include <cmath>

#include "dem/walls/triangle.hpp"
#include "dem/walls/wall.hpp"

namespace bionicwear::studies {

using dem::Vec3;

std::vector<CaseParticle> relay_periodic_slice(const std::vector<CaseParticle>& ps, double from, double to,
                                               double max_overlap_fraction, std::size_t* dropped) {
  if (dropped) *dropped = 0;
  if (from == to) return ps;
  std::vector<CaseParticle> out;
  const int copies = static_cast<int>(std::ceil(0.5 * to / from)) + 1;
  for (int k = -copies; k <= copies; ++k)
    for (const CaseParticle& p : ps) {
      CaseParticle q = p;
      q.x[1] += k * from;
      if (q.x[1] >= -0.5 * to && q.x[1] < 0.5 * to) out.push_back(q);
    }
  // Pairs across the new boundary: only particles within 2 r_max of it
  // can meet a neighbour there.
  double rmax = 0;
  for (const CaseParticle& p : out) rmax = std::max(rmax, p.r);
  std::vector<std::size_t> lo, hi;  // near -to/2, near +to/2
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out[i].x[1] < -0.5 * to + 2 * rmax) lo.push_back(i);
    if (out[i].x[1] >= 0.5 * to - 2 * rmax) hi.push_back(i);
  }
  std::vector<char> drop(out.size(), 0);
  for (std::size_t a : hi)
    for (std::size_t b : lo) {
      if (a == b || drop[a] || drop[b]) continue;
      const double dx = out[a].x[0] - out[b].x[0];
      const double dy = out[a].x[1] - (out[b].x[1] + to);  // b's image across the boundary
      const double dz = out[a].x[2] - out[b].x[2];
      const double overlap = out[a].r + out[b].r - std::sqrt(dx * dx + dy * dy + dz * dz);
      if (overlap > max_overlap_fraction * std::min(out[a].r, out[b].r)) drop[std::max(a, b)] = 1;
    }
  std::vector<CaseParticle> kept;
  kept.reserve(out.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    if (!drop[i]) kept.push_back(out[i]);
  if (dropped) *dropped = out.size() - kept.size();
  return kept;
}

namespace {
/// Distance from p to the wall within `reach`, and the side of p: the sign
/// of (p - nearest point) against the summed normals of the nearest
/// triangles (one at a face, those sharing the edge or vertex otherwise).
struct Nearest {
  bool found = false;
  double distance = 0, side = 0;
};
Nearest nearest(const dem::Wall& w, const Vec3& p, double reach, std::vector<uint32_t>& scratch) {
  scratch.clear();
  w.query(p, reach, scratch);
  Nearest n;
  double best = reach;
  Vec3 normal, point;
  for (uint32_t t : scratch) {
    const dem::ClosestPoint cp = dem::closest_point_on_triangle(p, w.v0(t), w.v1(t), w.v2(t));
    const double d = dem::norm(p - cp.point);
    if (d < best - 1e-12) {
      best = d;
      normal = w.normal(t);
      point = cp.point;
      n.found = true;
    } else if (n.found && d <= best + 1e-12 && dem::norm2(cp.point - point) < 1e-18) {
      normal = normal + w.normal(t);  // the same edge or vertex
    }
  }
  n.distance = best;
  if (n.found) n.side = dem::dot(p - point, normal);
  return n;
}
}  // namespace

std::size_t drop_wall_overlaps(std::vector<CaseParticle>& ps, const mesher::WallMesh& mesh,
                               double max_overlap_fraction, double max_reach, double period) {
  if (ps.empty() || mesh.triangles.empty()) return 0;
  dem::Wall w("probe", mesh, 0);
  w.build_bins(max_reach);
  // The stream's side of the wall: the side most particles near it are on
  // (a wall's triangles may face either way).
  struct Probe {
    bool overlaps = false;
    double side = 0;  ///< of the nearest image found (0: none within reach)
  };
  std::vector<uint32_t> scratch;
  std::vector<Probe> probes(ps.size());
  long front = 0, back = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const CaseParticle& p = ps[i];
    // The particle and, in a slice, its periodic images near the edges.
    double best = max_reach;
    for (double shift : {0.0, period, -period}) {
      if (shift != 0 && (period <= 0 || std::abs(p.x[1]) < 0.5 * period - max_reach)) continue;
      const Vec3 x{p.x[0], p.x[1] + shift, p.x[2]};
      const Nearest n = nearest(w, x, max_reach, scratch);
      if (!n.found) continue;
      if (n.distance < p.r * (1 - max_overlap_fraction)) probes[i].overlaps = true;
      if (n.distance < best) {
        best = n.distance;
        probes[i].side = n.side;
      }
    }
    if (period <= 0) probes[i].side = 0;  // full width: the side walls face their own way
    if (probes[i].side > 0) ++front;
    if (probes[i].side < 0) ++back;
  }
  const double stream_side = front >= back ? 1.0 : -1.0;
  std::vector<CaseParticle> kept;
  kept.reserve(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (!probes[i].overlaps && !(probes[i].side * stream_side < 0)) kept.push_back(ps[i]);
  const std::size_t removed = ps.size() - kept.size();
  ps.swap(kept);
  return removed;
}

}  // namespace bionicwear::studies
