#include "adjust/table_refresh.h"

#include <utility>

namespace uniat::adjust {

TableRefresh::TableRefresh(Block* block, ParameterSpace* space, bool universal)
    : block_(block), space_(space), universal_(universal), images_(block->images.size()) {
  for (const Observation& o : block->observations) images_[o.image].observed.push_back(o.point);
}

bool TableRefresh::Initialise(std::string* error) {
  space_->ApplyCorrections();
  space_->CopyToChains(block_);
  if (!universal_) return true;
  for (int j = 0; j < static_cast<int>(images_.size()); ++j) {
    if (!Rebuild(j, error)) return false;
  }
  return true;
}

void TableRefresh::PrepareForEvaluation(bool /*evaluate_jacobians*/, bool new_evaluation_point) {
  if (!new_evaluation_point) return;
  space_->ApplyCorrections();  // δ -> parameter values
  const std::vector<bool> changed = space_->CopyToChains(block_);
  if (!universal_) return;
  for (int j = 0; j < static_cast<int>(images_.size()); ++j) {
    ImageTableState& s = images_[j];
    if (changed[j] && s.exact && RefreshExact(j)) continue;
    if (s.table.direct()) continue;  // the chain itself: nothing to rebuild
    const bool left = !s.exact && PointsLeftBox(j);
    if (changed[j] && !left && s.table.num_segments() >= 1) {
      // Same split structure, re-formed and re-verified: the observations
      // keep their sticky segments (DESIGN.md "Segment faces").
      models::SegmentTableOptions options = block_->table_options;
      options.tolerance = block_->ToleranceFor(block_->images[j]);
      if (s.table.Refresh(block_->images[j].chain, options)) {
        ++refreshes_;
        continue;
      }
    }
    if (changed[j] || left) {
      std::string error;
      // A table that cannot be built for these parameters must not answer
      // with the old ones: its residuals fail and Ceres rejects the step.
      if (!Rebuild(j, &error)) s.table.Invalidate();
    }
  }
}

// The form is exact for any parameters (affine U, frame-like F): only the
// one segment's coefficients move; nothing to verify.
bool TableRefresh::RefreshExact(int j) {
  ImageTableState& s = images_[j];
  models::TaylorSegment segment;
  if (models::TaylorSegment::Build(block_->images[j].chain, s.table.segment(0).Xbar0, &segment) &&
      s.table.ReplaceSegment(0, segment)) {
    ++refreshes_;
    return true;
  }
  return false;
}

void TableRefresh::StickSegments() {
  for (ImageTableState& s : images_) {
    if (s.table.num_segments() <= 1) continue;  // nothing to choose (or direct)
    for (const auto& [point, r] : s.residuals) {
      r->set_segment(s.table.FindIndex(block_->points[point].Xbar));
    }
  }
}

bool TableRefresh::PointsLeftBox(int j) const {
  for (int p : images_[j].observed) {
    if (!images_[j].box.Contains(block_->points[p].Xbar)) return true;
  }
  return false;
}

// The observed points' box, with the footprint at the start values (it
// projects every point of the block: too dear for every rebuild), and a
// margin; empty if there is neither.
models::Box TableRefresh::TableBox(int j) {
  ImageTableState& s = images_[j];
  models::Box box = models::Box::Empty();
  for (int p : s.observed) box.Extend(block_->points[p].Xbar);
  if (block_->cameras[block_->images[j].camera].has_extent && !s.footprint_known) {
    std::string ignored;
    s.footprint_known = true;
    if (!ImageFootprint(*block_, j, &s.footprint, &ignored)) s.footprint = models::Box::Empty();
  }
  if (!s.footprint.IsEmpty()) {
    box.Extend(s.footprint.lo);
    box.Extend(s.footprint.hi);
  }
  if (box.IsEmpty()) return box;
  const Eigen::Vector3d margin =
      (0.05 * box.size()).cwiseMax(Eigen::Vector3d::Constant(1e-3 * (1.0 + box.size().norm())));
  box.lo -= margin;
  box.hi += margin;
  return box;
}

models::EvaluationChoiceOptions TableRefresh::ChoiceOptions(int j, const std::string& kind) const {
  const ImageTableState& s = images_[j];
  models::EvaluationChoiceOptions options;
  options.mode = block_->evaluation_mode;
  options.table = block_->table_options;
  options.table.tolerance = block_->ToleranceFor(block_->images[j]);
  options.u_fixed = s.u_fixed;
  // An earlier image of the same kind (camera, models, shortcut) was timed:
  // its costs hold for this one.
  const auto like = timed_kind_.find(kind);
  if (like != timed_kind_.end() && images_[like->second].chosen) {
    options.timed_like = &images_[like->second].choice;
  }
  // A rebuild during the solve keeps the evaluation chosen at the start:
  // the choice is the image's, not the iterate's.
  if (s.chosen) {
    options.mode = s.choice.table ? models::EvaluationMode::kTable : models::EvaluationMode::kDirect;
  }
  return options;
}

bool TableRefresh::Rebuild(int j, std::string* error) {
  const Image& image = block_->images[j];
  ImageTableState& s = images_[j];
  const models::Box box = TableBox(j);
  if (box.IsEmpty()) {
    *error = "image " + image.id + ": no observed point and no format to build a table over";
    return false;
  }
  const std::string kind = EvaluationKind(*block_, j, s.u_fixed);
  const models::EvaluationChoiceOptions options = ChoiceOptions(j, kind);
  std::vector<Eigen::Vector3d> points;
  for (int p : s.observed) points.push_back(block_->points[p].Xbar);
  models::SegmentTable table;
  models::EvaluationChoice choice;
  if (!models::ChooseEvaluation(image.chain, box, points, static_cast<int>(points.size()), options,
                                &table, &choice, error)) {
    *error = "image " + image.id + ": " + *error;
    return false;
  }
  ++builds_;
  if (!s.chosen) {
    s.choice = choice;
    s.chosen = true;
    timed_kind_.emplace(kind, j);
  } else {
    s.choice.segments = choice.segments;
    s.choice.max_error = choice.max_error;
    s.choice.met_tolerance = choice.met_tolerance;
  }
  s.exact = models::IsExactTable(image.chain, table);
  s.table = std::move(table);
  s.box = box;
  // A rebuilt table has new segments: sticky indices would point anywhere.
  for (const auto& entry : s.residuals) entry.second->set_segment(-1);
  return true;
}

}  // namespace uniat::adjust
