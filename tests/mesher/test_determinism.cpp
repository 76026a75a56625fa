// The triangulation is canonical: the same design and options give bitwise
// the same WallMesh (vertices, triangles in the same order, zones), whether
// the mesh is the first one built in a process or a later one, and across
// processes.  (ctest runs every TEST in its own process, so the first
// build_wall_mesh below is the first mesh of its process.)
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <unistd.h>

#include "design/design.hpp"
#include "mesher/mesher.hpp"
#include "tests/mesher/design_files.hpp"
#include "mesher/stl_io.hpp"

using namespace bionicwear;
using namespace bionicwear::mesher;
namespace dz = bionicwear::design;

namespace {
using test_files::designs;
using test_files::load;

/// The slices the studies mesh (studies/chute_case.cpp, fast fidelity):
/// one texture period wide (S3: 30 mm = d0, S4: 28 mm = 4 f0), bottom
/// only, bump chord error 0.05 mm, the design's max edge.
MeshOptions study_slice(double width_m) {
  MeshOptions o;
  o.slice_width_m = width_m;
  o.include_sides = false;
  o.chord_error_m = 5e-5;
  return o;
}

/// Bitwise equality (doubles compared with ==, no tolerance).
void expect_identical(const WallMesh& a, const WallMesh& b, const std::string& what) {
  ASSERT_EQ(a.vertices.size(), b.vertices.size()) << what;
  ASSERT_EQ(a.triangles.size(), b.triangles.size()) << what;
  std::size_t diff_v = 0, diff_t = 0;
  for (std::size_t i = 0; i < a.vertices.size(); ++i)
    if (a.vertices[i] != b.vertices[i] || a.surface_coords[i] != b.surface_coords[i]) ++diff_v;
  for (std::size_t f = 0; f < a.triangles.size(); ++f)
    if (a.triangles[f] != b.triangles[f]) ++diff_t;
  EXPECT_EQ(diff_v, 0u) << what << ": vertices that differ";
  EXPECT_EQ(diff_t, 0u) << what << ": triangles that differ (of " << a.triangles.size() << ")";
  EXPECT_TRUE(a.zone == b.zone) << what << ": zone tags differ";
  // How many triangles differ as geometry (not only in numbering or order).
  auto geometric = [](const WallMesh& m) {
    std::set<std::array<std::array<double, 3>, 3>> s;
    for (const auto& t : m.triangles) {
      std::array<std::array<double, 3>, 3> c{m.surface_coords[t[0]], m.surface_coords[t[1]], m.surface_coords[t[2]]};
      std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
      s.insert(c);
    }
    return s;
  };
  const auto ga = geometric(a), gb = geometric(b);
  std::size_t only_a = 0;
  for (const auto& t : ga) only_a += gb.count(t) == 0;
  EXPECT_EQ(only_a, 0u) << what << ": triangles (by their corner coordinates) in one mesh only";
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST(Determinism, StudySlicesRebuiltInOneProcessAreIdentical) {
  const auto abrasive = load("abrasive_g2");
  const auto erosive = load("erosive_g2");
  const auto oa = study_slice(0.030), oe = study_slice(0.028);
  // First thing in the process, then interleaved with the other design so
  // that later meshes reuse memory freed by earlier ones.
  const WallMesh a0 = build_wall_mesh(abrasive, oa);
  const WallMesh e0 = build_wall_mesh(erosive, oe);
  ASSERT_GT(a0.num_triangles(), 10000u);
  ASSERT_GT(e0.num_triangles(), 10000u);
  for (int rep = 1; rep <= 3; ++rep) {
    expect_identical(a0, build_wall_mesh(abrasive, oa), "abrasive_g2 slice, rebuild " + std::to_string(rep));
    expect_identical(e0, build_wall_mesh(erosive, oe), "erosive_g2 slice, rebuild " + std::to_string(rep));
  }
}

TEST(Determinism, FullAbrasiveWallWithSidesRebuiltIsIdentical) {
  // The full-fidelity wall: the whole S3 chute, bottom and sides, 218 k triangles.
  const auto abrasive = load("abrasive_g2");
  const auto erosive = load("erosive_g2");
  const WallMesh a0 = build_wall_mesh(abrasive);
  ASSERT_GT(a0.num_triangles(), 200000u);
  build_wall_mesh(erosive, study_slice(0.028));
  expect_identical(a0, build_wall_mesh(abrasive), "abrasive_g2 full wall, rebuild");
}

TEST(Determinism, ErosiveSliceFirstInProcessMatchesLater) {
  // The same with the other design first.
  const auto abrasive = load("abrasive_g2");
  const auto erosive = load("erosive_g2");
  const auto oa = study_slice(0.030), oe = study_slice(0.028);
  const WallMesh e0 = build_wall_mesh(erosive, oe);
  const WallMesh a0 = build_wall_mesh(abrasive, oa);
  for (int rep = 1; rep <= 2; ++rep) {
    expect_identical(a0, build_wall_mesh(abrasive, oa), "abrasive_g2 slice, rebuild " + std::to_string(rep));
    expect_identical(e0, build_wall_mesh(erosive, oe), "erosive_g2 slice, rebuild " + std::to_string(rep));
  }
}

TEST(Determinism, CliMeshBytesMatchAcrossProcessesAndInProcess) {
  const auto dir = std::filesystem::temp_directory_path() / ("bw_det_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto design_file = designs() / "abrasive_g2.toml";
  const std::string cmd = std::string(BIONICWEAR_CLI) + " mesh " + design_file.string() +
                          " --wall-only --slice-width 30 --chord-error 0.05 -o ";
  for (const char* name : {"cli1.stl", "cli2.stl"}) {
    const std::string c = cmd + (dir / name).string() + " > /dev/null 2>&1";
    ASSERT_EQ(std::system(c.c_str()), 0) << c;
  }
  const std::string b1 = slurp(dir / "cli1.stl"), b2 = slurp(dir / "cli2.stl");
  ASSERT_GT(b1.size(), 84u);
  EXPECT_TRUE(b1 == b2) << "two CLI runs wrote different STL bytes";
  // In this process, not first: the same mesh built after other meshes
  // must write the CLI's bytes too.
  const auto abrasive = load("abrasive_g2");
  const auto erosive = load("erosive_g2");
  for (int rep = 1; rep <= 3; ++rep) {
    build_wall_mesh(erosive, study_slice(0.028));
    write_stl(build_wall_mesh(abrasive, study_slice(0.030)), dir / "here.stl", true);
    EXPECT_TRUE(b1 == slurp(dir / "here.stl"))
        << "the CLI's STL differs from the same mesh built in this process, rebuild " << rep;
  }
  std::filesystem::remove_all(dir);
}
