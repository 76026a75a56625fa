#pragma once
// Particle output: VTK XML PolyData (.vtp, ASCII) with one vertex per
// particle and point fields, plus a ParaView .pvd collection writer.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "dem/core/system.hpp"

namespace bionicwear::dem {

/// Writes the particles of `sys` (points; fields id, radius [m],
/// velocity [m/s], omega [rad/s], material) atomically.
void write_particles_vtp(const std::filesystem::path& path, const System& sys);

/// Writes a .pvd collection: (time [s], file name relative to the .pvd).
void write_pvd(const std::filesystem::path& path, const std::vector<std::pair<double, std::string>>& frames);

}  // namespace bionicwear::dem
