#pragma once
// What a chute case is built from (studies/chute_case.hpp): the wall and
// its reporting zones, the DEM system (materials, contact pairs, step,
// skins, periodic slice), the inlet factory, the outlet sensor and sinks,
// the stream-speed probes.  Each piece is a function of the design, the
// operating point and the fidelity settings.
#include <cstdint>
#include <vector>

#include "dem/engine/runner.hpp"
#include "design/design.hpp"
#include "mesher/wall_mesh.hpp"
#include "studies/chute_case.hpp"

namespace bionicwear::studies {

/// The chute of a case: the design (its surface), the wall mesh (the
/// design's, or a warm start's worn wall), the width simulated.
struct ChuteGeometry {
  design::Design design;
  mesher::WallMesh mesh;
  bool slice = false;
  double width_m = 0;        ///< slice width, or the chute's bottom width
  double scale_to_full = 1;  ///< bottom width / simulated width
  const design::ChuteSurface& surface() const { return design.surface; }
};
ChuteGeometry chute_geometry(const design::DesignParams& params, const FidelitySettings& fid, const WarmStart* warm);

/// Material indices of the case's system.
struct ChuteMaterials {
  int ore = 0, steel = 0;
};

/// Ore and steel with their contact pairs, the step and skins, the
/// periodic slice, the seed, the wall "bottom", a warm start's particles
/// and the outlet sensor (index 0).
dem::SystemSetup chute_system(const OperatingPoint& op, const FidelitySettings& fid, const ChuteGeometry& g,
                              std::uint64_t seed, const WarmStart* warm, ChuteMaterials* mats);

/// The inlet stream's factory (see Inlet): its box, velocity and feed rate.
dem::FactorySetup inlet_factory(const OperatingPoint& op, const ChuteGeometry& g, const dem::SimParams& sp,
                                double feed_rate_kg_s, int material, std::uint64_t seed);

/// Particles past the outlet plane (by 2 r_max) or fallen 0.2 m below the
/// lowest wall vertex leave.
std::vector<dem::SinkRule> chute_sinks(const ChuteGeometry& g, double rmax);

/// The reporting zone of each triangle: the mesh's zone, texture triangles
/// the zone of their s.
std::vector<int> report_zones(const ChuteGeometry& g);

/// Stream-speed probe at a section of the bottom: the mass-weighted mean
/// velocity along the bottom tangent of the particles within 5 mm (along
/// s) of the section, up to 0.15 m above.
struct SpeedProbe {
  dem::Vec3 p, t, n;
  double mv = 0, m = 0;
  void sample(const dem::System& sys);
  double speed() const { return m > 0 ? mv / m : 0.0; }
};
/// Probes at the start and end of the curved-sliding zone (S3 zone 2).
std::vector<SpeedProbe> curved_zone_probes(const design::ChuteSurface& surf);

}  // namespace bionicwear::studies
