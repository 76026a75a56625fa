#pragma once
// A bionic chute design = chute base surface + texture, read from a TOML
// design file (schema in docs/geometry.md; mm and degrees in the file, SI
// inside).  This is what the optimiser varies (set_parameter) and what the
// mesher consumes (mesher::build_wall_mesh).
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "design/chute.hpp"
#include "design/texture.hpp"

namespace bionicwear::design {

/// Mesh defaults stored with the design ([mesh] table).
struct MeshDefaults {
  double max_edge_m = 0.006;       ///< d_g: 6 mm (S3, Sec. 6.2), 2 mm (S4, Sec. 7.2.1)
  double chord_error_m = 1e-5;     ///< max deviation of a bump's facets from its surface (0.01 mm)
};

struct DesignParams {
  std::string name;          ///< from the file name or [design].name
  std::string description;
  ChuteParams chute;
  TextureParams texture;
  MeshDefaults mesh;
};

/// A design ready to query: validated parameters, the base surface and the
/// laid-out texture.
struct Design {
  DesignParams params;
  ChuteSurface surface{ChuteParams{}};
  Texture texture;
  /// Total height field: texture height at (s, w) (0 on the sides).
  double height(double s, double w) const { return texture.height(s, w); }
  /// Point of the textured surface.
  Vec3 point(double s, double w) const { return surface.point(s, w, height(s, w)); }
};

/// The texture region of `p` over `surface` (resolves "default", "arc", ...).
Region texture_region(const DesignParams& p, const ChuteSurface& surface);

/// Validates `p` (throws InputError naming key, value and rule), builds the
/// surface and lays the texture out.  `region_override` (when non-null)
/// replaces the texture region (used for periodic slices).
Design build_design(const DesignParams& p, const Region* region_override = nullptr);

/// (design_from_toml(const toml::table&) is in design/design_toml.hpp.)
/// Parses design TOML text (InputError naming `source` on failure).
DesignParams design_from_toml_text(std::string_view text, const std::string& source = "design");
/// Reads and parses a design file (InputError naming the file on failure).
DesignParams load_design_params(const std::filesystem::path& path);
/// load_design_params + build_design.
Design load_design(const std::filesystem::path& path);
/// The design as TOML text (round-trips through design_from_toml).
std::string design_to_toml(const DesignParams& p);

/// Names accepted by set_parameter/get_parameter: "a0".."j0" (mm),
/// "height", "spike_height" (mm), "angle", "ridge_angle" (deg),
/// "max_edge", "chord_error", "d50" (mm).
const std::vector<std::string>& parameter_names();
/// Sets a texture/mesh parameter by name; lengths in mm, angles in degrees.
/// Throws InputError for an unknown name or a non-finite value.  Does not
/// validate the design rules (build_design does).
void set_parameter(DesignParams& p, std::string_view name, double value);
double get_parameter(const DesignParams& p, std::string_view name);

}  // namespace bionicwear::design
