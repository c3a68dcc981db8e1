// Rational polynomial taking model F, RPC00B, with the image-space bias
// compensation of Grodecki & Dial (2003) as its adjustable parameters
// (../shared/DESIGN.md "Rational polynomial"; ../shared/vectors/rpc00b.json).
//
// In: x = (lat, lon, h): WGS84 geodetic latitude (deg), longitude (deg),
// ellipsoidal height (m); a map-projected or cartesian block reaches it
// through a geodetic U. Out: x' = (line, sample) in px, in this order (the
// vectors' output_names), RPC00B pixel convention: the centre of the first
// (top-left) pixel is (line, sample) = (0, 0), line down, sample right.
//
//   P = (lat − LAT_OFF)/LAT_SCALE,  L = (lon − LONG_OFF)/LONG_SCALE,
//   H = (h − HEIGHT_OFF)/HEIGHT_SCALE                 (normalised, |·| <= 1 valid)
//   T = (1, L, P, H, LP, LH, PH, L², P², H², PLH, L³, LP², LH², L²P, P³, PH²,
//        L²H, P²H, H³)                                (RPC00B term order)
//   line_r   = (LINE_NUM·T)/(LINE_DEN·T) · LINE_SCALE + LINE_OFF
//   sample_r = (SAMP_NUM·T)/(SAMP_DEN·T) · SAMP_SCALE + SAMP_OFF
//   line   = line_r   + line_a0   + line_a_sample·sample_r   + line_a_line·line_r
//   sample = sample_r + sample_b0 + sample_b_sample·sample_r + sample_b_line·line_r
//
// The bias is a function of the RPC (rigorous, uncorrected) coordinates
// line_r, sample_r and is added to them: x' is the predicted OBSERVED image
// point, as in rpc00b.json's convention. lon − LONG_OFF is wrapped into
// [−180°, 180°], so an image across the antimeridian works with longitudes in
// either (−180, 180] or [0, 360).
//
// Parameters (this order, 96 = kMaxModelParams; all one per image):
//   0..5    line_a0 (px), line_a_sample (1), line_a_line (1),
//           sample_b0 (px), sample_b_sample (1), sample_b_line (1)
//           adjustable; model "rpc" frees only the shifts line_a0 and
//           sample_b0 by default (the affine terms are fixed at 0 unless the
//           project frees them), model "rpc-affine" frees all six.
//   6..15   LINE_OFF SAMP_OFF (px), LAT_OFF LONG_OFF (deg), HEIGHT_OFF (m),
//           LINE_SCALE SAMP_SCALE (px), LAT_SCALE LONG_SCALE (deg),
//           HEIGHT_SCALE (m)                             not adjustable
//   16..35  LINE_NUM_COEFF_1..20, 36..55 LINE_DEN_COEFF_1..20,
//   56..75  SAMP_NUM_COEFF_1..20, 76..95 SAMP_DEN_COEFF_1..20  not adjustable
// The 90 RPC numbers come from the image's RPC file (io/rpc_file.h).
//
// Derivatives: value, F_x, F_xx and F_p (all 96 columns) in closed form
// (each term is a monomial P^a L^b H^c, differentiated exactly);
// EvaluateAutodiff is the same kernel through Ceres Jets (the reference).
// There are two different denominators, so it is not a central perspective:
// has_ratio = false and R_F = F_xx. There is no projection centre
// (ProjectionCentre returns false): an eye-dependent U (two-media,
// curvature-refraction) cannot be combined with it (ImageChain::Check says so).
//
// Fails (returns false) only where a denominator is exactly zero. Points
// outside the validity box |P|, |L|, |H| <= 1 are extrapolated; the caller
// warns about them with RpcModel::InValidityBox.

#ifndef UNIAT_MODELS_RPC_MODEL_H_
#define UNIAT_MODELS_RPC_MODEL_H_

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/model.h"
#include "models/scalar.h"

namespace uniat::models {

struct RpcKernel {
  static constexpr const char* kName = "rpc";
  static constexpr const char* kDescription =
      "rational polynomial RPC00B with image-space bias (Grodecki & Dial)";
  static constexpr int kNumParams = 96;
  static constexpr int kNumTerms = 20;
  static constexpr bool kHasRatio = false;
  enum Param {
    kLineA0 = 0,
    kLineASample,
    kLineALine,
    kSampleB0,
    kSampleBSample,
    kSampleBLine,
    kLineOff,  // 6
    kSampOff,
    kLatOff,
    kLongOff,
    kHeightOff,
    kLineScale,  // 11
    kSampScale,
    kLatScale,
    kLongScale,
    kHeightScale,
    kLineNum = 16,  // 20 coefficients each
    kLineDen = 36,
    kSampNum = 56,
    kSampDen = 76,
  };
  static constexpr int kNumBiasParams = 6;
  // `affine_free`: whether the four affine bias terms are adjustable by default.
  static std::vector<ParamInfo> Params(bool affine_free = false);

  // Exponents (a, b, c) of term t = P^a L^b H^c, RPC00B order.
  static constexpr int kExponents[kNumTerms][3] = {
      {0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {1, 1, 0}, {0, 1, 1}, {1, 0, 1},
      {0, 2, 0}, {2, 0, 0}, {0, 0, 2}, {1, 1, 1}, {0, 3, 0}, {2, 1, 0}, {0, 1, 2},
      {1, 2, 0}, {3, 0, 0}, {1, 0, 2}, {0, 2, 1}, {2, 0, 1}, {0, 0, 3}};

  // (P, L, H) of x = (lat, lon, h), lon − LONG_OFF wrapped into [−180, 180].
  template <typename T>
  static void Normalise(const T* p, const T* x, T* PLH) {
    T dlon = x[1] - p[kLongOff];
    if (dlon > Constant<T>(180.0)) dlon -= Constant<T>(360.0);
    if (dlon < Constant<T>(-180.0)) dlon += Constant<T>(360.0);
    PLH[0] = (x[0] - p[kLatOff]) / p[kLatScale];
    PLH[1] = dlon / p[kLongScale];
    PLH[2] = (x[2] - p[kHeightOff]) / p[kHeightScale];
  }

  // The 20 terms T(P, L, H), RPC00B order.
  template <typename T>
  static void Terms(const T* PLH, T* t) {
    const T& P = PLH[0];
    const T& L = PLH[1];
    const T& H = PLH[2];
    t[0] = Constant<T>(1.0);
    t[1] = L;
    t[2] = P;
    t[3] = H;
    t[4] = L * P;
    t[5] = L * H;
    t[6] = P * H;
    t[7] = L * L;
    t[8] = P * P;
    t[9] = H * H;
    t[10] = P * L * H;
    t[11] = L * L * L;
    t[12] = L * P * P;
    t[13] = L * H * H;
    t[14] = L * L * P;
    t[15] = P * P * P;
    t[16] = P * H * H;
    t[17] = L * L * H;
    t[18] = P * P * H;
    t[19] = H * H * H;
  }

  template <typename T>
  static bool Project(const T* p, const T* x, T* xp) {
    T PLH[3], t[kNumTerms];
    Normalise(p, x, PLH);
    Terms(PLH, t);
    T ln = Constant<T>(0.0), ld = Constant<T>(0.0), sn = Constant<T>(0.0),
      sd = Constant<T>(0.0);
    for (int i = 0; i < kNumTerms; ++i) {
      ln += p[kLineNum + i] * t[i];
      ld += p[kLineDen + i] * t[i];
      sn += p[kSampNum + i] * t[i];
      sd += p[kSampDen + i] * t[i];
    }
    if (ld == Constant<T>(0.0) || sd == Constant<T>(0.0)) return false;
    const T line_r = ln / ld * p[kLineScale] + p[kLineOff];
    const T sample_r = sn / sd * p[kSampScale] + p[kSampOff];
    xp[0] = line_r + p[kLineA0] + p[kLineASample] * sample_r + p[kLineALine] * line_r;
    xp[1] = sample_r + p[kSampleB0] + p[kSampleBSample] * sample_r + p[kSampleBLine] * line_r;
    return true;
  }

  template <typename T>
  static bool ProjectionCentre(const T* p, T* eye) {
    return false;
  }
};

// The RPC model with analytic derivatives. Two registered names share it:
// "rpc" (affine bias terms fixed by default) and "rpc-affine" (all six free).
class RpcModel final : public TakingModel {
 public:
  explicit RpcModel(bool affine_free = false);
  std::string name() const override { return affine_free_ ? "rpc-affine" : "rpc"; }
  std::string description() const override { return RpcKernel::kDescription; }
  const std::vector<ParamInfo>& params_info() const override { return info_; }

  bool Project(const double* params, const Eigen::Vector3d& x,
               Eigen::Vector2d* xp) const override;
  // Analytic: x', F_x, F_p (2 × 96); with kSecond F_xx, R_F = F_xx, no ratio.
  bool Evaluate(const double* params, const Eigen::Vector3d& x, Order order,
                TakingDerivatives* d) const override;
  // Generated from RpcKernel by Jets (the reference for Evaluate).
  bool EvaluateAutodiff(const double* params, const Eigen::Vector3d& x, Order order,
                        TakingDerivatives* d) const override;
  // No viewpoint: false.
  bool ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                        ParamJacobian<3>* eye_p) const override;
  // Non-zero scales and constant denominator terms (LINE_DEN_COEFF_1,
  // SAMP_DEN_COEFF_1): a file that parsed but cannot be an RPC.
  bool CheckParams(const double* params, std::string* error) const override;

  // (P, L, H), the normalised coordinates of x = (lat deg, lon deg, h m).
  static Eigen::Vector3d Normalised(const double* params, const Eigen::Vector3d& x);
  // Whether x lies in the RPC's validity box: |P|, |L|, |H| <= 1 + margin
  // (margin >= 0, e.g. 0.1 for 10 % beyond the fitted domain). The report
  // warns "point outside the RPC validity box" where this is false.
  static bool InValidityBox(const double* params, const Eigen::Vector3d& x,
                            double margin = 0.0);
  // The validity box as the interface's validity domain: *where is
  // "RPC validity box (|P| = 1.234)", the worst normalised coordinate.
  bool has_validity_domain() const override { return true; }
  bool InValidityDomain(const double* params, const Eigen::Vector3d& x, double margin,
                        std::string* where) const override;
  // The six image-space bias terms (the first kNumBiasParams parameters).
  std::vector<int> bias_params() const override;

 private:
  bool affine_free_;
  std::vector<ParamInfo> info_;
};

// Factories for the registry.
std::unique_ptr<TakingModel> MakeRpcModel();        // "rpc"
std::unique_ptr<TakingModel> MakeRpcAffineModel();  // "rpc-affine"

}  // namespace uniat::models

#endif  // UNIAT_MODELS_RPC_MODEL_H_
