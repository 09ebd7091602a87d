// Inner balls of the arm's shapes (see inner.hpp).
#include "collision/inner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>

namespace cukekin::col {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Rounded down: a ball placed in floating point stays inside what it was fitted to.
double rounded_down(double r) { return std::max(0.0, r * (1 - 1e-12) - 1e-12); }

void add(std::vector<Ball>& out, const Vec3s& c, double r) {
  const double radius = rounded_down(r);
  if (radius > 0) out.push_back(Ball{c, radius});
}

// Centres evenly over [-span, span], `count` of them (one: the middle).
double spread(double span, int k, int count) {
  return count == 1 ? 0.0 : -span + 2 * span * k / (count - 1);
}

// How many balls of radius r cover a span of 2 * span along an axis, spaced by r or less.
int along(double span, double r) {
  return std::clamp(1 + static_cast<int>(std::ceil(span / r)), 1, static_cast<int>(kInnerBalls));
}

std::vector<Ball> box_inner(const double* s) {
  const Vec3s half(0.5 * s[0], 0.5 * s[1], 0.5 * s[2]);
  int small = 0;
  half.minCoeff(&small);
  const double r = half[small];
  int count[3] = {1, 1, 1};
  const int a = (small + 1) % 3, b = (small + 2) % 3;
  count[a] = along(half[a] - r, r);
  count[b] = along(half[b] - r, r);
  while (count[a] * count[b] > static_cast<int>(kInnerBalls)) {
    int& larger = count[a] >= count[b] ? count[a] : count[b];
    --larger;
  }
  std::vector<Ball> out;
  for (int i = 0; i < count[0]; ++i)
    for (int j = 0; j < count[1]; ++j)
      for (int k = 0; k < count[2]; ++k)
        add(out,
            Vec3s(spread(half[0] - r, i, count[0]), spread(half[1] - r, j, count[1]),
                  spread(half[2] - r, k, count[2])),
            r);
  return out;
}

// A capsule (capped) or cylinder of radius r and length along z.
std::vector<Ball> axial_inner(double r, double length, bool capped) {
  const double half = 0.5 * length;
  std::vector<Ball> out;
  if (capped || r <= half) {  // balls of the full radius along the axis
    const double span = capped ? half : half - r;
    const int count = along(span, r);
    for (int k = 0; k < count; ++k) add(out, Vec3s(0, 0, spread(span, k, count)), r);
    return out;
  }
  // A flat cylinder: balls of its half-length, one on the axis and a ring of six.
  add(out, Vec3s::Zero(), half);
  const double ring = r - half;
  if (ring > 0.5 * half)
    for (int k = 0; k < 6; ++k)
      add(out, Vec3s(ring * std::cos(k * kPi / 3), ring * std::sin(k * kPi / 3), 0), half);
  return out;
}

// The distance from p to triangle (a, b, c): Ericson's closest point, by Voronoi regions.
double triangle_distance(const Vec3s& p, const Vec3s& a, const Vec3s& b, const Vec3s& c) {
  const Vec3s ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3s bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (ap - ab * (d1 / (d1 - d3))).norm();
  const Vec3s cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (ap - ac * (d2 / (d2 - d6))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (bp - (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))).norm();
  const double denom = va + vb + vc;
  if (!(denom > 0)) {  // a degenerate triangle: its edges
    const auto segment = [&](const Vec3s& u, const Vec3s& v) {
      const Vec3s e = v - u;
      const double len = e.squaredNorm();
      const double t = len > 0 ? std::clamp((p - u).dot(e) / len, 0.0, 1.0) : 0.0;
      return (p - u - t * e).norm();
    };
    return std::min({segment(a, b), segment(b, c), segment(c, a)});
  }
  const double v = vb / denom, w = vc / denom;
  return (ap - ab * v - ac * w).norm();
}

// The solid angle of triangle (a, b, c) seen from p, signed by its orientation (van
// Oosterom and Strackee).
double solid_angle(const Vec3s& p, const Vec3s& a, const Vec3s& b, const Vec3s& c) {
  const Vec3s x = a - p, y = b - p, z = c - p;
  const double lx = x.norm(), ly = y.norm(), lz = z.norm();
  const double numerator = x.dot(y.cross(z));
  const double denominator = lx * ly * lz + x.dot(y) * lz + x.dot(z) * ly + y.dot(z) * lx;
  return 2 * std::atan2(numerator, denominator);
}

using Triangle = std::array<Vec3s, 3>;

// A ball about each triangle (centre: its corners' mean): no nearer than its distance
// less its radius, so most triangles are skipped.
struct Bounds {
  std::vector<Vec3s> centre;
  std::vector<double> radius;
  explicit Bounds(const std::vector<Triangle>& mesh) {
    for (const Triangle& t : mesh) {
      const Vec3s c = (t[0] + t[1] + t[2]) / 3.0;
      centre.push_back(c);
      radius.push_back(std::max({(t[0] - c).norm(), (t[1] - c).norm(), (t[2] - c).norm()}));
    }
  }
};

// The distance from p to the nearest triangle.
double surface_distance(const std::vector<Triangle>& mesh, const Bounds& bounds, const Vec3s& p) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < mesh.size(); ++k) {
    if ((p - bounds.centre[k]).norm() - bounds.radius[k] >= d) continue;
    const Triangle& t = mesh[k];
    d = std::min(d, triangle_distance(p, t[0], t[1], t[2]));
  }
  return d;
}

// Whether p (off the surface) is inside: its winding number, rounded, is not 0 (and the sum
// is near that integer, as it is for a closed surface).
bool inside(const std::vector<Triangle>& mesh, const Vec3s& p) {
  double angle = 0;
  for (const Triangle& t : mesh) angle += solid_angle(p, t[0], t[1], t[2]);
  const double winding = angle / (4 * kPi);
  const double whole = std::round(winding);
  return whole != 0 && std::abs(winding - whole) < 0.25;
}

std::vector<Ball> mesh_inner(const double* vertices, const std::int32_t* triangles,
                             std::size_t nt) {
  std::vector<Triangle> mesh(nt);
  Vec3s lo = Vec3s::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Vec3s centroid = Vec3s::Zero();  // of the triangles' corners
  for (std::size_t t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i) {
      const double* v = vertices + 3 * static_cast<std::size_t>(triangles[3 * t + i]);
      mesh[t][i] = Vec3s(v[0], v[1], v[2]);
      centroid += mesh[t][i] / (3.0 * static_cast<double>(nt));
      lo = lo.cwiseMin(mesh[t][i]);
      hi = hi.cwiseMax(mesh[t][i]);
    }
  if (!(lo.allFinite() && hi.allFinite()) || !((hi - lo).minCoeff() > 0)) return {};
  // A grid of candidate centres, then climbs from the best: kInnerWork point-triangle
  // distances at most (a big mesh gets a coarser grid and shorter climbs). Only the
  // candidates taken need their winding number: a step shorter than the clearance stays
  // in the ball about the point, inside with it.
  const double calls = std::max(64.0, kInnerWork / static_cast<double>(nt));
  const int grid = std::clamp(static_cast<int>(std::cbrt(0.5 * calls)), 3, 6);
  auto budget = static_cast<std::ptrdiff_t>(calls) - grid * grid * grid;
  const Vec3s cell = (hi - lo) / grid;
  const Bounds bounds(mesh);
  std::vector<std::pair<double, Vec3s>> found;
  for (int i = 0; i < grid; ++i)
    for (int j = 0; j < grid; ++j)
      for (int k = 0; k < grid; ++k) {
        const Vec3s c = lo + Vec3s((i + 0.5) * cell[0], (j + 0.5) * cell[1], (k + 0.5) * cell[2]);
        const double d = surface_distance(mesh, bounds, c);
        if (d > 0) found.emplace_back(d, c);
      }
  for (const Vec3s& c : {Vec3s(0.5 * (lo + hi)), centroid}) {  // the middles too
    const double d = surface_distance(mesh, bounds, c);
    if (d > 0) found.emplace_back(d, c);
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Ball> out;
  const auto covered = [&](const Vec3s& c) {
    return std::any_of(out.begin(), out.end(),
                       [&](const Ball& b) { return (c - b.center).norm() < b.radius; });
  };
  // Winding numbers (an atan2 per triangle each) asked, of candidates and of climbs.
  auto asks = static_cast<std::ptrdiff_t>(
      std::clamp(kInnerWork / 4 / static_cast<double>(nt), 8.0, 128.0));
  for (auto [d, c] : found) {
    if (out.size() >= kInnerBalls || asks <= 0) break;
    if (covered(c)) continue;
    --asks;
    if (!inside(mesh, c)) continue;
    // Climb away from the surface: the ball grows towards the medial axis.
    double step = 0.5 * cell.minCoeff();
    for (int round = 0; round < 10 && budget > 0; ++round) {
      bool moved = false;
      for (int axis = 0; axis < 3 && !moved; ++axis)
        for (const double sign : {1.0, -1.0}) {
          Vec3s next = c;
          next[axis] += sign * step;
          const double e = surface_distance(mesh, bounds, next);
          --budget;
          if (e > d && (step < 0.5 * d || (asks-- > 0 && inside(mesh, next)))) {
            c = next;
            d = e;
            moved = true;
            break;
          }
        }
      if (!moved) step *= 0.5;
    }
    if (covered(c)) continue;
    add(out, c, d * (1 - 1e-9) - 1e-9);
  }
  return out;
}

}  // namespace

bool closed_surface(const double* vertices, std::size_t nv, const std::int32_t* triangles,
                    std::size_t nt) {
  // Vertices matched by their coordinates: an STL's triangles repeat their corners.
  std::vector<std::uint32_t> order(nv);
  std::iota(order.begin(), order.end(), 0u);
  const auto less = [&](std::uint32_t a, std::uint32_t b) {
    return std::lexicographical_compare(vertices + 3 * a, vertices + 3 * a + 3, vertices + 3 * b,
                                        vertices + 3 * b + 3);
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<std::uint32_t> id(nv);
  for (std::size_t k = 0; k < nv; ++k)
    id[order[k]] = k > 0 && !less(order[k - 1], order[k]) ? id[order[k - 1]]
                                                          : static_cast<std::uint32_t>(k);
  std::unordered_map<std::uint64_t, std::int64_t> edges;
  for (std::size_t t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = id[static_cast<std::size_t>(triangles[3 * t + i])];
      const std::uint32_t b = id[static_cast<std::size_t>(triangles[3 * t + (i + 1) % 3])];
      if (a == b) continue;
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      edges[key] += a < b ? 1 : -1;
    }
  return nt > 0 && std::all_of(edges.begin(), edges.end(),
                               [](const auto& e) { return e.second == 0; });
}

std::vector<Ball> inner_balls(std::int32_t kind, const double* p, const double* vertices,
                              std::size_t nv, const std::int32_t* triangles, std::size_t nt) {
  switch (kind) {
    case SHAPE_SPHERE: {
      std::vector<Ball> out;
      add(out, Vec3s::Zero(), p[0]);
      return out;
    }
    case SHAPE_BOX:
      return box_inner(p);
    case SHAPE_CAPSULE:
      return axial_inner(p[0], p[1], true);
    case SHAPE_CYLINDER:
      return axial_inner(p[0], p[1], false);
    default:
      if (nt == 0 || nt > kInnerTriangles || nv > std::numeric_limits<std::uint32_t>::max() ||
          !closed_surface(vertices, nv, triangles, nt))
        return {};
      return mesh_inner(vertices, triangles, nt);
  }
}

}  // namespace cukekin::col
