#include "models/corrections/lens_fit.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace uniat::models {
namespace {

// The residuals T(x') − S(x') over the grid and, with J, their Jacobian
// w.r.t. the free parameters.
bool Residuals(const std::vector<Eigen::Vector2d>& xp, const std::vector<Eigen::Vector2d>& goal,
               const ImageCorrection& target, const std::vector<double>& p,
               const std::vector<int>& free, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
  const int n = static_cast<int>(xp.size());
  r->resize(2 * n);
  if (J != nullptr) J->resize(2 * n, free.size());
  CorrectionDerivatives d;
  for (int i = 0; i < n; ++i) {
    if (!target.Evaluate(p.data(), xp[i], J != nullptr ? Order::kFirst : Order::kValue, &d)) {
      return false;
    }
    r->segment<2>(2 * i) = d.xpk - goal[i];
    if (J == nullptr) continue;
    for (size_t c = 0; c < free.size(); ++c) J->block<2, 1>(2 * i, c) = d.G_p.col(free[c]);
  }
  return r->allFinite();
}

}  // namespace

LensFit FitCorrection(const ImageCorrection& source, const std::vector<double>& source_params,
                      const ImageCorrection& target, std::vector<double> start,
                      const std::vector<int>& free, const Eigen::Vector4d& box, int grid) {
  LensFit fit;
  std::vector<Eigen::Vector2d> xp, goal;
  for (int i = 0; i < grid; ++i) {
    for (int j = 0; j < grid; ++j) {
      const Eigen::Vector2d x(box[0] + (box[2] - box[0]) * i / (grid - 1.0),
                              box[1] + (box[3] - box[1]) * j / (grid - 1.0));
      Eigen::Vector2d y;
      if (!source.Apply(source_params.data(), x, &y)) continue;  // beyond the source's domain
      xp.push_back(x);
      goal.push_back(y);
    }
  }
  if (xp.size() < free.size()) return fit;
  std::vector<double> p = std::move(start);
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  if (!Residuals(xp, goal, target, p, free, &r, &J)) return fit;
  for (fit.iterations = 0; fit.iterations < 30; ++fit.iterations) {
    // Columns scaled to unit norm: k3 (iu⁻⁶) and p1 (iu⁻¹) differ by orders.
    Eigen::VectorXd scale = J.colwise().norm().transpose();
    for (Eigen::Index c = 0; c < scale.size(); ++c) scale[c] = scale[c] > 0 ? 1.0 / scale[c] : 1.0;
    const Eigen::VectorXd step =
        scale.asDiagonal() * (J * scale.asDiagonal()).colPivHouseholderQr().solve(-r);
    std::vector<double> trial = p;
    for (size_t c = 0; c < free.size(); ++c) trial[free[c]] += step[c];
    Eigen::VectorXd r_trial;
    Eigen::MatrixXd J_trial;
    if (!Residuals(xp, goal, target, trial, free, &r_trial, &J_trial)) break;
    const double before = r.squaredNorm(), after = r_trial.squaredNorm();
    if (!(after < before)) break;
    p = trial;
    r = r_trial;
    J = J_trial;
    if (before - after <= 1e-14 * before) break;  // converged
  }
  fit.ok = true;
  fit.params = p;
  fit.rms = std::sqrt(r.squaredNorm() / xp.size());
  for (size_t i = 0; i < xp.size(); ++i) fit.max = std::max(fit.max, r.segment<2>(2 * i).norm());
  return fit;
}

}  // namespace uniat::models
