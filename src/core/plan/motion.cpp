// Straight motions proven free piece by piece, the likeliest collision first (motion.hpp).
#include "plan/motion.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

namespace cukekin::plan {

Motion::Motion(const Problem& problem, Clock::time_point deadline, std::size_t threads,
               Cancel* cancel)
    : p_(problem), deadline_(deadline), threads_(std::max<std::size_t>(1, threads)),
      cancel_(cancel) {
  width_ = p_.checker->arm_count() + p_.checker->pair_count();
  bound_.assign(width_, 0.0);
  delta_.assign(p_.n, 0.0);
  main_.q.assign(p_.n, 0.0);
  main_.extra.assign(width_, 0.0);
  main_.rows.assign(kBatch * p_.n, 0.0);
  main_.extras.assign(kBatch * width_, 0.0);
}

std::ptrdiff_t Motion::batch(Scratch& s, const double* a, const double* delta,
                             const std::size_t* pieces, std::size_t m, double width) {
  if (Clock::now() > deadline_ || cancel_requested(cancel_)) return -1;
  const double half = 0.5 * width;
  for (std::size_t r = 0; r < m; ++r) {
    // The middle exactly as piece() and test() compute it: replay() gets the same rows.
    const double t = static_cast<double>(pieces[r]) * width + 0.5 * width;
    double* q = &s.rows[r * p_.n];
    for (std::size_t i = 0; i < p_.n; ++i) q[i] = a[i] + t * delta[i];
    double* extra = &s.extras[r * width_];
    for (std::size_t j = 0; j < width_; ++j) extra[j] = bound_[j] * half + kGJKSlack;
  }
  const std::size_t first =
      p_.checker->first_not_free(s.rows.data(), m, p_.margin, p_.self, s.extras.data());
  s.checks += std::min(first + 1, m);  // the rows after the first not free are not checked
  if (first < m) std::copy_n(&s.rows[first * p_.n], p_.n, s.q.begin());
  return static_cast<std::ptrdiff_t>(first);
}

int Motion::test(Scratch& s, const double* a, const double* delta, double t, double half,
                 bool plain) {
  if (Clock::now() > deadline_ || cancel_requested(cancel_)) return -1;
  for (std::size_t i = 0; i < p_.n; ++i) s.q[i] = a[i] + t * delta[i];
  const double* q = s.q.data();
  ++s.checks;
  if (plain) return p_.checker->free_one(q, p_.margin, p_.self) ? 1 : 0;
  for (std::size_t j = 0; j < width_; ++j) s.extra[j] = bound_[j] * half + kGJKSlack;
  return p_.checker->free_one(q, p_.margin, p_.self, s.extra.data()) ? 1 : 0;
}

Verdict Motion::piece(Scratch& s, const double* a, const double* delta, double t0, double width,
                      int level, int refine) {
  const double middle = t0 + 0.5 * width;
  const int swept = test(s, a, delta, middle, 0.5 * width, false);
  if (swept < 0) return Verdict::out_of_time;
  if (swept == 1) return Verdict::free;
  return unproven(s, a, delta, t0, width, level, refine);
}

Verdict Motion::unproven(Scratch& s, const double* a, const double* delta, double t0,
                         double width, int level, int refine) {
  const double middle = t0 + 0.5 * width;
  // Not proven: a collision at the middle itself ends the motion, else its two halves.
  const int at = test(s, a, delta, middle, 0.0, true);
  if (at < 0) return Verdict::out_of_time;
  if (at == 0) return Verdict::blocked;
  // Near a tight end of the motion (within kNear of its own widths), every level; else
  // kShallow.
  constexpr double kFar = std::numeric_limits<double>::infinity();
  const double gap = std::min((tight_ & kStart) != 0 ? t0 : kFar,
                              (tight_ & kEnd) != 0 ? 1.0 - (t0 + width) : kFar) /
                     width;
  if (level >= (gap <= kNear ? refine : std::min(refine, kShallow))) return Verdict::unproven;
  const double half = 0.5 * width;
  const Verdict v = piece(s, a, delta, t0, half, level + 1, refine);
  if (v != Verdict::free) return v;
  return piece(s, a, delta, middle, half, level + 1, refine);
}

bool Motion::at_margin(const double* q) {
  ++checks_;
  return p_.checker->free_one(q, p_.margin, p_.self);
}

std::ptrdiff_t Motion::first_colliding(const double* q, std::size_t m) {
  const std::size_t n = p_.n;
  for (std::size_t k = 0; k < m; k += kBatch) {
    if (Clock::now() > deadline_ || cancel_requested(cancel_)) return -1;
    const std::size_t rows = std::min(kBatch, m - k);
    const std::size_t first =
        p_.checker->first_not_free(q + k * n, rows, p_.margin, p_.self, nullptr);
    checks_ += std::min(first + 1, rows);
    if (first < rows) {
      std::copy_n(q + (k + first) * n, n, main_.q.begin());
      refuse(main_);
      return static_cast<std::ptrdiff_t>(k + first);
    }
  }
  return static_cast<std::ptrdiff_t>(m);
}

void Motion::refuse(const Scratch& s) {
  if (refused_.size() == 64) refused_.erase(refused_.begin());
  refused_.push_back(s.q);
}

std::size_t Motion::cut(const double* a, const double* b) {
  double most = 0;
  for (std::size_t i = 0; i < p_.n; ++i) delta_[i] = b[i] - a[i];
  for (std::size_t j = 0; j < width_; ++j) {
    const double* w = p_.weights + j * p_.n;
    double sum = 0;
    for (std::size_t i = 0; i < p_.n; ++i) sum += w[i] * std::abs(delta_[i]);
    bound_[j] = sum;
    most = std::max(most, sum);
  }
  const double wanted = std::ceil(most / (2.0 * kSlack));
  // A motion of a joint value's size (1e6 rad, checked by the Python layer) stays countable.
  return static_cast<std::size_t>(std::clamp(wanted, 1.0, 1e9));
}

Verdict Motion::prefix(const double* a, const double* b, double& proven, int tight) {
  tight_ = tight;
  const std::size_t count = cut(a, b);
  const double width = 1.0 / static_cast<double>(count);
  const std::size_t before = main_.checks;
  proven = 0.0;
  Verdict verdict = Verdict::free;
  std::size_t pieces[kBatch];
  for (std::size_t k = 0; k < count;) {
    const std::size_t m = std::min(kBatch, count - k);
    for (std::size_t r = 0; r < m; ++r) pieces[r] = k + r;
    const std::ptrdiff_t first = batch(main_, a, delta_.data(), pieces, m, width);
    if (first < 0) {
      verdict = Verdict::out_of_time;
      break;
    }
    k += static_cast<std::size_t>(first);  // the pieces before it are proven
    proven = k == count ? 1.0 : static_cast<double>(k) * width;
    if (k == count || static_cast<std::size_t>(first) == m) continue;
    verdict = unproven(main_, a, delta_.data(), static_cast<double>(k) * width, width, 0,
                       kRefine);
    if (verdict != Verdict::free) break;
    ++k;
    proven = k == count ? 1.0 : static_cast<double>(k) * width;
  }
  tight_ = kStart | kEnd;
  checks_ += main_.checks - before;
  if (verdict == Verdict::blocked || verdict == Verdict::unproven) refuse(main_);
  return verdict;
}

Verdict Motion::replay(const double* a, const double* b, double upto) {
  const std::size_t count = cut(a, b);
  const double width = 1.0 / static_cast<double>(count);
  // The piece that holds upto (prefix placed the nodes strictly inside its proven pieces).
  const auto last = static_cast<std::size_t>(
      std::min(static_cast<double>(count - 1), std::floor(upto * static_cast<double>(count))));
  const std::size_t before = main_.checks;
  Verdict verdict = Verdict::free;
  std::size_t pieces[kBatch];
  for (std::size_t k = 0; k <= last && verdict == Verdict::free;) {
    const std::size_t m = std::min(kBatch, last + 1 - k);
    for (std::size_t r = 0; r < m; ++r) pieces[r] = k + r;
    const std::ptrdiff_t first = batch(main_, a, delta_.data(), pieces, m, width);
    if (first < 0) {
      verdict = Verdict::out_of_time;
      break;
    }
    k += static_cast<std::size_t>(first);
    if (static_cast<std::size_t>(first) == m) continue;
    verdict = unproven(main_, a, delta_.data(), static_cast<double>(k) * width, width, 0,
                       kRefine);
    ++k;
  }
  checks_ += main_.checks - before;
  if (verdict == Verdict::blocked || verdict == Verdict::unproven) refuse(main_);
  return verdict;
}

Verdict Motion::check(const double* a, const double* b, int refine, bool serial) {
  const std::size_t count = cut(a, b);
  const double width = 1.0 / static_cast<double>(count);
  int bits = 0;
  while ((std::size_t{1} << bits) < count) ++bits;
  const std::size_t size = std::size_t{1} << bits;
  // The k-th piece of the raked order is the bit reversal of k (k = size: piece 0, last),
  // computed as it goes: a motion of many pieces needs no list of them.
  const auto reversed = [bits, size](std::size_t k) {
    const std::size_t key = k & (size - 1);
    std::size_t r = 0;
    for (int i = 0; i < bits; ++i) r |= ((key >> i) & 1U) << (bits - 1 - i);
    return r;
  };
  if (count < kParallelPieces || threads_ <= 1 || serial) {
    const std::size_t before = main_.checks;
    // The raked order kBatch pieces at a time; a piece not proven is refined alone and
    // the batch goes on after it.
    std::size_t pending[kBatch];
    std::size_t m = 0;
    std::size_t k = 1;
    for (;;) {
      for (; m < kBatch && k <= size; ++k) {
        const std::size_t r = reversed(k);
        if (r < count) pending[m++] = r;
      }
      if (m == 0) break;
      const std::ptrdiff_t first = batch(main_, a, delta_.data(), pending, m, width);
      Verdict v = Verdict::free;
      std::size_t done = m;
      if (first < 0) {
        v = Verdict::out_of_time;
      } else if (static_cast<std::size_t>(first) < m) {
        const std::size_t r = pending[first];
        v = unproven(main_, a, delta_.data(), static_cast<double>(r) * width, width, 0, refine);
        failed_at_ = static_cast<double>(r) * width;
        done = static_cast<std::size_t>(first) + 1;
      }
      if (v != Verdict::free) {
        checks_ += main_.checks - before;
        if (v != Verdict::out_of_time) refuse(main_);
        return v;
      }
      std::copy(pending + done, pending + m, pending);
      m -= done;
    }
    checks_ += main_.checks - before;
    return Verdict::free;
  }
  // Many pieces: the threads take the raked order in turn, and stop at the first failure
  // any of them finds (the verdict is the same; only which failure is kept may differ).
  const std::size_t workers = std::min(threads_, count / (kParallelPieces / 4));
  std::atomic<int> failed{static_cast<int>(Verdict::free)};
  std::atomic<std::size_t> failer{0};  // the thread whose failure is kept
  std::vector<Scratch> scratch(workers, main_);
  for (auto& s : scratch) s.checks = 0;
  const auto work = [&](std::size_t t) {
    Scratch& s = scratch[t];
    for (std::size_t k = 1 + t; k <= size; k += workers) {
      const std::size_t r = reversed(k);
      if (r >= count) continue;
      if (failed.load(std::memory_order_relaxed) != static_cast<int>(Verdict::free)) return;
      const Verdict v = piece(s, a, delta_.data(), r * width, width, 0, refine);
      if (v != Verdict::free) {
        s.failed_at = static_cast<double>(r) * width;
        int expected = static_cast<int>(Verdict::free);
        if (failed.compare_exchange_strong(expected, static_cast<int>(v))) failer.store(t);
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < workers; ++t) {
    try {
      pool.emplace_back(work, t);
    } catch (...) {  // no thread to be had: this one takes the rest below
      break;
    }
  }
  // The caller's thread: its own share, then the shares of the threads that did not start.
  for (std::size_t t = 0; t < workers; ++t)
    if (t == 0 || t > pool.size()) work(t);
  for (auto& thread : pool) thread.join();
  for (const auto& s : scratch) checks_ += s.checks;
  const auto verdict = static_cast<Verdict>(failed.load());
  if (verdict != Verdict::free) failed_at_ = scratch[failer.load()].failed_at;
  if (verdict == Verdict::blocked || verdict == Verdict::unproven) refuse(scratch[failer.load()]);
  return verdict;
}

}  // namespace cukekin::plan
