#include "dem/io/particle_vtk.hpp"

#include <fmt/format.h>

#include "util/atomic_file.hpp"

namespace bionicwear::dem {

void write_particles_vtp(const std::filesystem::path& path, const System& sys) {
  const size_t n = sys.size();
  std::string s;
  s.reserve(200 + n * 160);
  s += "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n";
  s += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n", n, n);
  s += "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (size_t i = 0; i < n; ++i) {
    const Vec3& p = sys.position(i);
    s += fmt::format("{:.9g} {:.9g} {:.9g}\n", p.x, p.y, p.z);
  }
  s += "</DataArray>\n</Points>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (size_t i = 0; i < n; ++i) s += fmt::format("{}\n", i);
  s += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (size_t i = 0; i < n; ++i) s += fmt::format("{}\n", i + 1);
  s += "</DataArray>\n</Verts>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  s += "<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
  for (size_t i = 0; i < n; ++i) s += fmt::format("{}\n", sys.id(i));
  s += "</DataArray>\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (size_t i = 0; i < n; ++i) s += fmt::format("{:.9g}\n", sys.radius(i));
  s += "</DataArray>\n<DataArray type=\"Int32\" Name=\"material\" format=\"ascii\">\n";
  for (size_t i = 0; i < n; ++i) s += fmt::format("{}\n", sys.material(i));
  s += "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (size_t i = 0; i < n; ++i) {
    const Vec3& v = sys.velocity(i);
    s += fmt::format("{:.7g} {:.7g} {:.7g}\n", v.x, v.y, v.z);
  }
  s += "</DataArray>\n<DataArray type=\"Float64\" Name=\"omega\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (size_t i = 0; i < n; ++i) {
    const Vec3& v = sys.omega(i);
    s += fmt::format("{:.7g} {:.7g} {:.7g}\n", v.x, v.y, v.z);
  }
  s += "</DataArray>\n</PointData>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  write_file_atomic(path, s);
}

void write_pvd(const std::filesystem::path& path, const std::vector<std::pair<double, std::string>>& frames) {
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, f] : frames) s += fmt::format("<DataSet timestep=\"{:.9g}\" part=\"0\" file=\"{}\"/>\n", t, f);
  s += "</Collection>\n</VTKFile>\n";
  write_file_atomic(path, s);
}

}  // namespace bionicwear::dem
