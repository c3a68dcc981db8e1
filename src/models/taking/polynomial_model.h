// 3-D polynomial taking model F (the paper's opto-mechanical scanner case;
// ../shared/DESIGN.md "F(x)": "plain 3-D polynomial"): image coordinates as
// polynomials of total order N (1, 2 or 3, fixed at construction) in
// normalised object coordinates.
//
//   u = (X − x_off)/x_scale,  v = (Y − y_off)/y_scale,  w = (Z − z_off)/z_scale
//   x' = Σ_t a_t · u^i_t v^j_t w^k_t,    y' = Σ_t b_t · u^i_t v^j_t w^k_t
//
// over the terms t with i + j + k <= N, ordered by total degree, then by
// descending exponent of u, then of v (PolynomialExponents):
//   1, u, v, w,                                           (N = 1: 4 terms)
//   u², uv, uw, v², vw, w²,                               (N = 2: 10 terms)
//   u³, u²v, u²w, uv², uvw, uw², v³, v²w, vw², w³         (N = 3: 20 terms)
// so that the terms of a lower order are the leading terms of a higher one.
//
// In: x, cartesian object point (m). Out: x' = (x', y') in image units (iu:
// the camera's unit, px or mm; the coefficients carry it).
//
// Parameters (this order; 6 + 2·n_terms: 14, 26 or 46 <= kMaxModelParams):
//   x_off y_off z_off (m), x_scale y_scale z_scale (m)   normalisation, fixed
//   a_ijk (iu), n_terms of them, the x' coefficients     adjustable
//   b_ijk (iu), n_terms of them, the y' coefficients     adjustable
// named after the exponents, e.g. a_100 multiplies u, b_012 multiplies v·w².
// All one per image (kImage): the polynomial describes one image's geometry.
// Defaults: offsets 0, scales 1, a_100 = b_010 = 1, others 0 (x' = X, y' = Y,
// a non-degenerate start). The scales must not be zero (CheckParams).
//
// Registered as "polynomial-1", "polynomial-2" and "polynomial-3" (a name
// per order): the order decides the parameter count and layout, which a
// registry factory and a project file's named parameters need fixed.
//
// Derivatives: value, F_x, F_xx and F_p (every column, the normalisation's
// too) in closed form; EvaluateAutodiff is the same polynomial through Ceres
// Jets (the reference). No denominator: has_ratio = false, R_F = F_xx. There
// is no projection centre (ProjectionCentre returns false): an eye-dependent
// U cannot be combined with it. The polynomial is defined everywhere
// (Project and Evaluate fail only for a zero scale or non-finite values).

#ifndef UNIAT_MODELS_POLYNOMIAL_MODEL_H_
#define UNIAT_MODELS_POLYNOMIAL_MODEL_H_

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/model.h"

namespace uniat::models {

// The highest order supported and the number of terms of an order.
inline constexpr int kPolynomialMaxOrder = 3;
inline constexpr int kPolynomialMaxTerms = 20;
// 4, 10, 20 for order 1, 2, 3; 0 for any other order.
int PolynomialNumTerms(int order);
// Exponents (i, j, k) of u, v, w of the terms in the header's order (the
// first PolynomialNumTerms(N) serve order N).
const std::array<std::array<int, 3>, kPolynomialMaxTerms>& PolynomialExponents();

class PolynomialModel final : public TakingModel {
 public:
  // Parameter indices.
  enum Param { kXOff = 0, kYOff, kZOff, kXScale, kYScale, kZScale, kFirstCoeff = 6 };
  static constexpr int kNumNormalisationParams = 6;

  // order 1, 2 or 3 (anything else is clamped into [1, 3]; the registry
  // only makes those three).
  explicit PolynomialModel(int order);
  int order() const { return order_; }
  int num_terms() const { return num_terms_; }
  // Index of a_t (x' coefficient of term t) and b_t (y').
  int a_index(int term) const { return kFirstCoeff + term; }
  int b_index(int term) const { return kFirstCoeff + num_terms_ + term; }

  std::string name() const override;  // "polynomial-N"
  std::string description() const override;
  const std::vector<ParamInfo>& params_info() const override { return info_; }

  bool Project(const double* params, const Eigen::Vector3d& x,
               Eigen::Vector2d* xp) const override;
  // Closed form, all orders of derivatives.
  bool Evaluate(const double* params, const Eigen::Vector3d& x, Order order,
                TakingDerivatives* d) const override;
  // The same polynomial through Jets (the reference of the closed form).
  bool EvaluateAutodiff(const double* params, const Eigen::Vector3d& x, Order order,
                        TakingDerivatives* d) const override;
  // No single viewpoint: false.
  bool ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                        ParamJacobian<3>* eye_p) const override;
  // Finite values, non-zero scales.
  bool CheckParams(const double* params, std::string* error) const override;

 private:
  int order_;
  int num_terms_;
  std::vector<ParamInfo> info_;
};

std::unique_ptr<TakingModel> MakePolynomial1Model();  // "polynomial-1"
std::unique_ptr<TakingModel> MakePolynomial2Model();  // "polynomial-2"
std::unique_ptr<TakingModel> MakePolynomial3Model();  // "polynomial-3"

}  // namespace uniat::models

#endif  // UNIAT_MODELS_POLYNOMIAL_MODEL_H_
