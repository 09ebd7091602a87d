// The compiled reference loop of benchmarks/bench_ik.py: the paper's branch of the
// closed form (the same formulas as src/core/ik/closed_form.hpp), no statuses, no
// limits, no branch choice, compiled for this machine only (-O3 -march=native
// -ffast-math: glibc's vector atan2 from libmvec) and split over the cores.
// Each pass writes q into fresh memory, as a library call that returns a new array
// must (the page faults of first touch included); the targets are read in place.
// Not part of the package: the benchmark builds it into a temporary directory.
//
// Usage: ik_loop TARGETS_FILE N REPEAT  (N x 3 float64 rows) -> prints the median
// seconds per pass over all rows.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

static void solve(const double* t, double* q, std::size_t lo, std::size_t hi) {
  const double l1 = 0.270, l2 = 0.2846, l3 = 0.433, l4 = 0.1676;
  const double k0 = l2 * l2 + l3 * l3, full2 = (l2 + l3) * (l2 + l3), fold2 = (l2 - l3) * (l2 - l3);
  const double ab = l2 * l2 - l3 * l3;
#pragma omp simd
  for (std::size_t i = lo; i < hi; ++i) {
    const double x = t[3 * i], y = t[3 * i + 1], z = t[3 * i + 2];
    const double u = std::sqrt(x * x + y * y) - l4, w = z - l1;
    const double rho2 = u * u + w * w;
    // Clamped like the kernel's, so no lane holds a NaN (which would send glibc's
    // vector atan2 to its scalar fallback and slow the reference on unreachable rows).
    const double b = -std::sqrt(std::max(0.0, (full2 - rho2) * (rho2 - fold2)));
    const double a = rho2 + ab;
    const double t2 = std::atan2(w * a - u * b, u * a + w * b);
    const double t3 = std::atan2(b, rho2 - k0);
    q[4 * i] = std::atan2(y, x);
    q[4 * i + 1] = t2;
    q[4 * i + 2] = t3;
    q[4 * i + 3] = -(t2 + t3);
  }
}

int main(int argc, char** argv) {
  if (argc != 4) return 2;
  const std::size_t n = std::strtoull(argv[2], nullptr, 10);
  const int repeat = std::atoi(argv[3]);
  std::vector<double> t(3 * n);
  std::FILE* f = std::fopen(argv[1], "rb");
  if (!f || std::fread(t.data(), sizeof(double), 3 * n, f) != 3 * n) return 3;
  std::fclose(f);
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  std::vector<double> times;
  for (int r = 0; r < repeat; ++r) {
    const auto start = std::chrono::steady_clock::now();
    std::unique_ptr<double[]> q(new double[4 * n]);  // uninitialised, like numpy.empty
    std::vector<std::thread> threads;
    const std::size_t step = (n + cores - 1) / cores;
    for (std::size_t k = 1; k < cores; ++k) {
      const std::size_t lo = std::min(n, k * step), hi = std::min(n, lo + step);
      threads.emplace_back([&, lo, hi] { solve(t.data(), q.get(), lo, hi); });
    }
    solve(t.data(), q.get(), 0, std::min(n, step));
    for (auto& th : threads) th.join();
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(times.begin(), times.end());
  std::printf("%.9g\n", times[times.size() / 2]);
  return 0;
}
