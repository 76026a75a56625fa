#pragma once
// Headless preview of a design: a shaded height map of the texture over
// (s, w), written as PNG by a tiny encoder (zlib stored blocks, no deps).
#include <cstdint>
#include <filesystem>
#include <vector>

#include "design/design.hpp"

namespace bionicwear::design {

/// Writes an RGB8 image as PNG (atomically).  `rgb` is width*height*3 bytes, row-major, top row first.
void write_png(const std::filesystem::path& path, int width, int height, const std::vector<std::uint8_t>& rgb);

/// Shaded height map of the texture region (or the whole bottom when the
/// design has no texture): s to the right, w upwards, colour = height
/// (dark blue 0 -> yellow max), hill-shaded.  The longer side has at most
/// `max_pixels` pixels.  Returns the pixel size used (m).
double write_height_map_png(const Design& design, const std::filesystem::path& path, int max_pixels = 2000);

}  // namespace bionicwear::design
