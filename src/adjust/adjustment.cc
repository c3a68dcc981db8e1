#include "adjust/adjustment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <thread>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "adjust/plausibility.h"
#include "adjust/universal_residual.h"
#include "models/rotation.h"

namespace uniat::adjust {

bool ParseResidualKind(const std::string& text, ResidualKind* kind) {
  if (text == "universal") {
    *kind = ResidualKind::kUniversal;
  } else if (text == "rigorous") {
    *kind = ResidualKind::kRigorous;
  } else {
    return false;
  }
  return true;
}

bool ParseLossKind(const std::string& text, LossKind* kind) {
  if (text == "none" || text.empty()) {
    *kind = LossKind::kNone;
  } else if (text == "huber") {
    *kind = LossKind::kHuber;
  } else if (text == "cauchy") {
    *kind = LossKind::kCauchy;
  } else {
    return false;
  }
  return true;
}

std::string ToString(ResidualKind kind) {
  return kind == ResidualKind::kUniversal ? "universal" : "rigorous";
}

std::string ToString(LossKind kind) {
  return kind == LossKind::kNone ? "none" : kind == LossKind::kHuber ? "huber" : "cauchy";
}

namespace {

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

bool AdjustOptions::Check(std::string* error) const {
  ceres::LinearSolverType ls;
  if (!ceres::StringToLinearSolverType(Upper(linear_solver), &ls)) {
    *error = "unknown linear_solver '" + linear_solver +
             "' (sparse_schur, dense_schur, iterative_schur, sparse_normal_cholesky, dense_qr)";
    return false;
  }
  ceres::PreconditionerType pt;
  if (!ceres::StringToPreconditionerType(Upper(preconditioner), &pt)) {
    *error = "unknown preconditioner '" + preconditioner +
             "' (schur_jacobi, jacobi, identity, cluster_jacobi, cluster_tridiagonal)";
    return false;
  }
  ceres::SparseLinearAlgebraLibraryType sl;
  if (!ceres::StringToSparseLinearAlgebraLibraryType(Upper(sparse_linear_algebra_library), &sl)) {
    *error = "unknown sparse linear algebra library '" + sparse_linear_algebra_library + "'";
    return false;
  }
  // Bounds a user can mean: beyond them a run is a typo or a hang.
  if (num_iterations < 0 || num_iterations > kMaxIterations) {
    *error = "num_iterations must be in [0, " + std::to_string(kMaxIterations) + "], not " +
             std::to_string(num_iterations);
    return false;
  }
  if (num_threads < 0 || num_threads > kMaxThreads) {
    *error = "num_threads must be in [0, " + std::to_string(kMaxThreads) + "] (0: all cores), not " +
             std::to_string(num_threads);
    return false;
  }
  auto positive = [](double v, double max) { return std::isfinite(v) && v > 0.0 && v <= max; };
  if (!positive(loss_scale, 1e6) || !positive(flag_threshold, 1e6)) {
    *error = "the robust loss scale and the flag threshold must be finite, > 0 and <= 1e6";
    return false;
  }
  if (!positive(function_tolerance, 1.0) || !positive(parameter_tolerance, 1.0) ||
      !positive(gradient_tolerance, 1.0)) {
    *error = "the solver tolerances must be finite, > 0 and <= 1";
    return false;
  }
  return true;
}

namespace {

// r = (X̄ − X̄_ref)/σ, one per axis; 0 on an axis with σ = 0 (that
// coordinate is a constant of the problem: AddControl).
class ControlResidual final : public ceres::SizedCostFunction<3, 3> {
 public:
  ControlResidual(const Eigen::Vector3d& reference, const Eigen::Vector3d& sigma)
      : reference_(reference),
        inv_sigma_((sigma.array() > 0.0).select(sigma.cwiseInverse(), 0.0)) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    for (int i = 0; i < 3; ++i) residuals[i] = (parameters[0][i] - reference_[i]) * inv_sigma_[i];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill(jacobians[0], jacobians[0] + 9, 0.0);
      for (int i = 0; i < 3; ++i) jacobians[0][4 * i] = inv_sigma_[i];
    }
    return true;
  }

 private:
  Eigen::Vector3d reference_, inv_sigma_;
};

// The control points' residuals. A coordinate with σ = 0 is fixed: set to
// its reference and held constant (the point's block constant, or a
// ceres::SubsetManifold over the fixed axes), not weighted. Adds the
// weighted coordinates to *num_equations; returns the number of fixed ones.
int AddControl(Block* block, const std::vector<bool>& in_problem, ceres::Problem* problem,
               int* num_equations) {
  int fixed = 0;
  for (size_t i = 0; i < block->points.size(); ++i) {
    ObjectPoint& p = block->points[i];
    if (p.kind != PointKind::kControl || !in_problem[i]) continue;
    std::vector<int> constant;
    for (int a = 0; a < 3; ++a) {
      if (p.sigma[a] == 0.0) {
        constant.push_back(a);
        p.Xbar[a] = p.reference[a];
      }
    }
    fixed += static_cast<int>(constant.size());
    *num_equations += 3 - static_cast<int>(constant.size());
    if (constant.size() == 3) {
      problem->SetParameterBlockConstant(p.Xbar.data());
      continue;
    }
    problem->AddResidualBlock(new ControlResidual(p.reference, p.sigma), nullptr, p.Xbar.data());
    if (!constant.empty()) {
      problem->SetManifold(p.Xbar.data(), new ceres::SubsetManifold(3, constant));
    }
  }
  return fixed;
}

// r = (|X̄1 − X̄2| − d)/σ: a distance between two object points (a scale
// bar), in object units.
class DistanceResidual final : public ceres::SizedCostFunction<1, 3, 3> {
 public:
  DistanceResidual(double distance, double sigma) : distance_(distance), inv_sigma_(1.0 / sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> X1(parameters[0]), X2(parameters[1]);
    const Eigen::Vector3d d = X1 - X2;
    const double length = d.norm();
    if (!(length > 0.0)) return false;  // the points coincide: no direction
    residuals[0] = (length - distance_) * inv_sigma_;
    if (jacobians != nullptr) {
      const Eigen::Vector3d u = d * (inv_sigma_ / length);
      for (int b = 0; b < 2; ++b) {
        if (jacobians[b] == nullptr) continue;
        Eigen::Map<Eigen::Vector3d> J(jacobians[b]);
        J = b == 0 ? u : Eigen::Vector3d(-u);
      }
    }
    return true;
  }

 private:
  double distance_, inv_sigma_;
};

// The distance observations' residuals; false (with *error) for a distance
// whose points are not in the problem (not observed in two images).
bool AddDistances(Block* block, const std::vector<bool>& in_problem, ceres::Problem* problem,
                  int* num_equations, std::string* error) {
  for (const DistanceObservation& d : block->distances) {
    for (int i : {d.point1, d.point2}) {
      if (!in_problem[i]) {
        *error = block->distance_file + ":" + std::to_string(d.line) + ": point " +
                 block->points[i].id + " of a distance is not in the adjustment (too few rays)";
        return false;
      }
    }
    problem->AddResidualBlock(new DistanceResidual(d.distance, d.sigma), nullptr,
                              block->points[d.point1].Xbar.data(),
                              block->points[d.point2].Xbar.data());
    ++*num_equations;
  }
  return true;
}

// The distances at the solution (v = measured − adjusted); adds (v/σ)² to *vPv.
void DistanceResults(const Block& block, AdjustResult* result, double* vPv) {
  result->distances.clear();
  for (const DistanceObservation& d : block.distances) {
    DistanceResult r;
    r.adjusted = (block.points[d.point1].Xbar - block.points[d.point2].Xbar).norm();
    r.v = d.distance - r.adjusted;
    r.normalized = r.v / d.sigma;
    *vPv += r.normalized * r.normalized;
    result->distances.push_back(r);
  }
}

// r = (p[index] − value)/σ on one parameter of a block.
class ParamPriorResidual final : public ceres::CostFunction {
 public:
  ParamPriorResidual(int block_size, int index, double value, double sigma)
      : size_(block_size), index_(index), value_(value), inv_sigma_(1.0 / sigma) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(block_size);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = (parameters[0][index_] - value_) * inv_sigma_;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill(jacobians[0], jacobians[0] + size_, 0.0);
      jacobians[0][index_] = inv_sigma_;
    }
    return true;
  }

 private:
  int size_, index_;
  double value_, inv_sigma_;
};

// r = angle-axis(R(q)·R_prior⁻¹) / σ, the rotation error about the object
// axes (small for a meaningful prior).
struct AttitudePriorFunctor {
  // r from the quaternion at q (4 values).
  template <typename T>
  bool Residual(const T* q, T* r) const {
    const T n = ceres::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const T qn[4] = {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
    const T prior_inv[4] = {T(prior[0]), T(-prior[1]), T(-prior[2]), T(-prior[3])};
    // R(q)·R_prior⁻¹: the rotation error about the object axes, the axes of
    // ω, φ (and, for a near-nadir image, κ) whose σ's the prior gives.
    T d[4];
    ceres::QuaternionProduct(qn, prior_inv, d);
    T aa[3];
    ceres::QuaternionToAngleAxis(d, aa);
    for (int i = 0; i < 3; ++i) r[i] = aa[i] / T(sigma[i]);
    return true;
  }
  // For ceres::DynamicAutoDiffCostFunction: the image block's corrections δ;
  // the rotation is exp(δ[tangent..tangent+2])·q0.
  template <typename T>
  bool operator()(T const* const* blocks, T* r) const {
    T e[4], q[4];
    ceres::AngleAxisToQuaternion(blocks[0] + tangent, e);
    const T q0[4] = {T(reference[0]), T(reference[1]), T(reference[2]), T(reference[3])};
    ceres::QuaternionProduct(e, q0, q);
    return Residual(q, r);
  }
  Eigen::Vector4d prior;
  Eigen::Vector3d sigma;
  int offset = 0;   // the quaternion in the image's block
  int tangent = 0;  // its corrections in δ
  double reference[4] = {1, 0, 0, 0};
};

// The segment tables of all images, rebuilt when the solver moves.
class TableManager final : public ceres::EvaluationCallback {
 public:
  TableManager(Block* block, ParameterSpace* space, bool universal)
      : block_(block), space_(space), universal_(universal),
        tables_(block->images.size()), boxes_(block->images.size()),
        exact_(block->images.size(), false), footprints_(block->images.size(), models::Box::Empty()),
        footprint_known_(block->images.size(), false), choices_(block->images.size()),
        chosen_(block->images.size(), false), residuals_(block->images.size()),
        observed_(block->images.size()), u_fixed_(block->images.size(), false) {
    for (const Observation& o : block->observations) observed_[o.image].push_back(o.point);
  }

  // Builds every table at the start values.
  bool Initialise(std::string* error) {
    space_->ApplyCorrections();
    space_->CopyToChains(block_);
    if (!universal_) return true;
    for (int j = 0; j < static_cast<int>(block_->images.size()); ++j) {
      if (!Rebuild(j, error)) return false;
    }
    return true;
  }

  void PrepareForEvaluation(bool /*evaluate_jacobians*/, bool new_evaluation_point) override {
    if (!new_evaluation_point) return;
    space_->ApplyCorrections();  // δ -> parameter values
    const std::vector<bool> changed = space_->CopyToChains(block_);
    if (!universal_) return;
    for (int j = 0; j < static_cast<int>(block_->images.size()); ++j) {
      if (changed[j] && exact_[j]) {
        // The form is exact for any parameters (affine U, frame-like F):
        // only the one segment's coefficients move; nothing to verify.
        models::TaylorSegment segment;
        if (models::TaylorSegment::Build(block_->images[j].chain, tables_[j].segment(0).Xbar0,
                                         &segment) &&
            tables_[j].ReplaceSegment(0, segment)) {
          ++refreshes_;
          continue;
        }
      }
      if (tables_[j].direct()) continue;  // the chain itself: nothing to rebuild
      const bool left = !exact_[j] && PointsLeftBox(j);
      if (changed[j] && !left && tables_[j].num_segments() >= 1) {
        // Same split structure, re-formed and re-verified: the observations
        // keep their sticky segments (DESIGN.md "Segment faces").
        models::SegmentTableOptions options = block_->table_options;
        options.tolerance = block_->ToleranceFor(block_->images[j]);
        if (tables_[j].Refresh(block_->images[j].chain, options)) {
          ++refreshes_;
          continue;
        }
      }
      if (changed[j] || left) {
        std::string error;
        // A table that cannot be built for these parameters must not answer
        // with the old ones: its residuals fail and Ceres rejects the step.
        if (!Rebuild(j, &error)) tables_[j].Invalidate();
      }
    }
  }

  void set_u_fixed(int image, bool u_fixed) { u_fixed_[image] = u_fixed; }

  void AddResidual(int image, int point, UniversalResidual* r) {
    residuals_[image].push_back({point, r});
  }

  // Sticky segments at the current (accepted) point.
  void StickSegments() {
    for (int j = 0; j < static_cast<int>(residuals_.size()); ++j) {
      if (tables_[j].num_segments() <= 1) continue;  // nothing to choose (or direct)
      for (const auto& [point, r] : residuals_[j]) {
        r->set_segment(tables_[j].FindIndex(block_->points[point].Xbar));
      }
    }
  }

  const models::SegmentTable& table(int j) const { return tables_[j]; }
  const models::EvaluationChoice& choice(int j) const { return choices_[j]; }
  const models::SegmentTable* table_ptr(int j) const { return &tables_[j]; }
  int builds() const { return builds_; }
  int refreshes() const { return refreshes_; }

 private:
  bool PointsLeftBox(int j) const {
    for (int p : observed_[j]) {
      if (!boxes_[j].Contains(block_->points[p].Xbar)) return true;
    }
    return false;
  }

  bool Rebuild(int j, std::string* error) {
    const Image& image = block_->images[j];
    const Camera& camera = block_->cameras[image.camera];
    models::Box box = models::Box::Empty();
    for (int p : observed_[j]) box.Extend(block_->points[p].Xbar);
    // The footprint at the start values (it projects every point of the
    // block: too dear for every rebuild); the observed points' box keeps
    // the table over them as they move.
    if (camera.has_extent && !footprint_known_[j]) {
      std::string ignored;
      footprint_known_[j] = true;
      if (!ImageFootprint(*block_, j, &footprints_[j], &ignored)) footprints_[j] = models::Box::Empty();
    }
    if (!footprints_[j].IsEmpty()) {
      box.Extend(footprints_[j].lo);
      box.Extend(footprints_[j].hi);
    }
    if (box.IsEmpty()) {
      *error = "image " + image.id + ": no observed point and no format to build a table over";
      return false;
    }
    const Eigen::Vector3d margin =
        (0.05 * box.size()).cwiseMax(Eigen::Vector3d::Constant(1e-3 * (1.0 + box.size().norm())));
    box.lo -= margin;
    box.hi += margin;
    models::EvaluationChoiceOptions options;
    options.mode = block_->evaluation_mode;
    options.table = block_->table_options;
    options.table.tolerance = block_->ToleranceFor(image);
    options.u_fixed = u_fixed_[j];
    // An earlier image of the same kind (camera, models, shortcut) was timed:
    // its costs hold for this one.
    const std::string kind = EvaluationKind(*block_, j, u_fixed_[j]);
    const auto like = timed_kind_.find(kind);
    if (like != timed_kind_.end() && chosen_[like->second]) {
      options.timed_like = &choices_[like->second];
    }
    // A rebuild during the solve keeps the evaluation chosen at the start:
    // the choice is the image's, not the iterate's.
    if (chosen_[j]) {
      options.mode = choices_[j].table ? models::EvaluationMode::kTable
                                       : models::EvaluationMode::kDirect;
    }
    std::vector<Eigen::Vector3d> points;
    for (int p : observed_[j]) points.push_back(block_->points[p].Xbar);
    models::SegmentTable table;
    models::EvaluationChoice choice;
    if (!models::ChooseEvaluation(image.chain, box, points, static_cast<int>(points.size()),
                                  options, &table, &choice, error)) {
      *error = "image " + image.id + ": " + *error;
      return false;
    }
    ++builds_;
    if (!chosen_[j]) {
      choices_[j] = choice;
      chosen_[j] = true;
      timed_kind_.emplace(kind, j);
    } else {
      choices_[j].segments = choice.segments;
      choices_[j].max_error = choice.max_error;
      choices_[j].met_tolerance = choice.met_tolerance;
    }
    const bool exact = models::IsExactTable(image.chain, table);
    tables_[j] = std::move(table);
    boxes_[j] = box;
    exact_[j] = exact;
    // A rebuilt table has new segments: sticky indices would point anywhere.
    for (const auto& entry : residuals_[j]) entry.second->set_segment(-1);
    return true;
  }

  Block* block_;
  ParameterSpace* space_;
  bool universal_;
  std::vector<models::SegmentTable> tables_;
  std::vector<models::Box> boxes_;
  std::vector<bool> exact_;
  std::vector<models::Box> footprints_;  // at the start values (empty: none)
  std::vector<bool> footprint_known_;
  std::vector<models::EvaluationChoice> choices_;  // per image, made at its first build
  std::vector<bool> chosen_;
  std::vector<std::vector<std::pair<int, UniversalResidual*>>> residuals_;  // (point, residual)
  std::vector<std::vector<int>> observed_;  // observed points per image
  std::vector<bool> u_fixed_;  // per image: UniversalResidual::UFixedFor its layout
  std::map<std::string, int> timed_kind_;  // ChainKind -> the first image timed
  int builds_ = 0;
  int refreshes_ = 0;
};

class StickyCallback final : public ceres::IterationCallback {
 public:
  explicit StickyCallback(TableManager* tables) : tables_(tables) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.step_is_successful) tables_->StickSegments();
    return ceres::SOLVER_CONTINUE;
  }

 private:
  TableManager* tables_;
};

// Image j's residual layout over its correction blocks δ (blocks without
// free entries take no part): scalar columns scaled by s, quaternion runs
// through ∂q/∂δ.
ResidualLayout LayoutFor(const ParameterSpace& space, int j,
                         const std::vector<ParameterBlock>& blocks) {
  ResidualLayout layout;
  std::vector<int> position(blocks.size(), -1);
  for (int b : space.image_blocks(j)) {
    if (blocks[b].delta.empty()) continue;
    position[b] = static_cast<int>(layout.block_sizes.size());
    layout.block_sizes.push_back(static_cast<int>(blocks[b].delta.size()));
  }
  const ColumnMap& map = space.columns(j);
  layout.column_block.assign(map.block.size(), -1);
  layout.column_index.assign(map.block.size(), -1);
  for (size_t c = 0; c < map.block.size(); ++c) {
    const ParameterBlock& pb = blocks[map.block[c]];
    const int i = map.index[c];
    const int pos = position[map.block[c]];
    if (pos < 0 || pb.tangent_index[i] < 0) continue;
    layout.column_block[c] = pos;
    layout.column_index[c] = pb.tangent_index[i];
    const int run = pb.QuaternionAt(i);
    if (run < 0) {
      layout.entries.push_back({static_cast<int>(c), pos, pb.tangent_index[i], pb.scale[i]});
    } else if (i == pb.quaternion_offsets[run]) {
      layout.quaternion_entries.push_back(
          {static_cast<int>(c), pos, pb.tangent_index[i], &pb.quaternion_jacobian[run]});
    }
  }
  return layout;
}

// The block holding image j's rotation (quaternion) and its offset there;
// false if the taking model has none.
bool RotationOf(const Block& block, const ParameterSpace& space, int j, int* b, int* offset) {
  const models::ImageChain& chain = block.images[j].chain;
  const std::vector<int> runs = chain.F().model->quaternion_offsets();
  if (runs.empty()) return false;
  const ColumnMap& map = space.columns(j);
  *b = map.block[chain.F_offset() + runs[0]];
  *offset = map.index[chain.F_offset() + runs[0]];
  return *b >= 0 && space.blocks()[*b].QuaternionAt(*offset) >= 0;
}

// The taking-model parameters that move the projection centre, from
// TakingModel::ProjectionCentre's Jacobian: index p and ∂eye/∂p (3).
std::vector<std::pair<int, Eigen::Vector3d>> PositionParams(const models::ImageChain& chain) {
  std::vector<std::pair<int, Eigen::Vector3d>> out;
  Eigen::Vector3d eye;
  models::ParamJacobian<3> eye_p;
  if (!chain.F().model->ProjectionCentre(chain.F().params.data(), &eye, &eye_p)) return out;
  for (int p = 0; p < static_cast<int>(eye_p.cols()); ++p) {
    if (eye_p.col(p).squaredNorm() > 0.0) out.push_back({p, eye_p.col(p)});
  }
  return out;
}

// `rotation_from_priors`: attitude priors fix the rotation datum, so only
// the first image's position is fixed.
std::string ChooseDatum(const Block& block, ParameterSpace* space, bool rotation_from_priors,
                        bool scale_from_distances) {
  if (block.images.size() < 2) return "";
  // Both images of the datum must observe points, or they fix nothing.
  std::vector<int> observations(block.images.size(), 0);
  for (const Observation& o : block.observations) ++observations[o.image];
  const Eigen::Vector3d c0 = block.images[0].chain.eye();
  int far = -1;
  double best = -1.0;
  for (int j = 1; j < static_cast<int>(block.images.size()); ++j) {
    if (observations[j] == 0) continue;
    const double d = (block.images[j].chain.eye() - c0).norm();
    if (d > best) {
      best = d;
      far = j;
    }
  }
  // First image: its exterior orientation fixed (only its position when
  // attitude priors give the rotation).
  if (rotation_from_priors) {
    const models::ImageChain& chain0 = block.images[0].chain;
    const ColumnMap& map0 = space->columns(0);
    for (const auto& [p, d_eye] : PositionParams(chain0)) {
      space->blocks()[map0.block[chain0.F_offset() + p]].free[map0.index[chain0.F_offset() + p]] = false;
    }
  } else {
    for (int b : space->image_blocks(0)) {
      ParameterBlock& pb = space->blocks()[b];
      for (size_t i = 0; i < pb.free.size(); ++i) {
        if (pb.param_scopes[i] == models::ParamScope::kImage) pb.free[i] = false;
      }
    }
  }
  if (scale_from_distances) {
    return "free network, minimal constraints: image " + block.images[0].id +
           (rotation_from_priors ? " position fixed, rotation from the attitude priors"
                                 : " exterior orientation fixed") +
           "; scale from " + std::to_string(block.distances.size()) + " distance(s)";
  }
  if (far < 0) return "free network: no second image with observations to fix the scale";
  // Scale: the position parameter of the far image that moves its centre
  // most along the baseline.
  const Eigen::Vector3d baseline = (block.images[far].chain.eye() - c0).normalized();
  const models::ImageChain& chain = block.images[far].chain;
  int best_param = -1;
  double best_dot = 0.0;
  for (const auto& [p, d_eye] : PositionParams(chain)) {
    const double dot = std::abs(baseline.dot(d_eye)) / d_eye.norm();
    if (dot > best_dot) {
      best_dot = dot;
      best_param = p;
    }
  }
  std::string datum = "free network, minimal constraints: image " + block.images[0].id +
                      (rotation_from_priors ? " position fixed, rotation from the attitude priors"
                                            : " exterior orientation fixed");
  if (best_param >= 0) {
    const ColumnMap& map = space->columns(far);
    const int b = map.block[chain.F_offset() + best_param];
    space->blocks()[b].free[map.index[chain.F_offset() + best_param]] = false;
    datum += ", " + chain.F().model->params_info()[best_param].name + " of image " +
             block.images[far].id + " fixed (scale)";
  }
  return datum;
}

// s_i = 1/RMS of the whitened residuals' derivative w.r.t. parameter i of
// each block, from the chains at (a sample of) the observations.
std::vector<std::vector<double>> ParameterScales(const Block& block, const ParameterSpace& space) {
  std::vector<std::vector<double>> sum2(space.blocks().size()), scale(space.blocks().size());
  std::vector<int> count(space.blocks().size(), 0);
  for (size_t b = 0; b < space.blocks().size(); ++b) sum2[b].assign(space.blocks()[b].values.size(), 0.0);
  std::vector<int> per_image(block.images.size(), 0);
  models::ChainDerivatives d;
  for (const Observation& o : block.observations) {
    if (++per_image[o.image] > 64) continue;  // a sample is enough for a scale
    const models::ImageChain& chain = block.images[o.image].chain;
    if (!chain.Evaluate(block.points[o.point].Xbar, models::Order::kFirst, &d)) continue;
    const ColumnMap& map = space.columns(o.image);
    for (int c = 0; c < chain.num_params(); ++c) {
      const double gx = d.J_p(0, c) / o.sigma[0], gy = d.J_p(1, c) / o.sigma[1];
      sum2[map.block[c]][map.index[c]] += gx * gx + gy * gy;
    }
    for (int b : space.image_blocks(o.image)) ++count[b];
  }
  for (size_t b = 0; b < space.blocks().size(); ++b) {
    for (double s2 : sum2[b]) {
      const double rms = count[b] > 0 ? std::sqrt(s2 / count[b]) : 0.0;
      scale[b].push_back(rms > 0.0 && std::isfinite(rms) ? 1.0 / rms : 1.0);
    }
  }
  return scale;
}

// σ of ω φ κ of quaternion run `run` from the covariance of its three
// corrections: J·C·Jᵀ with J = ∂(ω, φ, κ)/∂δ by central differences of the
// exact composition exp(δ)·q0.
Eigen::Vector3d RotationSigma(const ParameterBlock& pb, int run, const Eigen::Matrix3d& cov_delta) {
  const int t = pb.tangent_index[pb.quaternion_offsets[run]];
  Eigen::Matrix3d J;
  const double h = 1e-7;
  for (int k = 0; k < 3; ++k) {
    double dp[3] = {pb.delta[t], pb.delta[t + 1], pb.delta[t + 2]};
    double dm[3] = {dp[0], dp[1], dp[2]};
    dp[k] += h;
    dm[k] -= h;
    const Eigen::Vector4d qp = pb.QuaternionAtCorrection(run, dp);
    const Eigen::Vector4d qm = pb.QuaternionAtCorrection(run, dm);
    double a[3], b[3];
    models::OmegaPhiKappaFromQuaternion(qp.data(), &a[0], &a[1], &a[2]);
    models::OmegaPhiKappaFromQuaternion(qm.data(), &b[0], &b[1], &b[2]);
    for (int i = 0; i < 3; ++i) J(i, k) = std::remainder(a[i] - b[i], 2.0 * M_PI) / (2.0 * h);
  }
  const Eigen::Matrix3d cov = J * cov_delta * J.transpose();
  return cov.diagonal().cwiseMax(0.0).cwiseSqrt();
}

// σ 0 for the projection centres and rotations the project fixes (known);
// the others stay as they are.
void SetFixedSigmasToZero(const Block& block, const ParameterSpace& space, AdjustResult* result) {
  for (int j = 0; j < static_cast<int>(block.images.size()); ++j) {
    const models::ImageChain& chain = block.images[j].chain;
    const ColumnMap& map = space.columns(j);
    bool centre_free = false, has_centre = false;
    for (const auto& [p, d_eye] : PositionParams(chain)) {
      has_centre = true;
      const int b = map.block[chain.F_offset() + p];
      centre_free = centre_free || (b >= 0 && space.blocks()[b].free[map.index[chain.F_offset() + p]]);
    }
    if (has_centre && !centre_free) result->image_position_sigma[j].setZero();
    int b = -1, offset = -1;
    if (RotationOf(block, space, j, &b, &offset) && space.blocks()[b].tangent_index[offset] < 0) {
      result->image_rotation_sigma[j].setZero();
    }
  }
}

// A solve whose cost went non-finite, or whose evaluation failed, has no
// result: *error names what went non-finite first.
bool SolveStayedFinite(const Block& block, const ceres::Solver::Summary& summary,
                       std::string* error) {
  const bool evaluation_failed =
      summary.termination_type == ceres::FAILURE &&
      summary.message.find("evaluation failed") != std::string::npos;
  if (std::isfinite(summary.initial_cost) && std::isfinite(summary.final_cost) &&
      !evaluation_failed) {
    return true;
  }
  const std::string what = FirstNonFinite(block);
  *error = "the solve went non-finite (initial cost " + std::to_string(summary.initial_cost) +
           ", final cost " + std::to_string(summary.final_cost) + "; " + summary.message + ")" +
           (what.empty() ? std::string("; every parameter and residual is finite at its last state")
                         : "; first non-finite: " + what) +
           "; no output written";
  return false;
}

}  // namespace

bool Adjust(const AdjustOptions& options, Block* block, AdjustResult* result, std::string* error) {
  if (!options.Check(error)) return false;
  *result = AdjustResult{};
  result->residual = options.residual;
  result->loss = options.loss;
  const int num_images = static_cast<int>(block->images.size());
  const int num_points = static_cast<int>(block->points.size());
  if (num_images == 0 || block->observations.empty()) {
    *error = "nothing to adjust: the block has no images or no image observations";
    return false;
  }

  // Which points the adjustment determines: seen in >= 2 images, or control.
  std::vector<int> views(num_points, 0);
  for (const Observation& o : block->observations) {
    if (o.image < 0 || o.image >= num_images || o.point < 0 || o.point >= num_points) {
      *error = "an observation refers to an image or point that does not exist";
      return false;
    }
    ++views[o.point];
  }
  if (!CheckStartValues(*block, &result->warnings, error)) return false;
  std::vector<bool> determined(num_points, false);
  for (int i = 0; i < num_points; ++i) {
    determined[i] = views[i] >= 2 || (views[i] >= 1 && block->points[i].kind == PointKind::kControl);
  }

  ParameterSpace space;
  if (!ParameterSpace::Build(*block, &space, error)) return false;
  bool has_control = false, has_position_prior = false, user_fixed = false;
  for (int i = 0; i < num_points; ++i) {
    has_control = has_control || (block->points[i].kind == PointKind::kControl && determined[i]);
  }
  for (const ParamPrior& p : block->param_priors) {
    const int index = block->images[p.image].chain.F().model->ParamIndex(p.param);
    for (const auto& [q, d_eye] : PositionParams(block->images[p.image].chain)) {
      has_position_prior = has_position_prior || q == index;
    }
  }
  for (const Image& image : block->images) user_fixed = user_fixed || !image.freedom.fixed.empty();
  if (has_control || has_position_prior) {
    result->datum = has_control ? "control points" : "";
    if (has_position_prior) result->datum += std::string(has_control ? " and " : "") + "projection-centre priors";
  } else if (user_fixed) {
    result->datum = "the parameters the project fixes";
  } else if (options.automatic_datum) {
    result->datum = ChooseDatum(*block, &space, !block->attitude_priors.empty(),
                                !block->distances.empty());
  } else {
    result->datum = "none: the gauge freedom is left to the solver (as BAL's bundle_adjuster does)";
  }

  // Every observation must project at the start values.
  space.CopyToChains(block);
  std::vector<int> failing;
  for (size_t k = 0; k < block->observations.size(); ++k) {
    const Observation& o = block->observations[k];
    Eigen::Vector2d xp;
    if (!block->images[o.image].chain.Project(block->points[o.point].Xbar, &xp)) {
      failing.push_back(static_cast<int>(k));
    }
  }
  if (!failing.empty()) {
    const Observation& o = block->observations[failing[0]];
    *error = std::to_string(failing.size()) + " observation(s) do not project at the start values, "
             "e.g. point " + block->points[o.point].id + " in image " + block->images[o.image].id;
    return false;
  }

  // The unknowns: corrections δ to the start values, scaled so that each
  // moves the whitened residuals by about one unit (ParameterBlock).
  const std::vector<std::vector<double>> scales = ParameterScales(*block, space);
  for (size_t b = 0; b < space.blocks().size(); ++b) space.blocks()[b].StartCorrections(scales[b]);

  const bool universal = options.residual == ResidualKind::kUniversal;
  std::vector<ResidualLayout> layouts;
  for (int j = 0; j < num_images; ++j) layouts.push_back(LayoutFor(space, j, space.blocks()));
  TableManager tables(block, &space, universal);
  // How each image's residuals take their parameter Jacobian: the table
  // choice times that.
  for (int j = 0; j < num_images; ++j) {
    tables.set_u_fixed(j, UniversalResidual::UFixedFor(block->images[j].chain, layouts[j]));
  }
  if (!tables.Initialise(error)) return false;

  ceres::Problem::Options problem_options;
  problem_options.evaluation_callback = &tables;
  ceres::Problem problem(problem_options);
  // Blocks enter the problem with the residuals that use them: a block no
  // observation or prior reaches is not an unknown.
  std::vector<bool> used_block(space.blocks().size(), false);

  auto make_loss = [&]() -> ceres::LossFunction* {
    switch (options.loss) {
      case LossKind::kHuber:
        return new ceres::HuberLoss(options.loss_scale);
      case LossKind::kCauchy:
        return new ceres::CauchyLoss(options.loss_scale);
      case LossKind::kNone:
        return nullptr;
    }
    return nullptr;
  };

  int num_equations = 0;
  std::vector<bool> in_problem(num_points, false);
  // Residual blocks ordered by image, then segment: Ceres evaluates them in
  // this order, so each image's table stays in cache (DESIGN.md).
  std::vector<int> order(block->observations.size());
  std::vector<std::pair<int, int>> keys(block->observations.size());
  for (size_t k = 0; k < order.size(); ++k) {
    const Observation& o = block->observations[k];
    order[k] = static_cast<int>(k);
    const models::SegmentTable& t = tables.table(o.image);
    keys[k] = {o.image, universal && !t.direct() ? t.FindIndex(block->points[o.point].Xbar) : 0};
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return keys[a] < keys[b]; });
  for (int k : order) {
    const Observation& o = block->observations[k];
    if (!determined[o.point]) continue;
    const Eigen::Matrix2d sqrt_info = o.sigma.cwiseInverse().asDiagonal();
    models::ImageChain* chain = &block->images[o.image].chain;
    ceres::CostFunction* cost;
    if (universal) {
      auto* r = new UniversalResidual(chain, tables.table_ptr(o.image), &layouts[o.image], o.xp,
                                      sqrt_info);
      tables.AddResidual(o.image, o.point, r);
      cost = r;
    } else {
      cost = new RigorousChainResidual(chain, &layouts[o.image], o.xp, sqrt_info);
    }
    std::vector<double*> blocks = {block->points[o.point].Xbar.data()};
    for (int b : space.image_blocks(o.image)) {
      if (space.blocks()[b].delta.empty()) continue;
      blocks.push_back(space.blocks()[b].delta.data());
      used_block[b] = true;
    }
    problem.AddResidualBlock(cost, make_loss(), blocks);
    in_problem[o.point] = true;
    num_equations += 2;
  }
  const int fixed_control = AddControl(block, in_problem, &problem, &num_equations);
  if (!AddDistances(block, in_problem, &problem, &num_equations, error)) return false;
  if (fixed_control > 0) {
    result->datum += " (" + std::to_string(fixed_control) +
                     " control coordinate(s) with σ = 0 fixed: constants of the problem)";
  }
  for (const ParamPrior& prior : block->param_priors) {
    int b = -1, index = -1;
    if (!space.FindFParam(*block, prior.image, prior.param, &b, &index)) {
      *error = "image " + block->images[prior.image].id + ": its taking model has no parameter '" +
               prior.param + "' for a prior";
      return false;
    }
    const ParameterBlock& pb = space.blocks()[b];
    if (pb.tangent_index[index] < 0) {
      *error = "image " + block->images[prior.image].id + ": a prior on '" + prior.param +
               "', which the adjustment keeps fixed";
      return false;
    }
    problem.AddResidualBlock(
        new ParamPriorResidual(static_cast<int>(pb.delta.size()), pb.tangent_index[index],
                               (prior.value - pb.reference[index]) / pb.scale[index],
                               prior.sigma / pb.scale[index]),
        nullptr, space.blocks()[b].delta.data());
    used_block[b] = true;
    num_equations += 1;
  }
  for (const AttitudePrior& prior : block->attitude_priors) {
    int b = -1, offset = -1;
    if (!RotationOf(*block, space, prior.image, &b, &offset)) {
      *error = "image " + block->images[prior.image].id + ": no rotation for an attitude prior";
      return false;
    }
    const ParameterBlock& pb = space.blocks()[b];
    if (pb.tangent_index[offset] < 0) {
      *error = "image " + block->images[prior.image].id +
               ": an attitude prior on a rotation the adjustment keeps fixed";
      return false;
    }
    AttitudePriorFunctor* functor = new AttitudePriorFunctor{prior.q, prior.sigma, offset};
    functor->tangent = pb.tangent_index[offset];
    for (int k = 0; k < 4; ++k) functor->reference[k] = pb.reference[offset + k];
    auto* cost = new ceres::DynamicAutoDiffCostFunction<AttitudePriorFunctor, 4>(functor);
    cost->AddParameterBlock(static_cast<int>(pb.delta.size()));
    cost->SetNumResiduals(3);
    problem.AddResidualBlock(cost, nullptr, space.blocks()[b].delta.data());
    used_block[b] = true;
    num_equations += 3;
  }

  // Unknowns: free parameters of the blocks in the problem, and points.
  int num_unknowns = 0;
  for (size_t b = 0; b < space.blocks().size(); ++b) {
    if (used_block[b]) num_unknowns += space.blocks()[b].TangentSize();
  }
  for (int i = 0; i < num_points; ++i) num_unknowns += in_problem[i] ? 3 : 0;
  num_unknowns -= fixed_control;
  result->num_observations = num_equations;
  result->num_unknowns = num_unknowns;
  result->redundancy = num_equations - num_unknowns;

  ceres::Solver::Options solver;
  ceres::StringToLinearSolverType(Upper(options.linear_solver), &solver.linear_solver_type);
  ceres::StringToPreconditionerType(Upper(options.preconditioner), &solver.preconditioner_type);
  ceres::StringToSparseLinearAlgebraLibraryType(Upper(options.sparse_linear_algebra_library),
                                                &solver.sparse_linear_algebra_library_type);
  solver.max_num_iterations = options.num_iterations;
  solver.num_threads = options.num_threads > 0
                           ? options.num_threads
                           : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  solver.minimizer_progress_to_stdout = options.progress;
  solver.function_tolerance = options.function_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.update_state_every_iteration = true;
  StickyCallback sticky(&tables);
  if (universal) solver.callbacks.push_back(&sticky);
  if (solver.linear_solver_type == ceres::SPARSE_SCHUR ||
      solver.linear_solver_type == ceres::DENSE_SCHUR ||
      solver.linear_solver_type == ceres::ITERATIVE_SCHUR) {
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    // Points joined by a distance are not eliminated first (the first group
    // must be an independent set).
    std::vector<bool> joined(num_points, false);
    for (const DistanceObservation& d : block->distances) joined[d.point1] = joined[d.point2] = true;
    for (int i = 0; i < num_points; ++i) {
      if (in_problem[i]) ordering->AddElementToGroup(block->points[i].Xbar.data(), joined[i] ? 1 : 0);
    }
    for (size_t b = 0; b < space.blocks().size(); ++b) {
      if (used_block[b]) ordering->AddElementToGroup(space.blocks()[b].delta.data(), 1);
    }
    solver.linear_solver_ordering = ordering;
  }
  std::string solver_error;
  if (!solver.IsValid(&solver_error)) {
    *error = "solver options: " + solver_error;
    return false;
  }

  const auto start = std::chrono::steady_clock::now();
  ceres::Solve(solver, &problem, &result->summary);
  result->seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!SolveStayedFinite(*block, result->summary, error)) return false;
  // The state at the solution (Ceres' last evaluation may have been a
  // rejected trial point): parameters, chains and tables.
  tables.PrepareForEvaluation(/*evaluate_jacobians=*/false, /*new_evaluation_point=*/true);
  result->table_builds = tables.builds();
  result->table_refreshes = tables.refreshes();

  // Residuals at the solution, rigorous chain, without the robust loss.
  double vPv = 0.0, sum_v2 = 0.0, sum_v2_observed = 0.0;
  int n_v = 0;
  result->observations.resize(block->observations.size());
  std::map<int, ImageStats> per_image;
  for (size_t k = 0; k < block->observations.size(); ++k) {
    const Observation& o = block->observations[k];
    ObservationResult& r = result->observations[k];
    const models::ImageChain& chain = block->images[o.image].chain;
    if (!determined[o.point] ||
        !ObservationResiduals(chain, block->points[o.point].Xbar, o.xp, &r.v, &r.v_observed)) {
      r.valid = false;
      continue;
    }
    result->residual_space_corrected |= chain.corrects_observation();
    sum_v2_observed += r.v_observed.squaredNorm();
    r.normalized = r.v.cwiseQuotient(o.sigma);
    r.flagged = r.normalized.cwiseAbs().maxCoeff() > options.flag_threshold;
    vPv += r.normalized.squaredNorm();
    sum_v2 += r.v.squaredNorm();
    n_v += 2;
  }
  for (int i = 0; i < num_points; ++i) {
    const ObjectPoint& p = block->points[i];
    if (p.kind == PointKind::kControl && in_problem[i]) {
      for (int a = 0; a < 3; ++a) {
        if (p.sigma[a] > 0.0) vPv += std::pow((p.Xbar[a] - p.reference[a]) / p.sigma[a], 2);
      }
    }
  }
  for (const ParamPrior& prior : block->param_priors) {
    int b = -1, index = -1;
    space.FindFParam(*block, prior.image, prior.param, &b, &index);
    const double e = (space.blocks()[b].values[index] - prior.value) / prior.sigma;
    vPv += e * e;
  }
  for (const AttitudePrior& prior : block->attitude_priors) {
    int b = -1, offset = -1;
    RotationOf(*block, space, prior.image, &b, &offset);
    AttitudePriorFunctor f{prior.q, prior.sigma, offset};
    double r3[3];
    f.Residual(space.blocks()[b].values.data() + offset, r3);
    vPv += r3[0] * r3[0] + r3[1] * r3[1] + r3[2] * r3[2];
  }
  DistanceResults(*block, result, &vPv);
  result->sigma0 = result->redundancy > 0 ? std::sqrt(vPv / result->redundancy) : 0.0;
  result->rms_image_residual = n_v > 0 ? std::sqrt(sum_v2 / n_v) : 0.0;
  result->rms_observed_residual = n_v > 0 ? std::sqrt(sum_v2_observed / n_v) : 0.0;
  result->rms_observed_vector = n_v > 0 ? std::sqrt(2.0 * sum_v2_observed / n_v) : 0.0;

  // Per image and per camera statistics, flagged observations.
  result->images.resize(num_images);
  result->cameras.resize(block->cameras.size());
  std::vector<double> image_v2(num_images, 0.0), image_n2(num_images, 0.0), camera_v2(block->cameras.size(), 0.0);
  for (int j = 0; j < num_images; ++j) result->images[j].id = block->images[j].id;
  for (size_t c = 0; c < block->cameras.size(); ++c) result->cameras[c].id = block->cameras[c].id;
  for (const Image& image : block->images) ++result->cameras[image.camera].images;
  for (size_t k = 0; k < block->observations.size(); ++k) {
    const ObservationResult& r = result->observations[k];
    if (!r.valid) continue;
    const Observation& o = block->observations[k];
    ImageStats& s = result->images[o.image];
    ++s.observations;
    image_v2[o.image] += r.v.squaredNorm();
    image_n2[o.image] += r.normalized.squaredNorm();
    const int c = block->images[o.image].camera;
    ++result->cameras[c].observations;
    camera_v2[c] += r.v.squaredNorm();
    if (r.flagged) {
      ++s.flagged;
      result->flagged.push_back(static_cast<int>(k));
    }
  }
  for (int j = 0; j < num_images; ++j) {
    ImageStats& s = result->images[j];
    if (s.observations > 0) {
      s.rms = std::sqrt(image_v2[j] / (2.0 * s.observations));
      s.rms_normalized = std::sqrt(image_n2[j] / (2.0 * s.observations));
    }
  }
  for (size_t c = 0; c < block->cameras.size(); ++c) {
    if (result->cameras[c].observations > 0) {
      result->cameras[c].rms = std::sqrt(camera_v2[c] / (2.0 * result->cameras[c].observations));
    }
  }
  std::sort(result->flagged.begin(), result->flagged.end(), [&](int a, int b) {
    return result->observations[a].normalized.cwiseAbs().maxCoeff() >
           result->observations[b].normalized.cwiseAbs().maxCoeff();
  });

  // Check points.
  double ex = 0, ey = 0, ez = 0;
  for (int i = 0; i < num_points; ++i) {
    const ObjectPoint& p = block->points[i];
    if (p.kind != PointKind::kCheck || !in_problem[i]) continue;
    const Eigen::Vector3d e = p.Xbar - p.reference;
    ex += e[0] * e[0];
    ey += e[1] * e[1];
    ez += e[2] * e[2];
    CheckPointStats& c = result->check_points;
    c.max_abs_x = std::max(c.max_abs_x, std::abs(e[0]));
    c.max_abs_y = std::max(c.max_abs_y, std::abs(e[1]));
    c.max_abs_z = std::max(c.max_abs_z, std::abs(e[2]));
    ++c.count;
  }
  if (result->check_points.count > 0) {
    const double n = result->check_points.count;
    result->check_points.rmse_x = std::sqrt(ex / n);
    result->check_points.rmse_y = std::sqrt(ey / n);
    result->check_points.rmse_z = std::sqrt(ez / n);
  }

  // Tables at the solution.
  for (int j = 0; j < num_images; ++j) {
    result->segments.push_back(universal ? tables.table(j).num_segments() : 0);
    result->table_max_error.push_back(universal ? tables.table(j).stats().max_error : 0.0);
    result->evaluation.push_back(universal ? tables.choice(j) : models::EvaluationChoice{});
  }

  // Precision. Never 0 for an undetermined unknown: NaN until the covariance
  // gives it; fixed ones are known (0).
  const double unknown = std::numeric_limits<double>::quiet_NaN();
  result->point_sigma.assign(num_points, Eigen::Vector3d::Constant(unknown));
  result->image_position_sigma.assign(num_images, Eigen::Vector3d::Constant(unknown));
  result->image_rotation_sigma.assign(num_images, Eigen::Vector3d::Constant(unknown));
  SetFixedSigmasToZero(*block, space, result);
  // image_params: where each entry sits (block, index), for its σ below.
  std::vector<std::pair<const ParameterBlock*, size_t>> image_param_at;
  for (ParameterBlock& pb : space.blocks()) {
    for (size_t i = 0; i < pb.values.size(); ++i) {
      if (pb.param_scopes[i] == models::ParamScope::kImage) {
        if (!pb.free[i] || pb.QuaternionAt(static_cast<int>(i)) >= 0 || pb.owner < 0) continue;
        const models::ImageChain& chain = block->images[pb.owner].chain;
        bool centre = false;
        for (const auto& [p, d_eye] : PositionParams(chain)) {
          centre = centre || chain.F().model->params_info()[p].name == pb.param_names[i];
        }
        if (centre) continue;
        result->image_params.push_back(
            {block->images[pb.owner].id, pb.param_names[i], pb.values[i], unknown, true});
        image_param_at.push_back({&pb, i});
        continue;
      }
      result->camera_params.push_back(
          {pb.name, pb.param_names[i], pb.values[i], pb.free[i] ? unknown : 0.0, pb.free[i]});
    }
  }
  if (options.compute_covariance && result->IsSolutionUsable()) {
    ceres::Covariance::Options cov_options;
    cov_options.algorithm_type = ceres::SPARSE_QR;
    cov_options.num_threads = solver.num_threads;
    ceres::Covariance covariance(cov_options);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (int i = 0; i < num_points; ++i) {
      if (in_problem[i]) pairs.push_back({block->points[i].Xbar.data(), block->points[i].Xbar.data()});
    }
    for (size_t b = 0; b < space.blocks().size(); ++b) {
      if (used_block[b]) pairs.push_back({space.blocks()[b].delta.data(), space.blocks()[b].delta.data()});
    }
    const double s0 = result->sigma0 > 0.0 ? result->sigma0 : 1.0;
    if (covariance.Compute(pairs, &problem)) {
      result->covariance_ok = true;
      result->covariance_message = "a-posteriori: sigma0 * sqrt(q), q from ceres::Covariance (SPARSE_QR)";
      for (int i = 0; i < num_points; ++i) {
        if (!in_problem[i]) continue;
        Eigen::Matrix<double, 3, 3, Eigen::RowMajor> C;
        covariance.GetCovarianceBlock(block->points[i].Xbar.data(), block->points[i].Xbar.data(), C.data());
        result->point_sigma[i] = s0 * C.diagonal().cwiseMax(0.0).cwiseSqrt();
      }
      std::map<const ParameterBlock*, std::vector<double>> block_sigma;
      for (size_t bi = 0; bi < space.blocks().size(); ++bi) {
        ParameterBlock& pb = space.blocks()[bi];
        if (!used_block[bi]) continue;
        const int n = static_cast<int>(pb.values.size());
        const int m = static_cast<int>(pb.delta.size());
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Cd(m, m);
        covariance.GetCovarianceBlock(pb.delta.data(), pb.delta.data(), Cd.data());
        // Of the parameters: P·C_δ·Pᵀ with P = ∂values/∂δ.
        const Eigen::MatrixXd P = pb.CorrectionJacobian();
        const Eigen::MatrixXd C = P * Cd * P.transpose();
        std::vector<double> sig(n);
        for (int i = 0; i < n; ++i) {
          sig[i] = pb.free[i] && pb.QuaternionAt(i) < 0 ? s0 * std::sqrt(std::max(0.0, C(i, i))) : 0.0;
        }
        block_sigma[&pb] = sig;
        if (pb.scope != models::ParamScope::kImage || pb.owner < 0) continue;
        // σ of the projection centre: E·C·Eᵀ with E = ∂eye/∂(this block).
        {
          const models::ImageChain& chain = block->images[pb.owner].chain;
          const ColumnMap& map = space.columns(pb.owner);
          Eigen::Matrix<double, 3, Eigen::Dynamic> E = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, n);
          for (const auto& [p, d_eye] : PositionParams(chain)) {
            if (map.block[chain.F_offset() + p] == static_cast<int>(bi)) {
              E.col(map.index[chain.F_offset() + p]) += d_eye;
            }
          }
          const Eigen::Matrix3d C_eye = E * C * E.transpose();
          result->image_position_sigma[pb.owner] = s0 * C_eye.diagonal().cwiseMax(0.0).cwiseSqrt();
        }
        // The rotation: ω φ κ from the covariance of its corrections.
        for (size_t run = 0; run < pb.quaternion_offsets.size(); ++run) {
          const int o = pb.quaternion_offsets[run];
          const int t = pb.tangent_index[o];
          if (t < 0) continue;
          result->image_rotation_sigma[pb.owner] =
              s0 * RotationSigma(pb, static_cast<int>(run), Cd.block(t, t, 3, 3));
        }
      }
      for (size_t k = 0; k < result->image_params.size(); ++k) {
        auto it = block_sigma.find(image_param_at[k].first);
        if (it != block_sigma.end()) result->image_params[k].sigma = it->second[image_param_at[k].second];
      }
      for (ParamEstimate& e : result->camera_params) {
        for (const auto& [pb, sig] : block_sigma) {
          if (pb->name != e.block) continue;
          for (size_t i = 0; i < pb->param_names.size(); ++i) {
            if (pb->param_names[i] == e.name) e.sigma = sig[i];
          }
        }
      }
    } else {
      result->covariance_message = "ceres::Covariance failed: the normal matrix is rank deficient "
                                   "(datum defect or undetermined parameters)";
    }
  } else if (!options.compute_covariance) {
    result->covariance_message = "not computed (--covariance=false)";
  }
  // An image no determined observation reaches is not adjusted: no σ.
  for (int j = 0; j < num_images; ++j) {
    if (result->images[j].observations == 0) {
      result->image_position_sigma[j].setConstant(std::numeric_limits<double>::quiet_NaN());
      result->image_rotation_sigma[j].setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  }
  return true;
}

bool UFixedPerImage(const Block& block, std::vector<bool>* u_fixed, std::string* error) {
  u_fixed->assign(block.images.size(), false);
  ParameterSpace space;
  if (!ParameterSpace::Build(block, &space, error)) return false;
  // The corrections' layout as Adjust starts it (scales do not matter here).
  for (ParameterBlock& pb : space.blocks()) pb.StartCorrections({});
  for (int j = 0; j < static_cast<int>(block.images.size()); ++j) {
    (*u_fixed)[j] =
        UniversalResidual::UFixedFor(block.images[j].chain, LayoutFor(space, j, space.blocks()));
  }
  return true;
}

}  // namespace uniat::adjust
