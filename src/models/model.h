// The three interfaces of the universal chain x'_k = G(F(U(X̄)))
// (Mark & Bauer, "A universal algorithm for photogrammetric computations";
// ../shared/DESIGN.md):
//
//   U  ObjectTransform  X̄ (user's object system, m) -> x (cartesian, m)
//   F  TakingModel      x (cartesian, m)             -> x' (ideal image, camera units)
//   G  ImageCorrection  x' (ideal image)             -> x'_k (observed image)
//
// Every model supplies its value, its Jacobian and second derivatives
// (Hessian) with respect to its input, its Jacobian with respect to its own
// parameters, and a description of those parameters. A model is usually
// written as ONE templated kernel and its derivatives are generated
// (generated_model.h); analytic overrides are allowed and tested against the
// generated ones.
//
// Model numerics never throw (they run under Ceres' worker threads): they
// return false where the model is undefined at the point (behind the camera,
// outside a domain, iteration failure).

#ifndef UNIAT_MODELS_MODEL_H_
#define UNIAT_MODELS_MODEL_H_

#include <array>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace uniat::models {

// The most parameters one model may have. Parameter Jacobians use fixed
// maximum storage so that no evaluation allocates.
inline constexpr int kMaxModelParams = 96;
// The most parameters of one image's whole chain (U, F and G together).
inline constexpr int kMaxChainParams = 192;

// One row per output, one column per model parameter (row-major, as Ceres
// stores Jacobians).
template <int kRows>
using ParamJacobian =
    Eigen::Matrix<double, kRows, Eigen::Dynamic, Eigen::RowMajor, kRows, kMaxModelParams>;
// The same for all parameters of a chain.
template <int kRows>
using ChainParamJacobian =
    Eigen::Matrix<double, kRows, Eigen::Dynamic, Eigen::RowMajor, kRows, kMaxChainParams>;

// Who shares a parameter in a block adjustment.
enum class ParamScope {
  kDefault,  // by the stage: U -> kBlock, F -> kImage, G -> kCamera
  kImage,    // one value per image (exterior orientation)
  kCamera,   // one value per camera, shared by its images (interior orientation)
  kBlock,    // one value for the whole block (object system)
};

// What a model's parameter means. `unit` is the unit of the value inside the
// code (angles in rad; image quantities in the camera's unit, written "iu").
struct ParamInfo {
  std::string name;
  std::string unit;
  double default_value = 0.0;
  bool adjustable = true;  // free in an adjustment unless the project says otherwise
  std::string description;
  ParamScope scope = ParamScope::kDefault;
};

// How much of the derivatives an evaluation computes.
enum class Order {
  kValue = 0,   // value only
  kFirst = 1,   // value, Jacobian w.r.t. input and parameters
  kSecond = 2,  // and the Hessian w.r.t. input
};

// Common description of a model.
class Model {
 public:
  virtual ~Model() = default;
  // Registry name, e.g. "frame", "helmert", "brown".
  virtual std::string name() const = 0;
  // One line for people, e.g. "frame central perspective (collinearity)".
  virtual std::string description() const = 0;
  // The parameters in the order the parameter vector holds them.
  virtual const std::vector<ParamInfo>& params_info() const = 0;
  int num_params() const { return static_cast<int>(params_info().size()); }
  // Index of a parameter by name, or -1.
  int ParamIndex(const std::string& name) const;
  // The defaults, in order.
  std::vector<double> DefaultParams() const;
  // Whether parameter values lie in the model's domain (beyond finiteness,
  // which the chain checks); says why not in *error.
  virtual bool CheckParams(const double* params, std::string* error) const { return true; }
  // Offsets of parameter runs [i, i+4) that are unit quaternions (qw qx qy qz,
  // Ceres order): the solver keeps them on ceres::QuaternionManifold.
  // By default: every run named qw qx qy qz.
  virtual std::vector<int> quaternion_offsets() const;
};

// ---------------------------------------------------------------------------
// U: object coordinate transform X̄ -> x.
//
// A transform may depend on the image through its viewpoint `eye` (the
// projection centre in the cartesian system x, m): two-media refraction and
// the paper's refraction term do. `eye` is then an input like the parameters,
// differentiated in U_eye; the chain ties it to the taking model's projection
// centre (TakingModel::ProjectionCentre).
struct TransformDerivatives {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();    // U(X̄)
  Eigen::Matrix3d U_X = Eigen::Matrix3d::Zero();  // U_X(m, i) = ∂x_m/∂X̄_i
  // U_XX[m](i, j) = ∂²x_m/∂X̄_i∂X̄_j
  std::array<Eigen::Matrix3d, 3> U_XX = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(),
                                         Eigen::Matrix3d::Zero()};
  ParamJacobian<3> U_p;                             // ∂x/∂p, 3 × num_params
  Eigen::Matrix3d U_eye = Eigen::Matrix3d::Zero();  // ∂x/∂eye (zero unless uses_eye())
};

// What the project reader knows of a block when it sets block-dependent
// defaults (ObjectTransform::SetBlockDefaults). NaN where unknown.
struct BlockSummary {
  Eigen::Vector3d Xbar_centre = Eigen::Vector3d::Zero();  // centre of the points' box (X̄)
  double mean_centre_height = std::numeric_limits<double>::quiet_NaN();  // mean X̄3 of the images' centres
  double latitude_rad = std::numeric_limits<double>::quiet_NaN();  // of the centre, from a map grid
};

class ObjectTransform : public Model {
 public:
  // Whether U depends on the image's viewpoint.
  virtual bool uses_eye() const { return false; }
  // Whether U is affine in X̄ (U_XX ≡ 0): a frame image through it is exact
  // with one segment.
  virtual bool is_affine() const { return false; }
  // x = U(X̄). `eye` may be null when !uses_eye().
  virtual bool Apply(const double* params, const double* eye, const Eigen::Vector3d& Xbar,
                     Eigen::Vector3d* x) const = 0;
  // Value and derivatives up to `order`; fields beyond the order are unset.
  virtual bool Evaluate(const double* params, const double* eye, const Eigen::Vector3d& Xbar,
                        Order order, TransformDerivatives* d) const = 0;
  // The same with derivatives by Ceres autodiff (Jets) even where Evaluate
  // is analytic: the rigorous reference residual's derivatives.
  virtual bool EvaluateAutodiff(const double* params, const double* eye,
                                const Eigen::Vector3d& Xbar, Order order,
                                TransformDerivatives* d) const {
    return Evaluate(params, eye, Xbar, order, d);
  }
  // X̄ = U⁻¹(x) where U is invertible (map projections, Helmert, cylinder):
  // projection centres given in X̄ by a project file go through U into x, and
  // adjusted centres come back through this. False if the transform has no
  // inverse (the default) or x lies outside its range.
  virtual bool Inverse(const double* params, const double* eye, const Eigen::Vector3d& x,
                       Eigen::Vector3d* Xbar) const {
    return false;
  }
  // Whether `eye` (an image's projection centre in x, m) is an admissible
  // viewpoint for this transform (two-media: above the interface); says why
  // not in *error.
  virtual bool CheckEye(const double* params, const Eigen::Vector3d& eye,
                        std::string* error) const {
    return true;
  }
  // Block-dependent defaults (a tangent point at the block centre, an earth
  // radius at its latitude, a refraction constant for its flying height):
  // the project reader calls this before anything is evaluated; given[q]
  // says whether the file set parameter q, and only parameters not given may
  // be changed. By default the summary's centre goes to the overload below.
  virtual void SetBlockDefaults(const BlockSummary& block, const std::vector<bool>& given,
                                double* params) const {
    SetBlockDefaults(block.Xbar_centre, given, params);
  }
  // The same knowing only the centre of the block's object points (X̄).
  virtual void SetBlockDefaults(const Eigen::Vector3d& Xbar_centre, const std::vector<bool>& given,
                                double* params) const {}
  // The geodetic position (WGS84 lat, lon in rad, ellipsoidal height in m) of
  // X̄, for transforms that know it (map projections). False otherwise.
  virtual bool ToGeodetic(const double* params, const Eigen::Vector3d& Xbar, double* lat_rad,
                          double* lon_rad, double* h_m) const {
    return false;
  }
  // A plane X̄[axis] = value of this transform's input across which its
  // derivatives jump (two-media: the water surface): no Taylor segment may
  // straddle it. False if there is none (the default).
  virtual bool KinkPlane(const double* params, int* axis, double* value) const { return false; }
};

// ---------------------------------------------------------------------------
// F: the taking process x -> x'.
//
// A central-perspective-like F is a ratio: x' = N(x)/ξ(x) + const, and the
// universal form x' = x'0 + ξ0/(ξ0+dξ)·(K dX̄ + ½dX̄ᵀ R dX̄) carries its
// denominator ξ exactly. Such a model reports ξ with its gradient and Hessian
// (has_ratio) and R_F, its own second-order term of the ratio form in x:
//   R_F[k] = F_xx[k] + (F_x[k]ᵀ ξ_x + ξ_xᵀ F_x[k]) / ξ      (0 for a frame camera)
// so that for the chain F∘U (paper eq. 13 generalised):
//   R[k] = U_Xᵀ R_F[k] U_X + Σ_m F_x(k, m) U_XX[m].
// A model without a denominator has has_ratio = false and R_F = F_xx.
struct TakingDerivatives {
  Eigen::Vector2d xp = Eigen::Vector2d::Zero();                     // x'
  Eigen::Matrix<double, 2, 3> F_x = Eigen::Matrix<double, 2, 3>::Zero();  // ∂x'/∂x
  // F_xx[k](i, j) = ∂²x'_k/∂x_i∂x_j
  std::array<Eigen::Matrix3d, 2> F_xx = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
  ParamJacobian<2> F_p;  // ∂x'/∂p, 2 × num_params
  bool has_ratio = false;
  double xi = 1.0;                                   // ξ(x)
  Eigen::RowVector3d xi_x = Eigen::RowVector3d::Zero();  // ∂ξ/∂x
  Eigen::Matrix3d xi_xx = Eigen::Matrix3d::Zero();       // ∂²ξ/∂x²
  std::array<Eigen::Matrix3d, 2> R_F = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
  // A model that solves for an implicit variable τ (tau) before it gives x'
  // (a pushbroom's scan time t*, paper eq. 12) reports τ(x) with its total
  // derivatives through that solution: has_tau, tau and tau_x with kFirst,
  // tau_xx with kSecond. A segment table carries τ's second-order form, and
  // the universal residual evaluates the model at the tabulated τ
  // (TakingModel::EvaluateAtTau) instead of solving again per observation.
  bool has_tau = false;
  double tau = 0.0;
  Eigen::RowVector3d tau_x = Eigen::RowVector3d::Zero();  // ∂τ/∂x
  Eigen::Matrix3d tau_xx = Eigen::Matrix3d::Zero();       // ∂²τ/∂x²
};

class TakingModel : public Model {
 public:
  // x' = F(x) (value only; the fast path of the rigorous chain).
  virtual bool Project(const double* params, const Eigen::Vector3d& x,
                       Eigen::Vector2d* xp) const = 0;
  // Value and derivatives up to `order`. With kSecond also ξ and R_F.
  virtual bool Evaluate(const double* params, const Eigen::Vector3d& x, Order order,
                        TakingDerivatives* d) const = 0;
  // The same with derivatives by Ceres autodiff (see ObjectTransform).
  virtual bool EvaluateAutodiff(const double* params, const Eigen::Vector3d& x, Order order,
                                TakingDerivatives* d) const {
    return Evaluate(params, x, order, d);
  }
  // Whether x lies in front of the sensor (a frame camera: ξ < 0). Image
  // footprints use it to refuse the backward continuation of rays.
  virtual bool InFront(const double* params, const Eigen::Vector3d& x) const { return true; }
  // Projection centre (the viewpoint handed to eye-dependent U) in x (m) and
  // its Jacobian w.r.t. this model's parameters (3 × num_params). A model
  // without a single centre (pushbroom) returns the centre of its image.
  // Returns false if the model has no viewpoint at all.
  virtual bool ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                                ParamJacobian<3>* eye_p) const = 0;
  // Moves the viewpoint parameters so that ProjectionCentre gives `eye`
  // (x, m), leaving the attitude as it is: centres read in X̄ are brought into
  // x through U with it. False if the model has no such parameters (RPC).
  virtual bool SetProjectionCentre(double* params, const Eigen::Vector3d& eye) const {
    return false;
  }
  // For a model with an implicit variable τ (TakingDerivatives::has_tau):
  // x' and the derivatives of Evaluate up to `order` (kValue or kFirst) at
  // the GIVEN τ, without solving for it; the derivatives carry the implicit
  // term as if τ were the solution (∂τ/∂z = −(∂g/∂z)/(∂g/∂τ) for the
  // model's equation g(τ; x, p) = 0). At the solution this is Evaluate. False
  // for models without one (the default) or where undefined at τ.
  virtual bool EvaluateAtTau(const double* params, const Eigen::Vector3d& x, double tau,
                             Order order, TakingDerivatives* d) const {
    return false;
  }
  // Whether the model is valid only in a domain of x (an RPC's validity
  // box): reports then list the points outside it.
  virtual bool has_validity_domain() const { return false; }
  // Whether x lies in that domain widened by `margin` (a fraction of its
  // half-size); if not, *where names the domain and how far out x is, for a
  // warning ("RPC validity box (|P| = 1.234)"). Default: everywhere.
  virtual bool InValidityDomain(const double* params, const Eigen::Vector3d& x, double margin,
                                std::string* where) const {
    return true;
  }
  // The parameters reports list per image as the model's bias terms (an
  // RPC's image-space affine bias): their indices. Default: none.
  virtual std::vector<int> bias_params() const { return {}; }
};

// ---------------------------------------------------------------------------
// G: image correction x' -> x'_k (distortion, film deformation, pixel frame).
struct CorrectionDerivatives {
  Eigen::Vector2d xpk = Eigen::Vector2d::Zero();          // x'_k
  Eigen::Matrix2d G_xp = Eigen::Matrix2d::Zero();         // ∂x'_k/∂x'
  // G_xpxp[k](i, j) = ∂²x'_k_k/∂x'_i∂x'_j
  std::array<Eigen::Matrix2d, 2> G_xpxp = {Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero()};
  ParamJacobian<2> G_p;  // ∂x'_k/∂p, 2 × num_params
};

class ImageCorrection : public Model {
 public:
  virtual bool Apply(const double* params, const Eigen::Vector2d& xp,
                     Eigen::Vector2d* xpk) const = 0;
  virtual bool Evaluate(const double* params, const Eigen::Vector2d& xp, Order order,
                        CorrectionDerivatives* d) const = 0;
  // The same with derivatives by Ceres autodiff (see ObjectTransform).
  virtual bool EvaluateAutodiff(const double* params, const Eigen::Vector2d& xp, Order order,
                                CorrectionDerivatives* d) const {
    return Evaluate(params, xp, order, d);
  }

  // Where the correction enters the residual.
  //
  // false (the default, "forward", computer-vision style): the model is
  // x'_k = G(x'), evaluated at the ideal point, and the residual is
  // x'_k,obs − G(x').
  //
  // true ("backward", photogrammetric style: PhotoModeler, DBAT camera
  // models 1–5, AICON, Australis): the model defines the corrected point
  // x'_c = B(x'_k) = x'_k + Δ(x'_k) of an OBSERVATION, and the residual is
  // formed in corrected coordinates, B(x'_k,obs) − x'. Its Jacobian with
  // respect to the parameters depends on the observation only, not on X̄.
  // Apply and Evaluate still map ideal -> observed (object-to-image
  // projection, simulation): they give B⁻¹ (Newton; see
  // models/corrections/observation_correction.h). Observation-side
  // corrections come after all forward ones in a chain.
  virtual bool corrects_observation() const { return false; }
  // x'_c = B(x'_k) with ∂x'_c/∂x'_k in G_xp, ∂x'_c/∂p in G_p (kFirst) and
  // ∂²x'_c/∂x'_k² in G_xpxp (kSecond); d->xpk holds x'_c. False for a
  // forward correction (the default) or where B is undefined.
  virtual bool EvaluateObservation(const double* params, const Eigen::Vector2d& xp_obs,
                                   Order order, CorrectionDerivatives* d) const {
    return false;
  }
};

}  // namespace uniat::models

#endif  // UNIAT_MODELS_MODEL_H_
