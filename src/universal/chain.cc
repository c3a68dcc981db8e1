#include "universal/chain.h"

#include <cmath>

#include <Eigen/Dense>

namespace uniat::models {

ImageChain::ImageChain(std::vector<Stage<ObjectTransform>> U, Stage<TakingModel> F,
                       std::vector<Stage<ImageCorrection>> G)
    : U_(std::move(U)), F_(std::move(F)), G_(std::move(G)) {
  int offset = 0;
  for (const auto& s : U_) {
    U_offsets_.push_back(offset);
    offset += s.model ? s.model->num_params() : 0;
    has_eye_ = has_eye_ || (s.model && s.model->uses_eye());
  }
  F_offset_ = offset;
  offset += F_.model ? F_.model->num_params() : 0;
  for (const auto& s : G_) {
    G_offsets_.push_back(offset);
    offset += s.model ? s.model->num_params() : 0;
  }
  num_params_ = offset;
  num_forward_G_ = 0;
  while (num_forward_G_ < static_cast<int>(G_.size()) && G_[num_forward_G_].model &&
         !G_[num_forward_G_].model->corrects_observation()) {
    ++num_forward_G_;
  }
  Refresh();
}

void ImageChain::Refresh() {
  eye_.setZero();
  eye_p_.setZero(3, F_.model ? F_.model->num_params() : 0);
  if (F_.model && static_cast<int>(F_.params.size()) == F_.model->num_params()) {
    if (!F_.model->ProjectionCentre(F_.params.data(), &eye_, &eye_p_)) {
      eye_.setZero();
      eye_p_.setZero(3, F_.model->num_params());
    }
  }
}

namespace {

template <class M>
bool CheckStage(const Stage<M>& s, const char* what, std::string* error) {
  if (!s.model) {
    *error = std::string(what) + ": no model";
    return false;
  }
  if (static_cast<int>(s.params.size()) != s.model->num_params()) {
    *error = std::string(what) + " '" + s.model->name() + "': expected " +
             std::to_string(s.model->num_params()) + " parameters, got " +
             std::to_string(s.params.size());
    return false;
  }
  for (size_t i = 0; i < s.params.size(); ++i) {
    if (!std::isfinite(s.params[i])) {
      *error = std::string(what) + " '" + s.model->name() + "': parameter " +
               s.model->params_info()[i].name + " is not finite";
      return false;
    }
  }
  std::string why;
  if (!s.model->CheckParams(s.params.data(), &why)) {
    *error = std::string(what) + " '" + s.model->name() + "': " + why;
    return false;
  }
  return true;
}

}  // namespace

bool ImageChain::Check(std::string* error) const {
  for (const auto& s : U_) {
    if (!CheckStage(s, "object transform", error)) return false;
  }
  if (!CheckStage(F_, "taking model", error)) return false;
  if (num_params_ > kMaxChainParams) {
    *error = "the chain has " + std::to_string(num_params_) + " parameters, more than " +
             std::to_string(kMaxChainParams);
    return false;
  }
  for (size_t i = 0; i < G_.size(); ++i) {
    if (!CheckStage(G_[i], "image correction", error)) return false;
    if (static_cast<int>(i) > num_forward_G_ && !G_[i].model->corrects_observation()) {
      *error = "image correction '" + G_[i].model->name() +
               "' corrects the ideal point but follows '" +
               G_[num_forward_G_].model->name() +
               "', which corrects the observation: list forward corrections first";
      return false;
    }
  }
  if (has_eye_) {
    Eigen::Vector3d eye;
    if (!F_.model->ProjectionCentre(F_.params.data(), &eye, nullptr)) {
      *error = "an object transform needs the projection centre, but taking model '" +
               F_.model->name() + "' has none";
      return false;
    }
  }
  return true;
}

std::vector<std::string> ImageChain::ParamNames() const {
  std::vector<std::string> names;
  auto add = [&names](const Model& m) {
    for (const ParamInfo& p : m.params_info()) names.push_back(m.name() + "." + p.name);
  };
  for (const auto& s : U_) add(*s.model);
  add(*F_.model);
  for (const auto& s : G_) add(*s.model);
  return names;
}

bool ImageChain::IsAffineU() const {
  for (const auto& s : U_) {
    if (!s.model->is_affine()) return false;
  }
  return true;
}

bool ImageChain::uses_eye() const { return has_eye_; }

bool ImageChain::ApplyU(const Eigen::Vector3d& Xbar, Eigen::Vector3d* x) const {
  Eigen::Vector3d current = Xbar;
  for (const auto& s : U_) {
    Eigen::Vector3d next;
    if (!s.model->Apply(s.params.data(), eye_.data(), current, &next)) return false;
    current = next;
  }
  *x = current;
  return true;
}

bool ImageChain::InFront(const Eigen::Vector3d& Xbar) const {
  Eigen::Vector3d x;
  return ApplyU(Xbar, &x) && F_.model->InFront(F_.params.data(), x);
}

bool ImageChain::ProjectIdeal(const Eigen::Vector3d& Xbar, Eigen::Vector2d* xp) const {
  Eigen::Vector3d x;
  if (!ApplyU(Xbar, &x)) return false;
  return F_.model->Project(F_.params.data(), x, xp);
}

bool ImageChain::Correct(const Eigen::Vector2d& xp, Eigen::Vector2d* xpk) const {
  return CorrectStages(xp, xpk, static_cast<int>(G_.size()));
}

bool ImageChain::CorrectToResidualSpace(const Eigen::Vector2d& xp, Eigen::Vector2d* xr) const {
  return CorrectStages(xp, xr, num_forward_G_);
}

bool ImageChain::CorrectStages(const Eigen::Vector2d& xp, Eigen::Vector2d* xpk,
                               int num_G) const {
  Eigen::Vector2d current = xp;
  for (int i = 0; i < num_G; ++i) {
    Eigen::Vector2d next;
    if (!G_[i].model->Apply(G_[i].params.data(), current, &next)) return false;
    current = next;
  }
  *xpk = current;
  return true;
}

bool ImageChain::ObservationToResidualSpace(const Eigen::Vector2d& xpk_obs, Eigen::Vector2d* xr,
                                            ChainParamJacobian<2>* G_p) const {
  const int num_G = num_params_ - (G_.empty() ? num_params_ : G_offsets_[0]);
  if (G_p != nullptr) G_p->setZero(2, num_G);
  Eigen::Vector2d current = xpk_obs;
  CorrectionDerivatives bd;
  const Order order = G_p != nullptr ? Order::kFirst : Order::kValue;
  for (int s = static_cast<int>(G_.size()) - 1; s >= num_forward_G_; --s) {
    const auto& stage = G_[s];
    if (!stage.model->EvaluateObservation(stage.params.data(), current, order, &bd)) {
      return false;
    }
    const int np = stage.model->num_params();
    if (G_p != nullptr) {
      *G_p = bd.G_xp * (*G_p);
      if (np > 0) G_p->middleCols(G_offsets_[s] - G_offsets_[0], np) += bd.G_p.leftCols(np);
    }
    current = bd.xpk;
  }
  *xr = current;
  return true;
}

bool ImageChain::Project(const Eigen::Vector3d& Xbar, Eigen::Vector2d* xpk) const {
  Eigen::Vector2d xp;
  return ProjectIdeal(Xbar, &xp) && Correct(xp, xpk);
}

bool ImageChain::EvaluateIdeal(const Eigen::Vector3d& Xbar, Order order, IdealDerivatives* d,
                               DerivativeSource source) const {
  return EvaluateIdealWith(Xbar, order, d, source, nullptr);
}

bool ImageChain::EvaluateIdealAtTau(const Eigen::Vector3d& Xbar, double tau,
                                    IdealDerivatives* d) const {
  return EvaluateIdealWith(Xbar, Order::kFirst, d, DerivativeSource::kModel, &tau);
}

bool ImageChain::EvaluateIdealWith(const Eigen::Vector3d& Xbar, Order order, IdealDerivatives* d,
                                   DerivativeSource source, const double* tau) const {
  const bool autodiff = source == DerivativeSource::kAutodiff;
  if (order == Order::kValue) {
    if (!ApplyU(Xbar, &d->x)) return false;
    return F_.model->Project(F_.params.data(), d->x, &d->xp);
  }
  const bool second = order == Order::kSecond;
  if (tau != nullptr && (second || autodiff)) return false;
  const auto evaluate_F = [&](const Eigen::Vector3d& x, TakingDerivatives* fd) {
    if (tau != nullptr) return F_.model->EvaluateAtTau(F_.params.data(), x, *tau, order, fd);
    return autodiff ? F_.model->EvaluateAutodiff(F_.params.data(), x, order, fd)
                    : F_.model->Evaluate(F_.params.data(), x, order, fd);
  };
  const int num_UF = F_offset_ + F_.model->num_params();
  if (U_.empty() && !second) {
    // Cartesian object system: F alone (the frame solver's hot path).
    TakingDerivatives fd;
    d->x = Xbar;
    if (!evaluate_F(Xbar, &fd)) return false;
    d->xp = fd.xp;
    d->K = fd.F_x;
    d->J_p = fd.F_p;
    d->has_ratio = fd.has_ratio;
    d->has_tau = fd.has_tau;
    d->tau = fd.tau;
    d->tau_X = fd.tau_x;
    return true;
  }

  // U = U_n ∘ … ∘ U_1: accumulate the Jacobian J_U, Hessian H_U and the
  // parameter Jacobian P_U (3 × num_UF) of the composite.
  Eigen::Vector3d x = Xbar;
  Eigen::Matrix3d J_U = Eigen::Matrix3d::Identity();
  std::array<Eigen::Matrix3d, 3> H_U = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(),
                                        Eigen::Matrix3d::Zero()};
  ChainParamJacobian<3> P_U;
  P_U.setZero(3, num_UF);
  TransformDerivatives ud;
  for (size_t s = 0; s < U_.size(); ++s) {
    const auto& stage = U_[s];
    if (!(autodiff ? stage.model->EvaluateAutodiff(stage.params.data(), eye_.data(), x, order, &ud)
                   : stage.model->Evaluate(stage.params.data(), eye_.data(), x, order, &ud))) {
      return false;
    }
    // Hessian first: it needs the previous Jacobian.
    if (second) {
      std::array<Eigen::Matrix3d, 3> H_next;
      for (int m = 0; m < 3; ++m) {
        H_next[m] = J_U.transpose() * ud.U_XX[m] * J_U;
        for (int l = 0; l < 3; ++l) H_next[m] += ud.U_X(m, l) * H_U[l];
      }
      H_U = H_next;
    }
    J_U = ud.U_X * J_U;
    P_U = ud.U_X * P_U;
    const int np = stage.model->num_params();
    if (np > 0) P_U.middleCols(U_offsets_[s], np) += ud.U_p.leftCols(np);
    if (stage.model->uses_eye() && F_.model->num_params() > 0) {
      P_U.middleCols(F_offset_, F_.model->num_params()) += ud.U_eye * eye_p_;
    }
    x = ud.x;
  }
  d->x = x;

  TakingDerivatives fd;
  if (!evaluate_F(x, &fd)) return false;
  ComposeTaking(fd, J_U, H_U, P_U, second, d);
  return true;
}

void ImageChain::ComposeTaking(const TakingDerivatives& fd, const Eigen::Matrix3d& J_U,
                               const std::array<Eigen::Matrix3d, 3>& H_U,
                               const ChainParamJacobian<3>& P_U, bool second,
                               IdealDerivatives* d) const {
  d->xp = fd.xp;
  d->K = fd.F_x * J_U;
  d->J_p = fd.F_x * P_U;
  d->J_p.middleCols(F_offset_, F_.model->num_params()) += fd.F_p.leftCols(F_.model->num_params());
  d->has_ratio = fd.has_ratio;
  d->has_tau = fd.has_tau;
  d->tau = fd.tau;
  d->tau_X = fd.tau_x * J_U;
  if (!second) return;
  for (int k = 0; k < 2; ++k) {
    Eigen::Matrix3d FxHU = Eigen::Matrix3d::Zero();
    for (int m = 0; m < 3; ++m) FxHU += fd.F_x(k, m) * H_U[m];
    d->H[k] = J_U.transpose() * fd.F_xx[k] * J_U + FxHU;
    d->R[k] = J_U.transpose() * fd.R_F[k] * J_U + FxHU;
  }
  d->xi = fd.xi;
  d->xi_X = fd.xi_x * J_U;
  d->xi_XX = J_U.transpose() * fd.xi_xx * J_U;
  for (int m = 0; m < 3; ++m) d->xi_XX += fd.xi_x[m] * H_U[m];
  d->tau_XX.setZero();
  if (fd.has_tau) {
    d->tau_XX = J_U.transpose() * fd.tau_xx * J_U;
    for (int m = 0; m < 3; ++m) d->tau_XX += fd.tau_x[m] * H_U[m];
  }
  d->U_X = J_U;
  d->U_XX = H_U;
}

bool ImageChain::EvaluateIdealThroughU(const Eigen::Vector3d& x, const Eigen::Matrix3d& U_X,
                                       const std::array<Eigen::Matrix3d, 3>& U_XX,
                                       IdealDerivatives* d) const {
  TakingDerivatives fd;
  if (!F_.model->Evaluate(F_.params.data(), x, Order::kSecond, &fd)) return false;
  ChainParamJacobian<3> P_U;
  P_U.setZero(3, F_offset_ + F_.model->num_params());
  d->x = x;
  ComposeTaking(fd, U_X, U_XX, P_U, /*second=*/true, d);
  return true;
}

bool ImageChain::EvaluateTakingAt(const Eigen::Vector3d& x, Eigen::Vector2d* xp,
                                  ChainParamJacobian<2>* J_p) const {
  TakingDerivatives fd;
  if (!F_.model->Evaluate(F_.params.data(), x, Order::kFirst, &fd)) return false;
  *xp = fd.xp;
  J_p->setZero(2, F_offset_ + F_.model->num_params());
  J_p->middleCols(F_offset_, F_.model->num_params()) = fd.F_p.leftCols(F_.model->num_params());
  return true;
}

bool ImageChain::EvaluateTakingAtTau(const Eigen::Vector3d& x, double tau, Eigen::Vector2d* xp,
                                     ChainParamJacobian<2>* J_p) const {
  TakingDerivatives fd;
  if (!F_.model->EvaluateAtTau(F_.params.data(), x, tau, Order::kFirst, &fd)) return false;
  *xp = fd.xp;
  J_p->setZero(2, F_offset_ + F_.model->num_params());
  J_p->middleCols(F_offset_, F_.model->num_params()) = fd.F_p.leftCols(F_.model->num_params());
  return true;
}

bool ImageChain::EvaluateCorrection(const Eigen::Vector2d& xp, Eigen::Vector2d* xpk,
                                    Eigen::Matrix2d* G_xp,
                                    ChainParamJacobian<2>* G_p) const {
  return EvaluateCorrectionStages(xp, xpk, G_xp, G_p, static_cast<int>(G_.size()));
}

bool ImageChain::EvaluateResidualSpaceCorrection(const Eigen::Vector2d& xp, Eigen::Vector2d* xr,
                                                 Eigen::Matrix2d* G_xp,
                                                 ChainParamJacobian<2>* G_p) const {
  return EvaluateCorrectionStages(xp, xr, G_xp, G_p, num_forward_G_);
}

bool ImageChain::EvaluateCorrectionStages(const Eigen::Vector2d& xp, Eigen::Vector2d* xpk,
                                          Eigen::Matrix2d* G_xp, ChainParamJacobian<2>* G_p,
                                          int num_stages) const {
  const int num_G = num_params_ - (G_.empty() ? num_params_ : G_offsets_[0]);
  Eigen::Vector2d current = xp;
  Eigen::Matrix2d J = Eigen::Matrix2d::Identity();
  if (G_p != nullptr) G_p->setZero(2, num_G);
  CorrectionDerivatives gd;
  for (int s = 0; s < num_stages; ++s) {
    const auto& stage = G_[s];
    if (!stage.model->Evaluate(stage.params.data(), current, Order::kFirst, &gd)) return false;
    const int np = stage.model->num_params();
    if (G_p != nullptr) {
      *G_p = gd.G_xp * (*G_p);
      if (np > 0) G_p->middleCols(G_offsets_[s] - G_offsets_[0], np) += gd.G_p.leftCols(np);
    }
    J = gd.G_xp * J;
    current = gd.xpk;
  }
  *xpk = current;
  if (G_xp != nullptr) *G_xp = J;
  return true;
}

bool ImageChain::Evaluate(const Eigen::Vector3d& Xbar, Order order, ChainDerivatives* d,
                          DerivativeSource source) const {
  return EvaluateStages(Xbar, order, d, source, static_cast<int>(G_.size()));
}

bool ImageChain::EvaluateResidualSpace(const Eigen::Vector3d& Xbar, Order order,
                                       ChainDerivatives* d, DerivativeSource source) const {
  return EvaluateStages(Xbar, order, d, source, num_forward_G_);
}

bool ImageChain::EvaluateStages(const Eigen::Vector3d& Xbar, Order order, ChainDerivatives* d,
                                DerivativeSource source, int num_stages) const {
  if (!EvaluateIdeal(Xbar, order, &d->ideal, source)) return false;
  if (order == Order::kValue) return CorrectStages(d->ideal.xp, &d->xpk, num_stages);
  const bool second = order == Order::kSecond;

  Eigen::Vector2d current = d->ideal.xp;
  Eigen::Matrix<double, 2, 3> J = d->ideal.K;
  std::array<Eigen::Matrix3d, 2> H = d->ideal.H;
  ChainParamJacobian<2> P;
  P.setZero(2, num_params_);
  P.leftCols(d->ideal.J_p.cols()) = d->ideal.J_p;
  Eigen::Matrix2d G_total = Eigen::Matrix2d::Identity();
  CorrectionDerivatives gd;
  for (int s = 0; s < num_stages; ++s) {
    const auto& stage = G_[s];
    if (!(source == DerivativeSource::kAutodiff
              ? stage.model->EvaluateAutodiff(stage.params.data(), current, order, &gd)
              : stage.model->Evaluate(stage.params.data(), current, order, &gd))) {
      return false;
    }
    if (second) {
      std::array<Eigen::Matrix3d, 2> H_next;
      for (int k = 0; k < 2; ++k) {
        H_next[k] = J.transpose() * gd.G_xpxp[k] * J;
        for (int l = 0; l < 2; ++l) H_next[k] += gd.G_xp(k, l) * H[l];
      }
      H = H_next;
    }
    J = gd.G_xp * J;
    P = gd.G_xp * P;
    const int np = stage.model->num_params();
    if (np > 0) P.middleCols(G_offsets_[s], np) += gd.G_p.leftCols(np);
    G_total = gd.G_xp * G_total;
    current = gd.xpk;
  }
  d->xpk = current;
  d->J_X = J;
  d->H_X = H;
  d->G_xp = G_total;
  d->J_p = P;
  return true;
}

bool ImageToObjectAtHeight(const ImageChain& chain, const Eigen::Vector2d& xpk, double Xbar3,
                           const Eigen::Vector3d& start, Eigen::Vector3d* Xbar) {
  Eigen::Vector3d X(start[0], start[1], Xbar3);
  ChainDerivatives d;
  if (!chain.Evaluate(X, Order::kFirst, &d)) return false;
  Eigen::Vector2d r = d.xpk - xpk;
  for (int iteration = 0; iteration < 100; ++iteration) {
    const Eigen::Matrix2d J = d.J_X.leftCols<2>();
    const double det = J.determinant();
    if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return false;
    const Eigen::Vector2d step = -J.inverse() * r;
    // Damped: halve the step until the image residual decreases.
    double lambda = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < 30; ++halving, lambda *= 0.5) {
      Eigen::Vector3d trial = X;
      trial.head<2>() += lambda * step;
      ChainDerivatives dt;
      if (!chain.Evaluate(trial, Order::kFirst, &dt)) continue;
      const Eigen::Vector2d rt = dt.xpk - xpk;
      if (rt.norm() < r.norm() || rt.norm() == 0.0) {
        X = trial;
        d = dt;
        r = rt;
        accepted = true;
        break;
      }
    }
    const double scale = 1.0 + X.head<2>().norm();
    // No step lowers the residual: converged if the Newton step is at the
    // rounding level of the coordinates, a failure otherwise.
    if (!accepted) {
      if (step.norm() > 1e-11 * scale) return false;
      *Xbar = X;
      return true;
    }
    if ((lambda * step).norm() <= 1e-13 * scale) {
      *Xbar = X;
      return true;
    }
  }
  *Xbar = X;
  return r.norm() <= 1e-9 * (1.0 + xpk.norm());
}

bool ImageChain::KinkPlane(int* axis, double* value) const {
  return !U_.empty() && U_[0].model->KinkPlane(U_[0].params.data(), axis, value);
}

bool CentreToCartesian(const std::vector<Stage<ObjectTransform>>& U, const Eigen::Vector3d& Xbar,
                       Eigen::Vector3d* x) {
  Eigen::Vector3d v = Xbar;
  for (const auto& stage : U) {
    if (stage.model->uses_eye()) continue;
    Eigen::Vector3d next;
    if (!stage.model->Apply(stage.params.data(), nullptr, v, &next)) return false;
    v = next;
  }
  *x = v;
  return true;
}

bool CentreToObject(const std::vector<Stage<ObjectTransform>>& U, const Eigen::Vector3d& x,
                    Eigen::Vector3d* Xbar) {
  Eigen::Vector3d v = x;
  for (auto it = U.rbegin(); it != U.rend(); ++it) {
    if (it->model->uses_eye()) continue;
    Eigen::Vector3d previous;
    if (!it->model->Inverse(it->params.data(), nullptr, v, &previous)) return false;
    v = previous;
  }
  *Xbar = v;
  return true;
}

bool CentresAreCartesian(const std::vector<Stage<ObjectTransform>>& U) {
  for (const auto& stage : U) {
    if (!stage.model->uses_eye() && stage.model->name() != "identity") return false;
  }
  return true;
}

}  // namespace uniat::models
