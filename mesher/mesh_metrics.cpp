#include "mesher/mesh_metrics.hpp"

#include <algorithm>
#include <cmath>

#include "mesher/vec3.hpp"
#include <limits>
#include <unordered_map>

namespace bionicwear::mesher {
namespace {
using vec::V3;
using vec::cross;
using vec::dot;
using vec::norm;
using vec::sub;
V3 tri_cross(const WallMesh& m, std::size_t f) {
  const auto& t = m.triangles[f];
  return cross(sub(m.vertices[t[1]], m.vertices[t[0]]), sub(m.vertices[t[2]], m.vertices[t[0]]));
}
}  // namespace

double triangle_area(const WallMesh& mesh, std::size_t f) { return 0.5 * norm(tri_cross(mesh, f)); }

std::array<double, 3> triangle_normal(const WallMesh& mesh, std::size_t f) {
  V3 c = tri_cross(mesh, f);
  double l = norm(c);
  if (l == 0) return {0, 0, 0};
  return {c[0] / l, c[1] / l, c[2] / l};
}

double mesh_area(const WallMesh& mesh) {
  double a = 0;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) a += triangle_area(mesh, f);
  return a;
}

double mesh_signed_volume(const WallMesh& mesh) {
  // Relative to the first vertex to limit cancellation far from the origin.
  if (mesh.vertices.empty()) return 0;
  const V3 o = mesh.vertices[0];
  double v = 0;
  for (const auto& t : mesh.triangles) {
    V3 a = sub(mesh.vertices[t[0]], o), b = sub(mesh.vertices[t[1]], o), c = sub(mesh.vertices[t[2]], o);
    v += dot(a, cross(b, c));
  }
  return v / 6.0;
}

std::vector<double> zone_areas(const WallMesh& mesh) {
  std::vector<double> out;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    ZoneId z = mesh.zone.empty() ? 0 : mesh.zone[f];
    if (out.size() <= z) out.resize(z + 1, 0.0);
    out[z] += triangle_area(mesh, f);
  }
  return out;
}

EdgeStats edge_stats(const WallMesh& mesh) {
  EdgeStats s;
  std::unordered_map<std::uint64_t, std::pair<int, int>> edges;  // key(min,max) -> (count, signed dir sum)
  edges.reserve(mesh.triangles.size() * 2);
  double sum = 0;
  std::size_t n = 0;
  s.min_edge_m = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      std::uint32_t a = t[k], b = t[(k + 1) % 3];
      double l = norm(sub(mesh.vertices[a], mesh.vertices[b]));
      s.min_edge_m = std::min(s.min_edge_m, l);
      s.max_edge_m = std::max(s.max_edge_m, l);
      sum += l;
      ++n;
      std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      auto& e = edges[key];
      e.first += 1;
      e.second += a < b ? 1 : -1;
    }
  }
  if (n == 0) s.min_edge_m = 0;
  s.mean_edge_m = n ? sum / static_cast<double>(n) : 0;
  for (const auto& [k, e] : edges) {
    if (e.first == 1) ++s.boundary_edges;
    else if (e.first >= 3) ++s.nonmanifold_edges;
    else if (e.second != 0) ++s.misoriented_edges;
  }
  return s;
}

BBox bounding_box(const WallMesh& mesh) {
  BBox b;
  const double inf = std::numeric_limits<double>::infinity();
  b.lo = {inf, inf, inf};
  b.hi = {-inf, -inf, -inf};
  for (const auto& p : mesh.vertices)
    for (int c = 0; c < 3; ++c) b.lo[c] = std::min(b.lo[c], p[c]), b.hi[c] = std::max(b.hi[c], p[c]);
  return b;
}

}  // namespace bionicwear::mesher
