// The universal chain of one image, x'_k = G(F(U(X̄))) (../shared/DESIGN.md):
//
//   U = U_n ∘ … ∘ U_1   object transforms (identity when the list is empty)
//   F                   the taking model
//   G = G_m ∘ … ∘ G_1   image corrections (none when the list is empty)
//
// with the chain rule for first and second derivatives (paper eqs. 6, 7, 9):
//   K = F_x · U_X̄                                  (2×3, F∘U)
//   H[k] = U_X̄ᵀ F_xx[k] U_X̄ + Σ_m F_x(k,m) U_X̄X̄[m]   (Hessian of F∘U)
//   R[k] = U_X̄ᵀ R_F[k] U_X̄ + Σ_m F_x(k,m) U_X̄X̄[m]   (ratio-form term, eq. 13)
//   ξ_X̄ = ξ_x U_X̄,  ξ_X̄X̄ = U_X̄ᵀ ξ_xx U_X̄ + Σ_m ξ_x(m) U_X̄X̄[m]
//   J = G_x' · K,  H_G[k] = Kᵀ G_x'x'[k] K + Σ_l G_x'(k,l) H[l]
//
// Evaluations do not allocate (fixed maximum sizes), so residuals can call
// them under Ceres.
//
// Parameters: each stage keeps its own vector, in the order of its
// params_info(). The chain's parameter Jacobian has the columns of all
// stages in chain order: U_1 … U_n, F, G_1 … G_m. An eye-dependent U gets the
// taking model's projection centre, and its dependence on it is added to the
// F columns (the tie is a total derivative).

#ifndef UNIAT_UNIVERSAL_CHAIN_H_
#define UNIAT_UNIVERSAL_CHAIN_H_

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/model.h"

namespace uniat::models {

template <class M>
struct Stage {
  std::shared_ptr<const M> model;
  std::vector<double> params;  // model->num_params() values
};

// F∘U at one object point, with what the Taylor form needs.
struct IdealDerivatives {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();   // U(X̄)
  Eigen::Vector2d xp = Eigen::Vector2d::Zero();  // x' = F(U(X̄))
  Eigen::Matrix<double, 2, 3> K = Eigen::Matrix<double, 2, 3>::Zero();  // ∂x'/∂X̄
  std::array<Eigen::Matrix3d, 2> H = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
  std::array<Eigen::Matrix3d, 2> R = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
  bool has_ratio = false;
  double xi = 1.0;
  Eigen::RowVector3d xi_X = Eigen::RowVector3d::Zero();
  Eigen::Matrix3d xi_XX = Eigen::Matrix3d::Zero();
  ChainParamJacobian<2> J_p;  // ∂x'/∂(U and F parameters)
  // With Order::kSecond: U's own composite derivatives at X̄ (the segment
  // tables keep them to give x = U(X̄) without evaluating U).
  Eigen::Matrix3d U_X = Eigen::Matrix3d::Identity();
  std::array<Eigen::Matrix3d, 3> U_XX = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(),
                                         Eigen::Matrix3d::Zero()};
  // F's implicit variable τ (TakingDerivatives::has_tau) as a function of X̄:
  // τ_X = τ_x U_X (kFirst), τ_XX = U_Xᵀ τ_xx U_X + Σ_m τ_x(m) U_XX[m] (kSecond).
  bool has_tau = false;
  double tau = 0.0;
  Eigen::RowVector3d tau_X = Eigen::RowVector3d::Zero();
  Eigen::Matrix3d tau_XX = Eigen::Matrix3d::Zero();
};

// G∘F∘U at one object point.
struct ChainDerivatives {
  IdealDerivatives ideal;
  Eigen::Vector2d xpk = Eigen::Vector2d::Zero();  // x'_k
  Eigen::Matrix<double, 2, 3> J_X = Eigen::Matrix<double, 2, 3>::Zero();  // ∂x'_k/∂X̄
  std::array<Eigen::Matrix3d, 2> H_X = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
  Eigen::Matrix2d G_xp = Eigen::Matrix2d::Identity();  // ∂x'_k/∂x' (all of G)
  ChainParamJacobian<2> J_p;        // ∂x'_k/∂(all parameters)
};

// Where the chain takes derivatives from: the models' own (analytic where
// they have them), or Ceres autodiff throughout (the rigorous reference).
enum class DerivativeSource { kModel, kAutodiff };

class ImageChain {
 public:
  ImageChain() = default;
  ImageChain(std::vector<Stage<ObjectTransform>> U, Stage<TakingModel> F,
             std::vector<Stage<ImageCorrection>> G);

  // Checks that every stage has a model and the right number of finite
  // parameters, and that the viewpoint exists if a U needs it.
  bool Check(std::string* error) const;

  const std::vector<Stage<ObjectTransform>>& U() const { return U_; }
  const Stage<TakingModel>& F() const { return F_; }
  const std::vector<Stage<ImageCorrection>>& G() const { return G_; }

  // Parameter vectors; after changing any, call Refresh().
  std::vector<double>& mutable_U_params(int i) { return U_[i].params; }
  std::vector<double>& mutable_F_params() { return F_.params; }
  std::vector<double>& mutable_G_params(int i) { return G_[i].params; }
  // Recomputes what depends on the parameters (the viewpoint).
  void Refresh();

  // Column offsets of each stage in J_p, and their total.
  int num_params() const { return num_params_; }
  int U_offset(int i) const { return U_offsets_[i]; }
  int F_offset() const { return F_offset_; }
  int G_offset(int i) const { return G_offsets_[i]; }
  // "model.param" names of all parameters in J_p column order.
  std::vector<std::string> ParamNames() const;

  // True when U is affine and F is frame-like with R_F ≡ 0: the universal
  // form is then exact with one segment (the "rigid solution").
  bool IsAffineU() const;
  // The kink plane X̄[axis] = value of the first U stage (ObjectTransform::
  // KinkPlane; later stages' planes are not planes in X̄ and are not reported).
  bool KinkPlane(int* axis, double* value) const;
  bool uses_eye() const;
  // The viewpoint handed to eye-dependent U (F's projection centre).
  const Eigen::Vector3d& eye() const { return eye_; }

  // Value paths (no derivatives).
  bool ApplyU(const Eigen::Vector3d& Xbar, Eigen::Vector3d* x) const;
  bool ProjectIdeal(const Eigen::Vector3d& Xbar, Eigen::Vector2d* xp) const;  // F∘U
  bool Correct(const Eigen::Vector2d& xp, Eigen::Vector2d* xpk) const;       // G
  bool Project(const Eigen::Vector3d& Xbar, Eigen::Vector2d* xpk) const;     // G∘F∘U

  // Whether X̄ lies in front of the sensor (TakingModel::InFront after U).
  bool InFront(const Eigen::Vector3d& Xbar) const;
  // F∘U with derivatives up to `order` (kSecond also fills H, R and ξ terms).
  bool EvaluateIdeal(const Eigen::Vector3d& Xbar, Order order, IdealDerivatives* d,
                     DerivativeSource source = DerivativeSource::kModel) const;
  // F∘U and its first derivatives with F evaluated at a given value τ of its
  // implicit variable (TakingModel::EvaluateAtTau: the pushbroom at a scan
  // time a segment table predicts, no iteration). False if F has none.
  bool EvaluateIdealAtTau(const Eigen::Vector3d& Xbar, double tau, IdealDerivatives* d) const;
  // G∘F∘U with derivatives up to `order`.
  bool Evaluate(const Eigen::Vector3d& Xbar, Order order, ChainDerivatives* d,
                DerivativeSource source = DerivativeSource::kModel) const;
  // G at x' with its Jacobian (2×2) and parameter Jacobian (2 × all G
  // parameters, G columns only).
  bool EvaluateCorrection(const Eigen::Vector2d& xp, Eigen::Vector2d* xpk, Eigen::Matrix2d* G_xp,
                          ChainParamJacobian<2>* G_p) const;

  // The residual space. Where G ends in observation-side corrections
  // (ImageCorrection::corrects_observation, a backward lens model B), the
  // residual is formed after the forward stages G_f and before B:
  //   r = B(x'_k,obs) − G_f(F(U(X̄))),   B = B_1 ∘ … ∘ B_m (the stages in chain
  // order, applied to the observation from the last), so that B's
  // parameter Jacobian depends on the observation only. Without such
  // stages the residual space is the observed one (B = identity).
  bool corrects_observation() const { return num_forward_G_ < static_cast<int>(G_.size()); }
  // G_f at x' (the prediction in residual space), as EvaluateCorrection.
  bool CorrectToResidualSpace(const Eigen::Vector2d& xp, Eigen::Vector2d* xr) const;
  bool EvaluateResidualSpaceCorrection(const Eigen::Vector2d& xp, Eigen::Vector2d* xr,
                                       Eigen::Matrix2d* G_xp, ChainParamJacobian<2>* G_p) const;
  // B(x'_k,obs) and ∂B/∂(G parameters) (2 × all G parameters, G columns
  // only; may be null).
  bool ObservationToResidualSpace(const Eigen::Vector2d& xpk_obs, Eigen::Vector2d* xr,
                                  ChainParamJacobian<2>* G_p) const;
  // G_f∘F∘U with derivatives up to `order` (Evaluate without B).
  bool EvaluateResidualSpace(const Eigen::Vector3d& Xbar, Order order, ChainDerivatives* d,
                             DerivativeSource source = DerivativeSource::kModel) const;
  // x' = F(x) and ∂x'/∂(U and F parameters) at a cartesian point x, for a
  // chain whose U has neither free parameters nor a viewpoint: the U
  // columns are zero (the universal residual, which has x from its segment).
  bool EvaluateTakingAt(const Eigen::Vector3d& x, Eigen::Vector2d* xp,
                        ChainParamJacobian<2>* J_p) const;
  // F∘U to second order from U's value x and derivatives U_X, U_XX at X̄,
  // known already (a segment's U expansion when only F's parameters moved:
  // U is not evaluated). The U columns of J_p are zero.
  bool EvaluateIdealThroughU(const Eigen::Vector3d& x, const Eigen::Matrix3d& U_X,
                             const std::array<Eigen::Matrix3d, 3>& U_XX,
                             IdealDerivatives* d) const;
  // The same with F at a given τ (EvaluateIdealAtTau).
  bool EvaluateTakingAtTau(const Eigen::Vector3d& x, double tau, Eigen::Vector2d* xp,
                           ChainParamJacobian<2>* J_p) const;

 private:
  // x', K, J_p (and with `second` H, R, ξ, τ and U's terms) of F∘U from F's
  // derivatives and U's composite Jacobian J_U, Hessian H_U and parameter
  // Jacobian P_U (paper eqs. 6, 7, 9, 13).
  void ComposeTaking(const TakingDerivatives& fd, const Eigen::Matrix3d& J_U,
                     const std::array<Eigen::Matrix3d, 3>& H_U, const ChainParamJacobian<3>& P_U,
                     bool second, IdealDerivatives* d) const;
  // EvaluateIdeal, with F at `tau` where not null (kFirst only).
  bool EvaluateIdealWith(const Eigen::Vector3d& Xbar, Order order, IdealDerivatives* d,
                         DerivativeSource source, const double* tau) const;
  // Evaluate, EvaluateCorrection and Correct over the first `num_G` G stages.
  bool EvaluateStages(const Eigen::Vector3d& Xbar, Order order, ChainDerivatives* d,
                      DerivativeSource source, int num_G) const;
  bool EvaluateCorrectionStages(const Eigen::Vector2d& xp, Eigen::Vector2d* xpk,
                                Eigen::Matrix2d* G_xp, ChainParamJacobian<2>* G_p,
                                int num_G) const;
  bool CorrectStages(const Eigen::Vector2d& xp, Eigen::Vector2d* xpk, int num_G) const;
  std::vector<Stage<ObjectTransform>> U_;
  Stage<TakingModel> F_;
  std::vector<Stage<ImageCorrection>> G_;
  std::vector<int> U_offsets_, G_offsets_;
  int F_offset_ = 0;
  int num_params_ = 0;
  int num_forward_G_ = 0;  // G stages before the first observation-side one
  bool has_eye_ = false;
  Eigen::Vector3d eye_ = Eigen::Vector3d::Zero();
  ParamJacobian<3> eye_p_;
};

// X̄ with image coordinates x'_k at a fixed third object coordinate X̄3
// (the image-to-object job of the analytical plotter): damped Newton on
// (X̄1, X̄2) from `start`. Returns false if it does not converge.
bool ImageToObjectAtHeight(const ImageChain& chain, const Eigen::Vector2d& xpk, double Xbar3,
                           const Eigen::Vector3d& start, Eigen::Vector3d* Xbar);

// Projection centres in files are given in the object system X̄, like the
// points; F holds them in the cartesian system x. A centre passes through
// the transforms of U that do not depend on the viewpoint (map projections,
// Helmert, cylinder); a viewpoint-dependent U (two-media, the paper's
// curvature + refraction) takes the centre as the reference of its rays and
// leaves it unchanged. Rotations (ω φ κ) are always those of x.
// False if a transform is undefined there (or, back to X̄, has no inverse).
bool CentreToCartesian(const std::vector<Stage<ObjectTransform>>& U, const Eigen::Vector3d& Xbar,
                       Eigen::Vector3d* x);
bool CentreToObject(const std::vector<Stage<ObjectTransform>>& U, const Eigen::Vector3d& x,
                    Eigen::Vector3d* Xbar);
// Whether CentreToCartesian is the identity for these transforms (no stage
// moves a centre): files and F then agree.
bool CentresAreCartesian(const std::vector<Stage<ObjectTransform>>& U);

}  // namespace uniat::models

#endif  // UNIAT_UNIVERSAL_CHAIN_H_
