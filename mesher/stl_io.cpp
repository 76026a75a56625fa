#include "mesher/stl_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <unordered_map>

#include <fmt/format.h>

#include "util/atomic_file.hpp"
#include "util/error.hpp"
#include "mesher/mesh_metrics.hpp"

namespace bionicwear::mesher {
namespace {

constexpr const char* kZoneTag = "bionicwear zones=";

struct Key {
  std::int64_t x, y, z;
  bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct KeyHash {
  std::size_t operator()(const Key& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(k.x) * 0x9E3779B97F4A7C15ULL;
    h ^= static_cast<std::uint64_t>(k.y) + 0x7F4A7C159E3779B9ULL + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(k.z) * 0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

/// Welds a triangle soup (3 points per triangle) into an indexed mesh.
class Welder {
 public:
  explicit Welder(double tol) : tol_(tol) {}

  std::uint32_t add(const std::array<double, 3>& p, WallMesh& m) {
    if (tol_ <= 0) {
      Key k{bits(p[0]), bits(p[1]), bits(p[2])};
      auto [it, inserted] = exact_.try_emplace(k, static_cast<std::uint32_t>(m.vertices.size()));
      if (inserted) m.vertices.push_back(p);
      return it->second;
    }
    const Key c{cell(p[0]), cell(p[1]), cell(p[2])};
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          auto it = grid_.find(Key{c.x + dx, c.y + dy, c.z + dz});
          if (it == grid_.end()) continue;
          for (std::uint32_t v : it->second) {
            const auto& q = m.vertices[v];
            if (std::abs(q[0] - p[0]) <= tol_ && std::abs(q[1] - p[1]) <= tol_ && std::abs(q[2] - p[2]) <= tol_)
              return v;
          }
        }
    const auto id = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.push_back(p);
    grid_[c].push_back(id);
    return id;
  }

 private:
  static std::int64_t bits(double v) {
    if (v == 0.0) v = 0.0;  // -0 == +0
    std::int64_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
  }
  std::int64_t cell(double v) const { return static_cast<std::int64_t>(std::floor(v / tol_)); }

  double tol_;
  std::unordered_map<Key, std::uint32_t, KeyHash> exact_;
  std::unordered_map<Key, std::vector<std::uint32_t>, KeyHash> grid_;
};

void add_triangle(WallMesh& m, Welder& w, const std::array<std::array<double, 3>, 3>& t, ZoneId zone) {
  std::array<std::uint32_t, 3> f{w.add(t[0], m), w.add(t[1], m), w.add(t[2], m)};
  if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) return;  // collapsed
  m.triangles.push_back(f);
  m.zone.push_back(zone);
}

std::vector<std::string> parse_zone_names(const std::string& header) {
  std::vector<std::string> names;
  auto pos = header.find(kZoneTag);
  if (pos != 0) return names;
  std::string rest = header.substr(std::strlen(kZoneTag));
  rest = rest.substr(0, rest.find('\0'));
  rest = rest.substr(0, rest.find(';'));
  std::stringstream ss(rest);
  std::string item;
  while (std::getline(ss, item, ',')) {
    while (!item.empty() && (item.back() == ' ' || item.back() == '\n')) item.pop_back();
    if (!item.empty()) names.push_back(item);
  }
  return names;
}

WallMesh read_binary(const std::string& data, const std::filesystem::path& path, const StlReadOptions& opt) {
  std::uint32_t n;
  std::memcpy(&n, data.data() + 80, 4);
  WallMesh m;
  Welder w(opt.weld_tolerance_m);
  m.triangles.reserve(n);
  m.zone.reserve(n);
  m.vertices.reserve(n / 2 + 3);
  bool any_zone = false;
  for (std::uint32_t i = 0; i < n; ++i) {
    const char* p = data.data() + 84 + 50ull * i;
    float v[12];
    std::memcpy(v, p, sizeof v);
    std::uint16_t attr;
    std::memcpy(&attr, p + 48, 2);
    std::array<std::array<double, 3>, 3> t;
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) {
        t[k][c] = v[3 + 3 * k + c];
        if (!std::isfinite(t[k][c]))
          throw InputError(fmt::format("{}: broken STL: non-finite coordinate in facet {}", path.string(), i));
      }
    add_triangle(m, w, t, attr);
    any_zone = any_zone || attr != 0;
  }
  m.zone_names = parse_zone_names(data.substr(0, 80));
  if (m.zone_names.empty() && any_zone) {
    // Foreign attribute bytes (e.g. colour): ignore them.
    std::fill(m.zone.begin(), m.zone.end(), 0);
  }
  if (!m.zone_names.empty()) {
    ZoneId mx = 0;
    for (ZoneId z : m.zone) mx = std::max(mx, z);
    if (mx >= m.zone_names.size()) std::fill(m.zone.begin(), m.zone.end(), 0), m.zone_names.clear();
  }
  if (m.zone_names.empty()) m.zone_names = {"wall"};
  return m;
}

WallMesh read_ascii(const std::string& data, const std::filesystem::path& path, const StlReadOptions& opt) {
  std::istringstream in(data);
  WallMesh m;
  Welder w(opt.weld_tolerance_m);
  std::string tok;
  in >> tok;  // solid
  std::string line;
  std::getline(in, line);  // name
  std::size_t facet = 0;
  auto fail = [&](const std::string& why) {
    return InputError(fmt::format("{}: broken ASCII STL at facet {}: {}", path.string(), facet, why));
  };
  auto expect = [&](const char* word) {
    if (!(in >> tok) || tok != word) throw fail(fmt::format("expected '{}', found '{}'", word, tok));
  };
  while (in >> tok) {
    if (tok == "endsolid") break;
    if (tok != "facet") throw fail(fmt::format("expected 'facet', found '{}'", tok));
    expect("normal");
    double nx, ny, nz;
    if (!(in >> nx >> ny >> nz)) throw fail("bad normal");
    expect("outer");
    expect("loop");
    std::array<std::array<double, 3>, 3> t;
    for (int k = 0; k < 3; ++k) {
      expect("vertex");
      if (!(in >> t[k][0] >> t[k][1] >> t[k][2])) throw fail("bad vertex");
      for (double c : t[k])
        if (!std::isfinite(c)) throw fail("non-finite coordinate");
    }
    expect("endloop");
    expect("endfacet");
    add_triangle(m, w, t, 0);
    ++facet;
  }
  if (tok != "endsolid") throw fail("missing 'endsolid' (truncated file?)");
  m.zone_names = {"wall"};
  return m;
}

}  // namespace

namespace {
/// True when the header (binary: its 80 bytes; ASCII: the solid line)
/// says the coordinates are millimetres.
bool header_says_mm(const std::string& data, bool binary) {
  const std::string head = binary ? data.substr(0, 80) : data.substr(0, data.find('\n'));
  return head.find("units=mm") != std::string::npos;
}

WallMesh to_metres(WallMesh m, bool mm) {
  if (mm)
    for (auto& v : m.vertices)
      for (double& c : v) c *= 1e-3;
  return m;
}
}  // namespace

WallMesh read_stl(const std::filesystem::path& path, const StlReadOptions& options) {
  if (std::filesystem::is_directory(path)) throw InputError(fmt::format("{}: is a folder, not an STL file", path.string()));
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(fmt::format("{}: cannot open STL file", path.string()));
  std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (data.size() >= 84) {
    std::uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    if (data.size() == 84 + 50ull * n) return to_metres(read_binary(data, path, options), header_says_mm(data, true));
  }
  auto first = data.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && data.compare(first, 5, "solid") == 0)
    return to_metres(read_ascii(data.substr(first), path, options), header_says_mm(data.substr(first), false));
  throw InputError(fmt::format(
      "{}: broken STL: {} bytes is neither a binary STL (84 + 50·N bytes) nor an ASCII STL (starts with 'solid')",
      path.string(), data.size()));
}

void write_stl(const WallMesh& mesh, const std::filesystem::path& path, bool binary, LengthUnit unit) {
  const double k = metres_to(unit);
  const std::string units = unit == LengthUnit::mm ? "units=mm" : "";
  AtomicFile out(path, binary);
  auto& s = out.stream();
  const std::size_t nf = mesh.triangles.size();
  if (binary) {
    char header[80] = {};
    std::string h = kZoneTag;
    for (std::size_t i = 0; i < mesh.zone_names.size(); ++i) h += (i ? "," : "") + mesh.zone_names[i];
    if (!units.empty()) h += ";" + units;
    if (h.size() > 80 || mesh.zone_names.empty()) h = "bionicwear binary STL" + (units.empty() ? "" : " " + units);
    std::memcpy(header, h.data(), std::min<std::size_t>(80, h.size()));
    s.write(header, 80);
    const auto n = static_cast<std::uint32_t>(nf);
    s.write(reinterpret_cast<const char*>(&n), 4);
    std::string buf(50 * nf, '\0');
    for (std::size_t i = 0; i < nf; ++i) {
      float v[12];
      auto nrm = triangle_normal(mesh, i);
      for (int c = 0; c < 3; ++c) v[c] = static_cast<float>(nrm[c]);
      for (int j = 0; j < 3; ++j)
        for (int c = 0; c < 3; ++c) v[3 + 3 * j + c] = static_cast<float>(mesh.vertices[mesh.triangles[i][j]][c] * k);
      std::uint16_t attr = mesh.zone.empty() ? 0 : mesh.zone[i];
      std::memcpy(&buf[50 * i], v, 48);
      std::memcpy(&buf[50 * i + 48], &attr, 2);
    }
    s.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  } else {
    fmt::memory_buffer b;
    fmt::format_to(std::back_inserter(b), "solid bionicwear{}\n", units.empty() ? "" : " " + units);
    for (std::size_t i = 0; i < nf; ++i) {
      auto nrm = triangle_normal(mesh, i);
      fmt::format_to(std::back_inserter(b), "  facet normal {:.9g} {:.9g} {:.9g}\n    outer loop\n", nrm[0], nrm[1],
                     nrm[2]);
      for (int j = 0; j < 3; ++j) {
        const auto& p = mesh.vertices[mesh.triangles[i][j]];
        fmt::format_to(std::back_inserter(b), "      vertex {:.9g} {:.9g} {:.9g}\n", p[0] * k, p[1] * k, p[2] * k);
      }
      fmt::format_to(std::back_inserter(b), "    endloop\n  endfacet\n");
    }
    fmt::format_to(std::back_inserter(b), "endsolid bionicwear\n");
    s.write(b.data(), static_cast<std::streamsize>(b.size()));
  }
  out.commit();
}

}  // namespace bionicwear::mesher
