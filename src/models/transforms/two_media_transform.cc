#include "models/transforms/two_media_transform.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "models/generated_model.h"

namespace uniat::models {
namespace {

std::string Number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

template <TwoMediaOutput kOutput>
class TwoMediaTransform final : public GeneratedTransform<TwoMediaKernel<kOutput>> {
 public:
  using Kernel = TwoMediaKernel<kOutput>;

  bool CheckParams(const double* params, std::string* error) const override {
    for (const int i : {Kernel::kNa, Kernel::kNb}) {
      if (!(params[i] > 0.0)) {
        if (error == nullptr) return false;
        *error = std::string("two-media: refractive index ") + (i == Kernel::kNa ? "n_a" : "n_b") +
                 " must be > 0 (got " + Number(params[i]) + ")";
        return false;
      }
    }
    return true;
  }

  bool Inverse(const double* params, const double* eye, const Eigen::Vector3d& x,
               Eigen::Vector3d* Xbar) const override {
    if (eye == nullptr || !CheckParams(params, nullptr)) return false;
    const double z_w = params[Kernel::kZw];
    const double h = eye[2] - z_w;
    if (!(h > 0.0)) return false;
    // Above the interface U is the identity. The interface point P_G (and
    // the one-step one) is the image of a whole underwater ray: no inverse
    // on the interface itself.
    if (x[2] > z_w || (x[2] == z_w && kOutput == TwoMediaOutput::kVirtualPoint)) {
      *Xbar = x;
      return true;
    }
    if constexpr (kOutput != TwoMediaOutput::kVirtualPoint) {
      return false;
    } else {
      // The virtual point at apparent depth e = z_w − z: its air ray meets
      // the interface at r = F·h/(h + e), and d = e·N·K(r).
      const double N = params[Kernel::kNb] / params[Kernel::kNa];
      const double e = z_w - x[2];
      const double F = std::hypot(x[0] - eye[0], x[1] - eye[1]);
      const double r = F * h / (h + e);
      const double K2 = 1.0 + (N * N - 1.0) / (N * N * h * h) * r * r;
      if (!(K2 > 0.0)) return false;  // beyond total reflection (N < 1)
      *Xbar = Eigen::Vector3d(x[0], x[1], z_w - e * N * std::sqrt(K2));
      return true;
    }
  }

  bool CheckEye(const double* params, const Eigen::Vector3d& eye,
                std::string* error) const override {
    if (!(eye[2] > params[Kernel::kZw])) {
      *error = "two-media: the camera (Z0 = " + Number(eye[2]) +
               ") is at or below the water surface z_w = " + Number(params[Kernel::kZw]);
      return false;
    }
    return true;
  }

  // The water surface Z = z_w: U's derivatives jump there.
  bool KinkPlane(const double* params, int* axis, double* value) const override {
    *axis = 2;
    *value = params[Kernel::kZw];
    return true;
  }
};

}  // namespace

template <TwoMediaOutput kOutput>
std::vector<ParamInfo> TwoMediaKernel<kOutput>::Params() {
  return {
      {"z_w", "m", 0.0, false, "height of the interface (water surface) plane z = z_w"},
      {"n_a", "1", 1.0, false, "refractive index of the camera's medium (air)"},
      {"n_b", "1", 1.34, false, "refractive index of the point's medium (water)"},
  };
}

template struct TwoMediaKernel<TwoMediaOutput::kVirtualPoint>;
template struct TwoMediaKernel<TwoMediaOutput::kInterfacePoint>;
template struct TwoMediaKernel<TwoMediaOutput::kOneStep>;

bool SolveTwoMediaRatio(double c, double a, double F2, double* q) {
  if (!(c >= 0.0) || !(F2 >= 0.0) || !std::isfinite(a) || !std::isfinite(c) ||
      !std::isfinite(F2)) {
    return false;
  }
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  const double aF2 = a * F2;
  // g(0) = −1 < 0 and g(1) = c/K(1) >= 0: the root lies in (0, 1]; for N < 1
  // (a < 0) also below q where K = 0 (g → +∞ there).
  double lo = 0.0, hi = 1.0;
  if (aF2 < 0.0) hi = std::min(hi, 1.0 / std::sqrt(-aF2));
  // The paraxial root (K = 1), exact at the nadir. For N > 1, g is concave
  // and increasing and g(q0) <= 0, so Newton converges monotonically from it.
  double x = 1.0 / (1.0 + c);
  if (aF2 < 0.0 && !(x < hi)) x = 0.5 * (lo + hi);
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double K2 = 1.0 + aF2 * x * x;
    if (!(K2 > 0.0)) {  // beyond the total-reflection limit (N < 1)
      hi = x;
      x = 0.5 * (lo + hi);
      continue;
    }
    const double K = std::sqrt(K2);
    const double g = x * (1.0 + c / K) - 1.0;
    if (g == 0.0) {
      *q = x;
      return true;
    }
    if (g < 0.0) {
      lo = x;
    } else {
      hi = x;
    }
    double next = x - g / (1.0 + c / (K2 * K));
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - x) <= 2.0 * kEps * x) {
      *q = next;
      return true;
    }
    x = next;
  }
  return false;
}

bool TwoMediaRefractionRadius(const double* params, const Eigen::Vector3d& eye,
                              const Eigen::Vector3d& Xbar, double* r) {
  const double z_w = params[0], n_a = params[1], n_b = params[2];
  const double h = eye[2] - z_w, d = z_w - Xbar[2];
  if (!(h > 0.0) || !(d > 0.0) || !(n_a > 0.0) || !(n_b > 0.0)) return false;
  const double N = n_b / n_a;
  const double dx = Xbar[0] - eye[0], dy = Xbar[1] - eye[1];
  const double F2 = dx * dx + dy * dy;
  double q;
  if (!SolveTwoMediaRatio(d / (h * N), (N * N - 1.0) / (N * N * h * h), F2, &q)) return false;
  *r = q * std::sqrt(F2);
  return true;
}

std::unique_ptr<ObjectTransform> MakeTwoMediaTransform() {
  return std::make_unique<TwoMediaTransform<TwoMediaOutput::kVirtualPoint>>();
}
std::unique_ptr<ObjectTransform> MakeTwoMediaInterfaceTransform() {
  return std::make_unique<TwoMediaTransform<TwoMediaOutput::kInterfacePoint>>();
}
std::unique_ptr<ObjectTransform> MakeTwoMediaOneStepTransform() {
  return std::make_unique<TwoMediaTransform<TwoMediaOutput::kOneStep>>();
}

}  // namespace uniat::models
