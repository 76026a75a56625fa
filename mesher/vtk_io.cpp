#include "mesher/vtk_io.hpp"

#include <algorithm>
#include <iterator>

#include <fmt/format.h>

#include "util/atomic_file.hpp"
#include "util/error.hpp"
#include "mesher/mesh_metrics.hpp"

namespace bionicwear::mesher {
namespace {
std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}
std::string zone_name(const WallMesh& m, ZoneId z) {
  if (z < m.zone_names.size()) return m.zone_names[z];
  return z == 0 && m.zone_names.empty() ? "wall" : fmt::format("zone{}", z);
}
}  // namespace

void write_vtp(const std::filesystem::path& path, const WallMesh& mesh, const std::vector<CellField>& cell_fields) {
  const std::size_t nf = mesh.triangles.size(), nv = mesh.vertices.size();
  for (const auto& [name, values] : cell_fields)
    require(values.size() == nf, "cell field " + name, values.size(),
            fmt::format("rule: one value per triangle ({} triangles)", nf));
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out,
                 "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                 "<PolyData>\n");
  // Zone names as an XML comment (ids are the "zone" cell array).
  std::string legend;
  for (std::size_t i = 0; i < std::max<std::size_t>(1, mesh.zone_names.size()); ++i)
    legend += fmt::format(" {}={}", i, xml_escape(zone_name(mesh, static_cast<ZoneId>(i))));
  fmt::format_to(out, "<!-- bionicwear wall mesh, metres; zone ids:{} -->\n", legend);
  fmt::format_to(out, "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                      "NumberOfPolys=\"{}\">\n",
                 nv, nf);
  fmt::format_to(out, "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
  for (const auto& p : mesh.vertices) fmt::format_to(out, "{:.10g} {:.10g} {:.10g}\n", p[0], p[1], p[2]);
  fmt::format_to(out, "</DataArray>\n</Points>\n");
  fmt::format_to(out, "<CellData Scalars=\"zone\">\n<DataArray type=\"Int32\" Name=\"zone\" format=\"ascii\">\n");
  for (std::size_t f = 0; f < nf; ++f) fmt::format_to(out, "{}\n", mesh.zone.empty() ? 0 : mesh.zone[f]);
  fmt::format_to(out, "</DataArray>\n<DataArray type=\"Float64\" Name=\"area\" format=\"ascii\">\n");
  for (std::size_t f = 0; f < nf; ++f) fmt::format_to(out, "{:.10g}\n", triangle_area(mesh, f));
  fmt::format_to(out, "</DataArray>\n");
  for (const auto& [name, values] : cell_fields) {
    fmt::format_to(out, "<DataArray type=\"Float64\" Name=\"{}\" format=\"ascii\">\n", xml_escape(name));
    for (double v : values) fmt::format_to(out, "{:.10g}\n", v);
    fmt::format_to(out, "</DataArray>\n");
  }
  fmt::format_to(out, "</CellData>\n<Polys>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
  for (const auto& t : mesh.triangles) fmt::format_to(out, "{} {} {}\n", t[0], t[1], t[2]);
  fmt::format_to(out, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
  for (std::size_t f = 0; f < nf; ++f) fmt::format_to(out, "{}\n", 3 * (f + 1));
  fmt::format_to(out, "</DataArray>\n</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n");
  write_file_atomic(path, std::string_view(b.data(), b.size()));
}

void write_obj(const WallMesh& mesh, const std::filesystem::path& path, LengthUnit unit) {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  const double k = metres_to(unit);
  fmt::format_to(out, "# bionicwear mesh, units={} ({}), {} vertices, {} triangles\n", to_string(unit),
                 unit == LengthUnit::mm ? "millimetres" : "metres", mesh.vertices.size(), mesh.triangles.size());
  for (const auto& p : mesh.vertices) fmt::format_to(out, "v {:.10g} {:.10g} {:.10g}\n", p[0] * k, p[1] * k, p[2] * k);
  long current = -1;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    ZoneId z = mesh.zone.empty() ? 0 : mesh.zone[f];
    if (static_cast<long>(z) != current) {
      fmt::format_to(out, "g {}\n", zone_name(mesh, z));
      current = z;
    }
    const auto& t = mesh.triangles[f];
    fmt::format_to(out, "f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
  }
  write_file_atomic(path, std::string_view(b.data(), b.size()));
}

}  // namespace bionicwear::mesher
