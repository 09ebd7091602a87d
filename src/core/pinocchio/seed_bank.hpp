// The numerical IK's seed bank: configurations sampled inside the limits, with their tool
// poses, searched for the ones whose poses lie nearest a target (private to pinocchio/).
//
// A start from the configuration whose pose is near the target converges in fewer
// iterations than one from the neutral configuration, and fails less often: on the UR5 and
// the Panda the mean iterations a target fell by about half (docs/performance.md). The
// bank is built once per (Robot, frame, size, seed) by Robot::seed_bank (arm.cpp) and then
// only read: threads share it, and a target's starts are a function of the bank and the
// target alone.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

namespace cukekin::pin {

// How far a bank pose is from a target: the IK's own weights, normalised by the largest,
// d = sum_i wp_i (dp_i / L)^2 + sum_k c_k |R_goal e_k - R e_k|^2 with L the bank's
// reach (its positions' largest distance from their mean) and c_k the column weights
// whose sum over the columns that a rotation about tool axis j moves is w_j / 8
// (c_k = max(0, (w_x + w_y + w_z) / 2 - w_k) / 8: a masked axis leaves its column free).
// The 1/8 ranks position before orientation: on the UR5 and the Panda a start near the
// target's position converged more often than one near its orientation.
struct BankMetric {
  std::array<double, 3> position{};  // wp_i / L^2
  std::array<double, 3> column{};    // c_k
  bool grid = false;                 // every position weight > 0: the grid may prune
};

struct SeedBank {
  std::size_t size = 0, nq = 0;
  std::vector<double> q;     // size x nq, sorted by grid cell
  std::vector<double> pose;  // size x 12: the position [m], then the rotation's columns
  double inv_reach2 = 1.0;   // 1 / L^2
  // A grid over the positions (about kPerCell entries a cell of the bounding box, at most
  // kMostCellsPerEntry cells an entry): the search looks at the cells around the target's.
  // The positions of random configurations crowd the middle of the workspace, where most
  // targets are too: there a cell holds several times the mean, so a 3x3x3 cube of cells
  // holds about 70 entries on the UR5 (1-2 us a search of 4 or 16 entries).
  std::array<double, 3> lo{};
  double inv_cell = 0.0;
  std::array<std::int64_t, 3> dims{1, 1, 1};
  std::vector<std::int32_t> cell_start;  // cells + 1: the entries of cell c are [start[c], start[c + 1])
  static constexpr double kPerCell = 0.25;
  static constexpr std::int64_t kMostCellsPerEntry = 4;  // the grid never outweighs the bank

  std::size_t bytes() const {
    return sizeof(double) * (q.size() + pose.size()) + sizeof(std::int32_t) * cell_start.size();
  }

  // The bank of `size` configurations q (size x nq) and their poses (size x 16, row-major
  // 4x4 each), which it sorts by grid cell.
  static SeedBank make(const std::vector<double>& q, const std::vector<double>& poses, std::size_t size,
                       std::size_t nq) {
    SeedBank bank;
    bank.size = size;
    bank.nq = nq;
    if (size == 0) return bank;
    std::array<double, 3> hi{};
    std::array<double, 3> mean{};
    for (int a = 0; a < 3; ++a) {
      bank.lo[a] = std::numeric_limits<double>::infinity();
      hi[a] = -bank.lo[a];
    }
    for (std::size_t i = 0; i < size; ++i)
      for (int a = 0; a < 3; ++a) {
        const double v = poses[16 * i + 4 * a + 3];
        bank.lo[a] = std::min(bank.lo[a], v);
        hi[a] = std::max(hi[a], v);
        mean[a] += v / static_cast<double>(size);
      }
    double reach2 = 0.0;
    for (std::size_t i = 0; i < size; ++i) {
      double r2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double d = poses[16 * i + 4 * a + 3] - mean[a];
        r2 += d * d;
      }
      reach2 = std::max(reach2, r2);
    }
    // A bank of one pose, or of poses that do not move (a tool on the base): any reach.
    bank.inv_reach2 = reach2 > 0.0 && std::isfinite(reach2) ? 1.0 / reach2 : 1.0;
    double widest = 0.0;
    for (int a = 0; a < 3; ++a) widest = std::max(widest, hi[a] - bank.lo[a]);
    if (widest > 0.0 && std::isfinite(widest)) {
      // A flat workspace (a planar arm) is given a thickness, so its cells are not empty slivers.
      double volume = 1.0;
      for (int a = 0; a < 3; ++a) volume *= std::max(hi[a] - bank.lo[a], 1e-3 * widest);
      double cell = std::cbrt(volume * kPerCell / static_cast<double>(size));
      for (;;) {
        std::int64_t cells = 1;
        for (int a = 0; a < 3; ++a) {
          bank.dims[a] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil((hi[a] - bank.lo[a]) / cell)));
          cells *= bank.dims[a];
        }
        if (cells <= kMostCellsPerEntry * static_cast<std::int64_t>(size) + 1) break;
        cell *= 1.25;
      }
      bank.inv_cell = 1.0 / cell;
    }
    const std::size_t cells = static_cast<std::size_t>(bank.dims[0] * bank.dims[1] * bank.dims[2]);
    std::vector<std::int32_t> cell_of(size);
    for (std::size_t i = 0; i < size; ++i)
      cell_of[i] = static_cast<std::int32_t>(bank.cell(&poses[16 * i + 3], 4));
    std::vector<std::int32_t> order(size);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
      return cell_of[static_cast<std::size_t>(a)] < cell_of[static_cast<std::size_t>(b)];
    });
    bank.cell_start.assign(cells + 1, 0);
    for (std::size_t i = 0; i < size; ++i) ++bank.cell_start[static_cast<std::size_t>(cell_of[i]) + 1];
    for (std::size_t c = 0; c < cells; ++c) bank.cell_start[c + 1] += bank.cell_start[c];
    bank.q.resize(size * nq);
    bank.pose.resize(size * 12);
    for (std::size_t j = 0; j < size; ++j) {
      const auto i = static_cast<std::size_t>(order[j]);
      std::copy(&q[i * nq], &q[i * nq] + nq, &bank.q[j * nq]);
      double* out = &bank.pose[12 * j];
      for (int a = 0; a < 3; ++a) out[a] = poses[16 * i + 4 * a + 3];
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) out[3 + 3 * c + r] = poses[16 * i + 4 * r + c];
    }
    return bank;
  }

  // The cell of a position whose x, y, z are p[0], p[stride], p[2 stride] (clamped into the
  // grid: a target beyond the bank's box searches from its nearest face).
  std::int64_t cell(const double* p, std::size_t stride) const {
    std::int64_t index = 0;
    for (int a = 0; a < 3; ++a) index = index * dims[a] + axis_cell(a, p[stride * static_cast<std::size_t>(a)]);
    return index;
  }

  std::int64_t axis_cell(int a, double v) const {
    const double x = (v - lo[a]) * inv_cell;
    if (!(x > 0.0)) return 0;  // NaN too (the IK never asks with one)
    return std::min<std::int64_t>(dims[a] - 1, static_cast<std::int64_t>(std::min(x, 1e15)));
  }

  // Up to k (<= kMostPicks) entries nearest the target (position p [m], rotation r
  // row-major 3x3 or nullptr for a position target) under metric m, nearest first (ties by
  // entry), into picks; returns how many (min(k, size)). With m.grid, the candidates are
  // the entries of the cells within a cube around p's cell, widened until it holds k
  // : the nearest among those.
  static constexpr int kMostPicks = 64;
  int nearest(const double* p, const double* r, const BankMetric& m, int k, std::int32_t* picks) const {
    k = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(std::max(k, 0)), size));
    k = std::min(k, kMostPicks);
    if (k == 0) return 0;
    std::array<double, kMostPicks> best_d;
    int count = 0;
    const auto consider = [&](std::int32_t e) {
      const double* b = &pose[12 * static_cast<std::size_t>(e)];
      double d = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double dp = p[a] - b[a];
        d += m.position[static_cast<std::size_t>(a)] * dp * dp;
      }
      if (count == k && !(d < best_d[static_cast<std::size_t>(k - 1)])) return;
      if (r != nullptr)
        for (int c = 0; c < 3; ++c) {
          double s = 0.0;
          for (int row = 0; row < 3; ++row) {
            const double dr = r[3 * row + c] - b[3 + 3 * c + row];
            s += dr * dr;
          }
          d += m.column[static_cast<std::size_t>(c)] * s;
        }
      // Insertion into the sorted k best, by (d, entry): the same picks in any visiting order.
      int at = count < k ? count : k - 1;
      if (count == k && !(d < best_d[static_cast<std::size_t>(at)] ||
                          (d == best_d[static_cast<std::size_t>(at)] && e < picks[at])))
        return;
      while (at > 0 && (d < best_d[static_cast<std::size_t>(at - 1)] ||
                        (d == best_d[static_cast<std::size_t>(at - 1)] && e < picks[at - 1]))) {
        best_d[static_cast<std::size_t>(at)] = best_d[static_cast<std::size_t>(at - 1)];
        picks[at] = picks[at - 1];
        --at;
      }
      best_d[static_cast<std::size_t>(at)] = d;
      picks[at] = e;
      if (count < k) ++count;
    };
    if (!m.grid || inv_cell == 0.0) {
      for (std::size_t e = 0; e < size; ++e) consider(static_cast<std::int32_t>(e));
      return count;
    }
    std::array<std::int64_t, 3> centre{};
    for (int a = 0; a < 3; ++a) centre[static_cast<std::size_t>(a)] = axis_cell(a, p[a]);
    for (std::int64_t radius = 1;; radius *= 2) {
      std::array<std::int64_t, 3> from{}, to{};
      bool whole = true;
      std::size_t held = 0;
      for (int a = 0; a < 3; ++a) {
        const auto s = static_cast<std::size_t>(a);
        from[s] = std::max<std::int64_t>(0, centre[s] - radius);
        to[s] = std::min<std::int64_t>(dims[s] - 1, centre[s] + radius);
        whole = whole && from[s] == 0 && to[s] == dims[s] - 1;
      }
      for (std::int64_t x = from[0]; x <= to[0]; ++x)
        for (std::int64_t y = from[1]; y <= to[1]; ++y) {
          const std::int64_t row = (x * dims[1] + y) * dims[2];
          held += static_cast<std::size_t>(cell_start[static_cast<std::size_t>(row + to[2]) + 1] -
                                           cell_start[static_cast<std::size_t>(row + from[2])]);
        }
      if (held < static_cast<std::size_t>(k) && !whole) continue;
      count = 0;
      for (std::int64_t x = from[0]; x <= to[0]; ++x)
        for (std::int64_t y = from[1]; y <= to[1]; ++y) {
          const std::int64_t row = (x * dims[1] + y) * dims[2];
          const std::int32_t end = cell_start[static_cast<std::size_t>(row + to[2]) + 1];
          for (std::int32_t e = cell_start[static_cast<std::size_t>(row + from[2])]; e < end; ++e) consider(e);
        }
      return count;
    }
  }
};

}  // namespace cukekin::pin
