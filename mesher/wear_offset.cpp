#include "mesher/wear_offset.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "mesher/vec3.hpp"
#include <cstdint>
#include <map>
#include <unordered_map>

#include <fmt/format.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>

#include "util/error.hpp"
#include "mesher/mesh_metrics.hpp"

namespace bionicwear::mesher {
namespace {

using vec::V3;
using vec::cross;
using vec::dot;
using vec::norm;
using vec::sub;

struct TriInfo {
  V3 centroid, normal;
  double area;
};

std::vector<TriInfo> triangle_info(const WallMesh& m) {
  std::vector<TriInfo> t(m.triangles.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto& f = m.triangles[i];
    const V3 &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
    const V3 n = cross(sub(b, a), sub(c, a));
    const double len = norm(n);
    t[i].area = 0.5 * len;
    t[i].normal = len > 0 ? V3{n[0] / len, n[1] / len, n[2] / len} : V3{0, 0, 0};
    t[i].centroid = {(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3};
  }
  return t;
}

double mean_edge(const WallMesh& m) {
  double sum = 0;
  for (const auto& f : m.triangles) sum += norm(sub(m.vertices[f[1]], m.vertices[f[0]]));
  return m.triangles.empty() ? 0 : sum / static_cast<double>(m.triangles.size());
}

/// Spatial hash of triangle centroids in cells of `h`.
struct CentroidHash {
  double h;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;
  static std::int64_t key(std::int64_t i, std::int64_t j, std::int64_t k) {
    return (i * 73856093) ^ (j * 19349663) ^ (k * 83492791);
  }
  std::array<std::int64_t, 3> cell(const V3& p) const {
    return {static_cast<std::int64_t>(std::floor(p[0] / h)), static_cast<std::int64_t>(std::floor(p[1] / h)),
            static_cast<std::int64_t>(std::floor(p[2] / h))};
  }
  template <typename F>
  void near(const V3& p, F&& f) const {
    const auto c = cell(p);
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj)
        for (int dk = -1; dk <= 1; ++dk) {
          auto it = cells.find(key(c[0] + di, c[1] + dj, c[2] + dk));
          if (it != cells.end())
            for (auto j : it->second) f(j);
        }
  }
};

}  // namespace


VertexOffsets vertex_offsets(const WallMesh& m, const std::vector<double>& depth) {
  const auto tri = triangle_info(m);
  VertexOffsets o;
  o.direction.assign(m.vertices.size(), {0, 0, 0});
  o.depth_m.assign(m.vertices.size(), 0.0);
  std::vector<double> weight(m.vertices.size(), 0.0);
  for (std::size_t j = 0; j < tri.size(); ++j) {
    if (!(depth[j] > 0)) continue;
    for (auto v : m.triangles[j]) {
      for (int c = 0; c < 3; ++c) o.direction[v][c] += tri[j].area * tri[j].normal[c];
      o.depth_m[v] += tri[j].area * depth[j];
      weight[v] += tri[j].area;
    }
  }
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    if (weight[v] <= 0) continue;
    o.depth_m[v] /= weight[v];
    const double n = norm(o.direction[v]);
    for (int c = 0; c < 3; ++c) o.direction[v][c] = n > 0 ? -o.direction[v][c] / n : 0.0;
  }
  return o;
}

WallMesh displace(const WallMesh& m, const VertexOffsets& o) {
  WallMesh out = m;
  for (std::size_t v = 0; v < out.vertices.size(); ++v)
    for (int c = 0; c < 3; ++c) out.vertices[v][c] += o.depth_m[v] * o.direction[v][c];
  return out;
}

WallMesh removal_region(const WallMesh& m, const std::vector<double>& depth, double margin_m) {
  const VertexOffsets o = vertex_offsets(m, depth);
  const auto tri = triangle_info(m);
  // R must not share a surface with the solid (the level set cannot tell
  // which side of a shared surface a voxel is on): its outer copy is lifted
  // off the worn faces by `margin_m`, and where the worn region ends at an
  // edge of the solid (the rim), R reaches past the neighbouring face too.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> face_of;  // directed edge -> face
  for (std::uint32_t j = 0; j < m.triangles.size(); ++j)
    for (int e = 0; e < 3; ++e) face_of[{m.triangles[j][e], m.triangles[j][(e + 1) % 3]}] = j;
  std::vector<V3> rim(m.vertices.size(), V3{0, 0, 0});
  for (std::uint32_t j = 0; j < m.triangles.size(); ++j) {
    if (!(depth[j] > 0)) continue;
    for (int e = 0; e < 3; ++e) {
      const auto a = m.triangles[j][e], b = m.triangles[j][(e + 1) % 3];
      auto it = face_of.find({b, a});
      if (it == face_of.end() || depth[it->second] > 0) continue;
      const V3& n = tri[it->second].normal;
      if (dot(n, tri[j].normal) > 0.7) continue;  // a worn region's edge on a smooth surface
      for (int c = 0; c < 3; ++c) rim[a][c] += n[c], rim[b][c] += n[c];
    }
  }
  for (auto& v : rim) {
    const double n = norm(v);
    if (n > 0)
      for (double& c : v) c *= margin_m / n;
  }
  WallMesh r;
  std::vector<std::uint32_t> top(m.vertices.size(), UINT32_MAX), low(m.vertices.size(), UINT32_MAX);
  auto vid = [&](std::uint32_t v, bool moved) {
    auto& slot = moved ? low[v] : top[v];
    if (slot == UINT32_MAX) {
      auto p = m.vertices[v];
      const double along = moved ? o.depth_m[v] : -margin_m;
      for (int c = 0; c < 3; ++c) p[c] += along * o.direction[v][c] + rim[v][c];
      r.vertices.push_back(p);
      slot = static_cast<std::uint32_t>(r.vertices.size() - 1);
    }
    return slot;
  };
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;  // directed edge -> count of worn faces
  for (std::size_t j = 0; j < m.triangles.size(); ++j) {
    if (!(depth[j] > 0)) continue;
    const auto& f = m.triangles[j];
    r.triangles.push_back({vid(f[0], false), vid(f[1], false), vid(f[2], false)});
    r.triangles.push_back({vid(f[0], true), vid(f[2], true), vid(f[1], true)});
    for (int e = 0; e < 3; ++e) ++edges[{f[e], f[(e + 1) % 3]}];
  }
  for (const auto& [e, n] : edges) {
    if (edges.count({e.second, e.first})) continue;  // interior edge of the worn region
    const auto a = e.first, b = e.second;
    r.triangles.push_back({vid(b, false), vid(a, false), vid(a, true)});
    r.triangles.push_back({vid(b, false), vid(a, true), vid(b, true)});
  }
  r.zone.assign(r.triangles.size(), 0);
  r.zone_names = {"removed"};
  return r;
}

std::vector<double> smooth_depth(const WallMesh& m, const std::vector<double>& depth, double radius) {
  const auto tri = triangle_info(m);
  std::vector<double> out(depth.size(), 0.0);
  if (!(radius > 0)) radius = 1.5 * mean_edge(m);
  if (!(radius > 0)) return depth;
  CentroidHash hash{radius, {}};
  for (std::uint32_t i = 0; i < tri.size(); ++i) {
    const auto c = hash.cell(tri[i].centroid);
    hash.cells[CentroidHash::key(c[0], c[1], c[2])].push_back(i);
  }
  // Each triangle takes the area- and tent-weighted mean of the depths
  // around it (same facing), which keeps a uniform field uniform; a global
  // factor then restores Σ A d exactly.
  double booked = 0, spread = 0;
  for (std::uint32_t i = 0; i < tri.size(); ++i) {
    double num = 0, den = 0;
    hash.near(tri[i].centroid, [&](std::uint32_t j) {
      if (dot(tri[i].normal, tri[j].normal) < 0.5) return;
      const double d = norm(sub(tri[i].centroid, tri[j].centroid));
      if (d >= radius) return;
      const double w = tri[j].area * (1 - d / radius);
      num += w * depth[j];
      den += w;
    });
    out[i] = den > 0 ? num / den : depth[i];
    booked += tri[i].area * depth[i];
    spread += tri[i].area * out[i];
  }
  if (spread > 0)
    for (double& d : out) d *= booked / spread;
  return out;
}

WornSolid wear_offset(const WallMesh& solid, const std::vector<double>& depth_in, const WearOffsetOptions& o) {
  if (depth_in.size() != solid.triangles.size())
    throw InputError(fmt::format("wear depth: {} values for {} triangles (rule: one per triangle)", depth_in.size(),
                                 solid.triangles.size()));
  WornSolid r;
  const auto tri = triangle_info(solid);
  double dmax_in = 0;
  for (std::size_t i = 0; i < depth_in.size(); ++i) {
    require(std::isfinite(depth_in[i]) && depth_in[i] >= 0, fmt::format("wear depth[{}]", i), depth_in[i],
            "must be finite and >= 0 (m)");
    r.booked_volume_m3 += tri[i].area * depth_in[i];
    dmax_in = std::max(dmax_in, depth_in[i]);
  }
  const std::vector<double> depth = smooth_depth(solid, depth_in, o.smoothing_radius_m);
  for (std::size_t i = 0; i < depth.size(); ++i) {
    r.applied_volume_m3 += tri[i].area * depth[i];
    r.max_depth_m = std::max(r.max_depth_m, depth[i]);
  }
  const double voxel = o.voxel_m > 0 ? o.voxel_m : std::clamp(r.max_depth_m / 4, 0.05e-3, 0.5e-3);
  r.voxel_m = voxel;
  r.input_volume_m3 = mesh_signed_volume(solid);
  double area = 0;
  for (const auto& t : tri) area += t.area;
  const float ex_band = 3.0f;
  const float in_band = static_cast<float>(std::ceil(r.max_depth_m / voxel) + 3.0);
  const double est = area / (voxel * voxel) * (ex_band + in_band);
  if (!(est <= o.max_voxels))
    throw InputError(fmt::format("wear offset voxel = {:g} mm: about {:.3g} voxels (rule: at most {:.0e}; use a "
                                 "coarser voxel or a smaller part)",
                                 voxel * 1e3, est, o.max_voxels));

  openvdb::initialize();
  auto xform = openvdb::math::Transform::createLinearTransform(voxel);
  std::vector<openvdb::Vec3s> pts;
  pts.reserve(solid.vertices.size());
  for (const auto& v : solid.vertices) {
    const auto p = xform->worldToIndex(openvdb::Vec3d(v[0], v[1], v[2]));
    pts.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]));
  }
  std::vector<openvdb::Vec3I> tris;
  tris.reserve(solid.triangles.size());
  for (const auto& f : solid.triangles) tris.emplace_back(f[0], f[1], f[2]);
  openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> mesh(pts, tris);
  auto grid = openvdb::tools::meshToVolume<openvdb::FloatGrid>(mesh, *xform, ex_band, in_band);

  auto extract = [&](const openvdb::FloatGrid& g) {
    std::vector<openvdb::Vec3s> p;
    std::vector<openvdb::Vec3I> t;
    std::vector<openvdb::Vec4I> q;
    openvdb::tools::volumeToMesh(g, p, t, q, 0.0, o.adaptivity);
    WallMesh m;
    m.vertices.reserve(p.size());
    for (const auto& v : p) m.vertices.push_back({v[0], v[1], v[2]});
    m.triangles.reserve(t.size() + 2 * q.size());
    // OpenVDB winds its faces the other way round from an outward solid.
    for (const auto& f : t) m.triangles.push_back({f[0], f[2], f[1]});
    for (const auto& f : q) {
      m.triangles.push_back({f[0], f[2], f[1]});
      m.triangles.push_back({f[0], f[3], f[2]});
    }
    if (mesh_signed_volume(m) < 0)
      for (auto& f : m.triangles) std::swap(f[1], f[2]);
    m.zone.assign(m.triangles.size(), 0);
    m.zone_names = {"solid"};
    return m;
  };
  r.voxel_volume_m3 = mesh_signed_volume(extract(*grid));

  // The removed region R lies between the worn faces and the same faces
  // moved inwards along their vertex normals by their depth (a closed mesh:
  // the faces, their moved copies, and a wall along the worn region's
  // border).  The worn solid is the solid minus R: φ' = max(φ, −φ_R).  R may
  // reach through the plate (a wear-through makes a hole) and over a whole
  // convex (worn flat); where moved faces cross, the level set merges them.
  const WallMesh removed = removal_region(solid, depth, 2 * voxel);
  if (!removed.triangles.empty()) {
    std::vector<openvdb::Vec3s> rp;
    rp.reserve(removed.vertices.size());
    for (const auto& v : removed.vertices) {
      const auto p = xform->worldToIndex(openvdb::Vec3d(v[0], v[1], v[2]));
      rp.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]));
    }
    std::vector<openvdb::Vec3I> rt;
    rt.reserve(removed.triangles.size());
    for (const auto& f : removed.triangles) rt.emplace_back(f[0], f[1], f[2]);
    openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> rmesh(rp, rt);
    auto region = openvdb::tools::meshToVolume<openvdb::FloatGrid>(rmesh, *xform, 3.0f, 3.0f);
    auto racc = region->getConstAccessor();
    for (auto it = grid->beginValueOn(); it; ++it) {
      const float cut = -racc.getValue(it.getCoord());
      if (cut > it.getValue()) it.setValue(cut);
    }
  }
  r.active_voxels = grid->activeVoxelCount();
  r.mesh = extract(*grid);
  r.removed_volume_m3 = r.voxel_volume_m3 - mesh_signed_volume(r.mesh);
  return r;
}

}  // namespace bionicwear::mesher
