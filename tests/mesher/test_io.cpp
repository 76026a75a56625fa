// STL/OBJ/VTK I/O of WallMesh: round trips keep area, volume and zones.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "util/error.hpp"
#include "mesher/mesh_metrics.hpp"
#include "mesher/stl_io.hpp"
#include "mesher/vtk_io.hpp"

using namespace bionicwear;
using namespace bionicwear::mesher;

namespace {

/// This process's scratch folder, removed when the process exits.
std::filesystem::path tmpdir() {
  struct Root {
    std::filesystem::path p = std::filesystem::temp_directory_path() / ("bw_test_io_" + std::to_string(::getpid()));
    ~Root() {
      std::error_code ec;
      std::filesystem::remove_all(p, ec);
    }
  };
  static Root root;
  std::filesystem::create_directories(root.p);
  return root.p;
}

/// Axis-aligned box [0,a]x[0,b]x[0,c], outward normals, zone = face index / 2.
WallMesh box(double a, double b, double c) {
  WallMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.push_back({(i & 1) ? a : 0.0, (i & 2) ? b : 0.0, (i & 4) ? c : 0.0});
  auto quad = [&](std::uint32_t p, std::uint32_t q, std::uint32_t r, std::uint32_t s, ZoneId z) {
    m.triangles.push_back({p, q, r});
    m.triangles.push_back({p, r, s});
    m.zone.push_back(z);
    m.zone.push_back(z);
  };
  quad(0, 2, 3, 1, 0);  // z = 0, normal -z
  quad(4, 5, 7, 6, 0);  // z = c, +z
  quad(0, 1, 5, 4, 1);  // y = 0, -y
  quad(2, 6, 7, 3, 1);  // y = b, +y
  quad(0, 4, 6, 2, 2);  // x = 0, -x
  quad(1, 3, 7, 5, 2);  // x = a, +x
  m.zone_names = {"bottom", "sides", "ends"};
  return m;
}

}  // namespace

TEST(MeshMetrics, BoxInvariants) {
  auto m = box(0.053, 0.048, 0.006);
  EXPECT_NEAR(mesh_area(m), 2 * (0.053 * 0.048 + 0.053 * 0.006 + 0.048 * 0.006), 1e-15);
  EXPECT_NEAR(mesh_signed_volume(m), 0.053 * 0.048 * 0.006, 1e-15);
  auto e = edge_stats(m);
  EXPECT_EQ(e.boundary_edges, 0u);
  EXPECT_EQ(e.nonmanifold_edges, 0u);
  EXPECT_EQ(e.misoriented_edges, 0u);
}

TEST(StlIo, BinaryRoundTripKeepsAreaVolumeZones) {
  auto m = box(0.053, 0.048, 0.006);
  auto p = tmpdir() / "box.stl";
  write_stl(m, p, true);
  EXPECT_EQ(std::filesystem::file_size(p), 84u + 50u * 12u);
  auto r = read_stl(p);
  EXPECT_EQ(r.num_triangles(), 12u);
  EXPECT_EQ(r.num_vertices(), 8u);  // welded
  EXPECT_NEAR(mesh_area(r), mesh_area(m), 1e-6 * mesh_area(m));
  EXPECT_NEAR(mesh_signed_volume(r), mesh_signed_volume(m), 1e-6 * mesh_signed_volume(m));
  EXPECT_EQ(r.zone, m.zone);
  EXPECT_EQ(r.zone_names, m.zone_names);
  EXPECT_EQ(edge_stats(r).boundary_edges, 0u);
}

TEST(StlIo, AsciiRoundTrip) {
  auto m = box(1.5, 0.2, 0.3);
  auto p = tmpdir() / "box_ascii.stl";
  write_stl(m, p, false);
  auto r = read_stl(p);
  EXPECT_EQ(r.num_triangles(), 12u);
  EXPECT_EQ(r.num_vertices(), 8u);
  EXPECT_NEAR(mesh_area(r), mesh_area(m), 1e-9);
  EXPECT_NEAR(mesh_signed_volume(r), mesh_signed_volume(m), 1e-9);
  EXPECT_EQ(edge_stats(r).misoriented_edges, 0u);
}

TEST(StlIo, EpsilonWeld) {
  auto m = box(1, 1, 1);
  // Break the sharing: duplicate vertices per triangle with tiny noise.
  WallMesh soup;
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      auto v = m.vertices[m.triangles[f][k]];
      v[0] += 1e-9 * static_cast<double>((f * 3 + k) % 5);
      soup.vertices.push_back(v);
      if (k == 2)
        soup.triangles.push_back({static_cast<std::uint32_t>(3 * f), static_cast<std::uint32_t>(3 * f + 1),
                                  static_cast<std::uint32_t>(3 * f + 2)});
    }
  auto p = tmpdir() / "soup.stl";
  write_stl(soup, p, false);
  EXPECT_GT(read_stl(p).num_vertices(), 8u);
  EXPECT_EQ(read_stl(p, {.weld_tolerance_m = 1e-7}).num_vertices(), 8u);
}

TEST(StlIo, BrokenFilesNameTheFile) {
  auto d = tmpdir();
  {
    std::ofstream(d / "junk.stl") << "this is not an stl";
  }
  try {
    read_stl(d / "junk.stl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.stl"), std::string::npos);
  }
  {
    std::ofstream(d / "trunc.stl") << "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n";
  }
  EXPECT_THROW(read_stl(d / "trunc.stl"), InputError);
  // Truncated binary: header says 12 facets, file shorter.
  auto m = box(1, 1, 1);
  write_stl(m, d / "b.stl");
  std::filesystem::resize_file(d / "b.stl", 84 + 50 * 11);
  EXPECT_THROW(read_stl(d / "b.stl"), InputError);
  EXPECT_THROW(read_stl(d / "missing.stl"), InputError);
}

TEST(VtkIo, WritesPolyDataAndObj) {
  auto m = box(1, 2, 3);
  auto d = tmpdir();
  std::vector<double> wear(m.num_triangles(), 1e-9);
  write_vtp(d / "box.vtp", m, {{"wear_m3", wear}});
  std::ifstream in(d / "box.vtp");
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(s.find("NumberOfPolys=\"12\""), std::string::npos);
  EXPECT_NE(s.find("Name=\"zone\""), std::string::npos);
  EXPECT_NE(s.find("Name=\"wear_m3\""), std::string::npos);
  EXPECT_NE(s.find("</VTKFile>"), std::string::npos);
  EXPECT_THROW(write_vtp(d / "bad.vtp", m, {{"w", {1.0}}}), InputError);
  write_obj(m, d / "box.obj");
  std::ifstream obj(d / "box.obj");
  int faces = 0;
  for (std::string line; std::getline(obj, line);) faces += line.rfind("f ", 0) == 0;
  EXPECT_EQ(faces, 12);
}
