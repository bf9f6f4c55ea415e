#include "facet_geometry.hpp"

namespace debrislab::sim {

Facet make_facet(const Triangle& t, int group, int wall, double removal_time) {
  Facet f{t.a, t.b, t.c, (t.b - t.a).cross(t.c - t.a), group, wall, removal_time};
  const double length = f.unit_normal.norm();
  f.unit_normal = length > 0.0 ? Vec3(f.unit_normal / length) : Vec3::Zero();
  return f;
}

ClosestPoint closest_point(const Facet& f, const Vec3& p) {
  const Vec3 ab = f.b - f.a;
  const Vec3 ac = f.c - f.a;
  const Vec3 ap = p - f.a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {f.a, Feature::vertex};

  const Vec3 bp = p - f.b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {f.b, Feature::vertex};

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return {f.a + v * ab, Feature::edge};
  }

  const Vec3 cp = p - f.c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {f.c, Feature::vertex};

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return {f.a + w * ac, Feature::edge};
  }

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {f.b + w * (f.c - f.b), Feature::edge};
  }

  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom;
  const double w = vc * denom;
  return {f.a + ab * v + ac * w, Feature::face};
}

}  // namespace debrislab::sim
