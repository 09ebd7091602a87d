// Straight joint-space motions proven free on the exact geometry, with early exit.
//
// A motion a -> b moves the shapes of pair j (an arm shape and the scene, or a self pair)
// toward each other by at most B_j = W_j . |b - a| (plan/planner.hpp's weights). A piece
// [t0, t0 + w] of it whose middle keeps the margin plus B_j w / 2 for every pair j keeps
// the margin throughout: every configuration of it lies within w / 2 of the middle. The
// motion is cut into pieces of about 2 slack of sweep, checked in bit-reversed order (the
// middle first, then the quarters, ...: VAMP's rake, for one configuration at a time),
// which meets a collision early; their middles go to the checker 8 at a time
// (first_not_free: the same answers as one at a time, up to the first not proven). A piece whose test fails has its middle checked at the
// margin itself (a collision: the motion is blocked, stop) and is otherwise cut in halves:
// down to kRefine levels (1/16384 of the slack) for a piece within kNear of its own widths
// of a tight end of the motion (free, but perhaps within micrometres of an obstacle, so
// that the pieces beside it must shrink with their distance to it: both ends of check()
// and replay(), the ends prefix() is told are, which the search gives only for the
// problem's ends), and down to kShallow levels elsewhere: a motion that runs beside an
// obstacle closer than a quarter of the slack is refused there (halving such a stretch to
// the end cost most of the planner's checks; the trees find another way).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "plan/planner.hpp"

namespace cukekin::plan {

using Clock = std::chrono::steady_clock;

enum class Verdict { free, blocked, unproven, out_of_time };

class Motion {
 public:
  static constexpr double kSlack = 0.04;      // [m] the coarse pieces' half sweep
  static constexpr double kGJKSlack = 1e-5;   // [m] coal's yes/no answers: GJK's tolerance
  static constexpr int kRefine = 14;          // levels of halves (1/16384 of the slack)
  static constexpr int kShallow = 2;          // levels of a piece far from both ends
  static constexpr double kNear = 4;          // [its own widths] near an end: kRefine levels
  static constexpr std::size_t kParallelPieces = 256;  // pieces worth threads
  static constexpr int kStart = 1, kEnd = 2;  // prefix()'s tight ends

  Motion(const Problem& problem, Clock::time_point deadline, std::size_t threads,
         Cancel* cancel);

  // Whether the motion a -> b (n each) is proven free; `refine`: levels of halves.
  // `serial`: on the calling thread alone, so that failed_at() is the same on every run
  // (on threads, which failure is kept may differ).
  Verdict check(const double* a, const double* b, int refine = kRefine, bool serial = false);
  // The pieces of a -> b from a, in order, up to the first not proven: `proven` is the
  // fraction of the motion proven free from a (1: all of it); the verdict of that piece.
  // `tight`: the ends (kStart, kEnd) near which a piece is halved to every level; elsewhere
  // kShallow levels (a tree node the search grew is not tight: the trees grow around it).
  Verdict prefix(const double* a, const double* b, double& proven, int tight = kStart | kEnd);
  // The pieces of a -> b that prefix() proved to cover its fractions [0, upto], proven once
  // more as prefix() proved them (the same cut, the same tests, 8 middles to a checker call,
  // both ends tight: a refinement prefix() stopped short of is never needed, and one it
  // took follows the same tests): free unless the checker's answers changed.
  Verdict replay(const double* a, const double* b, double upto);
  // The fraction of a -> b where the last check() that failed found its first piece not
  // proven (the start of that piece, in [0, 1)): what the lazy search cuts a tree's line at.
  double failed_at() const { return failed_at_; }
  // Whether the configuration q (n) keeps the margin (a check, counted; no deadline).
  bool at_margin(const double* q);
  // The rows q[0, m) (m x n) at the margin, in order, kBatch to a checker call: the index of
  // the first not free (m: all), or -1 out of time or cancelled (the lazy trees' nodes).
  std::ptrdiff_t first_colliding(const double* q, std::size_t m);
  void set_deadline(Clock::time_point deadline) { deadline_ = deadline; }
  bool stopped() { return Clock::now() > deadline_ || cancelled(); }
  bool cancelled() { return cancel_requested(cancel_); }
  std::size_t checks() const { return checks_; }
  // The configurations where motions failed (the newest last, 64 at most).
  const std::vector<std::vector<double>>& refused() const { return refused_; }

 private:
  struct Scratch {  // one thread's buffers
    std::vector<double> q, extra;
    std::vector<double> rows, extras;  // kBatch configurations and their margins
    std::size_t checks = 0;
    double failed_at = 1;  // check(): the start of the first piece not proven
  };
  static constexpr std::size_t kBatch = 8;  // pieces' middles per checker call
  // The swept tests of the pieces pieces[0, m) of width `width` (m <= kBatch), in order, in
  // one call of the checker's first_not_free (the same answers as test's, row by row): the
  // index of the first not proven (m: all), or -1 out of time or cancelled.
  std::ptrdiff_t batch(Scratch& s, const double* a, const double* delta,
                       const std::size_t* pieces, std::size_t m, double width);
  // 1: the configuration at t keeps the margin plus bound * half + GJK slack; 0: not;
  // -1: out of time or cancelled.
  int test(Scratch& s, const double* a, const double* delta, double t, double half,
           bool plain);
  // The bounds of a -> b into bound_ and delta_; the count of its pieces.
  std::size_t cut(const double* a, const double* b);
  Verdict piece(Scratch& s, const double* a, const double* delta, double t0, double width,
                int level, int refine);
  // piece() once its swept test has failed: the middle at the margin, then the halves.
  Verdict unproven(Scratch& s, const double* a, const double* delta, double t0, double width,
                   int level, int refine);
  void refuse(const Scratch& s);

  const Problem& p_;
  Clock::time_point deadline_;
  std::size_t threads_;
  Cancel* cancel_;
  std::size_t width_ = 0;  // arm_count + pair_count
  std::vector<double> bound_, delta_;
  Scratch main_;
  std::size_t checks_ = 0;
  std::vector<std::vector<double>> refused_;
  double failed_at_ = 1;
  int tight_ = kStart | kEnd;  // prefix()'s, for unproven()
};

}  // namespace cukekin::plan
