#include "universal/evaluation_choice.h"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <random>

namespace uniat::models {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// Nanoseconds per call of `f` over `points`: the fastest of `repeats` passes,
// each at least ~20 µs long (many short passes: a preempted one does not
// count).
template <class F>
double NanosecondsPerCall(const std::vector<Eigen::Vector3d>& points, int repeats, F f) {
  if (points.empty()) return 0.0;
  double best = 1e300;
  volatile double sink = 0.0;
  size_t next = 0;  // the passes go round the points
  for (int r = 0; r < std::max(1, repeats); ++r) {
    long calls = 0;
    const auto start = Clock::now();
    double elapsed = 0.0;
    do {
      for (int k = 0; k < 8; ++k) {
        Eigen::Vector2d xpk = Eigen::Vector2d::Zero();
        f(points[next], &xpk);
        sink = sink + xpk[0];
        next = next + 1 == points.size() ? 0 : next + 1;
      }
      calls += 8;
      elapsed = Seconds(start);
    } while (elapsed < 2e-5);
    best = std::min(best, 1e9 * elapsed / static_cast<double>(calls));
  }
  return best;
}

std::vector<Eigen::Vector3d> TimingPoints(const Box& box, const std::vector<Eigen::Vector3d>& points,
                                          uint32_t seed) {
  constexpr size_t kMax = 200;  // enough to time; each pass costs ~kMax chain evaluations
  std::vector<Eigen::Vector3d> out;
  if (!points.empty()) {
    const size_t stride = std::max<size_t>(1, points.size() / kMax);
    for (size_t i = 0; i < points.size() && out.size() < kMax; i += stride) out.push_back(points[i]);
    return out;
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (size_t i = 0; i < 256; ++i) {
    Eigen::Vector3d X;
    for (int a = 0; a < 3; ++a) X[a] = box.lo[a] + u(rng) * (box.hi[a] - box.lo[a]);
    out.push_back(X);
  }
  return out;
}

std::string Format(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c);
  return buffer;
}

}  // namespace

bool ParseEvaluationMode(const std::string& text, EvaluationMode* mode) {
  if (text == "auto") *mode = EvaluationMode::kAuto;
  else if (text == "table") *mode = EvaluationMode::kTable;
  else if (text == "direct") *mode = EvaluationMode::kDirect;
  else return false;
  return true;
}

const char* EvaluationModeName(EvaluationMode mode) {
  switch (mode) {
    case EvaluationMode::kAuto: return "auto";
    case EvaluationMode::kTable: return "table";
    case EvaluationMode::kDirect: return "direct";
  }
  return "?";
}

bool IsExactTable(const ImageChain& chain, const SegmentTable& table) {
  return !table.direct() && table.num_segments() == 1 && !table.segment(0).has_R &&
         !table.segment(0).has_xi_quad && chain.IsAffineU();
}

namespace {

// The solver evaluates each observation about once per iteration value-only
// and once with Jacobians: `pairs` of evaluations.
double EvaluationPairs(int observations, const EvaluationChoiceOptions& options) {
  return static_cast<double>(std::max(observations, 1)) * std::max(1, options.expected_iterations);
}

// The chain's cost, both halves (value; value with the Jacobians the
// residual needs), timed at `samples` or taken from options.timed_like.
void TimeChain(const ImageChain& chain, const std::vector<Eigen::Vector3d>& samples,
               const EvaluationChoiceOptions& options, EvaluationChoice* choice) {
  const EvaluationChoice* like = options.timed_like;
  if (like != nullptr && like->direct_ns > 0.0) {
    choice->direct_ns = like->direct_ns;
    choice->direct_jacobian_ns = like->direct_jacobian_ns;
    return;
  }
  choice->direct_ns = NanosecondsPerCall(
      samples, options.timing_repeats,
      [&](const Eigen::Vector3d& X, Eigen::Vector2d* xpk) { chain.Project(X, xpk); });
  choice->direct_jacobian_ns = NanosecondsPerCall(
      samples, options.timing_repeats, [&](const Eigen::Vector3d& X, Eigen::Vector2d* xpk) {
        IdealDerivatives d;
        Eigen::Matrix2d G_xp;
        if (chain.EvaluateIdeal(X, Order::kFirst, &d)) {
          chain.EvaluateCorrection(d.xp, xpk, &G_xp, nullptr);
        }
      });
}

// The most segments a table can have and still pay, from the chain's cost:
// a segment costs ~3 chain evaluations per sample to build and ~16 per
// refresh; each table evaluation at least kLookupFloor_ns; a table of n
// segments can pay only if
//   2·kLookupFloor_ns + n·segment_cost / pairs < t_value + t_jacobian.
int SegmentsThatCanPay(const EvaluationChoice& choice, double pairs,
                       const EvaluationChoiceOptions& options) {
  constexpr double kLookupFloor_ns = 20.0;
  const int iterations = std::max(1, options.expected_iterations);
  const double samples_per_segment = 27.0 + options.table.random_samples;
  const double saving_ns = choice.direct_ns + choice.direct_jacobian_ns - 2.0 * kLookupFloor_ns;
  // Per segment: its build (~3 chain evaluations per sample) and a refresh
  // per iteration (a re-formed centre and the 27 grid points, F alone where
  // U is kept: about half a chain evaluation each).
  const double segment_cost_ns = (3.0 * samples_per_segment + iterations * (3.0 + 13.5)) *
                                 std::max(choice.direct_ns, 1e-3);
  const double budget = pairs * saving_ns / segment_cost_ns;
  return static_cast<int>(std::clamp(budget, 1.0, 1e9));
}

// The table's cost, both halves as the universal residual pays them (the
// form's value and ∂x'/∂X̄, G, and the parameter Jacobian at the point:
// TaylorSegment::IdealParamJacobian, F at the tabulated τ or F alone where U
// is fixed), and one refresh; or taken from options.timed_like. `built` is
// refreshed twice (at the same parameters: the same segments).
void TimeTable(const ImageChain& chain, const std::vector<Eigen::Vector3d>& samples,
               const EvaluationChoiceOptions& options, const SegmentTableOptions& table_options,
               SegmentTable* built, EvaluationChoice* choice) {
  const EvaluationChoice* like = options.timed_like;
  if (like != nullptr && like->table_ns > 0.0 && like->segments > 0) {
    choice->table_ns = like->table_ns;
    choice->table_jacobian_ns = like->table_jacobian_ns;
    choice->refresh_seconds = like->refresh_seconds * built->num_segments() / like->segments;
    return;
  }
  const SegmentTable& table = *built;
  choice->table_ns = NanosecondsPerCall(samples, options.timing_repeats,
                                        [&](const Eigen::Vector3d& X, Eigen::Vector2d* xpk) {
                                          Eigen::Vector2d xp;
                                          if (table.ProjectIdeal(X, &xp)) chain.Correct(xp, xpk);
                                        });
  choice->table_jacobian_ns = NanosecondsPerCall(
      samples, options.timing_repeats, [&](const Eigen::Vector3d& X, Eigen::Vector2d* xpk) {
        const TaylorSegment& segment = table.Find(X);
        Eigen::Vector2d xp;
        Eigen::Matrix<double, 2, 3> J_form;
        Eigen::Matrix2d G_xp;
        ChainParamJacobian<2> J_p;
        if (segment.EvaluateWithJacobian(X, &xp, &J_form) &&
            chain.EvaluateCorrection(xp, xpk, &G_xp, nullptr)) {
          segment.IdealParamJacobian(chain, X, options.u_fixed, &J_p);
        }
      });
  // The first refresh also keeps U at the grid points; the second is what
  // each iteration pays — through U again where the residual's U is not
  // fixed (its parameters move, or it takes the viewpoint). A table that
  // cannot be refreshed is built anew at every iteration.
  bool refreshed = built->Refresh(chain, table_options);
  const auto refresh_start = Clock::now();
  refreshed = refreshed && built->Refresh(chain, table_options, /*reuse_U=*/options.u_fixed);
  choice->refresh_seconds = refreshed ? Seconds(refresh_start) : choice->build_seconds;
}

// Table or chain, whichever costs less per pair of evaluations, the build
// and one refresh per iteration spread over the observations; says why.
void ChooseCheaper(const Box& box, double pairs, const EvaluationChoiceOptions& options,
                   SegmentTable* built, SegmentTable* table, EvaluationChoice* choice) {
  const int iterations = std::max(1, options.expected_iterations);
  const double build_ns = 1e9 * (choice->build_seconds + iterations * choice->refresh_seconds);
  const double table_cost_ns = choice->table_ns + choice->table_jacobian_ns + build_ns / pairs;
  const double direct_cost_ns = choice->direct_ns + choice->direct_jacobian_ns;
  if (table_cost_ns < direct_cost_ns) {
    choice->table = true;
    choice->reason = Format("table %.0f + %.0f ns + build/refreshes %.0f ns", choice->table_ns,
                            choice->table_jacobian_ns, build_ns / pairs) +
                     Format(" < chain %.0f + %.0f ns (value + Jacobians)", choice->direct_ns,
                            choice->direct_jacobian_ns);
    *table = std::move(*built);
  } else {
    choice->reason = Format("chain %.0f + %.0f ns <= table %.0f", choice->direct_ns,
                            choice->direct_jacobian_ns, choice->table_ns) +
                     Format(" + %.0f ns + build/refreshes %.0f ns (value + Jacobians): direct",
                            choice->table_jacobian_ns, build_ns / pairs);
    *table = SegmentTable::Direct(box);
  }
}

}  // namespace

bool ChooseEvaluation(const ImageChain& chain, const Box& box,
                      const std::vector<Eigen::Vector3d>& points, int observations,
                      const EvaluationChoiceOptions& options, SegmentTable* table,
                      EvaluationChoice* choice, std::string* error,
                      SegmentTable* candidate) {
  *choice = EvaluationChoice{};
  if (options.mode == EvaluationMode::kDirect) {
    *table = SegmentTable::Direct(box);
    choice->reason = "direct evaluation requested";
    return true;
  }
  const double pairs = EvaluationPairs(observations, options);
  SegmentTableOptions table_options = options.table;
  std::vector<Eigen::Vector3d> samples;
  if (options.mode == EvaluationMode::kAuto) {
    // The chain's cost first: it bounds the table worth building.
    samples = TimingPoints(box, points, options.table.seed);
    TimeChain(chain, samples, options, choice);
    table_options.max_segments = std::min(
        {table_options.max_segments, options.auto_max_segments,
         SegmentsThatCanPay(*choice, pairs, options)});
  }
  SegmentTable built;
  const auto start = Clock::now();
  std::string build_error;
  const bool formed = SegmentTable::Build(chain, box, table_options, &built, &build_error);
  choice->build_seconds = Seconds(start);
  if (formed) {
    choice->segments = built.num_segments();
    choice->met_tolerance = built.stats().met_tolerance;
    choice->max_error = built.stats().max_error;
    if (candidate != nullptr) *candidate = built;
  }
  if (options.mode == EvaluationMode::kTable) {
    if (!formed) {
      *error = build_error;
      return false;
    }
    choice->table = true;
    choice->exact = IsExactTable(chain, built);
    choice->reason = "table requested";
    *table = std::move(built);
    return true;
  }
  // kAuto.
  if (formed && IsExactTable(chain, built)) {
    choice->table = choice->exact = true;
    choice->reason = "exact with one segment";
    *table = std::move(built);
    return true;
  }
  if (!formed || !built.stats().met_tolerance) {
    *table = SegmentTable::Direct(box);
    choice->reason = formed ? Format("tolerance not met within %.0f segments (what could pay): "
                                     "direct",
                                     static_cast<double>(table_options.max_segments))
                            : "no table could be formed: direct";
    return true;
  }
  TimeTable(chain, samples, options, table_options, &built, choice);
  ChooseCheaper(box, pairs, options, &built, table, choice);
  return true;
}

}  // namespace uniat::models
