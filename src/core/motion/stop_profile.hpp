// Time-optimal one-joint profiles from any state (p0, v0, a0) within the limits to rest at a
// goal, with |v| <= V, |a| <= A and |jerk| <= J on the way (J = inf: acceleration-limited).
// The compiled kernel of cukekin.retarget (the method: cukekin/motion/_profile.py's docstring).
//
// Three phases: the fastest velocity change from (v0, a0) to a peak velocity vp with the
// acceleration back to 0; a cruise at vp (only when |vp| = V); the fastest stop from (vp, 0).
// Every vp in [-V, V] whose distance equals the goal's is found (a scan, then bisection; the
// distance is not monotonic in vp), plus the stops that brake all the way (the acceleration
// never crosses 0, searched by the acceleration they rise to), and the fastest that lands wins.
#pragma once

#include <cstddef>
#include <vector>

namespace cukekin {

// A piece of a profile: the acceleration is set to a_start at its start (a jump only when
// the jerk is unlimited) and changes at `jerk` for `duration`.
struct Segment {
  double duration, a_start, jerk;
};

// The segments of the fastest profile from (v0, a0) covering `distance`, ending at rest.
// The caller checks the state is within the limits and that vmax can be kept from it.
std::vector<Segment> stop_profile(double v0, double a0, double distance, double vmax,
                                  double amax, double jmax);

// A profile from (v0, a0) covering `distance` that ends at rest after `duration` [s] (the
// joints of a retarget start and stop together, Ruckig's time synchronisation): the three
// phases with a cruise at a lower peak velocity. The fastest profile where it is not shorter
// than `duration`, or where no peak velocity gives that duration.
// `fastest` is that joint's stop_profile (the caller has it: it sets the duration).
std::vector<Segment> timed_profile(double v0, double a0, double distance, double vmax,
                                   double amax, double jmax, double duration,
                                   const std::vector<Segment>& fastest);

// Duration of a profile [s].
double profile_duration(const std::vector<Segment>& segments);

// Samples at t_i = i * period, i < n, into p, v, a (element i at index i * stride); at rest on
// goal from the profile's end.
void sample_profile(double p0, double v0, double a0, const std::vector<Segment>& segments,
                    double goal, double period, std::size_t n, std::size_t stride, double* p,
                    double* v, double* a);

}  // namespace cukekin
