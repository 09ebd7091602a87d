// What a thread costs on this machine: std::thread create + join, and a condition-variable
// wake of a thread that waits (a pool's), 5000 times each; CPU and wall microseconds each.
// Build and run: g++ -O2 -pthread benchmarks/thread_start.cpp -o /tmp/thread_start && /tmp/thread_start
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <thread>

static double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

int main() {
  constexpr int kCalls = 5000;
  std::atomic<int> touched{0};
  double c0 = cpu_seconds();
  auto w0 = std::chrono::steady_clock::now();
  for (int i = 0; i < kCalls; ++i) {
    std::thread t([&touched] { touched.fetch_add(1); });
    t.join();
  }
  double c1 = cpu_seconds();
  auto w1 = std::chrono::steady_clock::now();
  std::printf("create + join: CPU %.1f us, wall %.1f us\n", 1e6 * (c1 - c0) / kCalls,
              std::chrono::duration<double, std::micro>(w1 - w0).count() / kCalls);
  std::mutex mutex;
  std::condition_variable wake;
  int asked = 0, done = 0;
  bool stop = false;
  std::thread waiter([&] {
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      wake.wait(lock, [&] { return stop || asked != done; });
      if (stop) return;
      done = asked;
      wake.notify_all();
    }
  });
  c0 = cpu_seconds();
  w0 = std::chrono::steady_clock::now();
  for (int i = 1; i <= kCalls; ++i) {
    std::unique_lock<std::mutex> lock(mutex);
    asked = i;
    wake.notify_all();
    wake.wait(lock, [&] { return done == i; });
  }
  c1 = cpu_seconds();
  w1 = std::chrono::steady_clock::now();
  std::printf("wake a waiting thread: CPU %.1f us, wall %.1f us\n", 1e6 * (c1 - c0) / kCalls,
              std::chrono::duration<double, std::micro>(w1 - w0).count() / kCalls);
  {
    const std::lock_guard<std::mutex> lock(mutex);
    stop = true;
  }
  wake.notify_all();
  waiter.join();
  return touched.load() == kCalls ? 0 : 1;
}
