#include "models/taking/rpc_model.h"

#include <cstdio>

#include <cmath>

#include "models/generated_model.h"

namespace uniat::models {
namespace {

using RK = RpcKernel;
constexpr int kTerms = RK::kNumTerms;

// Term t's value, gradient and Hessian w.r.t. u = (P, L, H): the monomial
// P^a L^b H^c differentiated exactly, from the powers u_v^0..u_v^3.
struct TermDerivatives {
  double t[kTerms];
  Eigen::Vector3d g[kTerms];
  Eigen::Matrix3d h[kTerms];
};

void TermsWithDerivatives(const Eigen::Vector3d& u, Order order, TermDerivatives* td) {
  double pw[3][4];
  for (int v = 0; v < 3; ++v) {
    pw[v][0] = 1.0;
    for (int e = 1; e < 4; ++e) pw[v][e] = pw[v][e - 1] * u[v];
  }
  // RPC00B exponents are given as (P, L, H) = u's order.
  for (int i = 0; i < kTerms; ++i) {
    const int* e = RK::kExponents[i];
    td->t[i] = pw[0][e[0]] * pw[1][e[1]] * pw[2][e[2]];
    if (order == Order::kValue) continue;
    for (int v = 0; v < 3; ++v) {
      if (e[v] == 0) {
        td->g[i][v] = 0.0;
        continue;
      }
      double prod = e[v] * pw[v][e[v] - 1];
      for (int w = 0; w < 3; ++w) {
        if (w != v) prod *= pw[w][e[w]];
      }
      td->g[i][v] = prod;
    }
    if (order != Order::kSecond) continue;
    for (int v = 0; v < 3; ++v) {
      for (int w = v; w < 3; ++w) {
        double prod;
        if (v == w) {
          prod = e[v] >= 2 ? e[v] * (e[v] - 1) * pw[v][e[v] - 2] : 0.0;
        } else {
          prod = (e[v] >= 1 && e[w] >= 1) ? e[v] * e[w] * pw[v][e[v] - 1] * pw[w][e[w] - 1] : 0.0;
        }
        if (prod != 0.0) {
          for (int z = 0; z < 3; ++z) {
            if (z != v && z != w) prod *= pw[z][e[z]];
          }
        }
        td->h[i](v, w) = td->h[i](w, v) = prod;
      }
    }
  }
}

// One ratio r = N/D with its gradient and Hessian w.r.t. u, and D.
struct Ratio {
  double r = 0.0, D = 1.0;
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
};

bool EvaluateRatio(const double* num, const double* den, const TermDerivatives& td, Order order,
                   Ratio* out) {
  double N = 0.0, D = 0.0;
  for (int i = 0; i < kTerms; ++i) {
    N += num[i] * td.t[i];
    D += den[i] * td.t[i];
  }
  if (D == 0.0) return false;
  out->D = D;
  out->r = N / D;
  if (order == Order::kValue) return true;
  Eigen::Vector3d gN = Eigen::Vector3d::Zero(), gD = Eigen::Vector3d::Zero();
  for (int i = 0; i < kTerms; ++i) {
    gN += num[i] * td.g[i];
    gD += den[i] * td.g[i];
  }
  // r = N/D: r' = (N' − r D')/D, r'' = (N'' − r D'' − r' D'ᵀ − D' r'ᵀ)/D.
  out->g = (gN - out->r * gD) / D;
  if (order != Order::kSecond) return true;
  Eigen::Matrix3d hN = Eigen::Matrix3d::Zero(), hD = Eigen::Matrix3d::Zero();
  for (int i = 0; i < kTerms; ++i) {
    hN += num[i] * td.h[i];
    hD += den[i] * td.h[i];
  }
  const Eigen::Matrix3d sym = out->g * gD.transpose();
  out->h = (hN - out->r * hD - sym - sym.transpose()) / D;
  return true;
}

}  // namespace

std::vector<ParamInfo> RpcKernel::Params(bool affine_free) {
  const ParamScope kI = ParamScope::kImage;
  std::vector<ParamInfo> p = {
      {"line_a0", "px", 0.0, true, "bias: line shift", kI},
      {"line_a_sample", "1", 0.0, affine_free, "bias: line per px of sample", kI},
      {"line_a_line", "1", 0.0, affine_free, "bias: line per px of line", kI},
      {"sample_b0", "px", 0.0, true, "bias: sample shift", kI},
      {"sample_b_sample", "1", 0.0, affine_free, "bias: sample per px of sample", kI},
      {"sample_b_line", "1", 0.0, affine_free, "bias: sample per px of line", kI},
      {"LINE_OFF", "px", 0.0, false, "RPC line offset", kI},
      {"SAMP_OFF", "px", 0.0, false, "RPC sample offset", kI},
      {"LAT_OFF", "deg", 0.0, false, "RPC latitude offset", kI},
      {"LONG_OFF", "deg", 0.0, false, "RPC longitude offset", kI},
      {"HEIGHT_OFF", "m", 0.0, false, "RPC height offset", kI},
      {"LINE_SCALE", "px", 1.0, false, "RPC line scale", kI},
      {"SAMP_SCALE", "px", 1.0, false, "RPC sample scale", kI},
      {"LAT_SCALE", "deg", 1.0, false, "RPC latitude scale", kI},
      {"LONG_SCALE", "deg", 1.0, false, "RPC longitude scale", kI},
      {"HEIGHT_SCALE", "m", 1.0, false, "RPC height scale", kI},
  };
  const char* blocks[4] = {"LINE_NUM_COEFF_", "LINE_DEN_COEFF_", "SAMP_NUM_COEFF_",
                           "SAMP_DEN_COEFF_"};
  for (int b = 0; b < 4; ++b) {
    for (int i = 0; i < kNumTerms; ++i) {
      const bool den_constant = (b == 1 || b == 3) && i == 0;
      p.push_back({std::string(blocks[b]) + std::to_string(i + 1), "1",
                   den_constant ? 1.0 : 0.0, false,
                   std::string("RPC coefficient ") + blocks[b] + std::to_string(i + 1), kI});
    }
  }
  return p;
}

RpcModel::RpcModel(bool affine_free)
    : affine_free_(affine_free), info_(RpcKernel::Params(affine_free)) {}

bool RpcModel::Project(const double* params, const Eigen::Vector3d& x,
                       Eigen::Vector2d* xp) const {
  return RpcKernel::Project(params, x.data(), xp->data());
}

bool RpcModel::EvaluateAutodiff(const double* params, const Eigen::Vector3d& x, Order order,
                                TakingDerivatives* d) const {
  return GeneratedTakingModel<RpcKernel>::EvaluateGenerated(params, x, order, d);
}

bool RpcModel::ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                                ParamJacobian<3>* eye_p) const {
  return false;
}

bool RpcModel::CheckParams(const double* p, std::string* error) const {
  const int scales[5] = {RK::kLineScale, RK::kSampScale, RK::kLatScale, RK::kLongScale,
                         RK::kHeightScale};
  for (int q : scales) {
    if (p[q] == 0.0) {
      *error = info_[q].name + " must not be zero";
      return false;
    }
  }
  if (p[RK::kLineDen] == 0.0 || p[RK::kSampDen] == 0.0) {
    *error =
        "the constant denominator terms LINE_DEN_COEFF_1 and SAMP_DEN_COEFF_1 must not be zero";
    return false;
  }
  return true;
}

Eigen::Vector3d RpcModel::Normalised(const double* params, const Eigen::Vector3d& x) {
  Eigen::Vector3d u;
  RpcKernel::Normalise(params, x.data(), u.data());
  return u;
}

bool RpcModel::InValidityBox(const double* params, const Eigen::Vector3d& x, double margin) {
  return Normalised(params, x).cwiseAbs().maxCoeff() <= 1.0 + margin;
}

bool RpcModel::InValidityDomain(const double* params, const Eigen::Vector3d& x, double margin,
                                std::string* where) const {
  if (InValidityBox(params, x, margin)) return true;
  const Eigen::Vector3d u = Normalised(params, x);
  int worst = 0;
  u.cwiseAbs().maxCoeff(&worst);
  char text[64];
  std::snprintf(text, sizeof(text), "RPC validity box (|%c| = %.3f)", "PLH"[worst],
                std::abs(u[worst]));
  *where = text;
  return false;
}

std::vector<int> RpcModel::bias_params() const {
  std::vector<int> out(RpcKernel::kNumBiasParams);
  for (int q = 0; q < RpcKernel::kNumBiasParams; ++q) out[q] = q;
  return out;
}

bool RpcModel::Evaluate(const double* p, const Eigen::Vector3d& x, Order order,
                        TakingDerivatives* d) const {
  if (order == Order::kValue) return Project(p, x, &d->xp);
  const Eigen::Vector3d u = Normalised(p, x);
  TermDerivatives td;
  TermsWithDerivatives(u, order, &td);
  Ratio rl, rs;
  if (!EvaluateRatio(p + RK::kLineNum, p + RK::kLineDen, td, order, &rl) ||
      !EvaluateRatio(p + RK::kSampNum, p + RK::kSampDen, td, order, &rs)) {
    return false;
  }
  const double line_scale = p[RK::kLineScale], samp_scale = p[RK::kSampScale];
  const double line_r = rl.r * line_scale + p[RK::kLineOff];
  const double sample_r = rs.r * samp_scale + p[RK::kSampOff];
  // x' = M (line_r, sample_r) + (a0, b0).
  Eigen::Matrix2d M;
  M << 1.0 + p[RK::kLineALine], p[RK::kLineASample],  //
      p[RK::kSampleBLine], 1.0 + p[RK::kSampleBSample];
  d->xp = M * Eigen::Vector2d(line_r, sample_r) +
          Eigen::Vector2d(p[RK::kLineA0], p[RK::kSampleB0]);
  // du/dx = diag(1/LAT_SCALE, 1/LONG_SCALE, 1/HEIGHT_SCALE).
  const Eigen::Vector3d s(1.0 / p[RK::kLatScale], 1.0 / p[RK::kLongScale],
                          1.0 / p[RK::kHeightScale]);
  Eigen::Matrix<double, 2, 3> J_r;  // ∂(line_r, sample_r)/∂x
  J_r.row(0) = line_scale * rl.g.cwiseProduct(s).transpose();
  J_r.row(1) = samp_scale * rs.g.cwiseProduct(s).transpose();
  d->F_x = M * J_r;

  d->F_p.setZero(2, RK::kNumParams);
  auto& Fp = d->F_p;
  Fp(0, RK::kLineA0) = 1.0;
  Fp(0, RK::kLineASample) = sample_r;
  Fp(0, RK::kLineALine) = line_r;
  Fp(1, RK::kSampleB0) = 1.0;
  Fp(1, RK::kSampleBSample) = sample_r;
  Fp(1, RK::kSampleBLine) = line_r;
  Fp.col(RK::kLineOff) = M.col(0);
  Fp.col(RK::kSampOff) = M.col(1);
  Fp.col(RK::kLineScale) = M.col(0) * rl.r;
  Fp.col(RK::kSampScale) = M.col(1) * rs.r;
  // P = (lat − LAT_OFF)/LAT_SCALE: ∂/∂LAT_OFF = −∂/∂lat, ∂/∂LAT_SCALE = −P ∂/∂lat.
  for (int v = 0; v < 3; ++v) {
    Fp.col(RK::kLatOff + v) = -d->F_x.col(v);
    Fp.col(RK::kLatScale + v) = -u[v] * d->F_x.col(v);
  }
  // r = N/D: ∂r/∂n_i = T_i/D, ∂r/∂d_i = −r T_i/D.
  for (int i = 0; i < kTerms; ++i) {
    const double tl = line_scale * td.t[i] / rl.D, ts = samp_scale * td.t[i] / rs.D;
    Fp.col(RK::kLineNum + i) = M.col(0) * tl;
    Fp.col(RK::kLineDen + i) = M.col(0) * (-rl.r * tl);
    Fp.col(RK::kSampNum + i) = M.col(1) * ts;
    Fp.col(RK::kSampDen + i) = M.col(1) * (-rs.r * ts);
  }
  d->has_ratio = false;
  if (order == Order::kFirst) return true;

  const Eigen::Matrix3d S = s.asDiagonal();
  const Eigen::Matrix3d H_line = line_scale * S * rl.h * S;
  const Eigen::Matrix3d H_sample = samp_scale * S * rs.h * S;
  d->F_xx[0] = M(0, 0) * H_line + M(0, 1) * H_sample;
  d->F_xx[1] = M(1, 0) * H_line + M(1, 1) * H_sample;
  d->xi = 1.0;
  d->xi_x.setZero();
  d->xi_xx.setZero();
  d->R_F = d->F_xx;
  return true;
}

std::unique_ptr<TakingModel> MakeRpcModel() { return std::make_unique<RpcModel>(false); }
std::unique_ptr<TakingModel> MakeRpcAffineModel() { return std::make_unique<RpcModel>(true); }

}  // namespace uniat::models
