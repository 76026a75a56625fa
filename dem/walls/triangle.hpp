#pragma once
// Closest point of a sphere centre on a triangle, with the feature it lies
// on (face interior, one of three edges, one of three vertices).  Ericson,
// Real-Time Collision Detection, 5.1.5 (Voronoi regions).
#include "dem/core/vec3.hpp"

namespace bionicwear::dem {

enum class Feature : unsigned char { Face = 0, Edge = 1, Vertex = 2 };

struct ClosestPoint {
  Vec3 point;
  Feature feature = Feature::Face;
  unsigned char index = 0;  ///< edge k = (v_k, v_{k+1 mod 3}) or vertex k
};

inline ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {a, Feature::Vertex, 0};
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {b, Feature::Vertex, 1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {a + ab * v, Feature::Edge, 0};
  }
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {c, Feature::Vertex, 2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {a + ac * w, Feature::Edge, 2};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + (c - b) * w, Feature::Edge, 1};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {a + ab * v + ac * w, Feature::Face, 0};
}

}  // namespace bionicwear::dem
