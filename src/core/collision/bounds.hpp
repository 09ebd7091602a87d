// Capsule bounds of a shape (pure geometry, no coal calls): an outer capsule that holds the
// shape and an inner one that lies inside it, and the tests on them that decide a pair
// without coal's GJK.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include <coal/data_types.h>

namespace cukekin::col {

using coal::Vec3s;

// A shape between two capsules on one axis (in its own frame): the outer one holds it, the
// inner one lies inside it. Two outer capsules apart by more than the margin prove a pair
// free, two inner ones nearer than it prove a collision, without coal's GJK; only a pair
// in between goes to coal. For a sphere or a capsule both are the shape itself.
struct Bound {
  Vec3s center = Vec3s::Zero();  // of the axis segment, in the shape's frame
  Vec3s axis = Vec3s::UnitZ();   // unit
  double outer_half = 0, outer_radius = 0;
  double inner_half = 0, inner_radius = -1;  // inner_radius < 0: no inner capsule
};

// A bound placed in the base frame: its axis' centre and direction.
struct Segment {
  Vec3s center = Vec3s::Zero();
  Vec3s axis = Vec3s::UnitZ();
};

// The bound of a shape of kind `kind`, parameters p; `vertices`: a mesh's, in its frame
// (nullptr for a primitive).
Bound bound_of(std::int32_t kind, const double* p, const std::vector<Vec3s>* vertices);

inline Segment place_bound(const Bound& b, const coal::Matrix3s& rotation, const Vec3s& translation) {
  return Segment{rotation * b.center + translation, rotation * b.axis};
}

// The distance between the segments centre +- half * axis of a and b (half >= 0).
inline double segment_distance(const Segment& a, double ha, const Segment& b, double hb) {
  const Vec3s w = a.center - b.center;
  const double c = a.axis.dot(b.axis), d = a.axis.dot(w), e = b.axis.dot(w);
  const double den = 1.0 - c * c;
  double s = den > 1e-12 ? (c * e - d) / den : 0.0;
  s = std::clamp(s, -ha, ha);
  double t = std::clamp(e + s * c, -hb, hb);
  s = std::clamp(t * c - d, -ha, ha);
  t = std::clamp(e + s * c, -hb, hb);
  return (w + s * a.axis - t * b.axis).norm();
}

// 1: the pair is within the margin (a collision), 0: apart by more than it, -1: ask coal.
// A slack of 1e-9 m leaves the borderline cases to coal.
// `outer_distance`, when given, receives the outer capsules' distance [m].
inline int bound_test(const Bound& ba, const Segment& sa, const Bound& bb, const Segment& sb,
               double margin, double* outer_distance = nullptr) {
  constexpr double slack = 1e-9;
  const double outer = segment_distance(sa, ba.outer_half, sb, bb.outer_half) - ba.outer_radius -
                       bb.outer_radius;
  if (outer_distance != nullptr) *outer_distance = outer;
  if (outer > margin + slack) return 0;
  if (ba.inner_radius < 0 || bb.inner_radius < 0) return -1;
  const double inner = segment_distance(sa, ba.inner_half, sb, bb.inner_half) - ba.inner_radius -
                       bb.inner_radius;
  return inner < margin - slack ? 1 : -1;
}


}  // namespace cukekin::col
