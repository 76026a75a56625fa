#include "design/preview.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "util/atomic_file.hpp"

namespace bionicwear::design {
namespace {

std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

void put32(std::string& s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
}

void chunk(std::string& out, const char* type, const std::string& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  std::string td = std::string(type, 4) + data;
  out += td;
  put32(out, crc32(reinterpret_cast<const std::uint8_t*>(td.data()), td.size()));
}

}  // namespace

void write_png(const std::filesystem::path& path, int width, int height, const std::vector<std::uint8_t>& rgb) {
  // Raw scanlines with filter byte 0.
  std::string raw;
  raw.reserve(static_cast<std::size_t>(height) * (3 * width + 1));
  for (int y = 0; y < height; ++y) {
    raw.push_back('\0');
    raw.append(reinterpret_cast<const char*>(&rgb[static_cast<std::size_t>(y) * 3 * width]), 3 * static_cast<std::size_t>(width));
  }
  // zlib stream of stored (uncompressed) deflate blocks.
  std::string z;
  z.push_back(static_cast<char>(0x78));
  z.push_back(static_cast<char>(0x01));
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  std::size_t pos = 0;
  do {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
    const bool last = pos + n == raw.size();
    z.push_back(static_cast<char>(last ? 1 : 0));
    z.push_back(static_cast<char>(n & 0xff));
    z.push_back(static_cast<char>(n >> 8));
    z.push_back(static_cast<char>(~n & 0xff));
    z.push_back(static_cast<char>((~n >> 8) & 0xff));
    z.append(raw, pos, n);
    pos += n;
  } while (pos < raw.size());
  put32(z, (b << 16) | a);
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  put32(ihdr, static_cast<std::uint32_t>(width));
  put32(ihdr, static_cast<std::uint32_t>(height));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bit RGB
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", "");
  write_file_atomic(path, png);
}

double write_height_map_png(const Design& d, const std::filesystem::path& path, int max_pixels) {
  Region r = d.texture.empty() ? Region{d.surface.s_min(), d.surface.s_max(), -d.surface.half_bottom(),
                                        d.surface.half_bottom()}
                               : d.texture.region();
  const double L = r.s1 - r.s0, W = r.w1 - r.w0;
  const double px = std::max(L, W) / std::max(16, max_pixels);
  const int nx = std::max(1, static_cast<int>(std::ceil(L / px))), ny = std::max(1, static_cast<int>(std::ceil(W / px)));
  std::vector<double> h(static_cast<std::size_t>(nx) * ny);
  double hmax = 0;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const double s = r.s0 + (x + 0.5) * px, w = r.w1 - (y + 0.5) * px;
      h[static_cast<std::size_t>(y) * nx + x] = d.height(s, w);
      hmax = std::max(hmax, h[static_cast<std::size_t>(y) * nx + x]);
    }
  std::vector<std::uint8_t> rgb(3 * h.size());
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      auto H = [&](int xx, int yy) {
        xx = std::clamp(xx, 0, nx - 1);
        yy = std::clamp(yy, 0, ny - 1);
        return h[static_cast<std::size_t>(yy) * nx + xx];
      };
      const double gx = (H(x + 1, y) - H(x - 1, y)) / (2 * px), gy = (H(x, y - 1) - H(x, y + 1)) / (2 * px);
      // light from the upper left
      const double nz = 1 / std::sqrt(1 + gx * gx + gy * gy);
      const double shade = std::clamp(nz * (0.6 + 0.4 * (-gx * 0.6 + gy * 0.6)), 0.15, 1.0);
      const double t = hmax > 0 ? H(x, y) / hmax : 0.0;
      const double cr = 0.15 + 0.85 * t, cg = 0.25 + 0.65 * t, cb = 0.55 - 0.45 * t;
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * nx + x);
      rgb[i] = static_cast<std::uint8_t>(std::clamp(255 * cr * shade, 0.0, 255.0));
      rgb[i + 1] = static_cast<std::uint8_t>(std::clamp(255 * cg * shade, 0.0, 255.0));
      rgb[i + 2] = static_cast<std::uint8_t>(std::clamp(255 * cb * shade, 0.0, 255.0));
    }
  write_png(path, nx, ny, rgb);
  return px;
}

}  // namespace bionicwear::design
