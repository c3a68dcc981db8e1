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

#include <string>
#include <vector>

#include <Eigen/Core>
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
  double sigma = 0.0;  // 0 when fixed or when covariance was not computed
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

  bool IsSolutionUsable() const { return summary.IsSolutionUsable(); }
};

// Adjusts `block` in place (the points' X̄ and the chains' parameters take the
// adjusted values). Returns false with *error on input the adjustment cannot
// start from (an observation that does not project, nothing to adjust, ...).
bool Adjust(const AdjustOptions& options, Block* block, AdjustResult* result, std::string* error);

// Per image: whether its universal residuals take the parameter Jacobian
// from F alone at a segment's x ≈ U(X̄) (UniversalResidual::UFixedFor its
// layout: U without free parameters and without a viewpoint), as Adjust
// would set up `block`; the table choice times that. False with *error (and
// every image false) if the block's parameters cannot be laid out.
bool UFixedPerImage(const Block& block, std::vector<bool>* u_fixed, std::string* error);

}  // namespace uniat::adjust

#endif  // UNIAT_ADJUST_ADJUSTMENT_H_
