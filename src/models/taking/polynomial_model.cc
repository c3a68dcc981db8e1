#include "models/taking/polynomial_model.h"

#include <algorithm>
#include <cmath>

#include <ceres/jet.h>

#include "models/generated_model.h"
#include "models/scalar.h"

namespace uniat::models {
namespace {

constexpr std::array<std::array<int, 3>, kPolynomialMaxTerms> kExponents = {{
    {0, 0, 0},                                                                   // 1
    {1, 0, 0}, {0, 1, 0}, {0, 0, 1},                                             // u v w
    {2, 0, 0}, {1, 1, 0}, {1, 0, 1}, {0, 2, 0}, {0, 1, 1}, {0, 0, 2},            // degree 2
    {3, 0, 0}, {2, 1, 0}, {2, 0, 1}, {1, 2, 0}, {1, 1, 1}, {1, 0, 2}, {0, 3, 0},  // degree 3
    {0, 2, 1}, {0, 1, 2}, {0, 0, 3},
}};

std::string ExponentName(int term) {
  const auto& e = kExponents[term];
  return std::to_string(e[0]) + std::to_string(e[1]) + std::to_string(e[2]);
}

std::vector<ParamInfo> MakeParams(int order) {
  const ParamScope img = ParamScope::kImage;
  std::vector<ParamInfo> info = {
      {"x_off", "m", 0.0, false, "normalisation offset of X: u = (X - x_off)/x_scale", img},
      {"y_off", "m", 0.0, false, "normalisation offset of Y: v = (Y - y_off)/y_scale", img},
      {"z_off", "m", 0.0, false, "normalisation offset of Z: w = (Z - z_off)/z_scale", img},
      {"x_scale", "m", 1.0, false, "normalisation scale of X (non-zero)", img},
      {"y_scale", "m", 1.0, false, "normalisation scale of Y (non-zero)", img},
      {"z_scale", "m", 1.0, false, "normalisation scale of Z (non-zero)", img},
  };
  const int n = PolynomialNumTerms(order);
  for (int row = 0; row < 2; ++row) {
    const char* letter = row == 0 ? "a_" : "b_";
    for (int t = 0; t < n; ++t) {
      const auto& e = kExponents[t];
      const bool identity = (row == 0 && e == std::array<int, 3>{1, 0, 0}) ||
                            (row == 1 && e == std::array<int, 3>{0, 1, 0});
      info.push_back({letter + ExponentName(t), "iu", identity ? 1.0 : 0.0, true,
                      std::string(row == 0 ? "x'" : "y'") + " coefficient of u^" +
                          std::to_string(e[0]) + " v^" + std::to_string(e[1]) + " w^" +
                          std::to_string(e[2]),
                      img});
    }
  }
  return info;
}

// The polynomial in T's arithmetic, for the generated reference.
template <int kOrder>
struct PolynomialKernel {
  static constexpr const char* kName = "polynomial";
  static constexpr const char* kDescription = "3-D polynomial";
  static constexpr int kNumTerms = kOrder == 1 ? 4 : (kOrder == 2 ? 10 : 20);
  static constexpr int kNumParams = 6 + 2 * kNumTerms;
  static constexpr bool kHasRatio = false;
  static std::vector<ParamInfo> Params() { return MakeParams(kOrder); }

  template <typename T>
  static bool Project(const T* p, const T* x, T* xp) {
    T pw[3][kPolynomialMaxOrder + 1];
    for (int m = 0; m < 3; ++m) {
      if (p[3 + m] == Constant<T>(0.0)) return false;
      const T u = (x[m] - p[m]) / p[3 + m];
      pw[m][0] = Constant<T>(1.0);
      for (int k = 1; k <= kOrder; ++k) pw[m][k] = pw[m][k - 1] * u;
    }
    xp[0] = Constant<T>(0.0);
    xp[1] = Constant<T>(0.0);
    for (int t = 0; t < kNumTerms; ++t) {
      const auto& e = kExponents[t];
      const T mono = pw[0][e[0]] * pw[1][e[1]] * pw[2][e[2]];
      xp[0] += p[6 + t] * mono;
      xp[1] += p[6 + kNumTerms + t] * mono;
    }
    return true;
  }
  template <typename T>
  static bool ProjectionCentre(const T* p, T* eye) {
    return false;
  }
};

}  // namespace

int PolynomialNumTerms(int order) {
  switch (order) {
    case 1:
      return 4;
    case 2:
      return 10;
    case 3:
      return 20;
    default:
      return 0;
  }
}

const std::array<std::array<int, 3>, kPolynomialMaxTerms>& PolynomialExponents() {
  return kExponents;
}

PolynomialModel::PolynomialModel(int order)
    : order_(std::clamp(order, 1, kPolynomialMaxOrder)),
      num_terms_(PolynomialNumTerms(order_)),
      info_(MakeParams(order_)) {}

std::string PolynomialModel::name() const { return "polynomial-" + std::to_string(order_); }

std::string PolynomialModel::description() const {
  return "3-D polynomial of order " + std::to_string(order_) +
         " in normalised object coordinates (opto-mechanical scanner)";
}

bool PolynomialModel::Project(const double* p, const Eigen::Vector3d& x,
                              Eigen::Vector2d* xp) const {
  TakingDerivatives d;
  if (!Evaluate(p, x, Order::kValue, &d)) return false;
  *xp = d.xp;
  return true;
}

bool PolynomialModel::Evaluate(const double* p, const Eigen::Vector3d& x, Order order,
                               TakingDerivatives* d) const {
  // Powers of the normalised coordinates, pw[m][k] = u_m^k (k <= 3).
  double u[3], inv_scale[3], pw[3][kPolynomialMaxOrder + 1];
  for (int m = 0; m < 3; ++m) {
    if (p[kXScale + m] == 0.0) return false;
    inv_scale[m] = 1.0 / p[kXScale + m];
    u[m] = (x[m] - p[kXOff + m]) * inv_scale[m];
    pw[m][0] = 1.0;
    for (int k = 1; k <= kPolynomialMaxOrder; ++k) pw[m][k] = pw[m][k - 1] * u[m];
  }
  const double* a = p + kFirstCoeff;
  const double* b = a + num_terms_;
  // Derivative of u^e: e·u^(e−1), second: e(e−1)·u^(e−2) (zero below).
  auto power = [&](int m, int e) { return pw[m][e]; };
  auto power_1 = [&](int m, int e) { return e >= 1 ? e * pw[m][e - 1] : 0.0; };
  auto power_2 = [&](int m, int e) { return e >= 2 ? e * (e - 1) * pw[m][e - 2] : 0.0; };

  double value[2] = {0.0, 0.0};
  double grad_u[2][3] = {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};  // ∂x'/∂u
  // ∂²x'/∂u∂u, the six distinct entries uu vv ww uv uw vw per output.
  double hess_u[2][6] = {{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
  if (order != Order::kValue) d->F_p.setZero(2, num_params());
  for (int t = 0; t < num_terms_; ++t) {
    const auto& e = kExponents[t];
    const double mono = power(0, e[0]) * power(1, e[1]) * power(2, e[2]);
    value[0] += a[t] * mono;
    value[1] += b[t] * mono;
    if (order == Order::kValue) continue;
    d->F_p(0, a_index(t)) = mono;
    d->F_p(1, b_index(t)) = mono;
    const double g[3] = {power_1(0, e[0]) * power(1, e[1]) * power(2, e[2]),
                         power(0, e[0]) * power_1(1, e[1]) * power(2, e[2]),
                         power(0, e[0]) * power(1, e[1]) * power_1(2, e[2])};
    for (int m = 0; m < 3; ++m) {
      grad_u[0][m] += a[t] * g[m];
      grad_u[1][m] += b[t] * g[m];
    }
    if (order != Order::kSecond || e[0] + e[1] + e[2] < 2) continue;
    const double h[6] = {power_2(0, e[0]) * power(1, e[1]) * power(2, e[2]),
                         power(0, e[0]) * power_2(1, e[1]) * power(2, e[2]),
                         power(0, e[0]) * power(1, e[1]) * power_2(2, e[2]),
                         power_1(0, e[0]) * power_1(1, e[1]) * power(2, e[2]),
                         power_1(0, e[0]) * power(1, e[1]) * power_1(2, e[2]),
                         power(0, e[0]) * power_1(1, e[1]) * power_1(2, e[2])};
    for (int k = 0; k < 6; ++k) {
      hess_u[0][k] += a[t] * h[k];
      hess_u[1][k] += b[t] * h[k];
    }
  }
  d->xp = Eigen::Vector2d(value[0], value[1]);
  if (order == Order::kValue) return std::isfinite(value[0]) && std::isfinite(value[1]);
  // Chain rule through u_m = (x_m − off_m)/scale_m: ∂u_m/∂x_m = 1/scale_m,
  // ∂u_m/∂off_m = −1/scale_m, ∂u_m/∂scale_m = −u_m/scale_m.
  for (int k = 0; k < 2; ++k) {
    for (int m = 0; m < 3; ++m) {
      d->F_x(k, m) = grad_u[k][m] * inv_scale[m];
      d->F_p(k, kXOff + m) = -d->F_x(k, m);
      d->F_p(k, kXScale + m) = -d->F_x(k, m) * u[m];
    }
  }
  d->has_ratio = false;
  d->xi = 1.0;
  d->xi_x.setZero();
  d->xi_xx.setZero();
  if (order == Order::kSecond) {
    // ∂²x'/∂x_i∂x_j = ∂²x'/∂u_i∂u_j / (scale_i scale_j).
    const double* s = inv_scale;
    for (int k = 0; k < 2; ++k) {
      const double* h = hess_u[k];
      Eigen::Matrix3d& H = d->F_xx[k];
      H(0, 0) = h[0] * s[0] * s[0];
      H(1, 1) = h[1] * s[1] * s[1];
      H(2, 2) = h[2] * s[2] * s[2];
      H(0, 1) = H(1, 0) = h[3] * s[0] * s[1];
      H(0, 2) = H(2, 0) = h[4] * s[0] * s[2];
      H(1, 2) = H(2, 1) = h[5] * s[1] * s[2];
      d->R_F[k] = H;
    }
  }
  return d->xp.allFinite() && d->F_x.allFinite();
}

bool PolynomialModel::EvaluateAutodiff(const double* params, const Eigen::Vector3d& x,
                                       Order order, TakingDerivatives* d) const {
  bool ok = false;
  switch (order_) {
    case 1:
      ok = GeneratedTakingModel<PolynomialKernel<1>>::EvaluateGenerated(params, x, order, d);
      break;
    case 2:
      ok = GeneratedTakingModel<PolynomialKernel<2>>::EvaluateGenerated(params, x, order, d);
      break;
    default:
      ok = GeneratedTakingModel<PolynomialKernel<3>>::EvaluateGenerated(params, x, order, d);
      break;
  }
  if (ok && order == Order::kSecond) {
    d->has_ratio = false;
    d->xi = 1.0;
    d->R_F = d->F_xx;
  }
  return ok;
}

bool PolynomialModel::ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                                       ParamJacobian<3>* eye_p) const {
  return false;
}

bool PolynomialModel::CheckParams(const double* p, std::string* error) const {
  for (int q = 0; q < num_params(); ++q) {
    if (!std::isfinite(p[q])) {
      *error = name() + " parameter " + info_[q].name + " is not finite";
      return false;
    }
  }
  for (int m = 0; m < 3; ++m) {
    if (p[kXScale + m] == 0.0) {
      *error = name() + ": " + info_[kXScale + m].name + " must not be zero";
      return false;
    }
  }
  return true;
}

std::unique_ptr<TakingModel> MakePolynomial1Model() {
  return std::make_unique<PolynomialModel>(1);
}
std::unique_ptr<TakingModel> MakePolynomial2Model() {
  return std::make_unique<PolynomialModel>(2);
}
std::unique_ptr<TakingModel> MakePolynomial3Model() {
  return std::make_unique<PolynomialModel>(3);
}

}  // namespace uniat::models
