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
#include "adjust/precision.h"
#include "adjust/statistics.h"
#include "adjust/table_refresh.h"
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
  for (double level : {alpha0, beta0, alpha_global}) {
    if (!(level > 0.0 && level < 1.0)) {
      *error = "the significance levels alpha0, alpha_global and the power beta0 must be in (0, 1)";
      return false;
    }
  }
  if (max_snooping_removals < 0 || max_snooping_removals > 1000000) {
    *error = "max_snooping_removals must be in [0, 1000000]";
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

// What the steps of Adjust share about the problem they set up.
struct ProblemSetup {
  std::vector<bool> determined;  // per point: seen in >= 2 images, or control seen once
  std::vector<bool> in_problem;  // per point: an unknown of the problem
  std::vector<bool> used_block;  // per parameter block: reached by a residual (an unknown)
  int num_equations = 0;         // scalar observation equations
  bool minimal_constraints = false;  // the datum is ChooseDatum's (a free network)
  // Per block observation: its residual block (nullptr if not in the problem).
  std::vector<ceres::ResidualBlockId> image_residual;
  // The other observations' residual blocks: control, parameter priors,
  // attitude priors (groups 0, 1, 2 of the variance components).
  std::vector<std::pair<int, ceres::ResidualBlockId>> other_residual;
  int fixed_control = 0;  // control coordinates with σ = 0: constants (AddControl)
};

// The control points' residuals. A coordinate with σ = 0 is fixed: set to
// its reference and held constant (the point's block constant, or a
// ceres::SubsetManifold over the fixed axes), not weighted. Adds the
// weighted coordinates to *num_equations; returns the number of fixed ones.
void AddControl(Block* block, ceres::Problem* problem, ProblemSetup* setup) {
  for (size_t i = 0; i < block->points.size(); ++i) {
    ObjectPoint& p = block->points[i];
    if (p.kind != PointKind::kControl || !setup->in_problem[i]) continue;
    std::vector<int> constant;
    for (int a = 0; a < 3; ++a) {
      if (p.sigma[a] == 0.0) {
        constant.push_back(a);
        p.Xbar[a] = p.reference[a];
      }
    }
    setup->fixed_control += static_cast<int>(constant.size());
    setup->num_equations += 3 - static_cast<int>(constant.size());
    if (constant.size() == 3) {
      problem->SetParameterBlockConstant(p.Xbar.data());
      continue;
    }
    setup->other_residual.push_back(
        {0, problem->AddResidualBlock(new ControlResidual(p.reference, p.sigma), nullptr,
                                      p.Xbar.data())});
    if (!constant.empty()) {
      problem->SetManifold(p.Xbar.data(), new ceres::SubsetManifold(3, constant));
    }
  }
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


// "X0 of image 101": the parameter behind correction `tangent` of `pb`.
std::string UnknownName(const ParameterBlock& pb, int tangent) {
  for (size_t i = 0; i < pb.values.size(); ++i) {
    const int t = pb.tangent_index[i];
    if (t < 0) continue;
    const int run = pb.QuaternionAt(static_cast<int>(i));
    if (run < 0 && t == tangent) return pb.param_names[i] + " of " + pb.name;
    if (run >= 0 && tangent >= t && tangent < t + 3) {
      return "the rotation (correction " + std::to_string(tangent - t + 1) + " of 3) of " + pb.name;
    }
  }
  return "unknown " + std::to_string(tangent) + " of " + pb.name;
}

using ImageParamAt = std::vector<std::pair<const ParameterBlock*, size_t>>;

// σ = s0·sqrt(q) of the points, and of every free parameter of the blocks in
// the problem (`other_of`: block → its index in the precision, or -1).
void SigmasFromPrecision(const Block& block, const ParameterSpace& space, const Precision& precision,
                         const std::vector<int>& point_of, const std::vector<int>& other_of,
                         double s0, const ImageParamAt& image_param_at, AdjustResult* result) {
  for (size_t i = 0; i < point_of.size(); ++i) {
    if (point_of[i] < 0) continue;
    result->point_sigma[i] = s0 * precision.Sigma_pp(point_of[i]).diagonal().cwiseMax(0.0).cwiseSqrt();
  }
  std::map<const ParameterBlock*, std::vector<double>> block_sigma;
  for (size_t bi = 0; bi < space.blocks().size(); ++bi) {
    const ParameterBlock& pb = space.blocks()[bi];
    if (other_of[bi] < 0) continue;
    const int n = static_cast<int>(pb.values.size());
    const Eigen::MatrixXd Cd = precision.Sigma_cc(other_of[bi], other_of[bi]);  // of δ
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
    const models::ImageChain& chain = block.images[pb.owner].chain;
    const ColumnMap& map = space.columns(pb.owner);
    Eigen::Matrix<double, 3, Eigen::Dynamic> E = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, n);
    for (const auto& [p, d_eye] : PositionParams(chain)) {
      if (map.block[chain.F_offset() + p] == static_cast<int>(bi)) {
        E.col(map.index[chain.F_offset() + p]) += d_eye;
      }
    }
    const Eigen::Matrix3d C_eye = E * C * E.transpose();
    result->image_position_sigma[pb.owner] = s0 * C_eye.diagonal().cwiseMax(0.0).cwiseSqrt();
    // The rotation: ω φ κ from the covariance of its corrections.
    for (size_t run = 0; run < pb.quaternion_offsets.size(); ++run) {
      const int t = pb.tangent_index[pb.quaternion_offsets[run]];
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
}

// vᵀPv and Σ r per observation group: the image coordinates of each camera,
// control, parameter priors, attitude priors (groups without observations
// are left out).
void VarianceComponentsAtSolution(const Block& block, const ProblemSetup& setup,
                                  const Precision& precision, AdjustResult* result) {
  std::vector<AdjustResult::VarianceComponent> groups(block.cameras.size() + 3);
  for (size_t c = 0; c < block.cameras.size(); ++c) {
    groups[c].group = "image coordinates of camera " + block.cameras[c].id;
  }
  const size_t base = block.cameras.size();
  groups[base].group = "control";
  groups[base + 1].group = "parameter priors (GNSS)";
  groups[base + 2].group = "attitude priors";
  for (size_t k = 0; k < result->observations.size(); ++k) {
    const ObservationResult& o = result->observations[k];
    if (!o.valid || !o.r.allFinite()) continue;
    AdjustResult::VarianceComponent& g = groups[block.images[block.observations[k].image].camera];
    g.observations += 2;
    g.vPv += o.normalized.squaredNorm();
    g.redundancy += o.r.sum();
  }
  for (const auto& [group, id] : setup.other_residual) {
    const int k = precision.residual_index(id);
    if (k < 0) continue;
    AdjustResult::VarianceComponent& g = groups[base + group];
    g.observations += static_cast<int>(precision.Residuals(k).size());
    g.vPv += precision.Residuals(k).squaredNorm();
    g.redundancy += precision.Redundancy(k).trace();
  }
  result->variance_components.clear();
  for (AdjustResult::VarianceComponent& g : groups) {
    if (g.observations == 0) continue;
    // A group with less than one redundant observation has no estimable
    // component: its σ's stay as given.
    const double f = std::sqrt(g.vPv / g.redundancy);
    g.sigma_factor = g.redundancy >= 1.0 && std::isfinite(f) && f > 0.0 ? f : 1.0;
    result->variance_components.push_back(g);
  }
}

// Redundancy numbers, normalized residuals, minimal detectable blunders and
// the external reliability of every image observation; Σ r over every
// residual; the global test and data snooping (Baarda).
// Redundancy numbers below this: the coordinate is not controlled by the
// others (w and ∇0 undefined).
constexpr double kUncontrolled = 1e-3;

void ReliabilityAtSolution(const AdjustOptions& options, const Block& block, const ProblemSetup& setup,
                           Precision* precision, AdjustResult* result) {
  const auto start = std::chrono::steady_clock::now();
  if (!precision->ComputeRedundancy()) return;
  ReliabilitySummary& rs = result->reliability;
  rs.alpha0 = options.alpha0;
  rs.beta0 = options.beta0;
  rs.alpha_global = options.alpha_global;
  rs.critical_w = NormalQuantile(1.0 - 0.5 * options.alpha0);
  rs.delta0 = NoncentralityForPower(options.alpha0, options.beta0);
  rs.min_redundancy_number = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < result->observations.size(); ++k) {
    ObservationResult& o = result->observations[k];
    const int index = setup.image_residual[k] ? precision->residual_index(setup.image_residual[k]) : -1;
    if (!o.valid || index < 0) continue;
    const Eigen::MatrixXd& R = precision->Redundancy(index);
    const Eigen::Vector2d& sigma = block.observations[k].sigma;  // a priori
    for (int a = 0; a < 2; ++a) {
      const double r = std::max(R(a, a), 0.0);
      // An uncontrolled coordinate (r below kUncontrolled: the x' of a point
      // on two rays along their base) has v ≈ 0 and r ≈ 0 to rounding: no
      // w, no finite MDB, never snooped.
      const bool controlled = r >= kUncontrolled;
      o.r[a] = r;
      o.w[a] = controlled ? o.normalized[a] / std::sqrt(r) : std::numeric_limits<double>::quiet_NaN();
      o.mdb[a] = controlled ? std::abs(sigma[a]) * rs.delta0 / std::sqrt(r)
                            : std::numeric_limits<double>::infinity();
      o.external[a] = controlled ? rs.delta0 * std::sqrt(std::max(0.0, 1.0 - r) / r)
                                 : std::numeric_limits<double>::infinity();
      rs.min_redundancy_number = std::min(rs.min_redundancy_number, r);
      if (std::isfinite(o.mdb[a])) rs.mdb_max = std::max(rs.mdb_max, o.mdb[a]);
      if (std::isfinite(o.external[a])) rs.external_max = std::max(rs.external_max, o.external[a]);
      if (std::abs(o.w[a]) > rs.max_abs_w) {
        rs.max_abs_w = std::abs(o.w[a]);
        rs.max_abs_w_observation = static_cast<int>(k);
      }
    }
    o.snooped = (std::abs(o.w[0]) > rs.critical_w) || (std::abs(o.w[1]) > rs.critical_w);
    if (o.snooped) rs.snooped.push_back(static_cast<int>(k));
  }
  if (!std::isfinite(rs.min_redundancy_number)) rs.min_redundancy_number = 0.0;
  const auto largest_w = [&](int k) {  // NaN (uncontrolled) counts as 0
    const Eigen::Vector2d& w = result->observations[k].w;
    return std::max(std::isnan(w[0]) ? 0.0 : std::abs(w[0]), std::isnan(w[1]) ? 0.0 : std::abs(w[1]));
  };
  std::sort(rs.snooped.begin(), rs.snooped.end(),
            [&](int a, int b) { return largest_w(a) > largest_w(b); });
  rs.flagged = static_cast<int>(rs.snooped.size());
  rs.sum_redundancy = precision->SumOfRedundancyNumbers();
  rs.chi2 = result->sigma0 * result->sigma0 * result->redundancy;
  rs.chi2_critical = result->redundancy > 0 ? ChiSquareQuantile(1.0 - options.alpha_global, result->redundancy) : 0.0;
  rs.global_test_passed = result->redundancy > 0 && rs.chi2 <= rs.chi2_critical;
  rs.computed = true;
  VarianceComponentsAtSolution(block, setup, *precision, result);
  rs.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The points' covariance S-transformed to the inner-constraint datum over
// options.datum_points (every point when empty); the report names it.
void InnerConstraintDatum(const AdjustOptions& options, const Block& block,
                          const std::vector<int>& point_of, Precision* precision,
                          AdjustResult* result) {
  std::vector<int> datum;
  for (const std::string& id : options.datum_points) {
    for (size_t i = 0; i < block.points.size(); ++i) {
      if (block.points[i].id == id && point_of[i] >= 0) datum.push_back(point_of[i]);
    }
  }
  if (options.datum_points.empty()) {
    for (int p : point_of) {
      if (p >= 0) datum.push_back(p);
    }
  }
  std::string error;
  // Attitude priors observe the rotation: then only translation and scale
  // are the datum's (ChooseDatum fixes only the first image's position).
  if (!precision->TransformToInnerConstraints(datum, block.attitude_priors.empty(), &error)) {
    result->warnings.push_back("inner constraints not applied (" + error +
                               "): the points' sigma keep the minimal constraints");
    return;
  }
  result->datum += "; the points' sigma in the inner-constraint datum (minimum trace over " +
                   std::to_string(datum.size()) + " points" +
                   (options.datum_points.empty() ? ", all" : ", the project's datum_points") +
                   "), the images' sigma with the minimal constraints";
}

// σ of a point the precision keeps among the other blocks (other block `o`):
// its tangent covariance Σ_cc(o, o) on the free axes (a SubsetManifold
// holds the others: σ 0), all three axes otherwise.
Eigen::Vector3d PointSigmaFromOthers(const ceres::Problem& problem, const ObjectPoint& point,
                                     const Precision& precision, int o, double s0) {
  const Eigen::MatrixXd C = precision.Sigma_cc(o, o);
  std::vector<int> free_axes;
  if (problem.GetManifold(const_cast<double*>(point.Xbar.data())) != nullptr) {
    for (int a = 0; a < 3; ++a) {
      if (point.sigma[a] != 0.0) free_axes.push_back(a);
    }
  } else {
    free_axes = {0, 1, 2};
  }
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
  for (size_t t = 0; t < free_axes.size() && static_cast<int>(t) < C.rows(); ++t) {
    sigma[free_axes[t]] = s0 * std::sqrt(std::max(0.0, C(t, t)));
  }
  return sigma;
}

// The precision of the solution from the normal equations (precision.h):
// decided before any work (a gauge left to the solver has none); a rank
// defect names what is not determined, and every σ stays NaN.
void PrecisionAtSolution(const AdjustOptions& options, const Block& block, ParameterSpace* space,
                         ceres::Problem* problem, const std::vector<bool>& in_problem,
                         const std::vector<bool>& used_block, int num_threads,
                         const ImageParamAt& image_param_at, const ProblemSetup& setup,
                         AdjustResult* result) {
  if (!options.automatic_datum && result->datum.rfind("none", 0) == 0) {
    result->covariance_message = "not computed: no datum (gauge left to the solver)";
    return;
  }
  std::vector<double*> points, others;
  std::vector<int> point_of(block.points.size(), -1), other_of(space->blocks().size(), -1);
  std::vector<int> point_id;  // precision's point -> block point
  std::vector<std::pair<int, int>> point_as_other;  // (block point, precision's other block)
  std::vector<bool> joined(block.points.size(), false);
  for (const DistanceObservation& d : block.distances) joined[d.point1] = joined[d.point2] = true;
  for (size_t i = 0; i < block.points.size(); ++i) {
    if (!in_problem[i]) continue;
    // A control point with σ = 0 on every axis is a constant: σ 0, not an unknown.
    if (problem->IsParameterBlockConstant(const_cast<double*>(block.points[i].Xbar.data()))) {
      result->point_sigma[i].setZero();
      continue;
    }
    // Points held in part (σ = 0 on some axes: a SubsetManifold) or joined
    // by a distance (a residual reaching two points) are not eliminated:
    // they join the other blocks (σ from Σ_cc, PointSigmaFromOthers).
    if (problem->GetManifold(const_cast<double*>(block.points[i].Xbar.data())) != nullptr ||
        joined[i]) {
      point_as_other.push_back({static_cast<int>(i), static_cast<int>(others.size())});
      others.push_back(const_cast<double*>(block.points[i].Xbar.data()));
      continue;
    }
    point_of[i] = static_cast<int>(points.size());
    point_id.push_back(static_cast<int>(i));
    points.push_back(const_cast<double*>(block.points[i].Xbar.data()));
  }
  // precision's other block -> parameter block (-1: a point, point_as_other)
  std::vector<int> block_id(others.size(), -1);
  for (size_t b = 0; b < space->blocks().size(); ++b) {
    if (!used_block[b]) continue;
    other_of[b] = static_cast<int>(others.size());
    block_id.push_back(static_cast<int>(b));
    others.push_back(space->blocks()[b].delta.data());
  }
  if (options.at_solution) options.at_solution(problem, points, others);
  PrecisionOptions precision_options;
  precision_options.num_threads = num_threads;
  Precision precision;
  std::string error;
  if (!precision.Compute(*problem, points, others, precision_options, &error)) {
    const Undetermined& u = precision.undetermined();
    if (u.point >= 0) {
      error = "point " + block.points[point_id[u.point]].id + " is not determined";
    } else if (u.block >= 0 && block_id[u.block] < 0) {
      for (const auto& [i, o] : point_as_other) {
        if (o == u.block) error = "point " + block.points[i].id + " is not determined";
      }
    } else if (u.block >= 0) {
      error = UnknownName(space->blocks()[block_id[u.block]], u.index) +
              " is not determined (the first zero pivot of the reduced normal equations)";
    }
    result->covariance_message = "not computed: " + error + "; every sigma is NaN";
    result->warnings.push_back("precision " + result->covariance_message);
    return;
  }
  // The redundancy numbers first: they take Σ in the solution's own datum
  // (they do not depend on it).
  ReliabilityAtSolution(options, block, setup, &precision, result);
  if (setup.minimal_constraints && options.inner_constraints && !block.distances.empty()) {
    result->warnings.push_back(
        "inner constraints not applied: distances observe the scale, and the inner-constraint "
        "datum here is the 7-parameter one; the points' sigma keep the minimal constraints");
  } else if (setup.minimal_constraints && options.inner_constraints) {
    InnerConstraintDatum(options, block, point_of, &precision, result);
  }
  result->covariance_ok = true;
  result->covariance_message =
      "a-posteriori: sigma0 * sqrt(q), q from the normal equations (points eliminated, "
      "dense Cholesky of the reduced system)";
  const double s0 = result->sigma0 > 0.0 ? result->sigma0 : 1.0;
  SigmasFromPrecision(block, *space, precision, point_of, other_of, s0, image_param_at, result);
  for (const auto& [i, o] : point_as_other) {
    result->point_sigma[i] = PointSigmaFromOthers(*problem, block.points[i], precision, o, s0);
  }
}


// Observations refer to existing images and points; which points the
// adjustment determines: seen in >= 2 images, or control seen once.
bool DeterminedPoints(const Block& block, std::vector<bool>* determined, std::string* error) {
  const int num_images = static_cast<int>(block.images.size());
  const int num_points = static_cast<int>(block.points.size());
  std::vector<int> views(num_points, 0);
  for (const Observation& o : block.observations) {
    if (o.image < 0 || o.image >= num_images || o.point < 0 || o.point >= num_points) {
      *error = "an observation refers to an image or point that does not exist";
      return false;
    }
    ++views[o.point];
  }
  determined->assign(num_points, false);
  for (int i = 0; i < num_points; ++i) {
    (*determined)[i] = views[i] >= 2 || (views[i] >= 1 && block.points[i].kind == PointKind::kControl);
  }
  return true;
}

// The datum, named: control and projection-centre priors, the parameters the
// project fixes, minimal constraints for a free network (ChooseDatum), or
// none (the gauge left to the solver).
std::string FixDatum(const AdjustOptions& options, const Block& block,
                     const std::vector<bool>& determined, ParameterSpace* space,
                     bool* minimal_constraints) {
  bool has_control = false, has_position_prior = false, user_fixed = false;
  for (size_t i = 0; i < block.points.size(); ++i) {
    has_control = has_control || (block.points[i].kind == PointKind::kControl && determined[i]);
  }
  for (const ParamPrior& p : block.param_priors) {
    const int index = block.images[p.image].chain.F().model->ParamIndex(p.param);
    for (const auto& [q, d_eye] : PositionParams(block.images[p.image].chain)) {
      has_position_prior = has_position_prior || q == index;
    }
  }
  for (const Image& image : block.images) user_fixed = user_fixed || !image.freedom.fixed.empty();
  if (has_control || has_position_prior) {
    std::string datum = has_control ? "control points" : "";
    if (has_position_prior) datum += std::string(has_control ? " and " : "") + "projection-centre priors";
    return datum;
  }
  if (user_fixed) return "the parameters the project fixes";
  if (options.automatic_datum) {
    *minimal_constraints = true;
    return ChooseDatum(block, space, !block.attitude_priors.empty(), !block.distances.empty());
  }
  return "none: the gauge freedom is left to the solver (as BAL's bundle_adjuster does)";
}

// Every observation must project at the start values.
bool ObservationsProjectAtStart(Block* block, const ParameterSpace& space, std::string* error) {
  space.CopyToChains(block);
  std::vector<int> failing;
  for (size_t k = 0; k < block->observations.size(); ++k) {
    const Observation& o = block->observations[k];
    Eigen::Vector2d xp;
    if (!block->images[o.image].chain.Project(block->points[o.point].Xbar, &xp)) {
      failing.push_back(static_cast<int>(k));
    }
  }
  if (failing.empty()) return true;
  const Observation& o = block->observations[failing[0]];
  *error = std::to_string(failing.size()) + " observation(s) do not project at the start values, "
           "e.g. point " + block->points[o.point].id + " in image " + block->images[o.image].id;
  return false;
}

ceres::LossFunction* MakeLoss(const AdjustOptions& options) {
  switch (options.loss) {
    case LossKind::kHuber:
      return new ceres::HuberLoss(options.loss_scale);
    case LossKind::kCauchy:
      return new ceres::CauchyLoss(options.loss_scale);
    case LossKind::kNone:
      return nullptr;
  }
  return nullptr;
}

// One residual per image observation of a determined point, ordered by
// image, then segment: Ceres evaluates them in this order, so each image's
// table stays in cache (DESIGN.md).
void AddImageResiduals(const AdjustOptions& options, Block* block, ParameterSpace* space,
                       const std::vector<ResidualLayout>& layouts, TableRefresh* tables,
                       ceres::Problem* problem, ProblemSetup* setup) {
  const bool universal = options.residual == ResidualKind::kUniversal;
  std::vector<int> order(block->observations.size());
  std::vector<std::pair<int, int>> keys(block->observations.size());
  for (size_t k = 0; k < order.size(); ++k) {
    const Observation& o = block->observations[k];
    order[k] = static_cast<int>(k);
    const models::SegmentTable& t = tables->table(o.image);
    keys[k] = {o.image, universal && !t.direct() ? t.FindIndex(block->points[o.point].Xbar) : 0};
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return keys[a] < keys[b]; });
  for (int k : order) {
    const Observation& o = block->observations[k];
    if (!setup->determined[o.point]) continue;
    const Eigen::Matrix2d sqrt_info = o.sigma.cwiseInverse().asDiagonal();
    models::ImageChain* chain = &block->images[o.image].chain;
    ceres::CostFunction* cost;
    if (universal) {
      auto* r = new UniversalResidual(chain, tables->table_ptr(o.image), &layouts[o.image], o.xp,
                                      sqrt_info);
      tables->AddResidual(o.image, o.point, r);
      cost = r;
    } else {
      cost = new RigorousChainResidual(chain, &layouts[o.image], o.xp, sqrt_info);
    }
    std::vector<double*> blocks = {block->points[o.point].Xbar.data()};
    for (int b : space->image_blocks(o.image)) {
      if (space->blocks()[b].delta.empty()) continue;
      blocks.push_back(space->blocks()[b].delta.data());
      setup->used_block[b] = true;
    }
    setup->image_residual[k] = problem->AddResidualBlock(cost, MakeLoss(options), blocks);
    setup->in_problem[o.point] = true;
    setup->num_equations += 2;
  }
}

// The control points' coordinates, the priors on taking-model parameters
// (GNSS projection centres) and on rotations (attitude).
bool AddControlAndPriors(Block* block, ParameterSpace* space, ceres::Problem* problem,
                         ProblemSetup* setup, std::string* error) {
  AddControl(block, problem, setup);
  if (!AddDistances(block, setup->in_problem, problem, &setup->num_equations, error)) return false;
  for (const ParamPrior& prior : block->param_priors) {
    int b = -1, index = -1;
    if (!space->FindFParam(*block, prior.image, prior.param, &b, &index)) {
      *error = "image " + block->images[prior.image].id + ": its taking model has no parameter '" +
               prior.param + "' for a prior";
      return false;
    }
    ParameterBlock& pb = space->blocks()[b];
    if (pb.tangent_index[index] < 0) {
      *error = "image " + block->images[prior.image].id + ": a prior on '" + prior.param +
               "', which the adjustment keeps fixed";
      return false;
    }
    setup->other_residual.push_back(
        {1, problem->AddResidualBlock(
                new ParamPriorResidual(static_cast<int>(pb.delta.size()), pb.tangent_index[index],
                                       (prior.value - pb.reference[index]) / pb.scale[index],
                                       prior.sigma / pb.scale[index]),
                nullptr, pb.delta.data())});
    setup->used_block[b] = true;
    setup->num_equations += 1;
  }
  for (const AttitudePrior& prior : block->attitude_priors) {
    int b = -1, offset = -1;
    if (!RotationOf(*block, *space, prior.image, &b, &offset)) {
      *error = "image " + block->images[prior.image].id + ": no rotation for an attitude prior";
      return false;
    }
    ParameterBlock& pb = space->blocks()[b];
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
    setup->other_residual.push_back({2, problem->AddResidualBlock(cost, nullptr, pb.delta.data())});
    setup->used_block[b] = true;
    setup->num_equations += 3;
  }
  return true;
}

// Unknowns: free parameters of the blocks in the problem, and points.
void CountRedundancy(const Block& block, const ParameterSpace& space, const ProblemSetup& setup,
                     AdjustResult* result) {
  int num_unknowns = 0;
  for (size_t b = 0; b < space.blocks().size(); ++b) {
    if (setup.used_block[b]) num_unknowns += space.blocks()[b].TangentSize();
  }
  for (size_t i = 0; i < block.points.size(); ++i) num_unknowns += setup.in_problem[i] ? 3 : 0;
  num_unknowns -= setup.fixed_control;  // σ = 0: constants, not unknowns
  result->num_observations = setup.num_equations;
  result->num_unknowns = num_unknowns;
  result->redundancy = setup.num_equations - num_unknowns;
}

// Ceres' options from ours; the Schur solvers eliminate the points first.
bool SolverOptionsFor(const AdjustOptions& options, Block* block, ParameterSpace* space,
                      const ProblemSetup& setup, ceres::Solver::Options* solver, std::string* error) {
  ceres::StringToLinearSolverType(Upper(options.linear_solver), &solver->linear_solver_type);
  ceres::StringToPreconditionerType(Upper(options.preconditioner), &solver->preconditioner_type);
  ceres::StringToSparseLinearAlgebraLibraryType(Upper(options.sparse_linear_algebra_library),
                                                &solver->sparse_linear_algebra_library_type);
  solver->max_num_iterations = options.num_iterations;
  solver->num_threads = options.num_threads > 0
                            ? options.num_threads
                            : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  solver->minimizer_progress_to_stdout = options.progress;
  solver->function_tolerance = options.function_tolerance;
  solver->parameter_tolerance = options.parameter_tolerance;
  solver->gradient_tolerance = options.gradient_tolerance;
  solver->update_state_every_iteration = true;
  if (solver->linear_solver_type == ceres::SPARSE_SCHUR ||
      solver->linear_solver_type == ceres::DENSE_SCHUR ||
      solver->linear_solver_type == ceres::ITERATIVE_SCHUR) {
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    // Points joined by a distance are not eliminated first (the first group
    // must be an independent set).
    std::vector<bool> joined(block->points.size(), false);
    for (const DistanceObservation& d : block->distances) joined[d.point1] = joined[d.point2] = true;
    for (size_t i = 0; i < block->points.size(); ++i) {
      if (setup.in_problem[i]) ordering->AddElementToGroup(block->points[i].Xbar.data(), joined[i] ? 1 : 0);
    }
    for (size_t b = 0; b < space->blocks().size(); ++b) {
      if (setup.used_block[b]) ordering->AddElementToGroup(space->blocks()[b].delta.data(), 1);
    }
    solver->linear_solver_ordering = ordering;
  }
  std::string solver_error;
  if (!solver->IsValid(&solver_error)) {
    *error = "solver options: " + solver_error;
    return false;
  }
  return true;
}

// vᵀPv of the control points and the priors at the solution.
double PriorsWeightedSquares(const Block& block, const ParameterSpace& space,
                             const ProblemSetup& setup) {
  double vPv = 0.0;
  for (size_t i = 0; i < block.points.size(); ++i) {
    const ObjectPoint& p = block.points[i];
    if (p.kind != PointKind::kControl || !setup.in_problem[i]) continue;
    for (int a = 0; a < 3; ++a) {  // σ = 0: a constant, no observation
      if (p.sigma[a] > 0.0) vPv += std::pow((p.Xbar[a] - p.reference[a]) / p.sigma[a], 2);
    }
  }
  for (const ParamPrior& prior : block.param_priors) {
    int b = -1, index = -1;
    space.FindFParam(block, prior.image, prior.param, &b, &index);
    const double e = (space.blocks()[b].values[index] - prior.value) / prior.sigma;
    vPv += e * e;
  }
  for (const AttitudePrior& prior : block.attitude_priors) {
    int b = -1, offset = -1;
    RotationOf(block, space, prior.image, &b, &offset);
    AttitudePriorFunctor f{prior.q, prior.sigma, offset};
    double r3[3];
    f.Residual(space.blocks()[b].values.data() + offset, r3);
    vPv += r3[0] * r3[0] + r3[1] * r3[1] + r3[2] * r3[2];
  }
  return vPv;
}

// Residuals at the solution, rigorous chain, without the robust loss; σ0 and
// the RMS of the image residuals.
void ResidualsAtSolution(const AdjustOptions& options, const Block& block,
                         const ParameterSpace& space, const ProblemSetup& setup,
                         AdjustResult* result) {
  double vPv = 0.0, sum_v2 = 0.0, sum_v2_observed = 0.0;
  int n_v = 0;
  result->observations.resize(block.observations.size());
  for (size_t k = 0; k < block.observations.size(); ++k) {
    const Observation& o = block.observations[k];
    ObservationResult& r = result->observations[k];
    const models::ImageChain& chain = block.images[o.image].chain;
    if (!setup.determined[o.point] ||
        !ObservationResiduals(chain, block.points[o.point].Xbar, o.xp, &r.v, &r.v_observed)) {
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
  vPv += PriorsWeightedSquares(block, space, setup);
  DistanceResults(block, result, &vPv);
  result->sigma0 = result->redundancy > 0 ? std::sqrt(vPv / result->redundancy) : 0.0;
  result->rms_image_residual = n_v > 0 ? std::sqrt(sum_v2 / n_v) : 0.0;
  result->rms_observed_residual = n_v > 0 ? std::sqrt(sum_v2_observed / n_v) : 0.0;
  result->rms_observed_vector = n_v > 0 ? std::sqrt(2.0 * sum_v2_observed / n_v) : 0.0;
}

// Per image and per camera statistics; flagged observations, largest |v/σ|
// first.
void ImageAndCameraStats(const Block& block, AdjustResult* result) {
  const int num_images = static_cast<int>(block.images.size());
  result->images.resize(num_images);
  result->cameras.resize(block.cameras.size());
  std::vector<double> image_v2(num_images, 0.0), image_n2(num_images, 0.0),
      camera_v2(block.cameras.size(), 0.0);
  for (int j = 0; j < num_images; ++j) result->images[j].id = block.images[j].id;
  for (size_t c = 0; c < block.cameras.size(); ++c) result->cameras[c].id = block.cameras[c].id;
  for (const Image& image : block.images) ++result->cameras[image.camera].images;
  for (size_t k = 0; k < block.observations.size(); ++k) {
    const ObservationResult& r = result->observations[k];
    if (!r.valid) continue;
    const Observation& o = block.observations[k];
    ImageStats& s = result->images[o.image];
    ++s.observations;
    image_v2[o.image] += r.v.squaredNorm();
    image_n2[o.image] += r.normalized.squaredNorm();
    const int c = block.images[o.image].camera;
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
  for (size_t c = 0; c < block.cameras.size(); ++c) {
    if (result->cameras[c].observations > 0) {
      result->cameras[c].rms = std::sqrt(camera_v2[c] / (2.0 * result->cameras[c].observations));
    }
  }
  std::sort(result->flagged.begin(), result->flagged.end(), [&](int a, int b) {
    return result->observations[a].normalized.cwiseAbs().maxCoeff() >
           result->observations[b].normalized.cwiseAbs().maxCoeff();
  });
}

// RMSE and largest |Δ| per axis of the check points (adjusted − reference).
void CheckPointStatistics(const Block& block, const ProblemSetup& setup, AdjustResult* result) {
  double ex = 0, ey = 0, ez = 0;
  CheckPointStats& c = result->check_points;
  for (size_t i = 0; i < block.points.size(); ++i) {
    const ObjectPoint& p = block.points[i];
    if (p.kind != PointKind::kCheck || !setup.in_problem[i]) continue;
    const Eigen::Vector3d e = p.Xbar - p.reference;
    ex += e[0] * e[0];
    ey += e[1] * e[1];
    ez += e[2] * e[2];
    c.max_abs_x = std::max(c.max_abs_x, std::abs(e[0]));
    c.max_abs_y = std::max(c.max_abs_y, std::abs(e[1]));
    c.max_abs_z = std::max(c.max_abs_z, std::abs(e[2]));
    ++c.count;
  }
  if (c.count > 0) {
    c.rmse_x = std::sqrt(ex / c.count);
    c.rmse_y = std::sqrt(ey / c.count);
    c.rmse_z = std::sqrt(ez / c.count);
  }
}

// Segment tables at the solution, per image.
void TablesAtSolution(bool universal, const TableRefresh& tables, int num_images,
                      AdjustResult* result) {
  result->table_builds = tables.builds();
  result->table_refreshes = tables.refreshes();
  for (int j = 0; j < num_images; ++j) {
    result->segments.push_back(universal ? tables.table(j).num_segments() : 0);
    result->table_max_error.push_back(universal ? tables.table(j).stats().max_error : 0.0);
    result->evaluation.push_back(universal ? tables.choice(j) : models::EvaluationChoice{});
  }
}

// Never σ 0 for an undetermined unknown: NaN until the precision gives it;
// fixed ones are known (0). Lists the camera- and block-scope parameters and
// the free image-scope parameters beyond the centre and rotation, with where
// each image parameter sits (block, index).
ImageParamAt StartSigmas(const Block& block, ParameterSpace* space, AdjustResult* result) {
  const double unknown = std::numeric_limits<double>::quiet_NaN();
  result->point_sigma.assign(block.points.size(), Eigen::Vector3d::Constant(unknown));
  result->image_position_sigma.assign(block.images.size(), Eigen::Vector3d::Constant(unknown));
  result->image_rotation_sigma.assign(block.images.size(), Eigen::Vector3d::Constant(unknown));
  SetFixedSigmasToZero(block, *space, result);
  ImageParamAt image_param_at;
  for (ParameterBlock& pb : space->blocks()) {
    for (size_t i = 0; i < pb.values.size(); ++i) {
      if (pb.param_scopes[i] == models::ParamScope::kImage) {
        if (!pb.free[i] || pb.QuaternionAt(static_cast<int>(i)) >= 0 || pb.owner < 0) continue;
        const models::ImageChain& chain = block.images[pb.owner].chain;
        bool centre = false;
        for (const auto& [p, d_eye] : PositionParams(chain)) {
          centre = centre || chain.F().model->params_info()[p].name == pb.param_names[i];
        }
        if (centre) continue;
        result->image_params.push_back(
            {block.images[pb.owner].id, pb.param_names[i], pb.values[i], unknown, true});
        image_param_at.push_back({&pb, i});
        continue;
      }
      result->camera_params.push_back(
          {pb.name, pb.param_names[i], pb.values[i], pb.free[i] ? unknown : 0.0, pb.free[i]});
    }
  }
  return image_param_at;
}

}  // namespace

bool Adjust(const AdjustOptions& options, Block* block, AdjustResult* result, std::string* error) {
  if (!options.Check(error)) return false;
  *result = AdjustResult{};
  result->residual = options.residual;
  result->loss = options.loss;
  const int num_images = static_cast<int>(block->images.size());
  if (num_images == 0 || block->observations.empty()) {
    *error = "nothing to adjust: the block has no images or no image observations";
    return false;
  }
  ProblemSetup setup;
  if (!DeterminedPoints(*block, &setup.determined, error)) return false;
  if (!CheckStartValues(*block, &result->warnings, error)) return false;
  ParameterSpace space;
  if (!ParameterSpace::Build(*block, &space, error)) return false;
  result->datum = FixDatum(options, *block, setup.determined, &space, &setup.minimal_constraints);
  if (!ObservationsProjectAtStart(block, space, error)) return false;

  // The unknowns: corrections δ to the start values, scaled so that each
  // moves the whitened residuals by about one unit (ParameterBlock).
  const std::vector<std::vector<double>> scales = ParameterScales(*block, space);
  for (size_t b = 0; b < space.blocks().size(); ++b) space.blocks()[b].StartCorrections(scales[b]);
  const bool universal = options.residual == ResidualKind::kUniversal;
  std::vector<ResidualLayout> layouts;
  for (int j = 0; j < num_images; ++j) layouts.push_back(LayoutFor(space, j, space.blocks()));
  TableRefresh tables(block, &space, universal);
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
  setup.used_block.assign(space.blocks().size(), false);
  setup.in_problem.assign(block->points.size(), false);
  setup.image_residual.assign(block->observations.size(), nullptr);
  AddImageResiduals(options, block, &space, layouts, &tables, &problem, &setup);
  if (!AddControlAndPriors(block, &space, &problem, &setup, error)) return false;
  if (setup.fixed_control > 0) {
    result->datum += " (" + std::to_string(setup.fixed_control) +
                     " control coordinate(s) with σ = 0 fixed: constants of the problem)";
  }
  CountRedundancy(*block, space, setup, result);

  ceres::Solver::Options solver;
  if (!SolverOptionsFor(options, block, &space, setup, &solver, error)) return false;
  StickyCallback sticky(&tables);
  if (universal) solver.callbacks.push_back(&sticky);
  const auto start = std::chrono::steady_clock::now();
  ceres::Solve(solver, &problem, &result->summary);
  result->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!SolveStayedFinite(*block, result->summary, error)) return false;
  // The state at the solution (Ceres' last evaluation may have been a
  // rejected trial point): parameters, chains and tables.
  tables.PrepareForEvaluation(/*evaluate_jacobians=*/false, /*new_evaluation_point=*/true);

  ResidualsAtSolution(options, *block, space, setup, result);
  ImageAndCameraStats(*block, result);
  CheckPointStatistics(*block, setup, result);
  TablesAtSolution(universal, tables, num_images, result);
  const ImageParamAt image_param_at = StartSigmas(*block, &space, result);
  if (options.compute_covariance && result->IsSolutionUsable()) {
    const auto precision_start = std::chrono::steady_clock::now();
    PrecisionAtSolution(options, *block, &space, &problem, setup.in_problem, setup.used_block,
                        solver.num_threads, image_param_at, setup, result);
    result->precision_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - precision_start).count() -
        result->reliability.seconds;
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

bool AdjustWithSnooping(const AdjustOptions& options, Block* block, AdjustResult* result,
                        std::string* error) {
  std::vector<AdjustResult::Removal> removed;
  for (int round = 0;; ++round) {
    if (!AdjustWithVarianceComponents(options, block, result, error)) return false;
    const ReliabilitySummary& rs = result->reliability;
    if (!options.snooping_iterate || !rs.computed || rs.snooped.empty() ||
        round >= options.max_snooping_removals || !result->IsSolutionUsable()) {
      break;
    }
    const int k = rs.snooped.front();  // the largest |w|
    const Observation& o = block->observations[k];
    const Eigen::Vector2d& w = result->observations[k].w;  // NaN: uncontrolled
    removed.push_back({block->images[o.image].id, block->points[o.point].id,
                       std::max(std::isnan(w[0]) ? 0.0 : std::abs(w[0]),
                                std::isnan(w[1]) ? 0.0 : std::abs(w[1]))});
    block->observations.erase(block->observations.begin() + k);
  }
  result->snooping_removed = removed;
  return true;
}

namespace {

// Multiplies the a-priori σ's of every group by its factor (groups named as
// VarianceComponentsAtSolution names them).
void ScaleGroupSigmas(const std::vector<AdjustResult::VarianceComponent>& groups, Block* block) {
  for (const AdjustResult::VarianceComponent& g : groups) {
    const double f = g.sigma_factor;
    for (size_t c = 0; c < block->cameras.size(); ++c) {
      if (g.group != "image coordinates of camera " + block->cameras[c].id) continue;
      for (Observation& o : block->observations) {
        if (block->images[o.image].camera == static_cast<int>(c)) o.sigma *= f;
      }
    }
    if (g.group == "control") {
      for (ObjectPoint& p : block->points) {
        if (p.kind == PointKind::kControl) p.sigma *= f;
      }
    } else if (g.group == "parameter priors (GNSS)") {
      for (ParamPrior& p : block->param_priors) p.sigma *= f;
    } else if (g.group == "attitude priors") {
      for (AttitudePrior& p : block->attitude_priors) p.sigma *= f;
    }
  }
}

}  // namespace

bool AdjustWithVarianceComponents(const AdjustOptions& options, Block* block, AdjustResult* result,
                                  std::string* error) {
  std::map<std::string, double> total;
  int iterations = 0;
  for (;;) {
    if (!Adjust(options, block, result, error)) return false;
    if (!options.variance_components || !result->reliability.computed) break;
    bool converged = true;
    for (const AdjustResult::VarianceComponent& g : result->variance_components) {
      converged = converged && std::abs(g.sigma_factor - 1.0) < 1e-3;
    }
    if (converged || iterations >= 30) break;
    for (const AdjustResult::VarianceComponent& g : result->variance_components) {
      total.emplace(g.group, 1.0).first->second *= g.sigma_factor;
    }
    ScaleGroupSigmas(result->variance_components, block);
    ++iterations;
  }
  for (AdjustResult::VarianceComponent& g : result->variance_components) {
    const auto it = total.find(g.group);
    g.sigma_factor *= it == total.end() ? 1.0 : it->second;
  }
  result->variance_component_iterations = iterations;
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
