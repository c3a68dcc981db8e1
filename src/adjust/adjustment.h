// The block adjustment: one Ceres problem with the universal residual for
// every image (../shared/DESIGN.md "In the solver").
//
// Unknowns: corrections δ to the parameter blocks of ParameterSpace
// (exterior orientation per image, its quaternion corrected by a rotation
// vector; interior orientation and distortion per camera; object-system
// parameters), scaled to unit effect on the residuals, and the object points.
// Observations: image coordinates (σ per coordinate), control-point
// coordinates (σ per axis), priors on taking-model parameters (GNSS
// projection centres) and on rotations (attitude).
//
// Before every new evaluation point an EvaluationCallback copies the blocks
// into the images' chains and rebuilds the segment tables of the images whose
// parameters moved (or whose points left the table's box); after every
// accepted step an IterationCallback sets each observation's sticky segment.
//
// A block without control or position priors is a free network: the datum is
// then fixed by minimal constraints (the first image's position and
// rotation, and the coordinate of the image farthest from it along their
// largest baseline component), and the report names it.

#ifndef UNIAT_ADJUST_ADJUSTMENT_H_
#define UNIAT_ADJUST_ADJUSTMENT_H_

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "adjust/block.h"
#include "adjust/parameter_space.h"

namespace uniat::adjust {

enum class ResidualKind { kUniversal, kRigorous };
enum class LossKind { kNone, kHuber, kCauchy };

bool ParseResidualKind(const std::string& text, ResidualKind* kind);
bool ParseLossKind(const std::string& text, LossKind* kind);
std::string ToString(ResidualKind kind);
std::string ToString(LossKind kind);

struct AdjustOptions {
  static constexpr int kMaxIterations = 100000;
  static constexpr int kMaxThreads = 1024;
  ResidualKind residual = ResidualKind::kUniversal;
  // Named as Ceres' bundle_adjuster names them (lower case).
  std::string linear_solver = "sparse_schur";  // dense_schur, iterative_schur, ...
  std::string preconditioner = "schur_jacobi";
  std::string sparse_linear_algebra_library = "suite_sparse";
  int num_iterations = 50;
  int num_threads = 0;  // 0: the machine's cores
  LossKind loss = LossKind::kNone;
  double loss_scale = 3.0;       // robust loss scale, in units of σ
  double flag_threshold = 3.0;   // flag |v/σ| above this (per coordinate)
  bool compute_covariance = true;
  bool progress = true;          // Ceres' per-iteration lines on stdout
  double function_tolerance = 1e-10;
  double parameter_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  bool automatic_datum = true;   // minimal constraints for a free network
  // A free network's precision in the inner-constraint datum: the points'
  // covariance S-transformed to minimum trace over `datum_points` (point
  // ids; empty: every point); the solution itself and the images' σ keep
  // the minimal constraints. False: the minimal-constraint datum throughout.
  bool inner_constraints = true;
  std::vector<std::string> datum_points;
  // Data snooping (Baarda): the two-sided level α0 of the test of each
  // normalized residual and the power β0 the minimal detectable blunders
  // are computed for; the global test of σ0 at level alpha_global.
  double alpha0 = 0.001;
  double beta0 = 0.80;
  double alpha_global = 0.05;
  // Iterated data snooping (AdjustWithSnooping): at most this many removals.
  bool snooping_iterate = false;
  // Variance components per observation group, Förstner's iterated
  // estimator (AdjustWithVarianceComponents).
  bool variance_components = false;
  int max_snooping_removals = 1000;
  // Called at the solution, before the precision, with the Ceres problem and
  // the unknowns in the precision's order (points, then the other blocks):
  // tests compute reference covariances on it.
  std::function<void(ceres::Problem*, const std::vector<double*>& points,
                     const std::vector<double*>& others)>
      at_solution;

  bool Check(std::string* error) const;
};

struct ObservationResult {
  // x'_obs − x'(adjusted), observed units, in the residual space (block.h
  // ObservationResiduals: corrected coordinates under a backward lens model)
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  Eigen::Vector2d v_observed = Eigen::Vector2d::Zero();  // the same in observed space
  Eigen::Vector2d normalized = Eigen::Vector2d::Zero();  // v / σ
  bool flagged = false;
  bool valid = true;  // false if it no longer projects
  // Reliability (with the precision; NaN without it): redundancy numbers
  // r = diag(Q_vv P) of the 2×2 block, normalized residuals
  // w = v/(σ·sqrt(r)) with σ a priori, minimal detectable blunders
  // ∇0 = σ·δ0/sqrt(r) (observed units) and the external reliability factor
  // δ̄0 = δ0·sqrt((1 − r)/r) (the blunder's effect on the unknowns, in σ's).
  Eigen::Vector2d r = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector2d w = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector2d mdb = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector2d external = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  bool snooped = false;  // max |w| above the critical value of α0
};

// The block's reliability figures (Baarda, Förstner).
struct ReliabilitySummary {
  bool computed = false;
  double alpha0 = 0.001, beta0 = 0.80;
  double critical_w = 0.0;  // Φ⁻¹(1 − α0/2)
  double delta0 = 0.0;      // Φ⁻¹(1 − α0/2) + Φ⁻¹(β0)
  // Global test: vᵀPv against χ² with the redundancy, one-sided at
  // alpha_global (H0: σ0 = 1, the a-priori σ's hold).
  double alpha_global = 0.05;
  // Iterated data snooping (AdjustWithSnooping): at most this many removals.
  bool snooping_iterate = false;
  // Variance components per observation group, Förstner's iterated
  // estimator (AdjustWithVarianceComponents).
  bool variance_components = false;
  int max_snooping_removals = 1000;
  double chi2 = 0.0, chi2_critical = 0.0;
  bool global_test_passed = false;
  double sum_redundancy = 0.0;  // Σ r_i over every observation (= redundancy)
  int flagged = 0;              // image observations with max |w| above critical_w
  std::vector<int> snooped;     // their indices, largest |w| first
  double max_abs_w = 0.0;
  int max_abs_w_observation = -1;
  double min_redundancy_number = 0.0;  // over image coordinates
  double mdb_max = 0.0;                // largest ∇0 of an image coordinate (observed units)
  double external_max = 0.0;           // largest δ̄0
  double seconds = 0.0;
};

// A distance observation after the adjustment: v = measured − adjusted
// (object units) and v/σ.
struct DistanceResult {
  double adjusted = 0.0;
  double v = 0.0;
  double normalized = 0.0;
};

struct ImageStats {
  std::string id;
  int observations = 0;
  double rms = 0.0;             // RMS of v over both coordinates (observed units)
  double rms_normalized = 0.0;  // RMS of v/σ
  int flagged = 0;
};

struct CameraStats {
  std::string id;
  int images = 0;
  int observations = 0;
  double rms = 0.0;
};

// A parameter's adjusted value with its a-posteriori standard deviation.
struct ParamEstimate {
  std::string block;  // parameter block name
  std::string name;
  double value = 0.0;
  double sigma = 0.0;  // 0 when fixed; NaN when free and not determined or not computed
  bool free = false;
};

struct CheckPointStats {
  int count = 0;
  double rmse_x = 0.0, rmse_y = 0.0, rmse_z = 0.0;
  double max_abs_x = 0.0, max_abs_y = 0.0, max_abs_z = 0.0;
};

struct AdjustResult {
  ceres::Solver::Summary summary;
  ResidualKind residual = ResidualKind::kUniversal;
  LossKind loss = LossKind::kNone;
  std::string datum;  // how the datum is defined
  int num_observations = 0;  // scalar observation equations
  int num_unknowns = 0;      // free scalar unknowns
  int redundancy = 0;
  double sigma0 = 0.0;  // a-posteriori σ0 = sqrt(vᵀPv / redundancy), without the robust loss
  double rms_image_residual = 0.0;  // over all image coordinates (observed units)
  // The same in observed space (differs where a camera's G corrects the
  // observation: PhotoModeler's "overall RMS"), and whether any does.
  double rms_observed_residual = 0.0;
  bool residual_space_corrected = false;
  // RMS of the residual vectors' length |v| in observed space (observed
  // units): √2 × rms_observed_residual for round residuals; PhotoModeler's
  // "overall RMS".
  double rms_observed_vector = 0.0;
  // One per Block::distances, in order.
  std::vector<DistanceResult> distances;
  std::vector<ObservationResult> observations;  // per block observation
  std::vector<ImageStats> images;
  std::vector<CameraStats> cameras;
  std::vector<int> flagged;  // observation indices, largest |v/σ| first
  CheckPointStats check_points;
  // a-posteriori σ (σ0·sqrt(q)) of every point (X̄, object units), and of the
  // images' projection centres and rotation angles ω φ κ (rad).
  std::vector<Eigen::Vector3d> point_sigma;
  std::vector<Eigen::Vector3d> image_position_sigma;
  std::vector<Eigen::Vector3d> image_rotation_sigma;
  std::vector<ParamEstimate> camera_params;  // camera-scope and block-scope parameters
  // Free image-scope parameters beyond the projection centre and rotation
  // (an RPC's bias, a pushbroom's orbit and attitude coefficients); `block`
  // is the image's id.
  std::vector<ParamEstimate> image_params;
  bool covariance_ok = false;
  std::string covariance_message;
  // Segment tables at the solution: segments per image and the largest
  // error the builder sampled.
  std::vector<int> segments;
  std::vector<double> table_max_error;
  // Per image: table or direct evaluation, and why (universal residual only).
  std::vector<models::EvaluationChoice> evaluation;
  int table_builds = 0;     // tables built (sampled and verified)
  int table_refreshes = 0;  // exact one-segment tables whose coefficients were updated
  // Doubts about the start values (plausibility.h), one line each.
  std::vector<std::string> warnings;
  double seconds = 0.0;  // wall time of the solve
  double precision_seconds = 0.0;  // wall time of the precision (σ of every unknown)
  ReliabilitySummary reliability;
  // Iterated data snooping: the image observations removed, in order.
  struct Removal {
    std::string image, point;
    double w = 0.0;  // its largest |w| when it was removed
  };
  std::vector<Removal> snooping_removed;
  // Per observation group (the image coordinates of each camera, control,
  // parameter priors (GNSS), attitude priors): vᵀPv, Σ r, and σ̂ = the factor
  // on the group's a-priori σ (iterated: the product over the iterations;
  // 1 for a group with Σ r < 1, which has no estimable component).
  struct VarianceComponent {
    std::string group;
    int observations = 0;  // scalar observations
    double vPv = 0.0;
    double redundancy = 0.0;  // Σ r_i of the group
    double sigma_factor = 1.0;
  };
  std::vector<VarianceComponent> variance_components;
  int variance_component_iterations = 0;

  bool IsSolutionUsable() const { return summary.IsSolutionUsable(); }
};

// Adjusts `block` in place (the points' X̄ and the chains' parameters take the
// adjusted values). Returns false with *error on input the adjustment cannot
// start from (an observation that does not project, nothing to adjust, ...).
bool Adjust(const AdjustOptions& options, Block* block, AdjustResult* result, std::string* error);

// Adjust, then, with options.snooping_iterate, data snooping iterated (Baarda):
// while an image observation's |w| exceeds the critical value, removes the
// one with the largest |w| from block->observations, re-adjusts from the
// solution reached, and repeats; result->snooping_removed lists them in
// order. Without the reliability (no precision) nothing is removed.
bool AdjustWithSnooping(const AdjustOptions& options, Block* block, AdjustResult* result,
                        std::string* error);

// Adjust with options.variance_components: Förstner's iterated estimator,
// σ̂_g² = v_gᵀP_g v_g / r_g per group g, the group's σ's scaled by σ̂_g and
// the block re-adjusted, until every σ̂_g is within 1e-3 of 1 (at most 30
// times); the block keeps the scaled σ's. result->variance_components
// gives each group's total factor.
bool AdjustWithVarianceComponents(const AdjustOptions& options, Block* block, AdjustResult* result,
                                  std::string* error);

// Per image: whether its universal residuals take the parameter Jacobian
// from F alone at a segment's x ≈ U(X̄) (UniversalResidual::UFixedFor its
// layout: U without free parameters and without a viewpoint), as Adjust
// would set up `block`; the table choice times that. False with *error (and
// every image false) if the block's parameters cannot be laid out.
bool UFixedPerImage(const Block& block, std::vector<bool>* u_fixed, std::string* error);

}  // namespace uniat::adjust

#endif  // UNIAT_ADJUST_ADJUSTMENT_H_
