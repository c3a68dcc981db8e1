// Precision of a least-squares solution from the structure of its normal
// equations (Schur complement on the points), exact, no damping.
//
// The residuals are whitened (r = sqrt_info·(x_obs − x)), so the cofactor
// matrix of the unknowns is Q_xx = (JᵀJ)⁻¹ with J the Jacobian of r at the
// solution; the a-posteriori covariance is σ0²·Q_xx. The unknowns are split
// into points p (3-vectors, eliminated) and the other blocks c (images,
// cameras, object systems: the reduced camera system):
//
//   JᵀJ = [ V  Wᵀ ]    V = blockdiag(V_i),  V_i = J_piᵀ J_pi   (3×3 per point)
//         [ W  U  ]    W_i = J_cᵀ J_pi                      (n_c×3 per point)
//                      U = J_cᵀ J_c                         (n_c×n_c)
//
//   S = U − Σ_i W_i V_i⁻¹ W_iᵀ                      (the reduced camera system)
//   Σ_cc = S⁻¹                                   (dense Cholesky, LAPACK)
//   Σ_pc,i = −V_i⁻¹ W_iᵀ Σ_cc                    (point–other cross block)
//   Σ_pp,i = V_i⁻¹ + V_i⁻¹ W_iᵀ Σ_cc W_i V_i⁻¹
//
// (the block inverse of the normal matrix; e.g. Triggs et al., "Bundle
// adjustment — a modern synthesis", 2000, sec. 6.1 and 9). S is dense:
// n_c² doubles (n_c = 4500: 160 MB; n_c = 22 500: 4 GB).
//
// Rank: every pivot of the Cholesky factors of V_i and S is compared with the
// diagonal it came from; a relative pivot L_kk²/S_kk below
// PrecisionOptions::rank_tolerance means unknown k is not determined by
// the observations (given the unknowns before it): a gauge freedom, an image
// with too few observations, a point on one ray. Precision::Compute then
// fails and names it (Precision::undetermined).
//
// Reliability (Baarda; Förstner): for every residual block k with whitened
// Jacobian J_k, the redundancy matrix of its whitened residuals
//   R_k = I − J_k Q_xx J_kᵀ          (Q_vv P of the block, rows × rows)
// whose diagonal are the redundancy numbers r_i (Σ r_i over all blocks is
// the redundancy n − u); J_k Q_xx J_kᵀ is formed from Σ_pp, Σ_pc and Σ_cc
// of the blocks the residual reaches, in parallel over points.
//
// Inner constraints (a free network; e.g. Förstner & Wrobel, Photogrammetric
// Computer Vision, 2016, sec. 4.5; Baarda's S-transformation): with the
// datum of a minimal-constraint solution, the points' covariance in the
// datum of minimum trace over the datum points D is
//   Σ' = S Σ Sᵀ,  S = I − G (GᵀWG)⁻¹ GᵀW,
// G (3 per point × 7, or × 4 without the rotation) the similarity's effect on the points (translation,
// rotation about and scale from the centroid of D), W the selection of D.
// Only G on the points enters (W is zero elsewhere): with Y = Σ W G (the
// normal equations solved for the 7 columns of WG through the Schur
// complement) and M = GᵀWG,
//   Σ'_ii = Σ_ii − Y_i M⁻¹ G_iᵀ − G_i M⁻¹ Y_iᵀ + G_i M⁻¹ (GᵀW Y) M⁻¹ G_iᵀ.
// The redundancy numbers do not depend on the datum.
//
// A residual block may reach at most one point; it may reach any number of
// other blocks. Parameter blocks the lists do not name must be constant.

#ifndef UNIAT_ADJUST_PRECISION_H_
#define UNIAT_ADJUST_PRECISION_H_

#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <ceres/problem.h>

namespace uniat::adjust {

struct PrecisionOptions {
  int num_threads = 1;
  // Smallest admissible relative pivot L_kk²/A_kk. The normal equations
  // carry rounding of ~1e-16·cond: a true zero pivot comes out ~1e-14, a
  // determined unknown of a sane block far above 1e-10.
  double rank_tolerance = 1e-10;
  bool Check(std::string* error) const;
};

// What is not determined: a point, or one unknown of another block.
struct Undetermined {
  int point = -1;       // index into `points`, or -1
  int block = -1;       // index into `others`, or -1
  int index = -1;       // the unknown within that block (tangent space)
  double relative_pivot = 0.0;
};

class Precision {
 public:
  // At the problem's current parameter values (the evaluation callback, if
  // any, must have been prepared for them). `points`: blocks of tangent size
  // 3; `others`: every other non-constant block. Residuals with the loss
  // function applied (as ceres::Covariance). False with *error on a layout
  // it cannot handle or a rank defect (then undetermined() names it).
  bool Compute(const ceres::Problem& problem, const std::vector<double*>& points,
               const std::vector<double*>& others, const PrecisionOptions& options,
               std::string* error);

  // Σ_pp of every point S-transformed to the inner-constraint datum over
  // the points `datum` (indices into `points`), after a successful Compute
  // with a minimal-constraint datum; `rotation` false: the datum defect is
  // translation and scale only (the rotation observed, e.g. by attitude
  // priors). False with *error if they cannot fix the datum (fewer than 3,
  // or all on one line).
  bool TransformToInnerConstraints(const std::vector<int>& datum, bool rotation, std::string* error);

  const Undetermined& undetermined() const { return undetermined_; }
  int num_other_unknowns() const { return n_c_; }
  int offset(int block) const { return offsets_[block]; }
  int size(int block) const { return sizes_[block]; }

  // Cofactors (σ0 = 1), after a successful Compute.
  // Σ_pp,i: the 3×3 block of point i.
  const Eigen::Matrix3d& Sigma_pp(int point) const { return Sigma_pp_[point]; }
  // Σ_cc restricted to blocks a (rows) and b (columns).
  Eigen::MatrixXd Sigma_cc(int a, int b) const;
  // Σ_pc,i restricted to block b (3 × size(b)).
  Eigen::MatrixXd Sigma_pc(int point, int b) const;

  // R_k of every residual block (ComputeRedundancy), indexed like
  // residual_index.
  bool ComputeRedundancy();
  int residual_index(ceres::ResidualBlockId id) const {
    auto it = residual_of_.find(id);
    return it == residual_of_.end() ? -1 : it->second;
  }
  const Eigen::MatrixXd& Redundancy(int k) const { return redundancy_[k]; }
  double SumOfRedundancyNumbers() const;  // Σ trace R_k
  // The whitened residuals of block k at the solution (loss applied).
  const Eigen::VectorXd& Residuals(int k) const { return jacobians_[k].r; }

  double seconds_normal_equations = 0.0;  // evaluation, V, W, S
  double seconds_inverse = 0.0;           // Cholesky and inverse of S
  double seconds_points = 0.0;            // Σ_pp of every point
  double seconds_redundancy = 0.0;        // R_k of every residual block

 private:
  struct PointPart {
    Eigen::Matrix3d V_inv;  // V_i⁻¹
    std::vector<int> blocks;  // the other blocks its residuals reach
    std::vector<Eigen::MatrixXd> W;  // W_i restricted to each of them (size × 3)
  };
  struct ResidualJacobian {
    int point = -1;
    std::vector<int> blocks;  // other blocks, in the residual's order
    Eigen::MatrixXd J_p;      // rows × 3 (empty without a point)
    std::vector<Eigen::MatrixXd> J_c;  // rows × size, per block
    Eigen::VectorXd r;                 // the whitened residuals
  };
  bool Layout(const ceres::Problem& problem, const std::vector<double*>& points,
              const std::vector<double*>& others, std::string* error);
  bool EvaluateJacobians(const ceres::Problem& problem, std::string* error);
  bool FormPointParts(std::string* error);
  void FormS();
  bool InvertS(std::string* error);
  void FormSigma_pp();
  // J_k Q_xx J_kᵀ of residual k (of point i, or without a point).
  Eigen::MatrixXd CofactorOfAdjusted(int k, const std::vector<Eigen::MatrixXd>& Sigma_pc) const;

  PrecisionOptions options_;
  int n_c_ = 0;
  std::vector<int> offsets_, sizes_;
  std::vector<ceres::ResidualBlockId> residual_ids_;
  std::unordered_map<ceres::ResidualBlockId, int> residual_of_;
  std::vector<Eigen::MatrixXd> redundancy_;
  std::vector<ResidualJacobian> jacobians_;
  std::vector<std::vector<int>> point_residuals_;  // per point: its residual blocks
  std::vector<PointPart> parts_;
  Eigen::MatrixXd S_;  // S, then Σ_cc (both triangles)
  std::vector<Eigen::Matrix3d> Sigma_pp_;
  Undetermined undetermined_;
  // Layout: parameter block → index into `points` or `others`.
  std::unordered_map<const double*, int> point_index_, other_index_;
  std::vector<Eigen::Vector3d> point_values_;  // the points' coordinates at Compute
};

}  // namespace uniat::adjust

#endif  // UNIAT_ADJUST_PRECISION_H_
