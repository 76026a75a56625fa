#include "dem/walls/primitives.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "util/error.hpp"

namespace bionicwear::dem {
namespace {
uint32_t add_vertex(mesher::WallMesh& m, const Vec3& p) {
  m.vertices.push_back({p.x, p.y, p.z});
  return static_cast<uint32_t>(m.vertices.size() - 1);
}
void append(mesher::WallMesh& dst, const mesher::WallMesh& src, mesher::ZoneId zone) {
  const auto off = static_cast<uint32_t>(dst.vertices.size());
  dst.vertices.insert(dst.vertices.end(), src.vertices.begin(), src.vertices.end());
  for (auto t : src.triangles) dst.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  dst.zone.resize(dst.triangles.size(), zone);
}
}  // namespace

mesher::WallMesh make_plane(const Vec3& origin, const Vec3& u, const Vec3& v, double h) {
  require(h > 0, "mesh_size", h, "must be > 0 (m)");
  // Limit: at most 4e7 triangles per plane, checked in doubles before the
  // counts are cast to int (a huge edge / h would overflow the int).
  const double du = std::max(1.0, std::ceil(norm(u) / h - 1e-9));
  const double dv = std::max(1.0, std::ceil(norm(v) / h - 1e-9));
  require(du * dv <= 2e7, "mesh_size", h, "gives more than 4e7 triangles");
  const int nu = static_cast<int>(du), nv = static_cast<int>(dv);
  mesher::WallMesh m;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) add_vertex(m, origin + u * (double(i) / nu) + v * (double(j) / nv));
  auto id = [&](int i, int j) { return static_cast<uint32_t>(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if ((i + j) % 2 == 0) {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      } else {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      }
    }
  m.zone.assign(m.triangles.size(), 0);
  return m;
}

mesher::WallMesh make_box(const Vec3& lo, const Vec3& hi, double h, bool inside) {
  for (int k = 0; k < 3; ++k) require(hi[k] > lo[k], "box.max", hi[k], "must exceed box.min");
  const Vec3 d = hi - lo;
  const Vec3 ex{d.x, 0, 0}, ey{0, d.y, 0}, ez{0, 0, d.z};
  mesher::WallMesh m;
  // Outward-facing faces (u x v points out); flipped for inside.
  struct F { Vec3 o, u, v; };
  const F faces[6] = {{lo, ey, ex}, {lo + ez, ex, ey}, {lo, ex, ez}, {lo + ey, ez, ex}, {lo, ez, ey}, {lo + ex, ey, ez}};
  for (const F& f : faces) {
    mesher::WallMesh p = inside ? make_plane(f.o, f.v, f.u, h) : make_plane(f.o, f.u, f.v, h);
    append(m, p, 0);
  }
  m.zone_names = {"wall"};
  return m;
}

mesher::WallMesh make_cylinder(const Vec3& base, const Vec3& axis_in, double R, double L, int seg, double h,
                               bool caps, bool inside) {
  require(R > 0, "cylinder.radius", R, "must be > 0");
  require(L > 0, "cylinder.length", L, "must be > 0");
  require(seg >= 3, "cylinder.segments", seg, "must be >= 3");
  const Vec3 k = normalized(axis_in);
  require(norm2(k) > 0, "cylinder.axis", 0, "must be non-zero");
  const Vec3 t0 = std::fabs(k.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 e1 = normalized(cross(k, t0)), e2 = cross(k, e1);
  // Limit: at most 4e7 triangles (mantle and caps), checked before the
  // ring count is cast to int.
  const double dl = std::max(1.0, std::ceil(L / h - 1e-9));
  require(2.0 * seg * (dl + 1) <= 4e7, "mesh_size", h,
          fmt::format("gives more than 4e7 triangles ({} segments x {:.3g} rings x 2)", seg, dl));
  const int nl = static_cast<int>(dl);
  mesher::WallMesh m;
  for (int j = 0; j <= nl; ++j)
    for (int i = 0; i < seg; ++i) {
      const double a = 2 * M_PI * i / seg;
      add_vertex(m, base + k * (L * j / nl) + e1 * (R * std::cos(a)) + e2 * (R * std::sin(a)));
    }
  auto id = [&](int i, int j) { return static_cast<uint32_t>(j * seg + (i % seg)); };
  for (int j = 0; j < nl; ++j)
    for (int i = 0; i < seg; ++i) {
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      // (b - a) x (d - a) ~ tangent x axis = outward
      if (inside) {
        m.triangles.push_back({a, d, c});
        m.triangles.push_back({a, c, b});
      } else {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      }
    }
  m.zone.assign(m.triangles.size(), 0);
  if (caps) {
    const uint32_t c0 = add_vertex(m, base), c1 = add_vertex(m, base + k * L);
    for (int i = 0; i < seg; ++i) {
      // cap at base: outward normal -k; fan (c0, id(i+1), id(i)) has normal -k
      if (inside) {
        m.triangles.push_back({c0, id(i, 0), id(i + 1, 0)});
        m.triangles.push_back({c1, id(i + 1, nl), id(i, nl)});
      } else {
        m.triangles.push_back({c0, id(i + 1, 0), id(i, 0)});
        m.triangles.push_back({c1, id(i, nl), id(i + 1, nl)});
      }
      m.zone.push_back(1);
      m.zone.push_back(1);
    }
    m.zone_names = {"mantle", "caps"};
  } else {
    m.zone_names = {"mantle"};
  }
  return m;
}

double mesh_area(const mesher::WallMesh& m) {
  double a = 0;
  for (auto t : m.triangles) {
    const auto& p = m.vertices[t[0]];
    const auto& q = m.vertices[t[1]];
    const auto& r = m.vertices[t[2]];
    const Vec3 P{p[0], p[1], p[2]}, Q{q[0], q[1], q[2]}, R{r[0], r[1], r[2]};
    a += 0.5 * norm(cross(Q - P, R - P));
  }
  return a;
}

}  // namespace bionicwear::dem
