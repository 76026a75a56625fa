// CGAL TU 1 of 2: constrained Delaunay triangulation in the (s, w) plane.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Spatial_sort_traits_adapter_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <cstdint>
#include <numeric>

#include "mesher/mesher.hpp"

namespace bionicwear::mesher {
namespace {
constexpr std::uint32_t kNone = 0xffffffffu;
struct Info {
  std::uint32_t id = kNone;
};
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<Info, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K>;
using TDS = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, TDS, CGAL::Exact_predicates_tag>;
using P2 = K::Point_2;

bool less_xy(const P2& a, const P2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); }
}  // namespace

std::vector<std::array<std::uint32_t, 3>> triangulate_2d(std::vector<std::array<double, 2>>& points,
                                                         const std::vector<std::array<std::uint32_t, 2>>& constraints,
                                                         double max_edge, std::vector<std::uint32_t>* alias) {
  const std::size_t n = points.size();
  std::vector<P2> P;
  P.reserve(n);
  for (const auto& p : points) P.emplace_back(p[0], p[1]);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  using Traits = CGAL::Spatial_sort_traits_adapter_2<K, CGAL::Pointer_property_map<P2>::type>;
  CGAL::spatial_sort(order.begin(), order.end(), Traits(CGAL::make_property_map(P)));

  CDT cdt;
  std::vector<CDT::Vertex_handle> vh(n);
  std::vector<std::uint32_t> al(n);
  std::iota(al.begin(), al.end(), 0u);
  CDT::Face_handle hint;
  for (std::size_t idx : order) {
    CDT::Vertex_handle v = cdt.insert(P[idx], hint);
    if (v->info().id == kNone) v->info().id = static_cast<std::uint32_t>(idx);
    else al[idx] = v->info().id;
    vh[idx] = v;
    hint = v->face();
  }
  for (const auto& c : constraints)
    if (vh[c[0]] != vh[c[1]]) cdt.insert_constraint(vh[c[0]], vh[c[1]]);

  // Split every edge longer than max_edge (the constraints stay conforming:
  // a point inserted on a constrained edge splits it).
  const double max2 = max_edge * max_edge * (1 + 1e-9);
  for (int iter = 0; iter < 64; ++iter) {
    std::vector<P2> mids;
    for (auto e = cdt.finite_edges_begin(); e != cdt.finite_edges_end(); ++e) {
      const auto& a = e->first->vertex(CDT::cw(e->second))->point();
      const auto& b = e->first->vertex(CDT::ccw(e->second))->point();
      if (CGAL::squared_distance(a, b) > max2) mids.push_back(CGAL::midpoint(a, b));
    }
    if (mids.empty()) break;
    // CGAL's edge iterator reports an edge from whichever of its two faces
    // has the lower address, so this list came out in an order that depends
    // on the heap (the first mesh of a process differed from later ones).
    // Sorted, the insertion sequence depends on the set of midpoints only.
    std::sort(mids.begin(), mids.end(), less_xy);
    mids.erase(std::unique(mids.begin(), mids.end()), mids.end());
    CGAL::spatial_sort(mids.begin(), mids.end());
    hint = CDT::Face_handle();
    for (const auto& m : mids) hint = cdt.insert(m, hint)->face();
  }

  // Points the triangulation added (midpoints, constraint intersections) get
  // ids in lexicographic (x, y) order.
  std::vector<CDT::Vertex_handle> added;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
    if (v->info().id == kNone) added.push_back(v);
  std::sort(added.begin(), added.end(),
            [](CDT::Vertex_handle a, CDT::Vertex_handle b) { return less_xy(a->point(), b->point()); });
  for (CDT::Vertex_handle v : added) {
    v->info().id = static_cast<std::uint32_t>(points.size());
    points.push_back({v->point().x(), v->point().y()});
  }
  // Canonical triangle list: each triangle starts at its smallest id (the
  // rotation keeps it CCW), and the list is sorted.
  std::vector<std::array<std::uint32_t, 3>> tris;
  tris.reserve(cdt.number_of_faces());
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    std::array<std::uint32_t, 3> t{f->vertex(0)->info().id, f->vertex(1)->info().id, f->vertex(2)->info().id};
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    tris.push_back(t);
  }
  std::sort(tris.begin(), tris.end());
  if (alias) *alias = std::move(al);
  return tris;
}

}  // namespace bionicwear::mesher
