// The bracketing search for a linear-array sensor's scan time t* (shared by
// the pushbroom models, pushbroom_model.h and
// circular_orbit_pushbroom_model.h): d1(t*) = 0 in a bracket [t_lo, t_hi]
// over which d1 changes sign, by Newton steps safeguarded by bisection.
//
//   state(t)      computes the line state at t and returns {d1(t), ∂d1/∂t};
//   finish(t)     classifies the root at t from the state last computed
//                 (kOk, or kBehind);
//   tolerance(t)  the Newton step below which t has converged (s).
//
// kNoRoot if d1 has the same sign (or is not finite) at both ends, or the
// search does not converge in 200 steps.

#ifndef UNIAT_MODELS_SCAN_TIME_SEARCH_H_
#define UNIAT_MODELS_SCAN_TIME_SEARCH_H_

#include <algorithm>
#include <cmath>
#include <utility>

#include "models/taking/line_scanner/pushbroom_model.h"  // ScanTimeStatus

namespace uniat::models {

struct ScanTimeValue {
  double d1 = 0.0;    // d1(t)
  double d1_t = 0.0;  // ∂d1/∂t
};

template <class State, class Finish, class Tolerance>
ScanTimeStatus SearchScanTimeInBracket(double t_lo, double t_hi, State state, Finish finish,
                                       Tolerance tolerance) {
  const double g_lo = state(t_lo).d1;
  if (g_lo == 0.0) return finish(t_lo);
  const double g_hi = state(t_hi).d1;
  if (g_hi == 0.0) return finish(t_hi);
  if (!(std::isfinite(g_lo) && std::isfinite(g_hi)) || (g_lo < 0.0) == (g_hi < 0.0)) {
    return ScanTimeStatus::kNoRoot;
  }
  // Orient so that g(lo) < 0 < g(hi).
  double lo = t_lo, hi = t_hi;
  if (g_lo > 0.0) std::swap(lo, hi);
  double t = 0.5 * (lo + hi);
  for (int iter = 0; iter < 200; ++iter) {
    const ScanTimeValue v = state(t);
    const double g = v.d1;
    if (g == 0.0) return finish(t);
    if (g < 0.0) {
      lo = t;
    } else {
      hi = t;
    }
    double t_next = (v.d1_t != 0.0) ? t - g / v.d1_t : lo;
    const bool newton = (t_next > std::min(lo, hi)) && (t_next < std::max(lo, hi));
    if (!newton) t_next = 0.5 * (lo + hi);
    const double step = t - t_next;
    t = t_next;
    // A Newton step converges as the models' Newton from t = 0; bisection
    // only when the bracket has shrunk to rounding.
    const double width = std::abs(hi - lo);
    if ((newton && std::abs(step) <= tolerance(t)) ||
        width <= 4e-16 * (std::abs(lo) + std::abs(hi)) + 1e-300) {
      state(t);
      return finish(t);
    }
  }
  return ScanTimeStatus::kNoRoot;
}

}  // namespace uniat::models

#endif  // UNIAT_MODELS_SCAN_TIME_SEARCH_H_
