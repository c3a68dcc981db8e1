// The segment tables of a block's images during the adjustment
// (../shared/DESIGN.md "In the solver", "Segment faces").
//
// Before every new evaluation point (a ceres::EvaluationCallback) the
// corrections δ are applied, the blocks copied into the images' chains, and
// the table of every image whose parameters moved is brought up to date, the
// cheapest way that stays exact:
//   - an exact one-segment table (affine U, frame-like F): only its segment's
//     coefficients are re-formed (a refresh; nothing to verify);
//   - a table whose points stayed inside its box: the same split structure,
//     re-formed and re-verified (a refresh; the sticky segments stay);
//   - otherwise, or if that fails: rebuilt over the observed points' box
//     (and the image's footprint at the start values), sampled and verified
//     (a build; the sticky segments are reset). A table that cannot be
//     built for the parameters is invalidated, so its residuals fail and
//     Ceres rejects the step instead of answering with old coefficients.
// The evaluation (table or direct) is chosen at an image's first build and
// kept; an image of a kind already timed takes that timing
// (EvaluationKind in block.h).
//
// After every accepted step StickSegments sets each universal residual's
// sticky segment to the one its point lies in now.

#ifndef UNIAT_ADJUST_TABLE_REFRESH_H_
#define UNIAT_ADJUST_TABLE_REFRESH_H_

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <ceres/evaluation_callback.h>
#include <ceres/iteration_callback.h>

#include "adjust/block.h"
#include "adjust/parameter_space.h"
#include "adjust/universal_residual.h"

namespace uniat::adjust {

// Everything the refresh keeps about one image.
struct ImageTableState {
  models::SegmentTable table;
  models::Box box = models::Box::Empty();        // the box the table was built over
  bool exact = false;                            // models::IsExactTable at its build
  models::Box footprint = models::Box::Empty();  // at the start values (empty: none)
  bool footprint_known = false;
  models::EvaluationChoice choice;  // made at the image's first build
  bool chosen = false;
  bool u_fixed = false;  // UniversalResidual::UFixedFor the image's layout
  std::vector<int> observed;  // the points it observes (block indices)
  std::vector<std::pair<int, UniversalResidual*>> residuals;  // (point, residual), not owned
};

class TableRefresh final : public ceres::EvaluationCallback {
 public:
  // `block` and `space` must outlive this; `universal` false: the rigorous
  // residual, no tables (only the parameters are copied into the chains).
  TableRefresh(Block* block, ParameterSpace* space, bool universal);

  // Builds every image's table at the start values; false with *error
  // ("image <id>: ...") if one cannot be built.
  bool Initialise(std::string* error);

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;

  void set_u_fixed(int image, bool u_fixed) { images_[image].u_fixed = u_fixed; }
  void AddResidual(int image, int point, UniversalResidual* r) {
    images_[image].residuals.push_back({point, r});
  }

  // Sticky segments at the current (accepted) point.
  void StickSegments();

  const ImageTableState& image(int j) const { return images_[j]; }
  const models::SegmentTable& table(int j) const { return images_[j].table; }
  const models::SegmentTable* table_ptr(int j) const { return &images_[j].table; }
  const models::EvaluationChoice& choice(int j) const { return images_[j].choice; }
  int builds() const { return builds_; }        // tables sampled and verified
  int refreshes() const { return refreshes_; }  // tables whose coefficients were updated

 private:
  bool PointsLeftBox(int j) const;
  bool RefreshExact(int j);
  bool Rebuild(int j, std::string* error);
  models::Box TableBox(int j);
  models::EvaluationChoiceOptions ChoiceOptions(int j, const std::string& kind) const;

  Block* block_;
  ParameterSpace* space_;
  bool universal_;
  std::vector<ImageTableState> images_;
  std::map<std::string, int> timed_kind_;  // EvaluationKind -> the first image timed
  int builds_ = 0;
  int refreshes_ = 0;
};

// Calls TableRefresh::StickSegments after every successful step.
class StickyCallback final : public ceres::IterationCallback {
 public:
  explicit StickyCallback(TableRefresh* tables) : tables_(tables) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.step_is_successful) tables_->StickSegments();
    return ceres::SOLVER_CONTINUE;
  }

 private:
  TableRefresh* tables_;
};

}  // namespace uniat::adjust

#endif  // UNIAT_ADJUST_TABLE_REFRESH_H_
