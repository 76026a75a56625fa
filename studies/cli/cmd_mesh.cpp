// `bionicwear mesh DESIGN.toml -o OUT [--wall-only] [--max-edge MM]
//   [--chord-error MM] [--coarse] [--slice-width MM] [--texture-only]
//   [--format stl|stl-ascii|obj|vtp] [--preview OUT.png] [--bumps OUT.csv] [--json]`
// Default: the closed liner plate (textured bottom + thickness) as binary
// STL, checked with CGAL before it is written (a broken solid is refused).
// --wall-only: the DEM wall mesh (bottom + sides, zone tags).
#include <cmath>
#include <cstdio>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "design/design.hpp"
#include "design/preview.hpp"
#include "util/atomic_file.hpp"
#include "util/error.hpp"
#include "util/output_dir.hpp"
#include "mesher/mesh_metrics.hpp"
#include "mesher/mesher.hpp"
#include "mesher/stl_io.hpp"
#include "mesher/vtk_io.hpp"
#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

namespace {
struct MeshArgs {
  std::string design, out, format, preview, bumps, units;
  bool wall_only = false, coarse = false, texture_only = false, json = false, no_sides = false;
  double max_edge_mm = 0, chord_error_mm = 0, slice_width_mm = 0;
};

std::string pick_format(const MeshArgs& a) {
  if (!a.format.empty()) return a.format;
  const std::string ext = std::filesystem::path(a.out).extension().string();
  if (ext == ".obj") return "obj";
  if (ext == ".vtp") return "vtp";
  if (ext == ".stl" || ext == ".STL") return "stl";
  throw bad_value("-o", a.out,
                  "rule: the extension names the format (.stl, .obj, .vtp), or --format names it");
}

/// Millimetres for the solid liner (what CAD tools assume of an STL),
/// metres for the DEM wall mesh.
mesher::LengthUnit pick_units(const MeshArgs& a, const std::string& format) {
  if (a.units.empty()) return a.wall_only || format == "vtp" ? mesher::LengthUnit::m : mesher::LengthUnit::mm;
  if (a.units == "mm") return mesher::LengthUnit::mm;
  if (a.units == "m") return mesher::LengthUnit::m;
  throw bad_value("--units", a.units, "rule: mm or m");
}

void run(const MeshArgs& a) {
  const std::string fmt_name = pick_format(a);
  if (fmt_name != "stl" && fmt_name != "stl-ascii" && fmt_name != "obj" && fmt_name != "vtp")
    throw bad_value("--format", fmt_name, "rule: one of stl, stl-ascii, obj, vtp");
  const mesher::LengthUnit units = pick_units(a, fmt_name);
  // Every output is checked before the mesh is built.
  require_writable_target(a.out, "-o");
  if (!a.preview.empty()) require_writable_target(a.preview, "--preview");
  if (!a.bumps.empty()) require_writable_target(a.bumps, "--bumps");
  auto design = design::load_design(a.design);
  mesher::MeshOptions o;
  o.max_edge_m = a.max_edge_mm * 1e-3;
  o.chord_error_m = a.chord_error_mm * 1e-3;
  o.thesis_like_coarse = a.coarse;
  o.slice_width_m = a.slice_width_mm * 1e-3;
  o.texture_region_only = a.texture_only;
  if (!(a.max_edge_mm >= 0)) throw bad_value("--max-edge", a.max_edge_mm, "rule: must be > 0 mm");
  if (!(a.chord_error_mm >= 0)) throw bad_value("--chord-error", a.chord_error_mm, "rule: must be > 0 mm");
  if (!(a.slice_width_mm >= 0)) throw bad_value("--slice-width", a.slice_width_mm, "rule: must be > 0 mm");
  mesher::MeshReport r;
  mesher::WallMesh m;
  mesher::SolidCheck c;
  if (a.wall_only) {
    o.include_sides = !a.no_sides;
    m = mesher::build_wall_mesh(design, o, &r);
    c = mesher::check_surface(m);
    if (!c.ok()) throw SimulationError("wall mesh failed its checks: " + c.problem + "; nothing written");
  } else {
    m = mesher::build_solid(design, o, &r);
    c = mesher::check_solid(m);
    if (!c.ok())
      throw SimulationError(fmt::format("refusing to write a broken solid to {}: {}", a.out, c.problem));
  }
  if (fmt_name == "stl") mesher::write_stl(m, a.out, true, units);
  else if (fmt_name == "stl-ascii") mesher::write_stl(m, a.out, false, units);
  else if (fmt_name == "obj") mesher::write_obj(m, a.out, units);
  else {
    if (units != mesher::LengthUnit::m) throw bad_value("--units", a.units, "rule: VTP files are written in metres");
    mesher::write_vtp(a.out, m);
  }
  if (!a.preview.empty()) design::write_height_map_png(design, a.preview);
  if (!a.bumps.empty()) {
    std::string csv = "index,shape,s_m,w_m,x_m,y_m,z_m,a_m,b_m,c_m,angle_deg,capped,volume_m3\n";
    const auto& bl = design.texture.bumps();
    for (std::size_t i = 0; i < bl.size(); ++i) {
      const auto& b = bl[i];
      const auto p = design.surface.point(b.s, b.w);
      const char* shape = b.shape == design::Bump::Shape::ridge ? "ridge"
                          : b.shape == design::Bump::Shape::cone ? "cone"
                                                                 : "ellipsoid";
      csv += fmt::format("{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{:.9g}\n", i, shape, b.s,
                         b.w, p[0], p[1], p[2], b.a, b.b, b.c, b.angle_rad * 180 / 3.14159265358979323846,
                         b.capped ? 1 : 0, b.volume());
    }
    write_file_atomic(a.bumps, csv);
  }
  const auto st = design.texture.stats();
  if (a.json) {
    nlohmann::json j{{"design", design.params.name},
                     {"kind", a.wall_only ? "wall" : "solid"},
                     {"output", a.out},
                     {"format", fmt_name},
                     {"units", mesher::to_string(units)},
                     {"triangles", r.triangles},
                     {"vertices", r.vertices},
                     {"bumps", r.bumps},
                     {"area_m2", r.area_m2},
                     {"volume_m3", a.wall_only ? 0.0 : c.volume_m3},
                     {"added_volume_m3", r.added_volume_m3},
                     {"exact_bump_volume_m3", r.exact_bump_volume_m3},
                     {"max_height_m", r.max_height_m},
                     {"max_edge_m", r.max_edge_m},
                     {"textured_area_fraction", st.area_fraction},
                     {"seconds", r.seconds},
                     {"checks", {{"manifold", c.manifold}, {"closed", c.closed}, {"outward", c.outward},
                                 {"self_intersection_free", c.self_intersection_free}}}};
    fmt::print("{}\n", j.dump(2));
    return;
  }
  fmt::print("{}: {} {} triangles, {} bumps, area {:.6g} m2{}, added volume {:.4g} mm3, max height {:.3g} mm, "
             "checks passed ({}) -> {} [{}, {}] in {:.2f} s\n",
             design.params.name, a.wall_only ? "wall" : "solid", r.triangles, r.bumps, r.area_m2,
             a.wall_only ? "" : fmt::format(", volume {:.6g} m3", c.volume_m3), r.added_volume_m3 * 1e9,
             r.max_height_m * 1e3,
             a.wall_only ? "manifold, oriented, no self-intersections"
                         : "closed, manifold, outward, no self-intersections",
             a.out, fmt_name, mesher::to_string(units), r.seconds);
}
}  // namespace

void add_mesh_command(CLI::App& app) {
  auto* sub = app.add_subcommand("mesh", "Mesh a design file: closed liner plate (STL) or DEM wall mesh");
  auto args = std::make_shared<MeshArgs>();
  sub->add_option("design", args->design, "design TOML file (studies/designs/*.toml)")->required();
  sub->add_option("-o,--output", args->out, "output file (.stl, .obj, .vtp)")->required();
  sub->add_flag("--wall-only", args->wall_only, "write the DEM wall mesh (bottom + sides, zone tags), not the solid");
  sub->add_flag("--no-sides", args->no_sides, "with --wall-only: bottom only");
  sub->add_option("--max-edge", args->max_edge_mm, "max edge length d_g in mm (default: the design's)");
  sub->add_option("--chord-error", args->chord_error_mm, "bump chord error in mm (default: the design's)");
  sub->add_flag("--coarse", args->coarse, "thesis-like coarse bumps (one ring per bump)");
  sub->add_option("--slice-width", args->slice_width_mm, "periodic slice of this width (mm), bottom only");
  sub->add_flag("--texture-only", args->texture_only, "mesh only the texture region's s range");
  sub->add_option("--format", args->format, "stl | stl-ascii | obj | vtp (default: from the extension)");
  sub->add_option("--units", args->units,
                  "mm | m: coordinates of the file (default mm for the solid liner, as CAD tools read STL; m for "
                  "--wall-only and VTP)");
  sub->add_option("--preview", args->preview, "also write a shaded height-map PNG of the texture");
  sub->add_option("--bumps", args->bumps, "also write the bump list as CSV (s, w, 3D centre, semi-axes, volume)");
  sub->add_flag("--json", args->json, "print the summary as JSON");
  sub->callback([args] { run(*args); });
}

}  // namespace bionicwear::cli
