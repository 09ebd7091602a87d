// Conservative sphere models and the tests on them (see spheres.hpp).
#include "collision/spheres.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

namespace cukekin::col {

namespace {

// Rounded up: a ball about points computed in floating point still holds them.
double rounded_up(double radius) { return radius * (1 + 1e-12) + 1e-12; }

// The smallest of three balls about the points: centred on their box's middle, on their
// mean, or where Badoiu and Clarkson's iteration (32 steps towards the farthest point, of
// 1 / (k + 1)) leaves it. The radius is the farthest point's distance, whatever the centre.
Ball ball_about(const std::vector<Vec3s>& points) {
  if (points.empty()) return Ball{Vec3s::Zero(), rounded_up(0)};
  Vec3s lo = Vec3s::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Vec3s mean = Vec3s::Zero();
  for (const Vec3s& v : points) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
    mean += v;
  }
  mean /= static_cast<double>(points.size());
  const auto farthest = [&](const Vec3s& c) {
    std::size_t best = 0;
    double r = -1;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const double d = (points[k] - c).squaredNorm();
      if (d > r) {
        r = d;
        best = k;
      }
    }
    return best;
  };
  Vec3s iterated = 0.5 * (lo + hi);
  for (int k = 1; k <= 32; ++k) iterated += (points[farthest(iterated)] - iterated) / (k + 1.0);
  Ball best;
  best.radius = std::numeric_limits<double>::infinity();
  for (const Vec3s& c : {Vec3s(0.5 * (lo + hi)), mean, iterated}) {
    const double r = (points[farthest(c)] - c).norm();
    if (r < best.radius) best = Ball{c, r};
  }
  best.radius = rounded_up(best.radius);
  return best;
}

// A triangle as its three corners.
using Triangle = std::array<Vec3s, 3>;

// The triangles cut at their longest edge's midpoint until no edge is longer than `edge`
// [m]: the pieces cover exactly the triangle's points, so balls about the pieces' corners
// hold the triangle, and a long thin triangle (a link's side, from one joint to the next)
// no longer drags one ball over the whole link. Returns false (out unspecified) past
// `budget` pieces.
bool cut(const Triangle& t, double edge, std::size_t budget, std::vector<Triangle>& out) {
  std::vector<Triangle> stack{t};
  while (!stack.empty()) {
    const Triangle a = stack.back();
    stack.pop_back();
    int k = 0;
    double longest = -1;
    for (int i = 0; i < 3; ++i) {
      const double e = (a[(i + 1) % 3] - a[i]).norm();
      if (e > longest) {
        longest = e;
        k = i;
      }
    }
    if (!(longest > edge)) {  // NaN corners are kept whole
      if (out.size() >= budget) return false;
      out.push_back(a);
      continue;
    }
    const Vec3s m = 0.5 * (a[k] + a[(k + 1) % 3]);
    stack.push_back(Triangle{a[k], m, a[(k + 2) % 3]});
    stack.push_back(Triangle{m, a[(k + 1) % 3], a[(k + 2) % 3]});
  }
  return true;
}

// Triangles split at the median of their centroids along the centroids' longest extent,
// `depth` times (a part of one triangle is not split).
void split(std::vector<std::size_t> part, int depth, const std::vector<Vec3s>& centroid,
           std::vector<std::vector<std::size_t>>& out) {
  if (depth == 0 || part.size() < 2) {
    out.push_back(std::move(part));
    return;
  }
  Vec3s lo = Vec3s::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t t : part) {
    lo = lo.cwiseMin(centroid[t]);
    hi = hi.cwiseMax(centroid[t]);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const auto middle = part.begin() + static_cast<std::ptrdiff_t>(part.size() / 2);
  std::nth_element(part.begin(), middle, part.end(), [&](std::size_t a, std::size_t b) {
    return centroid[a][axis] < centroid[b][axis];
  });
  std::vector<std::size_t> upper(middle, part.end());
  part.erase(middle, part.end());
  split(std::move(part), depth - 1, centroid, out);
  split(std::move(upper), depth - 1, centroid, out);
}

// [m] the pieces' longest edge, as a fraction of the mesh's longest extent; and the most
// pieces a mesh is cut into (past it, the edge doubles).
constexpr double kPieceEdge = 1.0 / 16;
constexpr std::size_t kPieceBudget = 1 << 17;
// The leaf level: a fine part's pieces cut again to kLeafCut of their edge, then split
// kLeafDepth times (up to 2^kLeafDepth leaves a fine ball); past kLeafBudget pieces a
// part, its pieces whole.
constexpr double kLeafCut = 1.0 / 2;
constexpr int kLeafDepth = 6;
constexpr std::size_t kLeafBudget = 1 << 14;
// The most witnesses (points on the mesh's triangles) a leaf keeps.
constexpr std::size_t kLeafWitnesses = 4;

// The leaves of a fine part (its pieces, cut pieces of edge at most `edge` [m]; `loose`:
// vertices on no triangle, into the first leaf): the part's pieces cut again to kLeafCut
// of that edge, split into up to 2^kLeafDepth clusters, a ball about each cluster's
// corners. Every point of a piece lies in a cut piece, so in its cluster's ball.
void leaves_of(const std::vector<Triangle>& pieces, const std::vector<std::size_t>& part,
               double edge, const std::vector<Vec3s>& loose, std::vector<Ball>& out,
               std::vector<Vec3s>& witnesses, std::vector<std::uint32_t>& witness_first) {
  std::vector<Triangle> small;
  bool done = std::isfinite(edge) && edge > 0;
  for (std::size_t t = 0; done && t < part.size(); ++t)
    done = cut(pieces[part[t]], kLeafCut * edge, kLeafBudget, small);
  if (!done) {
    small.clear();
    for (std::size_t t : part) small.push_back(pieces[t]);
  }
  std::vector<Vec3s> centroid(small.size());
  for (std::size_t t = 0; t < small.size(); ++t)
    centroid[t] = (small[t][0] + small[t][1] + small[t][2]) / 3.0;
  std::vector<std::size_t> all(small.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  std::vector<std::vector<std::size_t>> clusters;
  split(std::move(all), kLeafDepth, centroid, clusters);
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    std::vector<Vec3s> points;
    for (std::size_t t : clusters[c]) points.insert(points.end(), small[t].begin(), small[t].end());
    // Its witnesses: the distinct corners of its pieces (points on the triangles, not the
    // loose vertices), evenly through them, up to kLeafWitnesses.
    std::vector<Vec3s> corners = points;
    const auto less = [](const Vec3s& a, const Vec3s& b) {
      return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
    };
    std::sort(corners.begin(), corners.end(), less);
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    const std::size_t step = std::max<std::size_t>(1, (corners.size() + kLeafWitnesses - 1) /
                                                          kLeafWitnesses);
    for (std::size_t k = 0; k < corners.size(); k += step)
      if (corners[k].allFinite()) witnesses.push_back(corners[k]);
    witness_first.push_back(static_cast<std::uint32_t>(witnesses.size()));
    if (c == 0) points.insert(points.end(), loose.begin(), loose.end());
    out.push_back(ball_about(points));
  }
}

// A mesh: its triangles, cut into pieces (cut), in up to 4 coarse parts, each in up to 4
// fine ones; a ball about each part's corners holds its pieces, so the triangles (a ball is
// convex). A vertex on no triangle (coal never tests it) goes into the first balls too.
SphereModel mesh_spheres(const double* vertices, std::size_t nv, const std::int32_t* triangles,
                         std::size_t nt) {
  const auto vertex = [&](std::size_t k) {
    return Vec3s(vertices[3 * k], vertices[3 * k + 1], vertices[3 * k + 2]);
  };
  std::vector<char> used(nv, 0);
  Vec3s lo = Vec3s::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t k = 0; k < 3 * nt; ++k) {
    const auto v = static_cast<std::size_t>(triangles[k]);
    used[v] = 1;
    lo = lo.cwiseMin(vertex(v));
    hi = hi.cwiseMax(vertex(v));
  }
  std::vector<Triangle> pieces;
  const auto corners = [&](std::size_t t) {
    return Triangle{vertex(static_cast<std::size_t>(triangles[3 * t])),
                    vertex(static_cast<std::size_t>(triangles[3 * t + 1])),
                    vertex(static_cast<std::size_t>(triangles[3 * t + 2]))};
  };
  // Too many pieces (a huge mesh, or a tiny edge): twice the edge; no edge is longer than
  // sqrt(3) extents, so at two nothing is cut. A non-finite extent: the triangles whole.
  const double extent = (hi - lo).maxCoeff();
  bool done = false;
  double edge = kPieceEdge * extent;  // the pieces' longest edge (+inf: whole triangles)
  if (nt <= kPieceBudget && std::isfinite(extent) && extent > 0)
    for (; !done && edge <= 2 * extent; edge *= 2) {
      pieces.clear();
      done = true;
      for (std::size_t t = 0; done && t < nt; ++t) done = cut(corners(t), edge, kPieceBudget, pieces);
    }
  if (done) {
    edge *= 0.5;  // the loop doubled it once past the edge that fitted
  } else {
    pieces.clear();
    for (std::size_t t = 0; t < nt; ++t) pieces.push_back(corners(t));
    edge = std::numeric_limits<double>::infinity();
  }
  std::vector<Vec3s> centroid(pieces.size());
  for (std::size_t t = 0; t < pieces.size(); ++t)
    centroid[t] = (pieces[t][0] + pieces[t][1] + pieces[t][2]) / 3.0;
  std::vector<Vec3s> loose;
  for (std::size_t k = 0; k < nv; ++k)
    if (!used[k]) loose.push_back(vertex(k));
  const auto points_of = [&](const std::vector<std::size_t>& part, bool with_loose) {
    std::vector<Vec3s> points;
    for (std::size_t t : part) points.insert(points.end(), pieces[t].begin(), pieces[t].end());
    if (with_loose) points.insert(points.end(), loose.begin(), loose.end());
    return points;
  };
  std::vector<std::size_t> all(pieces.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  std::vector<std::vector<std::size_t>> coarse;
  split(std::move(all), 2, centroid, coarse);
  SphereModel m;
  m.first.push_back(0);
  m.leaf_first.push_back(0);
  m.witness_first.push_back(0);
  const std::vector<Vec3s> none;
  for (std::size_t i = 0; i < coarse.size(); ++i) {
    m.coarse.push_back(ball_about(points_of(coarse[i], i == 0)));
    std::vector<std::vector<std::size_t>> fine;
    split(coarse[i], 2, centroid, fine);
    for (std::size_t j = 0; j < fine.size(); ++j) {
      const bool first = i == 0 && j == 0;
      m.fine.push_back(ball_about(points_of(fine[j], first)));
      leaves_of(pieces, fine[j], edge, first ? loose : none, m.leaf, m.leaf_witness,
                m.witness_first);
      m.leaf_first.push_back(static_cast<std::uint32_t>(m.leaf.size()));
    }
    m.first.push_back(static_cast<std::uint32_t>(m.fine.size()));
  }
  return m;
}

// A capsule (capped: true) or cylinder of radius r along z over [-half, half]: `count`
// slabs of the axis, each held by a ball on its middle. A cylinder's slab of half-length h
// lies within sqrt(r^2 + h^2) of it; a capsule's end slab, with its cap, within h + r.
std::vector<Ball> slab_balls(double r, double lo, double hi, int count, bool capped,
                             double half) {
  std::vector<Ball> out;
  const double step = (hi - lo) / count;
  for (int k = 0; k < count; ++k) {
    const double a = lo + k * step, b = k + 1 == count ? hi : lo + (k + 1) * step;
    const double h = 0.5 * (b - a);
    const bool end = capped && (a <= -half || b >= half);
    out.push_back(Ball{Vec3s(0, 0, 0.5 * (a + b)), rounded_up(end ? h + r : std::hypot(r, h))});
  }
  return out;
}

SphereModel axial_spheres(double r, double length, bool capped) {
  const double half = 0.5 * length;
  const int coarse = std::clamp(static_cast<int>(std::ceil(length / (2 * r))), 1, 4);
  SphereModel m;
  m.coarse = slab_balls(r, -half, half, coarse, capped, half);
  m.first.push_back(0);
  const double step = length / coarse;
  m.leaf_first.push_back(0);
  for (int k = 0; k < coarse; ++k) {
    const double a = -half + k * step, b = k + 1 == coarse ? half : -half + (k + 1) * step;
    const int fine = std::clamp(static_cast<int>(std::ceil(2 * (b - a) / r)), 1, 4);
    for (const Ball& ball : slab_balls(r, a, b, fine, capped, half)) m.fine.push_back(ball);
    m.first.push_back(static_cast<std::uint32_t>(m.fine.size()));
    // Each fine slab's leaves: thinner slabs of it (slab_balls' bounds, as it cuts them).
    const double fine_step = (b - a) / fine;
    for (int j = 0; j < fine; ++j) {
      const double c = a + j * fine_step, e = j + 1 == fine ? b : a + (j + 1) * fine_step;
      const int leaves = std::clamp(static_cast<int>(std::ceil(4 * (e - c) / r)), 1, 8);
      for (const Ball& ball : slab_balls(r, c, e, leaves, capped, half)) m.leaf.push_back(ball);
      m.leaf_first.push_back(static_cast<std::uint32_t>(m.leaf.size()));
    }
  }
  return m;
}

// A box of full sides s: its longest side cut into up to 4 coarse pieces, each piece's
// sides of at least half its longest cut in two (up to 8 fine pieces); a piece lies within
// its half-diagonal of its middle.
SphereModel box_spheres(const double* s) {
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (s[i] > s[k]) k = i;
  const double mid = std::max(s[(k + 1) % 3], s[(k + 2) % 3]);
  const int coarse = std::clamp(static_cast<int>(std::lround(s[k] / mid)), 1, 4);
  const auto ball = [](const Vec3s& lo, const Vec3s& hi) {
    return Ball{0.5 * (lo + hi), rounded_up(0.5 * (hi - lo).norm())};
  };
  // The pieces of [lo, hi]: its sides of at least half its longest cut in two; each
  // piece's corners to `at`.
  const auto pieces = [](const Vec3s& lo, const Vec3s& hi, const auto& at) {
    const Vec3s side = hi - lo;
    int cuts[3];
    for (int i = 0; i < 3; ++i) cuts[i] = side[i] >= 0.5 * side.maxCoeff() ? 2 : 1;
    for (int i = 0; i < cuts[0]; ++i)
      for (int j = 0; j < cuts[1]; ++j)
        for (int l = 0; l < cuts[2]; ++l) {
          const Vec3s a = lo + Vec3s(side[0] * i / cuts[0], side[1] * j / cuts[1],
                                     side[2] * l / cuts[2]);
          const Vec3s b(i + 1 == cuts[0] ? hi[0] : lo[0] + side[0] * (i + 1) / cuts[0],
                        j + 1 == cuts[1] ? hi[1] : lo[1] + side[1] * (j + 1) / cuts[1],
                        l + 1 == cuts[2] ? hi[2] : lo[2] + side[2] * (l + 1) / cuts[2]);
          at(a, b);
        }
  };
  SphereModel m;
  m.first.push_back(0);
  m.leaf_first.push_back(0);
  const Vec3s half(0.5 * s[0], 0.5 * s[1], 0.5 * s[2]);
  for (int c = 0; c < coarse; ++c) {
    Vec3s lo = -half, hi = half;
    lo[k] = -half[k] + s[k] * c / coarse;
    hi[k] = c + 1 == coarse ? half[k] : -half[k] + s[k] * (c + 1) / coarse;
    m.coarse.push_back(ball(lo, hi));
    pieces(lo, hi, [&](const Vec3s& a, const Vec3s& b) {
      m.fine.push_back(ball(a, b));
      // Its leaves: its own pieces, cut the same way.
      pieces(a, b, [&](const Vec3s& e, const Vec3s& g) { m.leaf.push_back(ball(e, g)); });
      m.leaf_first.push_back(static_cast<std::uint32_t>(m.leaf.size()));
    });
    m.first.push_back(static_cast<std::uint32_t>(m.fine.size()));
  }
  return m;
}

// A negative margin counts as 0 (spheres.hpp: balls bound distances, not penetrations).
double ball_limit(double margin) { return std::max(margin, 0.0) + kBallSlack; }

bool apart(const Ball& a, const Ball& b, double margin) {
  return (a.center - b.center).norm() - a.radius - b.radius > ball_limit(margin);
}

}  // namespace

SphereModel spheres_of(std::int32_t kind, const double* p, const double* vertices,
                       std::size_t nv, const std::int32_t* triangles, std::size_t nt) {
  switch (kind) {
    case SHAPE_SPHERE: {
      SphereModel m;
      m.coarse = m.fine = m.leaf = {Ball{Vec3s::Zero(), rounded_up(p[0])}};
      m.first = m.leaf_first = {0, 1};
      return m;
    }
    case SHAPE_CAPSULE:
      return axial_spheres(p[0], p[1], true);
    case SHAPE_CYLINDER:
      return axial_spheres(p[0], p[1], false);
    case SHAPE_BOX:
      return box_spheres(p);
    default:
      return mesh_spheres(vertices, nv, triangles, nt);
  }
}

SceneShape scene_shape(std::int32_t kind, const double* p, const coal::Matrix3s& rotation,
                       const Vec3s& translation, const Bound& bound, const Vec3s& lo,
                       const Vec3s& hi) {
  SceneShape s;
  s.kind = kind;
  s.rotation = rotation;
  s.translation = translation;
  std::copy(p, p + 3, s.p);
  s.bound = bound;
  s.segment = place_bound(bound, rotation, translation);
  s.lo = lo;
  s.hi = hi;
  return s;
}

double distance_below(const SceneShape& s, const Vec3s& point) {
  const Vec3s x = s.rotation.transpose() * (point - s.translation);  // in the shape's frame
  switch (s.kind) {
    case SHAPE_SPHERE:
      return x.norm() - s.p[0];
    // Signed inside a box or a cylinder (minus the depth to its nearest face): a negative
    // margin asks for a penetration deeper than it, so 0 inside was no lower bound there.
    case SHAPE_BOX: {
      const Vec3s d = x.cwiseAbs() - 0.5 * Vec3s(s.p[0], s.p[1], s.p[2]);
      return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
    }
    case SHAPE_CAPSULE: {
      const double z = std::clamp(x[2], -0.5 * s.p[1], 0.5 * s.p[1]);
      return (x - Vec3s(0, 0, z)).norm() - s.p[0];
    }
    case SHAPE_CYLINDER: {
      const double radial = std::hypot(x[0], x[1]) - s.p[0];
      const double axial = std::abs(x[2]) - 0.5 * s.p[1];
      return std::hypot(std::max(radial, 0.0), std::max(axial, 0.0)) +
             std::min(std::max(radial, axial), 0.0);
    }
    default: {  // a mesh: its outer capsule
      const Segment at{point, Vec3s::UnitZ()};
      return segment_distance(at, 0.0, s.segment, s.bound.outer_half) - s.bound.outer_radius;
    }
  }
}

double signed_distance(const SceneShape& s, const Vec3s& point) {
  const Vec3s x = s.rotation.transpose() * (point - s.translation);
  switch (s.kind) {
    case SHAPE_SPHERE:
      return x.norm() - s.p[0];
    case SHAPE_BOX: {
      const Vec3s d = x.cwiseAbs() - 0.5 * Vec3s(s.p[0], s.p[1], s.p[2]);
      return d.maxCoeff() > 0 ? d.cwiseMax(0.0).norm() : d.maxCoeff();
    }
    case SHAPE_CAPSULE: {
      const double z = std::clamp(x[2], -0.5 * s.p[1], 0.5 * s.p[1]);
      return (x - Vec3s(0, 0, z)).norm() - s.p[0];
    }
    case SHAPE_CYLINDER: {
      const double radial = std::hypot(x[0], x[1]) - s.p[0];
      const double axial = std::abs(x[2]) - 0.5 * s.p[1];
      if (radial > 0 || axial > 0) return std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
      return std::max(radial, axial);
    }
    default:
      return std::numeric_limits<double>::infinity();
  }
}

std::vector<Vec3s> witnesses_of(const double* vertices, std::size_t nv,
                                const std::int32_t* triangles, std::size_t nt,
                                std::size_t count) {
  std::vector<char> used(nv, 0);
  for (std::size_t k = 0; k < 3 * nt; ++k) used[static_cast<std::size_t>(triangles[k])] = 1;
  std::vector<std::size_t> on;
  for (std::size_t k = 0; k < nv; ++k)
    if (used[k]) on.push_back(k);
  std::vector<Vec3s> out;
  const std::size_t step = std::max<std::size_t>(1, on.size() / count);
  for (std::size_t i = 0; i < on.size() && out.size() < count; i += step) {
    const std::size_t k = on[i];
    out.emplace_back(vertices[3 * k], vertices[3 * k + 1], vertices[3 * k + 2]);
  }
  return out;
}

bool balls_apart(const SphereModel& m, const Ball* coarse, const Ball* fine,
                 const SceneShape& s, double margin) {
  const double limit = ball_limit(margin);
  for (std::size_t i = 0; i < m.coarse.size(); ++i) {
    if (distance_below(s, coarse[i].center) - coarse[i].radius > limit) continue;
    for (std::uint32_t j = m.first[i]; j < m.first[i + 1]; ++j)
      if (!(distance_below(s, fine[j].center) - fine[j].radius > limit)) return false;
  }
  return true;
}

bool balls_apart(const SphereModel& ma, const Ball* coarse_a, const Ball* fine_a,
                 const SphereModel& mb, const Ball* coarse_b, const Ball* fine_b,
                 double margin) {
  for (std::size_t i = 0; i < ma.coarse.size(); ++i)
    for (std::size_t k = 0; k < mb.coarse.size(); ++k) {
      if (apart(coarse_a[i], coarse_b[k], margin)) continue;
      for (std::uint32_t j = ma.first[i]; j < ma.first[i + 1]; ++j)
        for (std::uint32_t l = mb.first[k]; l < mb.first[k + 1]; ++l)
          if (!apart(fine_a[j], fine_b[l], margin)) return false;
    }
  return true;
}

}  // namespace cukekin::col
