// Worn geometry through the OpenVDB level set: conservation of the removed
// volume against the booked (Archard) volume, a convex worn flat, a plate
// worn through, and loud bad input.
#include <cmath>
#include <functional>
#include <map>

#include <gtest/gtest.h>

#include "util/error.hpp"
#include "mesher/mesh_metrics.hpp"
#include "mesher/mesher.hpp"
#include "mesher/wear_offset.hpp"

namespace {

using bionicwear::mesher::WallMesh;
using bionicwear::mesher::wear_offset;
using bionicwear::mesher::WearOffsetOptions;

/// Off the voxel lattice, so that no face lies on voxel centres.
constexpr double kShift = 0.01237e-3;

/// A closed, outward box [0, lx] x [0, ly] x [0, lz] whose top is lifted by
/// `bump(x, y)`; every face a conforming grid (n per metre of edge).
WallMesh box(double lx, double ly, double lz, int nx, int ny, const std::function<double(double, double)>& bump = {}) {
  WallMesh m;
  std::map<std::array<long, 3>, std::uint32_t> ids;
  auto vid = [&](int i, int j, int k, int nz) {
    const std::array<long, 3> key{i, j, k};
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    const double x = lx * i / nx, y = ly * j / ny;
    double z = lz * k / nz;
    if (k == nz && bump) z += bump(x, y);
    m.vertices.push_back({x + kShift, y + kShift, z + kShift});
    return ids[key] = static_cast<std::uint32_t>(m.vertices.size() - 1);
  };
  const int nz = 2;
  auto quad = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    m.triangles.push_back({a, b, c});
    m.triangles.push_back({a, c, d});
  };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      quad(vid(i, j, nz, nz), vid(i + 1, j, nz, nz), vid(i + 1, j + 1, nz, nz), vid(i, j + 1, nz, nz));  // top, +z
      quad(vid(i, j, 0, nz), vid(i, j + 1, 0, nz), vid(i + 1, j + 1, 0, nz), vid(i + 1, j, 0, nz));      // bottom
    }
  for (int k = 0; k < nz; ++k) {
    for (int i = 0; i < nx; ++i) {
      quad(vid(i, 0, k, nz), vid(i + 1, 0, k, nz), vid(i + 1, 0, k + 1, nz), vid(i, 0, k + 1, nz));      // y = 0
      quad(vid(i, ny, k, nz), vid(i, ny, k + 1, nz), vid(i + 1, ny, k + 1, nz), vid(i + 1, ny, k, nz));  // y = ly
    }
    for (int j = 0; j < ny; ++j) {
      quad(vid(0, j, k, nz), vid(0, j, k + 1, nz), vid(0, j + 1, k + 1, nz), vid(0, j + 1, k, nz));      // x = 0
      quad(vid(nx, j, k, nz), vid(nx, j + 1, k, nz), vid(nx, j + 1, k + 1, nz), vid(nx, j, k + 1, nz));  // x = lx
    }
  }
  m.zone.assign(m.triangles.size(), 0);
  m.zone_names = {"solid"};
  return m;
}

struct Tri {
  double cx, cy, cz, nz, area;
};
Tri tri(const WallMesh& m, std::size_t i) {
  const auto& f = m.triangles[i];
  const auto &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
  const double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
  const double vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
  const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
  const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
  return {(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3, nz / len, 0.5 * len};
}

std::vector<double> top_depth(const WallMesh& m, const std::function<double(double, double)>& d) {
  std::vector<double> v(m.triangles.size(), 0.0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Tri t = tri(m, i);
    if (t.nz > 0.3) v[i] = d(t.cx - kShift, t.cy - kShift);
  }
  return v;
}

TEST(WearOffset, UniformDepthRemovesAreaTimesDepth) {
  const WallMesh b = box(0.04, 0.04, 0.006, 40, 40);
  WearOffsetOptions o;
  o.voxel_m = 0.15e-3;
  const auto w = wear_offset(b, top_depth(b, [](double, double) { return 0.6e-3; }), o);
  EXPECT_NEAR(w.booked_volume_m3, 0.04 * 0.04 * 0.6e-3, 1e-12);
  EXPECT_NEAR(w.applied_volume_m3, w.booked_volume_m3, 1e-9 * w.booked_volume_m3);
  EXPECT_NEAR(w.removed_volume_m3 / w.booked_volume_m3, 1.0, 0.02);
  EXPECT_NEAR(w.voxel_volume_m3 / w.input_volume_m3, 1.0, 0.01);
  const auto chk = bionicwear::mesher::check_solid(w.mesh);
  EXPECT_TRUE(chk.closed && chk.manifold && chk.outward) << chk.problem;
  double zmax = 0;
  for (const auto& v : w.mesh.vertices) {
    zmax = std::max(zmax, v[2] - kShift);
  }
  EXPECT_NEAR(zmax, 0.006 - 0.6e-3, o.voxel_m);  // a sharp edge is placed to within a voxel
}

TEST(WearOffset, VaryingDepthIsConservedAndSmoothingKeepsTheVolume) {
  const WallMesh b = box(0.04, 0.04, 0.006, 40, 40);
  auto gauss = [](double x, double y) {
    const double r2 = (x - 0.02) * (x - 0.02) + (y - 0.02) * (y - 0.02);
    return 0.8e-3 * std::exp(-r2 / (0.008 * 0.008));
  };
  const auto d = top_depth(b, gauss);
  const auto s = bionicwear::mesher::smooth_depth(b, d, 3e-3);
  double vb = 0, vs = 0, dmax = 0, smax = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    vb += tri(b, i).area * d[i];
    vs += tri(b, i).area * s[i];
    dmax = std::max(dmax, d[i]);
    smax = std::max(smax, s[i]);
  }
  EXPECT_NEAR(vs, vb, 1e-9 * vb);  // the spread conserves the volume exactly
  EXPECT_LT(smax, dmax);           // and lowers the peak
  WearOffsetOptions o;
  o.voxel_m = 0.15e-3;
  o.smoothing_radius_m = 3e-3;
  const auto w = wear_offset(b, d, o);
  EXPECT_NEAR(w.removed_volume_m3 / w.booked_volume_m3, 1.0, 0.02)
      << "removed " << w.removed_volume_m3 << " booked " << w.booked_volume_m3;
}

TEST(WearOffset, HotTriangleIsSpreadNotAPit) {
  const WallMesh b = box(0.04, 0.04, 0.006, 40, 40);
  std::vector<double> d(b.triangles.size(), 0.0);
  std::size_t hot = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const Tri t = tri(b, i);
    if (t.nz > 0.5 && std::abs(t.cx - 0.02) < 0.6e-3 && std::abs(t.cy - 0.02) < 0.6e-3) hot = i;
  }
  d[hot] = 2e-3;
  WearOffsetOptions o;
  o.voxel_m = 0.1e-3;
  o.smoothing_radius_m = 4e-3;
  const auto w = wear_offset(b, d, o);
  EXPECT_LT(w.max_depth_m, 0.2 * 2e-3);
  EXPECT_NEAR(w.removed_volume_m3 / w.booked_volume_m3, 1.0, 0.05);
}

TEST(WearOffset, ConvexWornCompletelyFlat) {
  const double R = 3e-3, t = 0.006;
  auto cap = [&](double x, double y) {
    const double r2 = (x - 0.01) * (x - 0.01) + (y - 0.01) * (y - 0.01);
    return r2 < R * R ? std::sqrt(R * R - r2) * (2.0 / 3.0) : 0.0;  // a semi-ellipsoid 2 mm high
  };
  const WallMesh b = box(0.02, 0.02, t, 80, 80, cap);
  WearOffsetOptions o;
  o.voxel_m = 0.1e-3;
  o.smoothing_radius_m = 0.3e-3;
  // The depth that flattens it, along each face's normal: its height over
  // the plate divided by the normal's vertical component.
  std::vector<double> d(b.triangles.size(), 0.0);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const Tri tr = tri(b, i);
    if (tr.nz > 0.05) d[i] = (tr.cz - kShift - t) / tr.nz;
  }
  const auto w = wear_offset(b, d, o);
  double zmax = 0;
  for (const auto& v : w.mesh.vertices) zmax = std::max(zmax, v[2] - kShift);
  EXPECT_LT(zmax, t + 2.5 * o.voxel_m) << "the convex still stands " << (zmax - t) * 1e3 << " mm";
  const double bump_volume = w.input_volume_m3 - 0.02 * 0.02 * t;  // the meshed convex
  EXPECT_NEAR(bump_volume / (2.0 / 3.0 * M_PI * R * R * (2.0 / 3.0 * R)), 1.0, 0.02);
  EXPECT_NEAR(w.removed_volume_m3 / bump_volume, 1.0, 0.05);
  const auto chk = bionicwear::mesher::check_solid(w.mesh);
  EXPECT_TRUE(chk.closed && chk.manifold) << chk.problem;
}

TEST(WearOffset, PlateWornThroughHasAHole) {
  const double t = 0.004, r = 0.006;
  const WallMesh b = box(0.04, 0.04, t, 40, 40);
  auto disk = [&](double x, double y) {
    return (x - 0.02) * (x - 0.02) + (y - 0.02) * (y - 0.02) < r * r ? 6e-3 : 0.0;
  };
  WearOffsetOptions o;
  o.voxel_m = 0.2e-3;
  o.smoothing_radius_m = 0.5e-3;
  const auto w = wear_offset(b, top_depth(b, disk), o);
  // Only the plate's material can go: a cylinder of the plate's thickness.
  EXPECT_NEAR(w.removed_volume_m3 / (M_PI * r * r * t), 1.0, 0.08);
  EXPECT_GT(w.booked_volume_m3, w.removed_volume_m3 * 1.3);
  // No surface left over the disk's centre: the vertical line x = y = 20 mm
  // meets no triangle.
  int crossings = 0;
  for (std::size_t i = 0; i < w.mesh.triangles.size(); ++i) {
    const auto& f = w.mesh.triangles[i];
    const auto &a = w.mesh.vertices[f[0]], &bb = w.mesh.vertices[f[1]], &c = w.mesh.vertices[f[2]];
    auto side = [](const std::array<double, 3>& p, const std::array<double, 3>& q) {
      return (q[0] - p[0]) * (0.02 + kShift - p[1]) - (q[1] - p[1]) * (0.02 + kShift - p[0]);
    };
    const double s1 = side(a, bb), s2 = side(bb, c), s3 = side(c, a);
    if ((s1 > 0 && s2 > 0 && s3 > 0) || (s1 < 0 && s2 < 0 && s3 < 0)) ++crossings;
  }
  EXPECT_EQ(crossings, 0);
  const auto chk = bionicwear::mesher::check_solid(w.mesh);
  EXPECT_TRUE(chk.closed && chk.manifold) << chk.problem;
}

TEST(WearOffset, SmallStepsMoveVerticesAndKeepTheMesh) {
  const WallMesh b = box(0.04, 0.04, 0.006, 20, 20);
  auto ramp = [](double x, double) { return 0.1e-3 + 0.2e-3 * x / 0.04; };
  const auto d = top_depth(b, ramp);
  const WallMesh moved = bionicwear::mesher::displace(b, bionicwear::mesher::vertex_offsets(b, d));
  ASSERT_EQ(moved.triangles, b.triangles);
  ASSERT_EQ(moved.zone, b.zone);
  double booked = 0;
  for (std::size_t i = 0; i < d.size(); ++i) booked += tri(b, i).area * d[i];
  const double removed = bionicwear::mesher::mesh_signed_volume(b) - bionicwear::mesher::mesh_signed_volume(moved);
  EXPECT_NEAR(removed / booked, 1.0, 0.02);
  const auto chk = bionicwear::mesher::check_solid(moved);
  EXPECT_TRUE(chk.ok()) << chk.problem;
}

TEST(WearOffset, BadInputIsRefused) {
  const WallMesh b = box(0.01, 0.01, 0.003, 4, 4);
  EXPECT_THROW(wear_offset(b, std::vector<double>(3, 0.0)), bionicwear::InputError);
  std::vector<double> d(b.triangles.size(), 0.0);
  d[0] = -1e-3;
  EXPECT_THROW(wear_offset(b, d), bionicwear::InputError);
  d[0] = std::nan("");
  EXPECT_THROW(wear_offset(b, d), bionicwear::InputError);
  WearOffsetOptions o;
  o.voxel_m = 1e-7;
  EXPECT_THROW(wear_offset(b, std::vector<double>(b.triangles.size(), 1e-4), o), bionicwear::InputError);
}

}  // namespace
