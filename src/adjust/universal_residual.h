// The universal residual (../shared/DESIGN.md "In the solver"): one Ceres
// cost function for every image type,
//
//   r = S · (x'_k,obs − G(T(X̄))),
//
// T the image's segment table (the Taylor form of F∘U), G applied exactly,
// S = Σ^(-1/2) of the observation (whitened, so ceres::Covariance applies).
// Where G ends in observation-side corrections B (a backward lens model,
// models/model.h ImageCorrection::corrects_observation) the residual is
// formed in corrected coordinates, r = S · (B(x'_k,obs) − G_f(T(X̄)))
// (universal/chain.h "The residual space"), and ∂r/∂(B's parameters) comes
// from the observation alone; the tables are untouched.
// ∂r/∂X̄ comes from the Taylor form; ∂r/∂(image parameters) from the model at
// the point (ImageChain::EvaluateIdeal: frame in closed form; a pushbroom at
// the scan time the segment predicts, without iterating). An image whose
// chain is cheaper than its table (universal/evaluation_choice.h) holds
// SegmentTable::Direct, and the same residual evaluates the chain.
//
// Parameter blocks: X̄ (3, object units), then one block per chain stage that
// has parameters, in chain order U_1 … U_n, F, G_1 … G_m. Each stage block
// IS that stage's parameter vector in the chain (ChainParameterBlocks), so
// the chain sees Ceres' values once the evaluation callback of the solver
// has refreshed it and rebuilt the table.

#ifndef UNIAT_ADJUST_UNIVERSAL_RESIDUAL_H_
#define UNIAT_ADJUST_UNIVERSAL_RESIDUAL_H_

#include <vector>

#include <Eigen/Core>
#include <ceres/cost_function.h>

#include "universal/chain.h"
#include "universal/segment_table.h"

namespace uniat::adjust {

// The stage parameter vectors of `chain` that have parameters, in chain
// order (the blocks after X̄), with their sizes.
std::vector<double*> ChainParameterBlocks(models::ImageChain* chain);
std::vector<int> ChainParameterBlockSizes(const models::ImageChain& chain);

// Where each column of the chain's parameter Jacobian goes among the
// residual's parameter blocks after X̄. Columns that share a slot (a
// correction parameter tied to a taking parameter) add up.
struct ResidualLayout {
  std::vector<int> block_sizes;   // the blocks after X̄
  std::vector<int> column_block;  // per chain column: position in block_sizes, or -1
  std::vector<int> column_index;  // per chain column: index within that block
  // The mapped columns only: what the residual loops over. A scalar entry
  // adds factor·(column) to (block, index); a quaternion entry adds the four
  // columns from `column` on, times the 4×3 ∂q/∂δ, to (block, index..index+2)
  // (the solver's corrections, ParameterBlock::ApplyCorrections).
  struct Entry {
    int column, block, index;
    double factor = 1.0;
  };
  struct QuaternionEntry {
    int column, block, index;
    const Eigen::Matrix<double, 4, 3>* jacobian;
  };
  std::vector<Entry> entries;
  std::vector<QuaternionEntry> quaternion_entries;
  // Fills `entries` (factor 1) from column_block / column_index.
  void Finalise();
  // One block per chain stage that has parameters (ChainParameterBlocks).
  static ResidualLayout Stages(const models::ImageChain& chain);
};

class UniversalResidual final : public ceres::CostFunction {
 public:
  // `chain` and `table` must outlive the residual.
  UniversalResidual(const models::ImageChain* chain, const models::SegmentTable* table,
                    const Eigen::Vector2d& xp_obs, const Eigen::Matrix2d& sqrt_info);
  UniversalResidual(const models::ImageChain* chain, const models::SegmentTable* table,
                    ResidualLayout layout, const Eigen::Vector2d& xp_obs,
                    const Eigen::Matrix2d& sqrt_info);
  // With a layout shared by all residuals of an image (it must outlive them
  // and be Finalise()d): keeps each residual small.
  UniversalResidual(const models::ImageChain* chain, const models::SegmentTable* table,
                    const ResidualLayout* layout, const Eigen::Vector2d& xp_obs,
                    const Eigen::Matrix2d& sqrt_info);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // The sticky segment (../shared/DESIGN.md "Segment faces"): the solver
  // sets it at each accepted iterate, so that trial points near a face keep
  // their form; -1 looks the segment up at every evaluation.
  void set_segment(int segment) { segment_ = segment; }
  // Whether U has no free parameter (in `layout`) and no viewpoint: then
  // the parameter Jacobian needs only F at the segment's x ≈ U(X̄).
  static bool UFixedFor(const models::ImageChain& chain, const ResidualLayout& layout);
  int segment() const { return segment_; }

 private:
  // A directly evaluated image (SegmentTable::Direct): the chain itself.
  bool EvaluateDirect(const Eigen::Vector3d& Xbar, double* residuals, double** jacobians) const;

  const models::ImageChain* chain_;
  const models::SegmentTable* table_;
  ResidualLayout owned_layout_;
  const ResidualLayout* layout_;
  Eigen::Vector2d xp_obs_;     // x'_k as measured (observed units)
  Eigen::Matrix2d sqrt_info_;  // Σ^(-1/2)
  int segment_ = -1;
  bool u_fixed_ = false;
};

// The rigorous reference: the same residual and blocks with the chain
// evaluated directly (no table) and differentiated by Ceres autodiff
// throughout (frame: collinearity with Jets), independent of the analytic
// derivatives the universal residual uses.
class RigorousChainResidual final : public ceres::CostFunction {
 public:
  RigorousChainResidual(const models::ImageChain* chain, const Eigen::Vector2d& xp_obs,
                        const Eigen::Matrix2d& sqrt_info);
  RigorousChainResidual(const models::ImageChain* chain, ResidualLayout layout,
                        const Eigen::Vector2d& xp_obs, const Eigen::Matrix2d& sqrt_info);
  RigorousChainResidual(const models::ImageChain* chain, const ResidualLayout* layout,
                        const Eigen::Vector2d& xp_obs, const Eigen::Matrix2d& sqrt_info);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const models::ImageChain* chain_;
  ResidualLayout owned_layout_;
  const ResidualLayout* layout_;
  Eigen::Vector2d xp_obs_;
  Eigen::Matrix2d sqrt_info_;
};

}  // namespace uniat::adjust

#endif  // UNIAT_ADJUST_UNIVERSAL_RESIDUAL_H_
