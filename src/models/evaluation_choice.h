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
//   - otherwise the chain's cost t_direct is timed first, and a table is
//     built with at most as many segments as could pay for themselves (a
//     segment costs ~3·t_direct per verification sample; see below) and at
//     most `auto_max_segments` (past ~2000 segments, ~0.5 MB, lookups leave
//     the cache); if it cannot meet the tolerance within them, the chain is
//     evaluated directly;
//   - else the cost per evaluation of the table (lookup + form) and of the
//     chain are timed over the points, and the table is chosen if
//       2·t_table + t_build / (observations · evaluations_per_observation) < t_direct,
//     since the residual evaluates the chain at the point for its parameter
//     Jacobian anyway and a table saves only on the value-only half of the
//     evaluations; t_build = 3·t_direct per rigorous evaluation the build
//     made. Both times are measured together, so the choice does not depend
//     on the machine's load: a map projection (~600 ns through
//     GeographicLib, ~35 ns through its table) is tabulated, the paper's
//     curvature + refraction (~50 ns, ~40 ns) is not.

#ifndef UNIAT_MODELS_EVALUATION_CHOICE_H_
#define UNIAT_MODELS_EVALUATION_CHOICE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/chain.h"
#include "models/segment_table.h"

namespace uniat::models {

enum class EvaluationMode { kAuto, kTable, kDirect };

// "auto", "table", "direct"; false for anything else.
bool ParseEvaluationMode(const std::string& text, EvaluationMode* mode);
const char* EvaluationModeName(EvaluationMode mode);

struct EvaluationChoiceOptions {
  EvaluationMode mode = EvaluationMode::kAuto;
  SegmentTableOptions table;
  int auto_max_segments = 2000;
  // How often the solver evaluates each observation over an adjustment
  // (values and Jacobians, ~2 per iteration): amortises the build time.
  int evaluations_per_observation = 40;
  int timing_repeats = 2;  // the fastest of this many timing passes (0.1 ms each) counts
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
  double table_ns = 0.0;        // per evaluation of x'_k through the table (0: not timed)
  double direct_ns = 0.0;       // per evaluation of x'_k through the chain (0: not timed)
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

#endif  // UNIAT_MODELS_EVALUATION_CHOICE_H_
