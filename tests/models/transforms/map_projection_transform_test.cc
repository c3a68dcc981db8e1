// Map-projection U (map_projection_transform.h): utm, transverse-mercator,
// geodetic, geocentric -> local ENU, against utm_enu.json (mpmath, Krüger
// 6th order), GeographicLib's own UTMUPS and LocalCartesian, high-order
// differences of the value path, central differences (model_checks.h),
// inverse round trips and error paths.

#include "models/transforms/map_projection_transform.h"

#include <cmath>
#include <functional>
#include <iostream>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/TransverseMercator.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <gtest/gtest.h>

#include "models/model_checks.h"
#include "models/registry.h"
#include "test_util.h"

namespace uniat::models {
namespace {

using testing::HessianNear;
using testing::Json;
using testing::JsonHessian;
using testing::JsonMatrix;
using testing::JsonVector;
using testing::MatrixNear;
using testing::VectorNear;

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;  // rad per degree

using Hessian = std::array<Eigen::Matrix3d, 3>;

// utm_enu.json case -> utm parameters zone, north, lat0, lon0 (rad), h0.
std::vector<double> UtmParams(const Json& c) {
  const Json& p = c["params"];
  return {p["zone"].get<double>(), p["hemisphere"] == "N" ? 1.0 : 0.0,
          p["lat0_deg"].get<double>() * kRad, p["lon0_deg"].get<double>() * kRad,
          p["h0"].get<double>()};
}

// Largest |a − b| over output m's block, relative to max |b| of that block.
double MaxRelativeError(const Hessian& a, const std::vector<Eigen::MatrixXd>& b) {
  double worst = 0.0;
  for (int m = 0; m < 3; ++m) {
    worst = std::max(worst, (a[m] - b[m]).cwiseAbs().maxCoeff() / b[m].cwiseAbs().maxCoeff());
  }
  return worst;
}
double MaxRelativeError(const Hessian& a, const Hessian& b) {
  return MaxRelativeError(a, std::vector<Eigen::MatrixXd>(b.begin(), b.end()));
}

// ---------------------------------------------------------------------------
// High-order differences of the value path alone (Apply): 6th-order central
// stencils, first derivative
//   f' ≈ (−f₋₃ + 9f₋₂ − 45f₋₁ + 45f₁ − 9f₂ + f₃)/(60h),
// pure second derivative
//   f'' ≈ (2f₋₃ − 27f₋₂ + 270f₋₁ − 490f₀ + 270f₁ − 27f₂ + 2f₃)/(180h²),
// mixed second derivatives by the first-derivative stencil nested. The value
// x = R0ᵀ(P − P0) differences ECEF vectors of 6.4e6 m, so it carries rounding
// noise of ~1e-9 m (and the TM series a few nm): the differences get noise
// floors of 2·kValueNoise_m/h (Jacobian) and 6·kValueNoise_m/h² (Hessian)
// with kValueNoise_m = 1e-8 m. With steps of ~5 km the Hessian floor is
// 2.4e-15 per m² (1.5e-8 of the entries ~1/R) while the truncation (~h⁶·f⁽⁸⁾,
// f varying on the earth radius) is far below: a reference independent of
// the Jacobian formulas and of the Richardson step.
using ValueFn = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;

Eigen::Vector3d D1(const ValueFn& f, const Eigen::Vector3d& X, int i, double h) {
  static const double w[6] = {-1, 9, -45, 45, -9, 1};
  static const int o[6] = {-3, -2, -1, 1, 2, 3};
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int s = 0; s < 6; ++s) {
    Eigen::Vector3d Xs = X;
    Xs[i] += o[s] * h;
    sum += w[s] * f(Xs);
  }
  return sum / (60.0 * h);
}

Eigen::Matrix3d HighOrderJacobian(const ValueFn& f, const Eigen::Vector3d& X,
                                  const Eigen::Vector3d& h) {
  Eigen::Matrix3d J;
  for (int i = 0; i < 3; ++i) J.col(i) = D1(f, X, i, h[i]);
  return J;
}

Hessian HighOrderHessian(const ValueFn& f, const Eigen::Vector3d& X, const Eigen::Vector3d& h) {
  static const double w[7] = {2, -27, 270, -490, 270, -27, 2};
  Hessian H;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int s = 0; s < 7; ++s) {
      Eigen::Vector3d Xs = X;
      Xs[i] += (s - 3) * h[i];
      sum += w[s] * f(Xs);
    }
    const Eigen::Vector3d fii = sum / (180.0 * h[i] * h[i]);
    for (int m = 0; m < 3; ++m) H[m](i, i) = fii[m];
    for (int j = i + 1; j < 3; ++j) {
      const ValueFn dj = [&](const Eigen::Vector3d& Y) { return D1(f, Y, j, h[j]); };
      const Eigen::Vector3d fij = D1(dj, X, i, h[i]);
      for (int m = 0; m < 3; ++m) H[m](i, j) = H[m](j, i) = fij[m];
    }
  }
  return H;
}

constexpr double kValueNoise_m = 1e-8;

ValueFn ValueOf(const ObjectTransform& U, const std::vector<double>& p) {
  return [&U, p](const Eigen::Vector3d& X) {
    Eigen::Vector3d x = Eigen::Vector3d::Constant(std::nan(""));
    EXPECT_TRUE(U.Apply(p.data(), nullptr, X, &x)) << "at " << X.transpose();
    return x;
  };
}

// U_X and U_XX against the high-order differences; returns the Hessian's
// relative error.
double ExpectMatchesHighOrderDifferences(const ObjectTransform& U, const std::vector<double>& p,
                                         const Eigen::Vector3d& X, const Eigen::Vector3d& h) {
  TransformDerivatives d;
  EXPECT_TRUE(U.Evaluate(p.data(), nullptr, X, Order::kSecond, &d));
  const ValueFn f = ValueOf(U, p);
  EXPECT_TRUE(MatrixNear(d.U_X, HighOrderJacobian(f, X, h), 1e-10, 2 * kValueNoise_m / h.minCoeff()))
      << "U_X at " << X.transpose();
  const Hessian H = HighOrderHessian(f, X, h);
  EXPECT_TRUE(HessianNear(d.U_XX, H, 1e-7, 6 * kValueNoise_m / (h.minCoeff() * h.minCoeff())))
      << "U_XX at " << X.transpose();
  return MaxRelativeError(d.U_XX, H);
}

// ---------------------------------------------------------------------------
TEST(MapProjectionTransform, DescriptionAndParameters) {
  struct Expected {
    const char* name;
    std::vector<std::string> params;
    int tangent_offset;
    bool affine;
  };
  const std::vector<Expected> all = {
      {"utm", {"zone", "north", "lat0", "lon0", "h0"}, 2, false},
      {"transverse-mercator",
       {"lon_cm", "k0", "false_easting", "false_northing", "lat_origin", "lat0", "lon0", "h0"},
       5,
       false},
      {"geodetic", {"lat0", "lon0", "h0"}, 0, false},
      {"geocentric", {"lat0", "lon0", "h0"}, 0, true},
  };
  for (const Expected& e : all) {
    SCOPED_TRACE(e.name);
    const auto U = DefaultRegistry().MakeTransform(e.name);
    ASSERT_NE(U, nullptr);
    EXPECT_EQ(U->name(), e.name);
    EXPECT_EQ(U->is_affine(), e.affine);
    EXPECT_FALSE(U->uses_eye());
    ASSERT_EQ(U->num_params(), static_cast<int>(e.params.size()));
    for (size_t q = 0; q < e.params.size(); ++q) {
      EXPECT_EQ(U->params_info()[q].name, e.params[q]);
      EXPECT_FALSE(U->params_info()[q].adjustable) << e.params[q];
      EXPECT_EQ(U->params_info()[q].scope, ParamScope::kBlock);
    }
    const auto& info = U->params_info();
    EXPECT_EQ(info[e.tangent_offset].unit, "rad");
    EXPECT_EQ(info[e.tangent_offset + 1].unit, "rad");
    EXPECT_EQ(info[e.tangent_offset + 2].unit, "m");
    EXPECT_EQ(static_cast<const MapProjectionTransform&>(*U).tangent_point_offset(),
              e.tangent_offset);
  }
  const auto tm = MakeTransverseMercatorTransform();
  EXPECT_EQ(tm->DefaultParams()[1], 1.0);  // k0
  EXPECT_EQ(tm->params_info()[0].unit, "rad");
  // utm has no default zone: it must be given.
  const auto utm = MakeUtmTransform();
  std::string error;
  EXPECT_FALSE(utm->CheckParams(utm->DefaultParams().data(), &error));
}

TEST(MapProjectionTransform, UtmReferenceVectors) {
  const auto U = MakeUtmTransform();
  const Json file = testing::LoadVectors("utm_enu.json");
  ASSERT_EQ(file["param_order"], Json({"lat0_deg", "lon0_deg", "h0"}));
  ASSERT_GE(file["cases"].size(), 30u);
  double worst_hessian = 0.0, worst_jacobian = 0.0, worst_value = 0.0;
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> p = UtmParams(c);
    std::string error;
    ASSERT_TRUE(U->CheckParams(p.data(), &error)) << error;
    const Eigen::Vector3d X = JsonVector(c["point"]);
    TransformDerivatives d;
    ASSERT_TRUE(U->Evaluate(p.data(), nullptr, X, Order::kSecond, &d));
    // README: UTM/ENU values 1e-6 m absolute, Jacobians 1e-7, Hessians 1e-6 row-wise.
    const Eigen::Vector3d value = JsonVector(c["value"]);
    EXPECT_TRUE(VectorNear(d.x, value, 0.0, 1e-6));
    const Eigen::MatrixXd J = JsonMatrix(c["jacobian"]);
    EXPECT_TRUE(MatrixNear(d.U_X, J, 1e-7));
    const std::vector<Eigen::MatrixXd> H = JsonHessian(c["hessian"]);
    EXPECT_TRUE(HessianNear(d.U_XX, H, 1e-6));
    worst_value = std::max(worst_value, (d.x - value).cwiseAbs().maxCoeff());
    for (int m = 0; m < 3; ++m) {
      worst_jacobian = std::max(worst_jacobian, (d.U_X.row(m) - J.row(m)).cwiseAbs().maxCoeff() /
                                                    J.row(m).cwiseAbs().maxCoeff());
    }
    worst_hessian = std::max(worst_hessian, MaxRelativeError(d.U_XX, H));
    // jacobian_params: the file's are per degree in lat0, lon0.
    Eigen::MatrixXd Jp = JsonMatrix(c["jacobian_params"]);
    Jp.col(0) /= kRad;
    Jp.col(1) /= kRad;
    const Eigen::MatrixXd ours = Eigen::MatrixXd(d.U_p).rightCols(3);
    EXPECT_TRUE(MatrixNear(ours, Jp, 1e-7));
    EXPECT_TRUE(testing::ColumnsNear(ours, Jp, 1e-7));
    EXPECT_TRUE(Eigen::MatrixXd(d.U_p).leftCols(2).isZero(0.0)) << "zone, north";
    // Apply is the value of Evaluate; the autodiff path is Evaluate.
    Eigen::Vector3d x;
    ASSERT_TRUE(U->Apply(p.data(), nullptr, X, &x));
    EXPECT_EQ(x, d.x);
    TransformDerivatives da;
    ASSERT_TRUE(U->EvaluateAutodiff(p.data(), nullptr, X, Order::kSecond, &da));
    EXPECT_EQ(da.U_X, d.U_X);
    EXPECT_EQ(da.U_XX[0], d.U_XX[0]);
    // The geodetic position (extras lat_deg, lon_deg): 1e-10 deg ~ 1e-5 m.
    double lat, lon, h;
    ASSERT_TRUE(static_cast<const MapProjectionTransform&>(*U).ToGeodetic(p.data(), X, &lat, &lon,
                                                                           &h));
    EXPECT_NEAR(lat / kRad, c["lat_deg"].get<double>(), 1e-10);
    EXPECT_NEAR(lon / kRad, c["lon_deg"].get<double>(), 1e-10);
    EXPECT_EQ(h, X[2]);
    double lat2, lon2;
    ASSERT_TRUE(UtmToGeodetic(static_cast<int>(p[0]), p[1] == 1.0, X[0], X[1], &lat2, &lon2));
    EXPECT_EQ(lat2, lat);
    EXPECT_EQ(lon2, lon);
  }
  // The measured accuracy (reported; README demands 1e-6 / 1e-7 / 1e-6 m).
  std::cout << "utm_enu.json: worst value error " << worst_value << " m, Jacobian "
            << worst_jacobian << " rel, Hessian " << worst_hessian << " rel\n";
  EXPECT_LT(worst_hessian, 1e-10) << "Richardson differences of the exact Jacobian";
}

// The same points through geodetic (the file's lat_deg, lon_deg) and
// geocentric X̄: the same local ENU values, and GeographicLib's LocalCartesian
// (value and rotation M) as an independent implementation of the last step.
TEST(MapProjectionTransform, GeodeticAndGeocentricReproduceTheVectors) {
  const auto geodetic = MakeGeodeticTransform();
  const auto geocentric = MakeGeocentricTransform();
  const Json file = testing::LoadVectors("utm_enu.json");
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> utm = UtmParams(c);
    const std::vector<double> p = {utm[2], utm[3], utm[4]};
    const double lat = c["lat_deg"], lon = c["lon_deg"], h = c["point"][2];
    const Eigen::Vector3d value = JsonVector(c["value"]);
    TransformDerivatives d;
    ASSERT_TRUE(geodetic->Evaluate(p.data(), nullptr, Eigen::Vector3d(lat, lon, h),
                                   Order::kSecond, &d));
    EXPECT_TRUE(VectorNear(d.x, value, 0.0, 1e-5));  // lat_deg, lon_deg hold 1e-14 deg ~ 1e-9 m

    const GeographicLib::LocalCartesian lc(c["params"]["lat0_deg"].get<double>(),
                                           c["params"]["lon0_deg"].get<double>(), utm[4]);
    std::vector<double> M(9);
    Eigen::Vector3d x_lc;
    lc.Forward(lat, lon, h, x_lc[0], x_lc[1], x_lc[2], M);
    EXPECT_TRUE(VectorNear(d.x, x_lc, 0.0, 1e-8)) << "vs LocalCartesian";
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Mlc(M.data());
    // Columns of U_X: ∂x/∂lat ∥ north axis, ∂x/∂lon ∥ east axis, ∂x/∂h = up axis at the point.
    EXPECT_TRUE(VectorNear(d.U_X.col(2), Mlc.col(2), 0.0, 1e-15));
    EXPECT_TRUE(VectorNear(d.U_X.col(0).normalized(), Mlc.col(1), 0.0, 1e-15));
    EXPECT_TRUE(VectorNear(d.U_X.col(1).normalized(), Mlc.col(0), 0.0, 1e-15));

    Eigen::Vector3d P;
    GeographicLib::Geocentric::WGS84().Forward(lat, lon, h, P[0], P[1], P[2]);
    TransformDerivatives dg;
    ASSERT_TRUE(geocentric->Evaluate(p.data(), nullptr, P, Order::kSecond, &dg));
    EXPECT_TRUE(VectorNear(dg.x, x_lc, 0.0, 1e-8));
    for (const auto& H : dg.U_XX) EXPECT_TRUE(H.isZero(0.0));
    // U_X = R0ᵀ, orthonormal.
    EXPECT_TRUE(MatrixNear(dg.U_X * dg.U_X.transpose(), Eigen::Matrix3d::Identity(), 0.0, 1e-15));
    // The tangent-point Jacobian is the same function of x for every kind.
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(dg.U_p), Eigen::MatrixXd(d.U_p), 1e-9));
  }
}

TEST(MapProjectionTransform, UtmMatchesGeographicLibUtmups) {
  const auto U = MakeUtmTransform();
  // Zone 33N/S and both UPS (zone 0) hemispheres, through UTMUPS::Reverse
  // and LocalCartesian directly.
  struct Case {
    int zone;
    bool north;
    Eigen::Vector3d X;
  };
  const std::vector<Case> cases = {
      {33, true, {512345.6, 5432109.8, 345.6}},   {33, false, {388000.0, 6123456.7, 12.0}},
      {0, true, {2012345.0, 1987654.0, 2500.0}},  {0, false, {1990000.0, 2020000.0, 2800.0}},
      {0, true, {2000000.0, 2000000.0, 100.0}},  // the pole itself
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message() << "zone " << c.zone << (c.north ? "N" : "S"));
    double lat, lon, gamma, k;
    GeographicLib::UTMUPS::Reverse(c.zone, c.north, c.X[0], c.X[1], lat, lon, gamma, k);
    // Tangent point 3 km away.
    double lat0, lon0;
    GeographicLib::UTMUPS::Reverse(c.zone, c.north, c.X[0] + 2000.0, c.X[1] - 2000.0, lat0, lon0);
    const std::vector<double> p = {double(c.zone), c.north ? 1.0 : 0.0, lat0 * kRad, lon0 * kRad,
                                   50.0};
    Eigen::Vector3d x, x_lc;
    ASSERT_TRUE(U->Apply(p.data(), nullptr, c.X, &x));
    GeographicLib::LocalCartesian(lat0, lon0, 50.0).Forward(lat, lon, c.X[2], x_lc[0], x_lc[1],
                                                            x_lc[2]);
    EXPECT_TRUE(VectorNear(x, x_lc, 0.0, 1e-8));
    // A point 2.8 km of grid from the tangent point lies 2.8 km/k away in x
    // (k = 0.994 .. 1.0004 here).
    EXPECT_NEAR(std::hypot(x[0], x[1]), std::hypot(2000.0, 2000.0), 20.0);
  }
}

// Jacobians and Hessians against the 6th-order differences of the value, at
// the vector points and at UPS points (north and south, at and near the pole).
TEST(MapProjectionTransform, UtmDerivativesMatchHighOrderDifferences) {
  const auto U = MakeUtmTransform();
  const Json file = testing::LoadVectors("utm_enu.json");
  double worst = 0.0;
  const Eigen::Vector3d h(5000.0, 5000.0, 5000.0);
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    worst = std::max(worst, ExpectMatchesHighOrderDifferences(*U, UtmParams(c),
                                                              JsonVector(c["point"]), h));
  }
  // UPS: tangent point at 88.5 deg (N) / -87 deg (S).
  const std::vector<double> ups_n = {0.0, 1.0, 88.5 * kRad, 20.0 * kRad, 0.0};
  const std::vector<double> ups_s = {0.0, 0.0, -87.0 * kRad, -120.0 * kRad, 1000.0};
  for (const Eigen::Vector3d& X :
       {Eigen::Vector3d(2000000.0, 2000000.0, 300.0), Eigen::Vector3d(2150000.0, 1890000.0, 0.0),
        Eigen::Vector3d(1800000.0, 2300000.0, 2500.0)}) {
    worst = std::max(worst, ExpectMatchesHighOrderDifferences(*U, ups_n, X, h));
    worst = std::max(worst, ExpectMatchesHighOrderDifferences(*U, ups_s, X, h));
  }
  // Held-out-like geometry: 5.5 deg from the central meridian, at 84 deg N
  // and near the equator (zone 31: CM 3 deg E), tangent point 20 km away.
  for (const Eigen::Vector2d& latlon :
       {Eigen::Vector2d(84.0, 8.5), Eigen::Vector2d(0.3, -2.5), Eigen::Vector2d(-60.0, 8.5)}) {
    const bool north = latlon[0] >= 0;
    double E, N, lat0, lon0;
    // TransverseMercator directly: UTMUPS refuses eastings this far out.
    GeographicLib::TransverseMercator::UTM().Forward(3.0, latlon[0], latlon[1], E, N);
    E += 500000.0;
    N += north ? 0.0 : 10000000.0;
    GeographicLib::TransverseMercator::UTM().Reverse(3.0, E - 520000.0,
                                                     N + 5000.0 - (north ? 0.0 : 1e7), lat0, lon0);
    const std::vector<double> p = {31, north ? 1.0 : 0.0, lat0 * kRad, lon0 * kRad, 0.0};
    worst = std::max(worst,
                     ExpectMatchesHighOrderDifferences(*U, p, Eigen::Vector3d(E, N, 1500.0), h));
  }
  std::cout << "utm: Hessian vs 6th-order differences of the value: worst " << worst
            << " rel\n";
}

// The Richardson step: differences of the exact Jacobian, here against the
// file. Plain central differences are O(s²) (3e-13 per m² at s = 10 km,
// 2e-6 relative); extrapolated they are O(s⁴): the result hardly depends on s
// over two orders of magnitude, so the step of the code (4 km) is not tuned.
TEST(MapProjectionTransform, HessianInsensitiveToTheRichardsonStep) {
  const auto U = MakeUtmTransform();
  const Json file = testing::LoadVectors("utm_enu.json");
  const Json& c = file["cases"][18];  // 2.9 deg from the central meridian
  const std::vector<double> p = UtmParams(c);
  const Eigen::Vector3d X = JsonVector(c["point"]);
  const std::vector<Eigen::MatrixXd> H_file = JsonHessian(c["hessian"]);
  // D(s): row i of H[m] is ∂U_X(m, :)/∂X̄_i by central differences.
  auto central = [&](double step) {
    Hessian H;
    for (int i = 0; i < 3; ++i) {
      TransformDerivatives dp, dm;
      Eigen::Vector3d Xp = X, Xm = X;
      Xp[i] += step;
      Xm[i] -= step;
      EXPECT_TRUE(U->Evaluate(p.data(), nullptr, Xp, Order::kFirst, &dp));
      EXPECT_TRUE(U->Evaluate(p.data(), nullptr, Xm, Order::kFirst, &dm));
      const Eigen::Matrix3d D = (dp.U_X - dm.U_X) / (2 * step);
      for (int m = 0; m < 3; ++m) H[m].row(i) = D.row(m);
    }
    for (auto& Hm : H) Hm = (0.5 * (Hm + Hm.transpose())).eval();
    return H;
  };
  for (double step : {250.0, 1000.0, 4000.0, 16000.0}) {
    const Hessian Hs = central(step), Hh = central(step / 2);
    Hessian R;
    for (int m = 0; m < 3; ++m) R[m] = (4 * Hh[m] - Hs[m]) / 3;
    std::cout << "step " << step << " m: plain " << MaxRelativeError(Hs, H_file)
              << " rel, Richardson " << MaxRelativeError(R, H_file) << " rel\n";
    EXPECT_TRUE(HessianNear(R, H_file, 1e-9)) << "step " << step;
  }
  EXPECT_TRUE(HessianNear(central(1000.0), H_file, 1e-6));  // plain, 1 km
  TransformDerivatives d;
  ASSERT_TRUE(U->Evaluate(p.data(), nullptr, X, Order::kSecond, &d));
  EXPECT_TRUE(HessianNear(d.U_XX, H_file, 1e-9));
}

// model_checks.h: U_X, U_XX and U_p against central differences of the value.
TEST(MapProjectionTransform, MatchCentralDifferences) {
  // Steps: 1 m in grid and ECEF coordinates and heights, 1e-5 deg (~1 m) in
  // geodetic lat/lon, 1e-6 rad (~6 m) in angles, 1 m in false origins, 1e-6
  // in k0: the value's third derivatives are ~1/R², so truncation is < 1e-12
  // relative and the rounding ~ε|x|/h dominates.
  testing::FiniteDifferenceSteps h;
  h.input = 1.0;
  const std::vector<double> tm = {15.0 * kRad, 0.9993, 450000.0, -2000000.0, 30.0 * kRad,
                                  48.2 * kRad, 16.1 * kRad,  250.0};
  const auto TM = MakeTransverseMercatorTransform();
  h.params.resize(8);
  h.params << 1e-6, 1e-6, 1.0, 1.0, 1e-6, 1e-6, 1e-6, 1.0;
  double lat, lon, hh;
  ASSERT_TRUE(static_cast<const MapProjectionTransform&>(*TM).ToGeodetic(
      tm.data(), Eigen::Vector3d(455000.0, -2000000.0 + 2013000.0, 0.0), &lat, &lon, &hh));
  EXPECT_NEAR(lat / kRad, 48.2, 0.5);  // the test point lies near the tangent point
  for (const Eigen::Vector3d& X :
       {Eigen::Vector3d(455000.0, 13000.0, 300.0), Eigen::Vector3d(470000.0, 20000.0, 2000.0)}) {
    testing::ExpectTransformMatchesCentralDifferences(*TM, tm, Eigen::Vector3d::Zero(), X, h,
                                                      {1e-6, 1e-5});
  }
  const auto geodetic = MakeGeodeticTransform();
  const std::vector<double> g = {-33.8 * kRad, 151.2 * kRad, 40.0};
  h.params.resize(3);
  h.params << 1e-6, 1e-6, 1.0;
  h.input = 1e-5;
  for (const Eigen::Vector3d& X :
       {Eigen::Vector3d(-33.85, 151.15, 300.0), Eigen::Vector3d(-33.7, 151.3, 1500.0)}) {
    testing::ExpectTransformMatchesCentralDifferences(*geodetic, g, Eigen::Vector3d::Zero(), X,
                                                      h, {1e-6, 1e-5});
  }
  const auto geocentric = MakeGeocentricTransform();
  h.input = 1.0;
  Eigen::Vector3d P;
  GeographicLib::Geocentric::WGS84().Forward(-33.75, 151.25, 500.0, P[0], P[1], P[2]);
  testing::ExpectTransformMatchesCentralDifferences(*geocentric, g, Eigen::Vector3d::Zero(), P, h,
                                                    {1e-6, 1e-5});
}

// utm's parameters zone, north are discrete: its tangent-point columns by
// central differences (1e-6 rad, 1 m), the discrete ones are zero.
TEST(MapProjectionTransform, UtmTangentPointColumnsMatchCentralDifferences) {
  const auto U = MakeUtmTransform();
  for (const std::vector<double>& p0 :
       {std::vector<double>{32, 1, 49.9 * kRad, 6.3 * kRad, 221.0},
        std::vector<double>{0, 0, -88.0 * kRad, 45.0 * kRad, 2000.0}}) {
    const Eigen::Vector3d X = p0[0] == 0 ? Eigen::Vector3d(2100000.0, 2150000.0, 800.0)
                                         : Eigen::Vector3d(297972.68, 5535244.6, 491.3);
    TransformDerivatives d;
    ASSERT_TRUE(U->Evaluate(p0.data(), nullptr, X, Order::kFirst, &d));
    const Eigen::VectorXd t0 = Eigen::Vector3d(p0[2], p0[3], p0[4]);
    auto value_of_t = [&](const Eigen::VectorXd& t) {
      std::vector<double> p = p0;
      for (int i = 0; i < 3; ++i) p[2 + i] = t[i];
      Eigen::Vector3d x;
      EXPECT_TRUE(U->Apply(p.data(), nullptr, X, &x));
      return Eigen::VectorXd(x);
    };
    const Eigen::Vector3d ht(1e-6, 1e-6, 1.0);
    const Eigen::MatrixXd fd = testing::CentralDifference(value_of_t, t0, ht);
    EXPECT_TRUE(testing::ParamJacobianNear(Eigen::MatrixXd(d.U_p).rightCols(3), fd, ht,
                                           d.x.cwiseAbs(), 1e-6));
    EXPECT_TRUE(Eigen::MatrixXd(d.U_p).leftCols(2).isZero(0.0));
  }
}

TEST(MapProjectionTransform, GeodeticHessianIsExactAgainstHighOrderDifferences) {
  const auto U = MakeGeodeticTransform();
  const std::vector<double> p = {61.0 * kRad, 25.0 * kRad, 100.0};
  // Steps: 0.05 deg (~5.5 km) in lat/lon, 5 km in h. Also near a pole and
  // across the antimeridian.
  const Eigen::Vector3d h(0.05, 0.05, 5000.0);
  double worst = 0.0;
  for (const Eigen::Vector3d& X : {Eigen::Vector3d(61.05, 24.9, 400.0),
                                   Eigen::Vector3d(60.8, 25.3, 2500.0)}) {
    worst = std::max(worst, ExpectMatchesHighOrderDifferences(*U, p, X, h));
  }
  const std::vector<double> polar = {89.5 * kRad, 179.95 * kRad, 0.0};
  worst = std::max(worst, ExpectMatchesHighOrderDifferences(
                              *U, polar, Eigen::Vector3d(89.6, -179.9, 100.0), h));
  std::cout << "geodetic: Hessian vs 6th-order differences: worst " << worst << " rel\n";
  Eigen::Vector3d x;
  EXPECT_FALSE(U->Apply(p.data(), nullptr, Eigen::Vector3d(90.5, 0.0, 0.0), &x));
}

TEST(MapProjectionTransform, TransverseMercatorWithUtmValuesIsUtm) {
  const auto utm = MakeUtmTransform();
  const auto tm = MakeTransverseMercatorTransform();
  const Json file = testing::LoadVectors("utm_enu.json");
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> pu = UtmParams(c);
    const std::vector<double> pt = {(6.0 * pu[0] - 183.0) * kRad,
                                    0.9996,
                                    500000.0,
                                    pu[1] == 1.0 ? 0.0 : 10000000.0,
                                    0.0,
                                    pu[2],
                                    pu[3],
                                    pu[4]};
    std::string error;
    ASSERT_TRUE(tm->CheckParams(pt.data(), &error)) << error;
    const Eigen::Vector3d X = JsonVector(c["point"]);
    TransformDerivatives du, dt;
    ASSERT_TRUE(utm->Evaluate(pu.data(), nullptr, X, Order::kSecond, &du));
    ASSERT_TRUE(tm->Evaluate(pt.data(), nullptr, X, Order::kSecond, &dt));
    // k0 applied outside vs inside the series: the same to the value's
    // rounding (a few nm, see kValueNoise_m).
    EXPECT_TRUE(VectorNear(dt.x, du.x, 0.0, 1e-8));
    EXPECT_TRUE(MatrixNear(dt.U_X, du.U_X, 1e-13));
    EXPECT_TRUE(HessianNear(dt.U_XX, du.U_XX, 1e-9));
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(dt.U_p).rightCols(3),
                           Eigen::MatrixXd(du.U_p).rightCols(3), 1e-12));
    // The vectors through the TM path too.
    EXPECT_TRUE(VectorNear(dt.x, JsonVector(c["value"]), 0.0, 1e-6));
    EXPECT_TRUE(HessianNear(dt.U_XX, JsonHessian(c["hessian"]), 1e-6));
  }
}

TEST(MapProjectionTransform, TransverseMercatorOriginAndScale) {
  const auto U = MakeTransverseMercatorTransform();
  const auto& T = static_cast<const MapProjectionTransform&>(*U);
  // (false_easting, false_northing) is (lat_origin, lon_cm).
  const std::vector<double> p = {-2.0 * kRad, 0.9996012717, 400000.0, -100000.0, 49.0 * kRad,
                                 52.0 * kRad, -1.5 * kRad,  0.0};  // British National Grid-like
  double lat, lon, h;
  ASSERT_TRUE(T.ToGeodetic(p.data(), Eigen::Vector3d(400000.0, -100000.0, 0.0), &lat, &lon, &h));
  EXPECT_NEAR(lat / kRad, 49.0, 1e-12);
  EXPECT_NEAR(lon / kRad, -2.0, 1e-12);
  // 1 km of easting on the central meridian is 1 km/k0 on the ground.
  Eigen::Vector3d a;
  std::vector<double> q = p;
  q[5] = 49.0 * kRad;
  q[6] = -2.0 * kRad;
  ASSERT_TRUE(U->Apply(q.data(), nullptr, Eigen::Vector3d(400000.0, -100000.0, 0.0), &a));
  TransformDerivatives d;
  ASSERT_TRUE(U->Evaluate(q.data(), nullptr, Eigen::Vector3d(400000.0, -100000.0, 0.0),
                          Order::kFirst, &d));
  EXPECT_TRUE(VectorNear(a, Eigen::Vector3d::Zero(), 0.0, 1e-8));
  EXPECT_TRUE(MatrixNear(d.U_X, Eigen::Vector3d(1 / p[1], 1 / p[1], 1.0).asDiagonal().toDenseMatrix(),
                         0.0, 1e-12));
}

// X̄ → x → X̄ and x → X̄ → x over a 10 km block (heights −100 .. 3000 m).
TEST(MapProjectionTransform, InverseRoundTripsOverA10KmBlock) {
  struct Setup {
    std::unique_ptr<ObjectTransform> U;
    std::vector<double> p;
    Eigen::Vector3d centre, extent;  // X̄ block centre and half extents
    double tol;                      // X̄ units (lat, lon of geodetic: deg; h always 1e-6 m)
  };
  std::vector<Setup> setups;
  setups.push_back({MakeUtmTransform(), {32, 1, 0, 0, 0}, {400000, 5500000, 1450}, {5000, 5000, 1550}, 1e-6});
  setups.push_back({MakeUtmTransform(), {56, 0, 0, 0, 0}, {780000, 6600000, 1450}, {5000, 5000, 1550}, 1e-6});
  setups.push_back({MakeUtmTransform(), {0, 1, 0, 0, 0}, {2000000, 2003000, 1450}, {5000, 5000, 1550}, 1e-6});
  setups.push_back({MakeUtmTransform(), {0, 0, 0, 0, 0}, {2100000, 1950000, 1450}, {5000, 5000, 1550}, 1e-6});
  setups.push_back({MakeTransverseMercatorTransform(),
                    {9.0 * kRad, 1.0, 3500000, 0, 0, 0, 0, 0}, {3520000, 5400000, 1450}, {5000, 5000, 1550}, 1e-6});
  setups.push_back({MakeGeodeticTransform(), {0, 0, 0}, {-12.0, 179.97, 1450}, {0.045, 0.045, 1550}, 1e-11});
  Eigen::Vector3d P;
  GeographicLib::Geocentric::WGS84().Forward(47.0, 8.0, 1450.0, P[0], P[1], P[2]);
  setups.push_back({MakeGeocentricTransform(), {0, 0, 0}, P, {5000, 5000, 5000}, 1e-6});
  for (Setup& s : setups) {
    SCOPED_TRACE(s.U->name());
    const auto& T = static_cast<const MapProjectionTransform&>(*s.U);
    std::vector<bool> given(s.p.size(), true);
    for (int i = 0; i < 3; ++i) given[T.tangent_point_offset() + i] = false;
    s.U->SetBlockDefaults(s.centre, given, s.p.data());
    std::string error;
    ASSERT_TRUE(s.U->CheckParams(s.p.data(), &error)) << error;
    double worst = 0.0;
    for (int i = -2; i <= 2; ++i) {
      for (int j = -2; j <= 2; ++j) {
        for (int k = -1; k <= 1; ++k) {
          const Eigen::Vector3d X =
              s.centre + Eigen::Vector3d(i / 2.0, j / 2.0, double(k)).cwiseProduct(s.extent);
          Eigen::Vector3d x, X2, x2;
          ASSERT_TRUE(s.U->Apply(s.p.data(), nullptr, X, &x));
          ASSERT_TRUE(s.U->Inverse(s.p.data(), nullptr, x, &X2));
          worst = std::max(worst, (X2 - X).cwiseAbs().maxCoeff());
          EXPECT_TRUE(VectorNear(X2.head<2>(), X.head<2>(), 0.0, s.tol)) << "X̄ = " << X.transpose();
          EXPECT_NEAR(X2[2], X[2], 1e-6) << "X̄ = " << X.transpose();
          ASSERT_TRUE(s.U->Apply(s.p.data(), nullptr, X2, &x2));
          EXPECT_TRUE(VectorNear(x2, x, 0.0, 1e-6));
        }
      }
    }
    std::cout << s.U->name() << ": worst round trip " << worst << "\n";
  }
}

TEST(MapProjectionTransform, SetBlockDefaultsPutsTheTangentPointAtTheCentre) {
  const auto U = MakeUtmTransform();
  const Eigen::Vector3d centre(600000.0, 5300000.0, 812.0);
  std::vector<double> p = {33, 1, 0.0, 0.0, 0.0};
  U->SetBlockDefaults(centre, {true, true, false, false, false}, p.data());
  double lat, lon;
  ASSERT_TRUE(UtmToGeodetic(33, true, centre[0], centre[1], &lat, &lon));
  EXPECT_EQ(p[2], lat);
  EXPECT_EQ(p[3], lon);
  EXPECT_EQ(p[4], 812.0);
  Eigen::Vector3d x;
  ASSERT_TRUE(U->Apply(p.data(), nullptr, centre, &x));
  EXPECT_TRUE(VectorNear(x, Eigen::Vector3d::Zero(), 0.0, 1e-8));
  // Given values stay.
  std::vector<double> q = {33, 1, 0.8, 0.25, 100.0};
  U->SetBlockDefaults(centre, {true, true, true, false, true}, q.data());
  EXPECT_EQ(q[2], 0.8);
  EXPECT_EQ(q[3], lon);
  EXPECT_EQ(q[4], 100.0);
  // Geodetic X̄ (deg) gives rad.
  const auto G = MakeGeodeticTransform();
  std::vector<double> g = {0, 0, 0};
  G->SetBlockDefaults(Eigen::Vector3d(45.0, -90.0, 10.0), {false, false, false}, g.data());
  EXPECT_DOUBLE_EQ(g[0], kPi / 4);
  EXPECT_DOUBLE_EQ(g[1], -kPi / 2);
  EXPECT_EQ(g[2], 10.0);
}

TEST(MapProjectionTransform, InvalidParametersAreRejectedWithAMessage) {
  const auto utm = MakeUtmTransform();
  std::string error;
  struct Bad {
    std::vector<double> p;
    std::string message;
  };
  const std::vector<Bad> bad = {
      {{61, 1, 0, 0, 0}, "utm: zone must be an integer 1..60 or 0 (UPS), got 61"},
      {{32.5, 1, 0, 0, 0}, "utm: zone must be an integer 1..60 or 0 (UPS), got 32.5"},
      {{-1, 1, 0, 0, 0}, "utm: zone must be an integer 1..60 or 0 (UPS), got -1"},
      {{32, 2, 0, 0, 0}, "utm: north must be 1 (northern hemisphere) or 0 (southern), got 2"},
      {{32, 1, 1.6, 0, 0}, "utm: lat0 must lie in [-pi/2, pi/2] rad, got 1.6 rad"},
  };
  for (const Bad& b : bad) {
    error.clear();
    EXPECT_FALSE(utm->CheckParams(b.p.data(), &error));
    EXPECT_EQ(error.substr(0, b.message.size()), b.message);
    Eigen::Vector3d x;
    EXPECT_FALSE(utm->Apply(b.p.data(), nullptr, Eigen::Vector3d(500000, 5e6, 0), &x));
    TransformDerivatives d;
    EXPECT_FALSE(utm->Evaluate(b.p.data(), nullptr, Eigen::Vector3d(500000, 5e6, 0),
                               Order::kSecond, &d));
    EXPECT_FALSE(utm->Inverse(b.p.data(), nullptr, Eigen::Vector3d::Zero(), &x));
  }
  const auto tm = MakeTransverseMercatorTransform();
  const std::vector<Bad> bad_tm = {
      {{0, 0, 0, 0, 0, 0, 0, 0}, "transverse-mercator: k0 must be > 0, got 0"},
      {{0, -1, 0, 0, 0, 0, 0, 0}, "transverse-mercator: k0 must be > 0, got -1"},
      {{0, 1, 0, 0, -2, 0, 0, 0}, "transverse-mercator: lat_origin must lie in [-pi/2, pi/2]"},
      {{0, 1, 0, 0, 0, 2, 0, 0}, "transverse-mercator: lat0 must lie in [-pi/2, pi/2]"},
  };
  for (const Bad& b : bad_tm) {
    error.clear();
    EXPECT_FALSE(tm->CheckParams(b.p.data(), &error));
    EXPECT_EQ(error.substr(0, b.message.size()), b.message);
    Eigen::Vector3d x;
    EXPECT_FALSE(tm->Apply(b.p.data(), nullptr, Eigen::Vector3d(0, 0, 0), &x));
  }
  const auto geodetic = MakeGeodeticTransform();
  const double g[3] = {-1.6, 0, 0};
  EXPECT_FALSE(geodetic->CheckParams(g, &error));
  EXPECT_EQ(error, "geodetic: lat0 must lie in [-pi/2, pi/2] rad, got -1.6 rad (-91.67324722 deg)");
  // Good parameters pass; non-finite points fail.
  const double ok[5] = {0, 0, -1.5, 0, 0};
  EXPECT_TRUE(utm->CheckParams(ok, &error));
  Eigen::Vector3d x;
  EXPECT_FALSE(utm->Apply(ok, nullptr, Eigen::Vector3d(std::nan(""), 2e6, 0), &x));
}

TEST(MapProjectionTransform, ParseUtmZone) {
  int zone = -5;
  bool north = false;
  std::string error;
  ASSERT_TRUE(ParseUtmZone("33N", &zone, &north, &error));
  EXPECT_EQ(zone, 33);
  EXPECT_TRUE(north);
  ASSERT_TRUE(ParseUtmZone("7s", &zone, &north, &error));
  EXPECT_EQ(zone, 7);
  EXPECT_FALSE(north);
  ASSERT_TRUE(ParseUtmZone("60S", &zone, &north, &error));
  EXPECT_EQ(zone, 60);
  ASSERT_TRUE(ParseUtmZone("UPS-N", &zone, &north, &error));
  EXPECT_EQ(zone, 0);
  EXPECT_TRUE(north);
  ASSERT_TRUE(ParseUtmZone("ups-s", &zone, &north, &error));
  EXPECT_EQ(zone, 0);
  EXPECT_FALSE(north);
  for (const std::string bad : {"61X", "61N", "0N", "07N", "33", "33U", "N", "", "UPS", "33NN",
                                "-3N", "UPS-X"}) {
    error.clear();
    EXPECT_FALSE(ParseUtmZone(bad, &zone, &north, &error)) << bad;
    EXPECT_EQ(error, "unknown UTM zone '" + bad + "'");
  }
}

TEST(MapProjectionTransform, GaussianRadiusOfCurvature) {
  // Equator: √(M N) = a(1 − f) = b; pole: M = N = a²/b.
  const double a = 6378137.0, f = 1 / 298.257223563, b = a * (1 - f);
  EXPECT_NEAR(GaussianRadiusOfCurvature(0.0), b, 1e-8);
  EXPECT_NEAR(GaussianRadiusOfCurvature(kPi / 2), a * a / b, 1e-8);
  EXPECT_NEAR(GaussianRadiusOfCurvature(-kPi / 2), a * a / b, 1e-8);
  // 45 deg, by M = a(1−e²)/w³ᐟ², N = a/w¹ᐟ², w = 1 − e²/2.
  const double e2 = f * (2 - f), w = 1 - e2 / 2;
  EXPECT_NEAR(GaussianRadiusOfCurvature(kPi / 4), a * std::sqrt(1 - e2) / w, 1e-8);
  double lat, lon;
  EXPECT_FALSE(UtmToGeodetic(61, true, 5e5, 0, &lat, &lon));
  EXPECT_FALSE(UtmToGeodetic(32, true, std::nan(""), 0, &lat, &lon));
  ASSERT_TRUE(UtmToGeodetic(32, true, 500000.0, 0.0, &lat, &lon));
  EXPECT_NEAR(lat, 0.0, 1e-15);
  EXPECT_NEAR(lon, 9.0 * kRad, 1e-15);
}

// The tangent point's trigonometry is cached per thread: a changed tangent
// point (also in one sign bit) must take effect at once, for every kind.
TEST(MapProjectionTransform, TangentPointChangesTakeEffect) {
  const auto U = MakeGeocentricTransform();
  const std::vector<double> a = {0.5, 0.1, 10.0}, b = {0.5, 0.1, 11.0}, c = {0.5, -0.1, 10.0};
  Eigen::Vector3d P;
  GeographicLib::Geocentric::WGS84().Forward(28.6, 5.7, 100.0, P[0], P[1], P[2]);
  Eigen::Vector3d xa, xb, xc, xa2;
  ASSERT_TRUE(U->Apply(a.data(), nullptr, P, &xa));
  ASSERT_TRUE(U->Apply(b.data(), nullptr, P, &xb));
  ASSERT_TRUE(U->Apply(c.data(), nullptr, P, &xc));
  ASSERT_TRUE(U->Apply(a.data(), nullptr, P, &xa2));
  EXPECT_NEAR(xb[2], xa[2] - 1.0, 1e-8);  // 1 m higher origin
  EXPECT_GT((xc - xa).norm(), 1e5);
  EXPECT_EQ(xa2, xa);
  const auto G = MakeGeodeticTransform();
  ASSERT_TRUE(G->Apply(c.data(), nullptr, Eigen::Vector3d(28.6, 5.7, 100.0), &xc));
  ASSERT_TRUE(G->Apply(a.data(), nullptr, Eigen::Vector3d(28.6, 5.7, 100.0), &xa2));
  EXPECT_TRUE(VectorNear(xa2, xa, 0.0, 1e-8));
}

TEST(MapProjectionTransform, EvaluateFillsWhatTheOrderAsks) {
  const auto U = MakeUtmTransform();
  const std::vector<double> p = {32, 1, 49.9 * kRad, 6.3 * kRad, 221.0};
  const Eigen::Vector3d X(297972.68, 5535244.6, 491.3);
  TransformDerivatives d;
  d.U_X.setConstant(7.0);
  ASSERT_TRUE(U->Evaluate(p.data(), nullptr, X, Order::kValue, &d));
  EXPECT_EQ(d.U_X(0, 0), 7.0);
  ASSERT_TRUE(U->Evaluate(p.data(), nullptr, X, Order::kFirst, &d));
  EXPECT_EQ(d.U_p.cols(), 5);
  EXPECT_NE(d.U_X(0, 0), 7.0);
  EXPECT_TRUE(d.U_eye.isZero(0.0));
  d.U_XX[0].setConstant(7.0);
  ASSERT_TRUE(U->Evaluate(p.data(), nullptr, X, Order::kFirst, &d));
  EXPECT_EQ(d.U_XX[0](0, 0), 7.0);
  ASSERT_TRUE(U->Evaluate(p.data(), nullptr, X, Order::kSecond, &d));
  EXPECT_EQ(d.U_XX[0](2, 2), 0.0);  // linear in h
  EXPECT_EQ(d.U_XX[0](0, 1), d.U_XX[0](1, 0));
}


// ---------------------------------------------------------------------------
// Geodetic output: utm-geodetic, transverse-mercator-geodetic (the U of an
// RPC block in map coordinates).

// Largest |a − b| of the lat and lon blocks (outputs 0, 1) relative to max |b|
// of the block; the height block must be exactly zero.
double MaxRelativeErrorLatLon(const Hessian& a, const Hessian& b) {
  double worst = 0.0;
  for (int m = 0; m < 2; ++m) {
    worst = std::max(worst, (a[m] - b[m]).cwiseAbs().maxCoeff() / b[m].cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(MapProjectionTransform, UtmGeodeticDescriptionAndParameters) {
  const auto U = MakeUtmGeodeticTransform();
  EXPECT_EQ(U->name(), "utm-geodetic");
  EXPECT_FALSE(U->is_affine());
  EXPECT_FALSE(U->uses_eye());
  ASSERT_EQ(U->num_params(), 2);
  EXPECT_EQ(U->params_info()[0].name, "zone");
  EXPECT_EQ(U->params_info()[1].name, "north");
  EXPECT_EQ(static_cast<const MapProjectionTransform&>(*U).tangent_point_offset(), -1);
  const auto TM = MakeTransverseMercatorGeodeticTransform();
  EXPECT_EQ(TM->name(), "transverse-mercator-geodetic");
  ASSERT_EQ(TM->num_params(), 5);
  EXPECT_EQ(TM->params_info()[4].name, "lat_origin");
  // No tangent point: block defaults change nothing.
  std::vector<double> p = {32, 1};
  U->SetBlockDefaults(Eigen::Vector3d(297972.0, 5535244.0, 400.0), {false, false}, p.data());
  EXPECT_EQ(p, (std::vector<double>{32, 1}));
  std::string error;
  EXPECT_TRUE(U->CheckParams(p.data(), &error)) << error;
  const double bad_zone[2] = {61, 1};
  EXPECT_FALSE(U->CheckParams(bad_zone, &error));
  EXPECT_NE(error.find("utm-geodetic: zone"), std::string::npos) << error;
  const double bad_k0[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
  EXPECT_FALSE(TM->CheckParams(bad_k0, &error));
  EXPECT_NE(error.find("k0 must be > 0"), std::string::npos) << error;
  Eigen::Vector3d x;
  EXPECT_FALSE(U->Apply(bad_zone, nullptr, Eigen::Vector3d(5e5, 5e6, 0.0), &x));
  EXPECT_FALSE(U->Apply(p.data(), nullptr, Eigen::Vector3d(std::nan(""), 5e6, 0.0), &x));
  // Each order fills what it promises, and the lower orders agree with it.
  const Eigen::Vector3d X(297972.68, 5535244.6, 491.3);
  TransformDerivatives d0, d1, d2;
  ASSERT_TRUE(U->Evaluate(p.data(), nullptr, X, Order::kValue, &d0));
  ASSERT_TRUE(U->Evaluate(p.data(), nullptr, X, Order::kFirst, &d1));
  ASSERT_TRUE(U->Evaluate(p.data(), nullptr, X, Order::kSecond, &d2));
  ASSERT_TRUE(U->Apply(p.data(), nullptr, X, &x));
  EXPECT_EQ(d0.x, x);
  EXPECT_EQ(d1.x, x);
  EXPECT_EQ(d2.U_X, d1.U_X);
  EXPECT_TRUE(d0.U_X.isZero(0.0));
  EXPECT_TRUE(d1.U_XX[0].isZero(0.0));
  EXPECT_FALSE(d2.U_XX[0].isZero(0.0));
  EXPECT_EQ(d1.U_p.cols(), 2);
}

// The vectors' lat_deg / lon_deg extras; and U_X, U_XX of "utm" (the file's
// mpmath derivatives) recomposed as geodetic(ENU) ∘ utm-geodetic by the
// chain rule: a check of the new derivatives against the independent
// reference.
TEST(MapProjectionTransform, UtmGeodeticReproducesTheVectors) {
  const auto U = MakeUtmGeodeticTransform();
  const auto G = MakeGeodeticTransform();
  const Json file = testing::LoadVectors("utm_enu.json");
  double worst_deg = 0.0, worst_jac = 0.0, worst_hess = 0.0;
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> p_utm = UtmParams(c);
    const std::vector<double> p = {p_utm[0], p_utm[1]};
    const std::vector<double> p_geodetic = {p_utm[2], p_utm[3], p_utm[4]};
    const Eigen::Vector3d X = JsonVector(c["point"]);
    TransformDerivatives d;
    ASSERT_TRUE(U->Evaluate(p.data(), nullptr, X, Order::kSecond, &d));
    const double lat = c["lat_deg"].get<double>(), lon = c["lon_deg"].get<double>();
    worst_deg = std::max({worst_deg, std::abs(d.x[0] - lat), std::abs(d.x[1] - lon)});
    EXPECT_NEAR(d.x[0], lat, 1e-11);
    EXPECT_NEAR(d.x[1], lon, 1e-11);
    EXPECT_EQ(d.x[2], X[2]);
    TransformDerivatives g;
    ASSERT_TRUE(G->Evaluate(p_geodetic.data(), nullptr, d.x, Order::kSecond, &g));
    const Eigen::Matrix3d J = g.U_X * d.U_X;
    const Eigen::Matrix3d J_ref = JsonMatrix(c["jacobian"]);
    worst_jac = std::max(worst_jac, (J - J_ref).cwiseAbs().maxCoeff());
    EXPECT_TRUE(MatrixNear(J, J_ref, 1e-9, 1e-12));
    Hessian H;
    for (int m = 0; m < 3; ++m) {
      H[m] = d.U_X.transpose() * g.U_XX[m] * d.U_X;
      for (int k = 0; k < 3; ++k) H[m] += g.U_X(m, k) * d.U_XX[k];
    }
    const std::vector<Eigen::MatrixXd> H_ref = JsonHessian(c["hessian"]);
    worst_hess = std::max(worst_hess, MaxRelativeError(H, H_ref));
    EXPECT_LT(MaxRelativeError(H, H_ref), 1e-6);
    EXPECT_TRUE(d.U_XX[2].isZero(0.0));
    EXPECT_EQ(d.U_X(2, 2), 1.0);
    EXPECT_TRUE((d.U_X.block<2, 1>(0, 2).isZero(0.0)));
    EXPECT_TRUE(Eigen::MatrixXd(d.U_p).isZero(0.0));  // zone, north are discrete
  }
  std::cout << "utm-geodetic vs utm_enu.json: lat/lon " << worst_deg << " deg, chained U_X "
            << worst_jac << " abs, chained U_XX " << worst_hess << " rel\n";
}

TEST(MapProjectionTransform, UtmGeodeticDerivativesMatchHighOrderDifferences) {
  const auto U = MakeUtmGeodeticTransform();
  const Json file = testing::LoadVectors("utm_enu.json");
  // Value noise of lat/lon in degrees: ~1e-14 deg (rounding of ~50 deg).
  const double noise_deg = 2e-14;
  // Steps 5 km; 1 km near the poles, where the longitude varies on the scale
  // of the distance to the pole (~150 km here), not of the earth radius.
  Eigen::Vector3d h(5000.0, 5000.0, 5000.0);
  double worst_j = 0.0, worst_h = 0.0;
  auto check = [&](const std::vector<double>& p, const Eigen::Vector3d& X) {
    TransformDerivatives d;
    ASSERT_TRUE(U->Evaluate(p.data(), nullptr, X, Order::kSecond, &d));
    const ValueFn f = ValueOf(*U, p);
    const Eigen::Matrix3d J = HighOrderJacobian(f, X, h);
    EXPECT_TRUE(MatrixNear(d.U_X, J, 1e-10, 2 * noise_deg / h.minCoeff())) << X.transpose();
    worst_j = std::max(worst_j, (d.U_X - J).cwiseAbs().maxCoeff() / J.cwiseAbs().maxCoeff());
    const Hessian H = HighOrderHessian(f, X, h);
    EXPECT_LT(MaxRelativeErrorLatLon(d.U_XX, H), 1e-6) << X.transpose();
    EXPECT_TRUE(d.U_XX[2].isZero(0.0));
    EXPECT_LT(H[2].cwiseAbs().maxCoeff(), 1e-12);  // h = X̄3 exactly
    worst_h = std::max(worst_h, MaxRelativeErrorLatLon(d.U_XX, H));
  };
  for (const Json& c : file["cases"]) {
    SCOPED_TRACE(c["id"].get<std::string>());
    const std::vector<double> p_utm = UtmParams(c);
    check({p_utm[0], p_utm[1]}, JsonVector(c["point"]));
  }
  // UPS (away from the pole itself, where the longitude is singular).
  h = Eigen::Vector3d(1000.0, 1000.0, 1000.0);
  check({0.0, 1.0}, Eigen::Vector3d(2150000.0, 1890000.0, 300.0));
  check({0.0, 0.0}, Eigen::Vector3d(1800000.0, 2300000.0, 2500.0));
  std::cout << "utm-geodetic vs 6th-order differences: U_X worst " << worst_j << " rel, U_XX worst "
            << worst_h << " rel\n";
}

TEST(MapProjectionTransform, GeodeticOutputMatchesCentralDifferences) {
  testing::FiniteDifferenceSteps h;
  h.input = 1.0;
  const auto TM = MakeTransverseMercatorGeodeticTransform();
  const std::vector<double> tm = {15.0 * kRad, 0.9993, 450000.0, -2000000.0, 30.0 * kRad};
  h.params.resize(5);
  h.params << 1e-6, 1e-6, 1.0, 1.0, 1e-6;
  for (const Eigen::Vector3d& X :
       {Eigen::Vector3d(455000.0, 13000.0, 300.0), Eigen::Vector3d(470000.0, 20000.0, 2000.0)}) {
    testing::ExpectTransformMatchesCentralDifferences(*TM, tm, Eigen::Vector3d::Zero(), X, h,
                                                      {1e-6, 1e-5});
  }
}

TEST(MapProjectionTransform, TransverseMercatorGeodeticWithUtmValuesIsUtmGeodetic) {
  const auto U = MakeUtmGeodeticTransform();
  const auto TM = MakeTransverseMercatorGeodeticTransform();
  const std::vector<double> utm = {33, 0};
  const std::vector<double> tm = {15.0 * kRad, 0.9996, 500000.0, 10000000.0, 0.0};
  const Eigen::Vector3d X(512345.0, 6123456.0, 812.0);
  TransformDerivatives a, b;
  ASSERT_TRUE(U->Evaluate(utm.data(), nullptr, X, Order::kSecond, &a));
  ASSERT_TRUE(TM->Evaluate(tm.data(), nullptr, X, Order::kSecond, &b));
  EXPECT_TRUE(VectorNear(a.x, b.x, 1e-14, 1e-12));
  EXPECT_TRUE(MatrixNear(a.U_X, b.U_X, 1e-12, 0.0));
  EXPECT_TRUE(HessianNear(a.U_XX, b.U_XX, 1e-9, 1e-25));
  double lat, lon, hh;
  ASSERT_TRUE(U->ToGeodetic(utm.data(), X, &lat, &lon, &hh));
  EXPECT_NEAR(lat / kRad, a.x[0], 1e-12);
  EXPECT_NEAR(lon / kRad, a.x[1], 1e-12);
}

TEST(MapProjectionTransform, GeodeticOutputInverseRoundTrips) {
  const auto U = MakeUtmGeodeticTransform();
  const std::vector<double> p = {32, 1};
  double worst = 0.0;
  for (double E = 280000.0; E <= 320000.0; E += 10000.0) {
    for (double N = 5520000.0; N <= 5560000.0; N += 10000.0) {
      const Eigen::Vector3d X(E, N, 350.0);
      Eigen::Vector3d x, back, again;
      ASSERT_TRUE(U->Apply(p.data(), nullptr, X, &x));
      ASSERT_TRUE(U->Inverse(p.data(), nullptr, x, &back));
      worst = std::max(worst, (back - X).cwiseAbs().maxCoeff());
      ASSERT_TRUE(U->Apply(p.data(), nullptr, back, &again));
      EXPECT_NEAR(again[0], x[0], 1e-12);
      EXPECT_NEAR(again[1], x[1], 1e-12);
    }
  }
  EXPECT_LT(worst, 1e-6);  // m
  std::cout << "utm-geodetic round trip over 40 km: " << worst << " m\n";
  // Across the antimeridian (zone 60, CM 177 deg): the longitude runs on past
  // 180 deg, continuously, and comes back.
  const std::vector<double> z60 = {60, 0};
  double E, N;
  GeographicLib::TransverseMercator::UTM().Forward(177.0, -16.0, -179.5, E, N);
  const Eigen::Vector3d X(E + 500000.0, N + 1e7, 10.0);
  Eigen::Vector3d x, back;
  ASSERT_TRUE(U->Apply(z60.data(), nullptr, X, &x));
  EXPECT_NEAR(x[1], 180.5, 1e-9);
  ASSERT_TRUE(U->Inverse(z60.data(), nullptr, x, &back));
  EXPECT_TRUE(VectorNear(back, X, 0.0, 1e-6));
  TransformDerivatives d;
  EXPECT_TRUE(U->Evaluate(z60.data(), nullptr, X, Order::kSecond, &d));
  EXPECT_TRUE(d.U_XX[1].allFinite());
  // A latitude beyond the pole has no grid point.
  EXPECT_FALSE(U->Inverse(p.data(), nullptr, Eigen::Vector3d(91.0, 9.0, 0.0), &back));
}

}  // namespace
}  // namespace uniat::models
