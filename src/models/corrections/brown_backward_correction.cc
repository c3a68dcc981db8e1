#include "models/corrections/brown_backward_correction.h"

#include "models/corrections/observation_correction.h"
#include "models/generated_model.h"

namespace uniat::models {

std::vector<ParamInfo> BrownBackwardKernel::Params() {
  return {
      {"xp_H", "iu", 0.0, false, "distortion centre x (the principal point)"},
      {"yp_H", "iu", 0.0, false, "distortion centre y (the principal point)"},
      {"k1", "iu^-2", 0.0, false, "radial r^3 coefficient (at the observed point)"},
      {"k2", "iu^-4", 0.0, false, "radial r^5 coefficient"},
      {"k3", "iu^-6", 0.0, false, "radial r^7 coefficient"},
      {"p1", "iu^-1", 0.0, false, "decentering p1"},
      {"p2", "iu^-1", 0.0, false, "decentering p2"},
      {"aspect", "1", 0.0, false, "off-unit aspect: x scale 1 + aspect before the distortion"},
      {"skew", "1", 0.0, false, "skew: x += skew * y before the distortion"},
  };
}

namespace {

using Generated = GeneratedCorrection<BrownBackwardKernel>;

class BrownBackwardCorrection final : public ObservationCorrection {
 public:
  explicit BrownBackwardCorrection(bool analytic)
      : info_(BrownBackwardKernel::Params()), analytic_(analytic) {}
  std::string name() const override { return BrownBackwardKernel::kName; }
  std::string description() const override { return BrownBackwardKernel::kDescription; }
  const std::vector<ParamInfo>& params_info() const override { return info_; }

  bool EvaluateObservation(const double* p, const Eigen::Vector2d& xk, Order order,
                           CorrectionDerivatives* d) const override {
    if (!analytic_) return Generated::EvaluateGenerated(p, xk, order, d);
    if (order != Order::kSecond) return EvaluateAnalytic(p, xk, order, d);
    // The Hessian generated; value and first derivatives analytic, so that
    // every order agrees with the value path to the last bit.
    if (!Generated::EvaluateGenerated(p, xk, order, d)) return false;
    CorrectionDerivatives first;
    EvaluateAnalytic(p, xk, Order::kFirst, &first);
    d->xpk = first.xpk;
    d->G_xp = first.G_xp;
    d->G_p = first.G_p;
    return true;
  }
  bool EvaluateObservationAutodiff(const double* p, const Eigen::Vector2d& xk, Order order,
                                   CorrectionDerivatives* d) const override {
    return Generated::EvaluateGenerated(p, xk, order, d);
  }

 private:
  static bool EvaluateAnalytic(const double* p, const Eigen::Vector2d& xk, Order order,
                               CorrectionDerivatives* d);
  std::vector<ParamInfo> info_;
  bool analytic_;
};

bool BrownBackwardCorrection::EvaluateAnalytic(const double* p, const Eigen::Vector2d& xk,
                                               Order order, CorrectionDerivatives* d) {
  const double xb = xk[0] - p[0], yb = xk[1] - p[1];
  const double k1 = p[2], k2 = p[3], k3 = p[4], p1 = p[5], p2 = p[6], as = p[7], sk = p[8];
  const double ax = (1.0 + as) * xb + sk * yb, ay = yb;
  const double r2 = ax * ax + ay * ay, axy = ax * ay;
  const double radial = r2 * (k1 + r2 * (k2 + r2 * k3));
  d->xpk[0] = p[0] + ax + ax * radial + p1 * (r2 + 2.0 * ax * ax) + 2.0 * p2 * axy;
  d->xpk[1] = p[1] + ay + ay * radial + p2 * (r2 + 2.0 * ay * ay) + 2.0 * p1 * axy;
  if (order == Order::kValue) return true;
  // Δ_a: the distortion's derivative w.r.t. a (as in the forward brown).
  const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
  Eigen::Matrix2d Delta_a;
  Delta_a(0, 0) = radial + 2.0 * ax * ax * dradial + 6.0 * p1 * ax + 2.0 * p2 * ay;
  Delta_a(0, 1) = 2.0 * axy * dradial + 2.0 * p1 * ay + 2.0 * p2 * ax;
  Delta_a(1, 0) = Delta_a(0, 1);
  Delta_a(1, 1) = radial + 2.0 * ay * ay * dradial + 6.0 * p2 * ay + 2.0 * p1 * ax;
  Eigen::Matrix2d A;
  A << 1.0 + as, sk, 0.0, 1.0;
  const Eigen::Matrix2d D = Eigen::Matrix2d::Identity() + Delta_a;
  d->G_xp = D * A;
  d->G_p.resize(2, BrownBackwardKernel::kNumParams);
  // ∂/∂x'_H = I − D·A = (I − A) − Δ_a·A, formed without cancelling digits.
  Eigen::Matrix2d I_minus_A;
  I_minus_A << -as, -sk, 0.0, 0.0;
  d->G_p.leftCols<2>() = I_minus_A - Delta_a * A;
  const double r4 = r2 * r2, r6 = r4 * r2;
  d->G_p.col(2) << ax * r2, ay * r2;
  d->G_p.col(3) << ax * r4, ay * r4;
  d->G_p.col(4) << ax * r6, ay * r6;
  d->G_p.col(5) << r2 + 2.0 * ax * ax, 2.0 * axy;
  d->G_p.col(6) << 2.0 * axy, r2 + 2.0 * ay * ay;
  d->G_p.col(7) = D.col(0) * xb;
  d->G_p.col(8) = D.col(0) * yb;
  return true;
}

}  // namespace

std::unique_ptr<ImageCorrection> MakeBrownBackwardCorrection() {
  return std::make_unique<BrownBackwardCorrection>(/*analytic=*/true);
}

std::unique_ptr<ImageCorrection> MakeGeneratedBrownBackwardCorrection() {
  return std::make_unique<BrownBackwardCorrection>(/*analytic=*/false);
}

}  // namespace uniat::models
