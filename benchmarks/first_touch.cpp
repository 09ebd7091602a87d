// Where a 1e6-row batch Jacobian's time goes, below Python: the cucumber kernel against the
// first touch of its output (docs/performance.md, "Issue 32, the prefetch pass").
//
//   g++ -std=c++17 -O3 -ffp-contract=off -fno-math-errno -Isrc/core benchmarks/first_touch.cpp
//       src/core/kinematics/cucumber.cpp -o /tmp/first_touch -lpthread   (one line)
//   /tmp/first_touch CASE [REPS]          # e.g. fresh2 30; SLEEP=3000 for 3 s idle before each
//
// (another checkout's kernel: its -I.../src/core and .../cucumber.cpp with this file.)
// Prints, over REPS calls after two untimed ones: the median and least wall time, the mean
// user and system CPU time (getrusage, every thread) [ms] and the page faults per call.
// The output is a fresh 2 MB aligned, huge-page eligible mapping (as model/_rows.py's
// output_array makes it), unmapped after each call, or one written before ("warm").
// Cases (a trailing digit: the threads, through CUKEKIN_NUM_THREADS and parallel_for):
//   fill            ordinary stores of 1.0 into a fresh output (the fill's floor)
//   refill          the same into the warm output (no faults)
//   zero / zero2    one store per 4 kB of a fresh output, on 1 / 2 threads: the faults alone
//   warmN           the kernel into the warm output, streamed (as stream_into decides)
//   freshN          the kernel into a fresh output, ordinary stores (as the public call)
//   pagesN          freshN with one chunk of rows per 2 MB of output, handed out in order
//   aheadN          freshN with the output's huge pages populated (MADV_POPULATE_WRITE)
//                   LEAD (default 4) pages ahead of the rows handed out, by one thread at a time
//   l2 / l1         the kernel into a 4096-row (L2) / 512-row (L1, q reused) output, in
//                   turn over all rows: its arithmetic, with and without q's reads from memory
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "common/parallel.hpp"
#include "common/stream.hpp"
#include "kinematics/cucumber.hpp"

#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23
#endif

using namespace cukekin;

namespace {

constexpr std::size_t kRows = 1000000, kWidth = 24, kCount = kRows * kWidth;
constexpr std::size_t kBytes = kCount * 8, kHuge = std::size_t{2} << 20;
const CucumberGeometry kArm{0.3, 0.4, 0.35, 0.1};
std::vector<double> q;
std::size_t lead = 4;

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Mapping {
  void* base;
  double* out;
};

Mapping fresh() {
  void* p = mmap(nullptr, kBytes + 2 * kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS,
                 -1, 0);
  if (p == MAP_FAILED) std::abort();
  madvise(p, kBytes + 2 * kHuge, MADV_HUGEPAGE);
  const auto at = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  return {p, reinterpret_cast<double*>(at)};
}

void release(const Mapping& m) { munmap(m.base, kBytes + 2 * kHuge); }

void threads(std::size_t n) { setenv("CUKEKIN_NUM_THREADS", std::to_string(n).c_str(), 1); }

void kernel(double* out, std::size_t n, bool stream) {
  threads(n);
  parallel_for(kRows, 8192, [&](std::size_t lo, std::size_t hi) {
    cucumber_jacobian(kArm, q.data() + 4 * lo, hi - lo, out + kWidth * lo, stream);
  });
}

void by_pages(double* out, std::size_t n) {
  std::atomic<std::size_t> next{0};
  const std::size_t pages = (kBytes + kHuge - 1) / kHuge;
  const auto work = [&] {
    for (std::size_t p; (p = next.fetch_add(1)) < pages;) {
      const std::size_t lo = (p * kHuge / 8 + kWidth - 1) / kWidth;
      const std::size_t hi = std::min(kRows, ((p + 1) * kHuge / 8 + kWidth - 1) / kWidth);
      cucumber_jacobian(kArm, q.data() + 4 * lo, hi - lo, out + kWidth * lo, false);
    }
  };
  std::vector<std::thread> others;
  for (std::size_t k = 1; k < n; ++k) others.emplace_back(work);
  work();
  for (auto& t : others) t.join();
}

void ahead(double* out, std::size_t n) {
  threads(n);
  std::atomic<std::size_t> touched{0};
  std::atomic<bool> busy{false};
  char* base = reinterpret_cast<char*>(out);
  parallel_for(kRows, 8192, [&](std::size_t lo, std::size_t hi) {
    const std::size_t want = std::min(kBytes, ((hi * kWidth * 8 + kHuge - 1) / kHuge + lead) * kHuge);
    if (touched.load() < want && !busy.exchange(true)) {
      for (std::size_t t = touched.load(); t < want; t += kHuge) {
        madvise(base + t, std::min(kHuge, kBytes - t), MADV_POPULATE_WRITE);
        touched.store(t + kHuge);
      }
      busy.store(false);
    }
    cucumber_jacobian(kArm, q.data() + 4 * lo, hi - lo, out + kWidth * lo, false);
  });
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CASE [REPS] (the cases: this file's header)\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1];
  const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 30;
  if (const char* env = std::getenv("LEAD")) lead = static_cast<std::size_t>(std::atoi(env));
  const int idle_ms = std::getenv("SLEEP") ? std::atoi(std::getenv("SLEEP")) : 0;
  q.resize(4 * kRows);
  std::srand(1);
  for (double& x : q) x = (std::rand() / double(RAND_MAX) - 0.5) * 3.0;
  const Mapping warm = fresh();
  std::memset(warm.out, 0, kBytes);
  const bool counted = mode != "l1" && mode != "l2" && mode.size() > 1 &&
                       std::isdigit(static_cast<unsigned char>(mode.back()));
  const std::size_t n = counted ? static_cast<std::size_t>(mode.back() - '0') : 1;
  const std::string name = counted ? mode.substr(0, mode.size() - 1) : mode;
  std::vector<double> wall, user, sys;
  long faults = 0;
  for (int r = 0; r < reps + 2; ++r) {
    if (idle_ms > 0) usleep(static_cast<useconds_t>(idle_ms) * 1000);
    rusage a, b;
    getrusage(RUSAGE_SELF, &a);
    const double t0 = now();
    if (name == "fill") {
      const Mapping m = fresh();
      std::fill(m.out, m.out + kCount, 1.0);
      release(m);
    } else if (name == "refill") {
      std::fill(warm.out, warm.out + kCount, 1.0);
    } else if (name == "zero") {
      const Mapping m = fresh();
      threads(n);
      parallel_for(kCount / 512, 1, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t i = lo; i < hi; ++i) m.out[512 * i] = 0.0;
      });
      release(m);
    } else if (name == "warm") {
      kernel(warm.out, n, stream_into(warm.out, kCount));
    } else if (name == "fresh" || name == "pages" || name == "ahead") {
      const Mapping m = fresh();
      if (name == "fresh") kernel(m.out, n, false);
      if (name == "pages") by_pages(m.out, n);
      if (name == "ahead") ahead(m.out, n);
      release(m);
    } else if (name == "l2" || name == "l1") {
      const std::size_t step = name == "l2" ? 4096 : 512;
      for (std::size_t lo = 0; lo < kRows; lo += step)
        cucumber_jacobian(kArm, q.data() + (name == "l2" ? 4 * lo : 0),
                          std::min(step, kRows - lo), warm.out, false);
    } else {
      std::fprintf(stderr, "unknown case %s\n", mode.c_str());
      return 2;
    }
    const double t1 = now();
    getrusage(RUSAGE_SELF, &b);
    if (r < 2) continue;
    wall.push_back(t1 - t0);
    user.push_back((b.ru_utime.tv_sec - a.ru_utime.tv_sec) + 1e-6 * (b.ru_utime.tv_usec - a.ru_utime.tv_usec));
    sys.push_back((b.ru_stime.tv_sec - a.ru_stime.tv_sec) + 1e-6 * (b.ru_stime.tv_usec - a.ru_stime.tv_usec));
    faults += b.ru_minflt - a.ru_minflt;
  }
  std::vector<double> sorted = wall;
  std::sort(sorted.begin(), sorted.end());
  double u = 0, s = 0;
  for (std::size_t i = 0; i < user.size(); ++i) u += user[i], s += sys[i];
  std::printf("%-8s wall %7.2f min %7.2f  user %6.2f sys %6.2f faults %ld\n", mode.c_str(),
              1e3 * sorted[sorted.size() / 2], 1e3 * sorted.front(), 1e3 * u / reps, 1e3 * s / reps,
              faults / reps);
  release(warm);
  return 0;
}
