#include "models/evaluation_choice.h"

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
// each pass at least ~0.1 ms long.
template <class F>
double NanosecondsPerCall(const std::vector<Eigen::Vector3d>& points, int repeats, F f) {
  if (points.empty()) return 0.0;
  double best = 1e300;
  volatile double sink = 0.0;
  for (int r = 0; r < std::max(1, repeats); ++r) {
    long calls = 0;
    const auto start = Clock::now();
    double elapsed = 0.0;
    do {
      for (const Eigen::Vector3d& X : points) {
        Eigen::Vector2d xpk = Eigen::Vector2d::Zero();
        f(X, &xpk);
        sink = sink + xpk[0];
      }
      calls += static_cast<long>(points.size());
      elapsed = Seconds(start);
    } while (elapsed < 1e-4);
    best = std::min(best, 1e9 * elapsed / static_cast<double>(calls));
  }
  return best;
}

std::vector<Eigen::Vector3d> TimingPoints(const Box& box, const std::vector<Eigen::Vector3d>& points,
                                          uint32_t seed) {
  constexpr size_t kMax = 1000;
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
  SegmentTableOptions table_options = options.table;
  std::vector<Eigen::Vector3d> samples;
  const double evaluations =
      std::max(1.0, static_cast<double>(std::max(observations, 1)) *
                        std::max(1, options.evaluations_per_observation));
  const double samples_per_segment = 27.0 + options.table.random_samples;
  if (options.mode == EvaluationMode::kAuto) {
    // The chain's cost first: it bounds the table worth building. A segment
    // costs ~3 chain evaluations per sample to build; a lookup at least
    // kLookupFloor_ns; a table of n segments can pay only if
    //   2·kLookupFloor_ns + n·samples·3·t_direct / evaluations < t_direct.
    constexpr double kLookupFloor_ns = 20.0;
    samples = TimingPoints(box, points, options.table.seed);
    choice->direct_ns = NanosecondsPerCall(
        samples, options.timing_repeats,
        [&](const Eigen::Vector3d& X, Eigen::Vector2d* xpk) { chain.Project(X, xpk); });
    const double budget = evaluations * (choice->direct_ns - 2.0 * kLookupFloor_ns) /
                          (3.0 * samples_per_segment * std::max(choice->direct_ns, 1e-3));
    const int most = static_cast<int>(std::clamp(budget, 1.0, 1e9));
    table_options.max_segments =
        std::min({table_options.max_segments, options.auto_max_segments, most});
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
  choice->table_ns = NanosecondsPerCall(samples, options.timing_repeats,
                                        [&](const Eigen::Vector3d& X, Eigen::Vector2d* xpk) {
                                          Eigen::Vector2d xp;
                                          if (built.ProjectIdeal(X, &xp)) chain.Correct(xp, xpk);
                                        });
  // The residual evaluates the chain at the point for its parameter
  // Jacobian in any case: a table saves only on the value-only evaluations
  // (about half of them), and costs its build (its rigorous evaluations, ~3
  // chain evaluations each with the second-order ones at segment centres),
  // spread over the observations' evaluations. Both sides are measured here
  // and now, so their ratio does not depend on the machine's load.
  const double build_ns = 3.0 * built.stats().rigorous_evaluations * choice->direct_ns;
  const double table_cost_ns = 2.0 * choice->table_ns + build_ns / evaluations;
  if (table_cost_ns < choice->direct_ns) {
    choice->table = true;
    choice->reason = Format("2 x table %.0f ns + build %.0f ns < chain %.0f ns", choice->table_ns,
                            build_ns / evaluations, choice->direct_ns);
    *table = std::move(built);
  } else {
    choice->reason = Format("chain %.0f ns <= 2 x table %.0f ns + build %.0f ns: direct",
                            choice->direct_ns, choice->table_ns, build_ns / evaluations);
    *table = SegmentTable::Direct(box);
  }
  return true;
}

}  // namespace uniat::models
