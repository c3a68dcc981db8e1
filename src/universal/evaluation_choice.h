// Table or direct evaluation, per image (../shared/DESIGN.md "Where a table
// pays"): tabulate what is expensive (map projections, pushbroom), evaluate
// cheap chains directly (the paper's curvature + refraction is a 20-flop
// closed form; two-media at tight tolerances would need ~17 000 segments).
// The residual stays one: the "table" of a directly evaluated chain is the
// chain itself (SegmentTable::Direct).
//
// kAuto decides by cost, measured on this machine:
//   - a form that is exact with one segment (affine U, frame-like F: R = 0)
//     is always tabulated — one segment, no error, cheaper than the chain;
//   - otherwise the chain's cost is timed first, value-only (t_value) and
//     with the Jacobians the residual needs (t_jacobian), and a table is
//     built with at most as many segments as could pay for themselves (a
//     segment costs ~3·t_value per verification sample; see below) and at
//     most `auto_max_segments` (past ~2000 segments, ~0.5 MB, lookups leave
//     the cache); if it cannot meet the tolerance within them, the chain is
//     evaluated directly;
//   - else the table's costs are timed over the same points, value-only
//     (lookup + form + G) and with Jacobians (the form's ∂x'/∂X̄ and the
//     parameter Jacobian as the residual takes it: the chain at the point,
//     F at the tabulated τ for a pushbroom, F alone where U is fixed), one
//     refresh is timed (what every iteration pays once F's parameters
//     moved), and the table is chosen if
//       t_table_value + t_table_jacobian + (t_build + n·t_refresh) / (n·obs)
//         < t_value + t_jacobian,
//     n = expected_iterations (each evaluates every observation about once
//     with and once without Jacobians). All of it is measured within a few
//     milliseconds, so the machine's load affects both sides alike: a map
//     projection (~600 ns through GeographicLib, ~35 ns through its table) is
//     tabulated, the paper's curvature + refraction (~50 ns, ~40 ns) is not.

#ifndef UNIAT_UNIVERSAL_EVALUATION_CHOICE_H_
#define UNIAT_UNIVERSAL_EVALUATION_CHOICE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "universal/chain.h"
#include "universal/segment_table.h"

namespace uniat::models {

enum class EvaluationMode { kAuto, kTable, kDirect };

// "auto", "table", "direct"; false for anything else.
bool ParseEvaluationMode(const std::string& text, EvaluationMode* mode);
const char* EvaluationModeName(EvaluationMode mode);

struct EvaluationChoice;

struct EvaluationChoiceOptions {
  EvaluationMode mode = EvaluationMode::kAuto;
  SegmentTableOptions table;
  int auto_max_segments = 2000;
  // Solver iterations an adjustment is expected to take: each evaluates
  // every observation about twice (a trial value, then Jacobians) and
  // refreshes the table once (SegmentTable::Refresh) — what the build and
  // the refreshes are spread over.
  int expected_iterations = 10;
  int timing_repeats = 8;  // the fastest of this many timing passes (~20 µs each) counts
  // Whether the residual takes F alone at the segment's x ≈ U(X̄) for the
  // parameter Jacobian (U without free parameters and viewpoint:
  // adjust::UniversalResidual::UFixedFor); the table's cost is timed so.
  bool u_fixed = false;
  // The choice made for a chain of the same kind (the same camera and
  // models: the block's earlier image), whose per-evaluation costs are taken
  // instead of timing them again (null: time them). The build is always
  // measured; a refresh is scaled by the segment counts.
  const EvaluationChoice* timed_like = nullptr;
};

// What was chosen and why.
struct EvaluationChoice {
  bool table = false;           // tabulated (else the chain is evaluated directly)
  bool exact = false;           // one segment that is exact everywhere
  std::string reason;           // one line for people
  int segments = 0;             // of the table built (0 if none was built)
  bool met_tolerance = false;   // that table met the tolerance
  double max_error = 0.0;       // its largest sampled error (observed units)
  double build_seconds = 0.0;   // time to build it
  double refresh_seconds = 0.0; // time to refresh it once (0: not timed)
  double table_ns = 0.0;        // per evaluation of x'_k through the table (0: not timed)
  double direct_ns = 0.0;       // per evaluation of x'_k through the chain (0: not timed)
  // The same with the Jacobians the universal residual needs (∂/∂X̄ and the
  // parameters; 0: not timed).
  double table_jacobian_ns = 0.0;
  double direct_jacobian_ns = 0.0;
};

// Builds the evaluation of `chain` over `box` (the image's object space) as
// `options` asks: *table is a segment table or SegmentTable::Direct.
// `points` are where the observations are (timing samples; may be empty:
// then points of the box are used); `observations` their number. False only
// if a table was required (kTable) and could not be formed at all.
// `candidate` (may be null) receives the table that was built even where the
// chain was chosen (`uniat segments` describes it).
bool ChooseEvaluation(const ImageChain& chain, const Box& box,
                      const std::vector<Eigen::Vector3d>& points, int observations,
                      const EvaluationChoiceOptions& options, SegmentTable* table,
                      EvaluationChoice* choice, std::string* error,
                      SegmentTable* candidate = nullptr);

// Whether a table of `chain` is exact with one segment for any parameters:
// affine U and a segment without R and without dξ's quadratic term.
bool IsExactTable(const ImageChain& chain, const SegmentTable& table);

}  // namespace uniat::models

#endif  // UNIAT_UNIVERSAL_EVALUATION_CHOICE_H_
