#include "models/corrections/brown_correction.h"

#include "models/generated_model.h"

namespace uniat::models {

std::vector<ParamInfo> BrownKernel::Params() {
  return {
      {"xp_H", "iu", 0.0, false, "distortion centre x (the principal point)"},
      {"yp_H", "iu", 0.0, false, "distortion centre y (the principal point)"},
      {"k1", "iu^-2", 0.0, false, "radial r^3 coefficient"},
      {"k2", "iu^-4", 0.0, false, "radial r^5 coefficient"},
      {"k3", "iu^-6", 0.0, false, "radial r^7 coefficient"},
      {"p1", "iu^-1", 0.0, false, "decentering p1"},
      {"p2", "iu^-1", 0.0, false, "decentering p2"},
  };
}

namespace {

// Brown with analytic first derivatives (the solver's hot path); the
// Hessian (kSecond) stays generated.
class BrownCorrection final : public GeneratedCorrection<BrownKernel> {
 public:
  bool Evaluate(const double* p, const Eigen::Vector2d& xp, Order order,
                CorrectionDerivatives* d) const override {
    if (order == Order::kSecond) return EvaluateGenerated(p, xp, order, d);
    const double xb = xp[0] - p[0], yb = xp[1] - p[1];
    const double r2 = xb * xb + yb * yb;
    const double k1 = p[2], k2 = p[3], k3 = p[4], p1 = p[5], p2 = p[6];
    const double radial = r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xy = xb * yb;
    d->xpk[0] = xp[0] + xb * radial + p1 * (r2 + 2.0 * xb * xb) + 2.0 * p2 * xy;
    d->xpk[1] = xp[1] + yb * radial + p2 * (r2 + 2.0 * yb * yb) + 2.0 * p1 * xy;
    if (order == Order::kValue) return true;
    const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);  // ∂radial/∂r²
    // The distortion's own derivative w.r.t. (x̄, ȳ); ∂/∂x'_H is its negative
    // (computed directly, not as 1 − G_xp, which would cancel digits).
    const double cross = 2.0 * xy * dradial + 2.0 * p1 * yb + 2.0 * p2 * xb;
    const double dxx = radial + 2.0 * xb * xb * dradial + 6.0 * p1 * xb + 2.0 * p2 * yb;
    const double dyy = radial + 2.0 * yb * yb * dradial + 6.0 * p2 * yb + 2.0 * p1 * xb;
    d->G_xp(0, 0) = 1.0 + dxx;
    d->G_xp(0, 1) = cross;
    d->G_xp(1, 0) = cross;
    d->G_xp(1, 1) = 1.0 + dyy;
    d->G_p.resize(2, BrownKernel::kNumParams);
    d->G_p(0, 0) = -dxx;
    d->G_p(0, 1) = -cross;
    d->G_p(1, 0) = -cross;
    d->G_p(1, 1) = -dyy;
    const double r4 = r2 * r2, r6 = r4 * r2;
    d->G_p(0, 2) = xb * r2;
    d->G_p(0, 3) = xb * r4;
    d->G_p(0, 4) = xb * r6;
    d->G_p(1, 2) = yb * r2;
    d->G_p(1, 3) = yb * r4;
    d->G_p(1, 4) = yb * r6;
    d->G_p(0, 5) = r2 + 2.0 * xb * xb;
    d->G_p(0, 6) = 2.0 * xy;
    d->G_p(1, 5) = 2.0 * xy;
    d->G_p(1, 6) = r2 + 2.0 * yb * yb;
    return true;
  }
};

}  // namespace

std::unique_ptr<ImageCorrection> MakeBrownCorrection() {
  return std::make_unique<BrownCorrection>();
}

}  // namespace uniat::models
