// CGAL TU 2 of 2: validity checks with Surface_mesh and
// Polygon_mesh_processing.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <fmt/format.h>

#include "mesher/mesher.hpp"

namespace bionicwear::mesher {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SM = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

/// Builds a Surface_mesh; false (and `why`) if a face cannot be added
/// (non-manifold edge or inconsistent orientation).
bool to_surface_mesh(const WallMesh& w, SM& sm, std::string& why) {
  std::vector<SM::Vertex_index> vi;
  vi.reserve(w.vertices.size());
  for (const auto& p : w.vertices) vi.push_back(sm.add_vertex(K::Point_3(p[0], p[1], p[2])));
  for (std::size_t f = 0; f < w.triangles.size(); ++f) {
    const auto& t = w.triangles[f];
    if (sm.add_face(vi[t[0]], vi[t[1]], vi[t[2]]) == SM::null_face()) {
      why = fmt::format("triangle {} cannot be added: non-manifold edge or inconsistent orientation", f);
      return false;
    }
  }
  // Non-manifold vertices (two fans meeting in a vertex).
  for (auto v : sm.vertices()) {
    if (sm.is_isolated(v)) continue;
    std::size_t border = 0;
    for (auto h : CGAL::halfedges_around_target(v, sm))
      if (sm.is_border(h)) ++border;
    if (border > 1) {
      why = fmt::format("vertex {} is non-manifold", static_cast<std::size_t>(v));
      return false;
    }
  }
  return true;
}

SolidCheck check(const WallMesh& w, bool solid) {
  SolidCheck c;
  SM sm;
  if (!to_surface_mesh(w, sm, c.problem)) return c;
  c.manifold = true;
  c.closed = CGAL::is_closed(sm);
  if (solid && !c.closed) c.problem = "not closed: the mesh has border edges";
  if (c.closed) {
    c.outward = PMP::is_outward_oriented(sm);
    c.volume_m3 = PMP::volume(sm);
    if (solid && !c.outward && c.problem.empty()) c.problem = "not outward oriented";
  } else if (!solid) {
    c.outward = true;  // not applicable to an open surface
  }
  std::vector<std::pair<SM::Face_index, SM::Face_index>> pairs;
  PMP::self_intersections(sm, std::back_inserter(pairs));
  c.self_intersection_free = pairs.empty();
  if (!pairs.empty() && c.problem.empty())
    c.problem = fmt::format("{} pairs of self-intersecting triangles (e.g. {} and {})", pairs.size(),
                            static_cast<std::size_t>(pairs[0].first), static_cast<std::size_t>(pairs[0].second));
  if (!solid) c.closed = true;  // not required
  return c;
}
}  // namespace

SolidCheck check_solid(const WallMesh& mesh) { return check(mesh, true); }
SolidCheck check_surface(const WallMesh& mesh) { return check(mesh, false); }

}  // namespace bionicwear::mesher
