#include "adjust/universal_residual.h"

#include <algorithm>

namespace uniat::adjust {
namespace {

struct BlockColumns {
  int offset;  // column offset in the chain's J_p
  int size;
};

std::vector<BlockColumns> StageColumns(const models::ImageChain& chain) {
  std::vector<BlockColumns> out;
  for (size_t i = 0; i < chain.U().size(); ++i) {
    const int n = chain.U()[i].model->num_params();
    if (n > 0) out.push_back({chain.U_offset(static_cast<int>(i)), n});
  }
  if (chain.F().model->num_params() > 0) {
    out.push_back({chain.F_offset(), chain.F().model->num_params()});
  }
  for (size_t i = 0; i < chain.G().size(); ++i) {
    const int n = chain.G()[i].model->num_params();
    if (n > 0) out.push_back({chain.G_offset(static_cast<int>(i)), n});
  }
  return out;
}

void SetBlockSizes(const ResidualLayout& layout, std::vector<int32_t>* sizes) {
  sizes->clear();
  sizes->push_back(3);
  for (int n : layout.block_sizes) sizes->push_back(n);
}

// Writes −S·J_p into the parameter blocks' Jacobians (row-major 2 × size
// each), adding the columns that share a slot; only mapped columns are read.
void WriteStageJacobians(const ResidualLayout& layout, const Eigen::Matrix2d& S,
                         const models::ChainParamJacobian<2>& J_p, double** jacobians) {
  for (size_t b = 0; b < layout.block_sizes.size(); ++b) {
    if (jacobians[b + 1] != nullptr) {
      std::fill(jacobians[b + 1], jacobians[b + 1] + 2 * layout.block_sizes[b], 0.0);
    }
  }
  const double s00 = -S(0, 0), s01 = -S(0, 1), s10 = -S(1, 0), s11 = -S(1, 1);
  for (const ResidualLayout::Entry& e : layout.entries) {
    double* out = jacobians[e.block + 1];
    if (out == nullptr) continue;
    const double j0 = e.factor * J_p(0, e.column), j1 = e.factor * J_p(1, e.column);
    out[e.index] += s00 * j0 + s01 * j1;
    out[layout.block_sizes[e.block] + e.index] += s10 * j0 + s11 * j1;
  }
  for (const ResidualLayout::QuaternionEntry& e : layout.quaternion_entries) {
    double* out = jacobians[e.block + 1];
    if (out == nullptr) continue;
    // (2×4 columns of J_p) · (4×3 ∂q/∂δ)
    const Eigen::Matrix<double, 2, 3> Jq = J_p.middleCols<4>(e.column) * (*e.jacobian);
    const int size = layout.block_sizes[e.block];
    for (int c = 0; c < 3; ++c) {
      out[e.index + c] += s00 * Jq(0, c) + s01 * Jq(1, c);
      out[size + e.index + c] += s10 * Jq(0, c) + s11 * Jq(1, c);
    }
  }
}

bool AnyStageJacobian(double** jacobians, int num_blocks) {
  if (jacobians == nullptr) return false;
  for (int b = 1; b < num_blocks; ++b) {
    if (jacobians[b] != nullptr) return true;
  }
  return false;
}

// The observation in the residual space (ImageChain::
// ObservationToResidualSpace): itself unless G corrects the observation.
// With `B_p`, its Jacobian w.r.t. the G parameters (left zero otherwise).
bool ObservedInResidualSpace(const models::ImageChain& chain, const Eigen::Vector2d& xp_obs,
                             Eigen::Vector2d* xr, models::ChainParamJacobian<2>* B_p) {
  if (!chain.corrects_observation()) {
    *xr = xp_obs;
    return true;
  }
  return chain.ObservationToResidualSpace(xp_obs, xr, B_p);
}

// Subtracts ∂B(x'_k,obs)/∂p from the G columns of J_all (the residual is
// B(x'_k,obs) − prediction, and J_all holds the prediction's derivatives).
void SubtractObservationJacobian(const models::ImageChain& chain,
                                 const models::ChainParamJacobian<2>& B_p,
                                 models::ChainParamJacobian<2>* J_all) {
  if (!chain.corrects_observation() || B_p.cols() == 0) return;
  J_all->rightCols(B_p.cols()) -= B_p;
}

}  // namespace

std::vector<double*> ChainParameterBlocks(models::ImageChain* chain) {
  std::vector<double*> blocks;
  for (size_t i = 0; i < chain->U().size(); ++i) {
    if (chain->U()[i].model->num_params() > 0) {
      blocks.push_back(chain->mutable_U_params(static_cast<int>(i)).data());
    }
  }
  if (chain->F().model->num_params() > 0) blocks.push_back(chain->mutable_F_params().data());
  for (size_t i = 0; i < chain->G().size(); ++i) {
    if (chain->G()[i].model->num_params() > 0) {
      blocks.push_back(chain->mutable_G_params(static_cast<int>(i)).data());
    }
  }
  return blocks;
}

void ResidualLayout::Finalise() {
  entries.clear();
  quaternion_entries.clear();
  for (size_t c = 0; c < column_block.size(); ++c) {
    if (column_block[c] >= 0) {
      entries.push_back({static_cast<int>(c), column_block[c], column_index[c], 1.0});
    }
  }
}

ResidualLayout ResidualLayout::Stages(const models::ImageChain& chain) {
  ResidualLayout layout;
  layout.column_block.assign(chain.num_params(), -1);
  layout.column_index.assign(chain.num_params(), -1);
  const std::vector<BlockColumns> columns = StageColumns(chain);
  for (size_t b = 0; b < columns.size(); ++b) {
    layout.block_sizes.push_back(columns[b].size);
    for (int i = 0; i < columns[b].size; ++i) {
      layout.column_block[columns[b].offset + i] = static_cast<int>(b);
      layout.column_index[columns[b].offset + i] = i;
    }
  }
  layout.Finalise();
  return layout;
}

std::vector<int> ChainParameterBlockSizes(const models::ImageChain& chain) {
  std::vector<int> sizes;
  for (const BlockColumns& c : StageColumns(chain)) sizes.push_back(c.size);
  return sizes;
}

UniversalResidual::UniversalResidual(const models::ImageChain* chain,
                                     const models::SegmentTable* table,
                                     const Eigen::Vector2d& xp_obs,
                                     const Eigen::Matrix2d& sqrt_info)
    : UniversalResidual(chain, table, ResidualLayout::Stages(*chain), xp_obs, sqrt_info) {}

UniversalResidual::UniversalResidual(const models::ImageChain* chain,
                                     const models::SegmentTable* table, ResidualLayout layout,
                                     const Eigen::Vector2d& xp_obs,
                                     const Eigen::Matrix2d& sqrt_info)
    : chain_(chain), table_(table), owned_layout_(std::move(layout)), layout_(&owned_layout_),
      xp_obs_(xp_obs), sqrt_info_(sqrt_info) {
  if (owned_layout_.entries.empty()) owned_layout_.Finalise();
  u_fixed_ = UFixedFor(*chain_, *layout_);
  set_num_residuals(2);
  SetBlockSizes(*layout_, mutable_parameter_block_sizes());
}

UniversalResidual::UniversalResidual(const models::ImageChain* chain,
                                     const models::SegmentTable* table,
                                     const ResidualLayout* layout, const Eigen::Vector2d& xp_obs,
                                     const Eigen::Matrix2d& sqrt_info)
    : chain_(chain), table_(table), layout_(layout), xp_obs_(xp_obs), sqrt_info_(sqrt_info) {
  u_fixed_ = UFixedFor(*chain_, *layout_);
  set_num_residuals(2);
  SetBlockSizes(*layout_, mutable_parameter_block_sizes());
}

bool UniversalResidual::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> Xbar(parameters[0]);
  if (table_->direct()) return EvaluateDirect(Xbar, residuals, jacobians);
  Eigen::Vector2d xp, xpk;
  Eigen::Matrix<double, 2, 3> J_form;
  bool sticky = segment_ >= 0 && segment_ < table_->num_segments();
  int kink_axis;
  double kink;
  if (sticky && chain_->KinkPlane(&kink_axis, &kink)) {
    // A trial point across the kink plane (the water surface) from its
    // sticky segment: that form was never verified there.
    const models::Box& b = table_->segment_box(segment_);
    sticky = (Xbar[kink_axis] >= kink) == (b.lo[kink_axis] >= kink);
  }
  const models::TaylorSegment& segment =
      sticky ? table_->segment(segment_) : table_->Find(Xbar);
  Eigen::Vector2d xr_obs;
  if (jacobians == nullptr) {
    if (!segment.Evaluate(Xbar, &xp) || !chain_->CorrectToResidualSpace(xp, &xpk) ||
        !ObservedInResidualSpace(*chain_, xp_obs_, &xr_obs, nullptr)) {
      return false;
    }
    Eigen::Map<Eigen::Vector2d> r(residuals);
    r = sqrt_info_ * (xr_obs - xpk);
    return true;
  }
  if (!segment.EvaluateWithJacobian(Xbar, &xp, &J_form)) return false;
  const int num_blocks = static_cast<int>(parameter_block_sizes().size());
  const bool stage_jacobians = AnyStageJacobian(jacobians, num_blocks);
  Eigen::Matrix2d G_xp;
  models::ChainParamJacobian<2> J_p, B_p;
  if (!chain_->EvaluateResidualSpaceCorrection(xp, &xpk, &G_xp,
                                               stage_jacobians ? &J_p : nullptr) ||
      !ObservedInResidualSpace(*chain_, xp_obs_, &xr_obs, stage_jacobians ? &B_p : nullptr)) {
    return false;
  }
  Eigen::Map<Eigen::Vector2d> r(residuals);
  r = sqrt_info_ * (xr_obs - xpk);
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J_X(jacobians[0]);
    J_X = -sqrt_info_ * G_xp * J_form;
  }
  if (!stage_jacobians) return true;
  // Image parameters: the model at the point (TaylorSegment::
  // IdealParamJacobian) — F at the segment's τ where F solves for an
  // implicit variable (the pushbroom's scan time: no iteration per
  // observation, paper eqs. 12, 14, 15), and F alone at the segment's
  // x ≈ U(X̄) where U has neither free parameters nor a viewpoint (a map
  // projection's U costs ~20× the frame model; its second-order expansion
  // over a segment is good to far better than a Jacobian needs).
  models::ChainParamJacobian<2> J_ideal;
  if (!segment.IdealParamJacobian(*chain_, Xbar, u_fixed_, &J_ideal)) return false;
  const int num_G = static_cast<int>(J_p.cols());
  models::ChainParamJacobian<2> J_all;
  J_all.setZero(2, chain_->num_params());
  J_all.leftCols(J_ideal.cols()) = G_xp * J_ideal;
  if (num_G > 0) J_all.rightCols(num_G) = J_p;
  SubtractObservationJacobian(*chain_, B_p, &J_all);
  WriteStageJacobians(*layout_, sqrt_info_, J_all, jacobians);
  return true;
}

bool UniversalResidual::UFixedFor(const models::ImageChain& chain, const ResidualLayout& layout) {
  for (const auto& stage : chain.U()) {
    if (stage.model->uses_eye()) return false;
  }
  for (int c = 0; c < chain.F_offset() && c < static_cast<int>(layout.column_block.size()); ++c) {
    if (layout.column_block[c] >= 0) return false;
  }
  return true;
}

bool UniversalResidual::EvaluateDirect(const Eigen::Vector3d& Xbar, double* residuals,
                                       double** jacobians) const {
  Eigen::Map<Eigen::Vector2d> r(residuals);
  Eigen::Vector2d xr_obs;
  if (jacobians == nullptr) {
    Eigen::Vector2d xp, xpk;
    if (!chain_->ProjectIdeal(Xbar, &xp) || !chain_->CorrectToResidualSpace(xp, &xpk) ||
        !ObservedInResidualSpace(*chain_, xp_obs_, &xr_obs, nullptr)) {
      return false;
    }
    r = sqrt_info_ * (xr_obs - xpk);
    return true;
  }
  // One evaluation of F∘U gives x', K = ∂x'/∂X̄ and the parameter Jacobian.
  models::IdealDerivatives d;
  if (!chain_->EvaluateIdeal(Xbar, models::Order::kFirst, &d)) return false;
  const int num_blocks = static_cast<int>(parameter_block_sizes().size());
  const bool stage_jacobians = AnyStageJacobian(jacobians, num_blocks);
  Eigen::Vector2d xpk;
  Eigen::Matrix2d G_xp;
  models::ChainParamJacobian<2> J_p, B_p;
  if (!chain_->EvaluateResidualSpaceCorrection(d.xp, &xpk, &G_xp,
                                               stage_jacobians ? &J_p : nullptr) ||
      !ObservedInResidualSpace(*chain_, xp_obs_, &xr_obs, stage_jacobians ? &B_p : nullptr)) {
    return false;
  }
  r = sqrt_info_ * (xr_obs - xpk);
  if (jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J_X(jacobians[0]);
    J_X = -sqrt_info_ * G_xp * d.K;
  }
  if (!stage_jacobians) return true;
  const int num_G = static_cast<int>(J_p.cols());
  models::ChainParamJacobian<2> J_all;
  J_all.setZero(2, chain_->num_params());
  J_all.leftCols(d.J_p.cols()) = G_xp * d.J_p;
  if (num_G > 0) J_all.rightCols(num_G) = J_p;
  SubtractObservationJacobian(*chain_, B_p, &J_all);
  WriteStageJacobians(*layout_, sqrt_info_, J_all, jacobians);
  return true;
}

RigorousChainResidual::RigorousChainResidual(const models::ImageChain* chain,
                                             const Eigen::Vector2d& xp_obs,
                                             const Eigen::Matrix2d& sqrt_info)
    : RigorousChainResidual(chain, ResidualLayout::Stages(*chain), xp_obs, sqrt_info) {}

RigorousChainResidual::RigorousChainResidual(const models::ImageChain* chain,
                                             ResidualLayout layout,
                                             const Eigen::Vector2d& xp_obs,
                                             const Eigen::Matrix2d& sqrt_info)
    : chain_(chain), owned_layout_(std::move(layout)), layout_(&owned_layout_), xp_obs_(xp_obs),
      sqrt_info_(sqrt_info) {
  if (owned_layout_.entries.empty()) owned_layout_.Finalise();
  set_num_residuals(2);
  SetBlockSizes(*layout_, mutable_parameter_block_sizes());
}

RigorousChainResidual::RigorousChainResidual(const models::ImageChain* chain,
                                             const ResidualLayout* layout,
                                             const Eigen::Vector2d& xp_obs,
                                             const Eigen::Matrix2d& sqrt_info)
    : chain_(chain), layout_(layout), xp_obs_(xp_obs), sqrt_info_(sqrt_info) {
  set_num_residuals(2);
  SetBlockSizes(*layout_, mutable_parameter_block_sizes());
}

bool RigorousChainResidual::Evaluate(double const* const* parameters, double* residuals,
                                     double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> Xbar(parameters[0]);
  Eigen::Vector2d xr_obs;
  if (jacobians == nullptr) {
    models::ChainDerivatives d;
    if (!chain_->EvaluateResidualSpace(Xbar, models::Order::kValue, &d) ||
        !ObservedInResidualSpace(*chain_, xp_obs_, &xr_obs, nullptr)) {
      return false;
    }
    Eigen::Map<Eigen::Vector2d> r(residuals);
    r = sqrt_info_ * (xr_obs - d.xpk);
    return true;
  }
  models::ChainDerivatives d;
  models::ChainParamJacobian<2> B_p;
  if (!chain_->EvaluateResidualSpace(Xbar, models::Order::kFirst, &d,
                                     models::DerivativeSource::kAutodiff) ||
      !ObservedInResidualSpace(*chain_, xp_obs_, &xr_obs, &B_p)) {
    return false;
  }
  Eigen::Map<Eigen::Vector2d> r(residuals);
  r = sqrt_info_ * (xr_obs - d.xpk);
  if (jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J_X(jacobians[0]);
    J_X = -sqrt_info_ * d.J_X;
  }
  SubtractObservationJacobian(*chain_, B_p, &d.J_p);
  WriteStageJacobians(*layout_, sqrt_info_, d.J_p, jacobians);
  return true;
}

}  // namespace uniat::adjust
