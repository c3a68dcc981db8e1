// Map-projection object transforms U through GeographicLib (../shared/DESIGN.md
// "The rigorous alternative is U = map projection → geodetic → local
// cartesian"): the object coordinates X̄ are map (grid) coordinates with
// ellipsoidal heights, geodetic coordinates or geocentric coordinates on
// WGS84 (a = 6378137 m, f = 1/298.257223563); the cartesian system x in which
// the taking model holds is the local east-north-up system (GeographicLib
// LocalCartesian) with origin at the tangent point (lat0, lon0, h0), by
// default the block centre (SetBlockDefaults):
//
//   X̄ ──grid reverse──▶ (φ, λ, h) ──Geocentric──▶ P (ECEF) ──▶ x = R0ᵀ·(P − P0)
//
// R0 = [ê0 n̂0 û0] holds the east, north and up axes at the tangent point in
// ECEF, P0 its ECEF position (exactly LocalCartesian's x, y, z).
//
// Registered transforms (all parameters fixed in an adjustment, scope block):
//   "utm"                  X̄ = (E, N, h) UTM/UPS easting, northing, ellipsoidal
//                          height (m). Params: zone (1..60, 0 = UPS), north
//                          (1 northern / 0 southern hemisphere; UPS: which
//                          pole), lat0 lon0 (rad), h0 (m).
//                          UTM: Krüger 6th-order transverse Mercator, k0 = 0.9996,
//                          false easting 500 000 m, false northing 0 (N) or
//                          10 000 000 m (S), central meridian 6·zone − 183°;
//                          UPS: polar stereographic, k0 = 0.994, false easting
//                          and northing 2 000 000 m. No range limits: a block
//                          may run past its zone edge (accuracy of the series
//                          5 nm within 3900 km of the central meridian).
//   "transverse-mercator"  X̄ = (E, N, h) (m). Params: lon_cm (rad, central
//                          meridian), k0 (1, scale on the central meridian),
//                          false_easting false_northing (m), lat_origin (rad,
//                          the latitude where N = false_northing on the central
//                          meridian), lat0 lon0 (rad), h0 (m). With UTM's values
//                          it is UTM.
//   "geodetic"             X̄ = (lat, lon, h) in DEGREES, degrees, m (the RPC
//                          convention of DESIGN.md). Params: lat0 lon0 (rad),
//                          h0 (m). Derivatives are per degree in lat, lon.
//   "geocentric"           X̄ = ECEF (X, Y, Z) (m). Params: lat0 lon0 (rad), h0
//                          (m). Affine (a rotation and a shift): U_XX ≡ 0.
//
// Geodetic output (the input of an RPC taking model, models/taking/rpc_model.h: a
// map-projected block reaches it through these; no tangent point, no ENU):
//   "utm-geodetic"         X̄ = (E, N, h) as "utm" -> x = (lat deg, lon deg,
//                          h m). Params: zone, north (as "utm").
//   "transverse-mercator-geodetic"  X̄ = (E, N, h) as "transverse-mercator"
//                          -> x = (lat deg, lon deg, h m). Params: lon_cm k0
//                          false_easting false_northing lat_origin.
//   x's longitude is continued from the central meridian (lon_cm ± 180°, not
//   wrapped into (−180, 180]; UPS: GeographicLib's). U_X exact: with γ and k
//   as below, dφ = (−sin γ dE + cos γ dN)/(k M), dλ = (cos γ dE + sin γ dN)/
//   (k N cos φ) (times 180/π per degree), ∂h/∂h = 1, nothing else; U_XX: the
//   (E, N) block of lat and lon by the same Richardson differences, all
//   height rows and columns 0. Inverse: the grid forward of (lat, lon), h.
//   Not affine. Cartesian-looking outputs (points_cartesian.txt) hold
//   lat lon h for them.
//
// Derivatives (no Jets: GeographicLib is double-only; EvaluateAutodiff =
// Evaluate, the rigorous reference for this U is GeographicLib itself):
//   U_X exact. Grid kinds: the grid is conformal, so with GeographicLib's
//     meridian convergence γ (bearing of grid north from true north) and point
//     scale k, the ground displacement (east, north) on the ellipsoid is
//     (1/k)·[cos γ, sin γ; −sin γ, cos γ]·(dE, dN); at height h the east and
//     north arcs grow by (N+h)/N and (M+h)/M (M meridional, N prime-vertical
//     radius), and U_X = R0ᵀ·R(φ, λ)·A with R(φ, λ) the point's ENU axes.
//     Regular at the poles (UPS). Geodetic: ∂P/∂φ = (M+h)·n̂, ∂P/∂λ =
//     (N+h)cos φ·ê, ∂P/∂h = û. Geocentric: U_X = R0ᵀ.
//   U_XX. Grid kinds: the (E, N) block by Richardson-extrapolated central
//     differences of the exact Jacobian, (4·D(s/2) − D(s))/3 with
//     D(s) = (U_X(X̄ + s·e_i) − U_X(X̄ − s·e_i))/(2s), s = kHessianStep_m = 4 km;
//     the height rows and columns analytically (U_X is linear in h, U_X(:, h)
//     does not depend on h). Error: truncation O(s⁴/R⁵) and rounding
//     ~ε·|U_X|/s, both ~1e-19 per m² against entries ~1/R ≈ 1.6e-7 per m.
//     Measured against utm_enu.json: ≤ 2.2e-12 relative (README asks 1e-6);
//     plain central differences would give 3e-7 at this step, and Richardson
//     stays ≤ 1e-11 for any s in 250 m .. 16 km. Cost: 8 extra Jacobians.
//     Geodetic: closed form. Geocentric: 0.
//   U_p analytic for the tangent point (∂x/∂lat0, ∂x/∂lon0 per rad, ∂x/∂h0)
//     and the TM constants (lon_cm, k0, false_easting, false_northing,
//     lat_origin); 0 for the discrete zone and north.
// Inverse: x → P = P0 + R0·x → Geocentric reverse → grid forward (geodetic:
// longitude on the tangent point's side of ±180°).
//
// Implementation notes: UTM zones call TransverseMercator::UTM() and UPS
// PolarStereographic::UPS() directly (what UTMUPS calls, without its range
// checks, which throw); a general TM uses one k0 = 1 TransverseMercator and
// scales by k0. The ENU step is LocalCartesian's formula written out (its
// rotation M comes only through a std::vector, which would allocate per
// call); tests pin both against UTMUPS and LocalCartesian. The tangent point's
// trigonometry is cached per thread for the last (lat0, lon0, h0).
// Accuracy: values agree with the mpmath vectors to 2e-9 m, Jacobians to
// 7e-16 relative; the value itself carries ~1e-9 m of rounding (x differences
// ECEF vectors of 6.4e6 m).

#ifndef UNIAT_MODELS_MAP_PROJECTION_TRANSFORM_H_
#define UNIAT_MODELS_MAP_PROJECTION_TRANSFORM_H_

#include <memory>
#include <string>
#include <vector>

#include "models/model.h"

namespace uniat::models {

enum class MapProjectionKind {
  kUtm,                 // "utm"
  kTransverseMercator,  // "transverse-mercator"
  kGeodetic,            // "geodetic"
  kGeocentric,          // "geocentric"
  kUtmGeodetic,                 // "utm-geodetic"
  kTransverseMercatorGeodetic,  // "transverse-mercator-geodetic"
};

class MapProjectionTransform final : public ObjectTransform {
 public:
  // Step s (m of grid coordinate) of the Richardson differences for U_XX.
  static constexpr double kHessianStep_m = 4000.0;

  explicit MapProjectionTransform(MapProjectionKind kind);

  MapProjectionKind kind() const { return kind_; }
  std::string name() const override;
  std::string description() const override;
  const std::vector<ParamInfo>& params_info() const override { return info_; }
  bool is_affine() const override { return kind_ == MapProjectionKind::kGeocentric; }
  bool CheckParams(const double* params, std::string* error) const override;

  bool Apply(const double* params, const double* eye, const Eigen::Vector3d& Xbar,
             Eigen::Vector3d* x) const override;
  bool Evaluate(const double* params, const double* eye, const Eigen::Vector3d& Xbar,
                Order order, TransformDerivatives* d) const override;
  bool Inverse(const double* params, const double* eye, const Eigen::Vector3d& x,
               Eigen::Vector3d* Xbar) const override;
  // Sets lat0, lon0, h0 (those not given) to the geodetic position of X̄_centre.
  using ObjectTransform::SetBlockDefaults;
  void SetBlockDefaults(const Eigen::Vector3d& Xbar_centre, const std::vector<bool>& given,
                        double* params) const override;

  // Index of lat0 in the parameter vector (lon0, h0 follow); -1 for the
  // geodetic-output kinds, which have no tangent point.
  int tangent_point_offset() const { return tangent_offset_; }
  // The geodetic position (rad, rad, m) of an object point X̄ (does not
  // depend on the tangent point). False outside the domain.
  bool ToGeodetic(const double* params, const Eigen::Vector3d& Xbar, double* lat_rad,
                  double* lon_rad, double* h_m) const override;

 private:
  MapProjectionKind kind_;
  int tangent_offset_;
  std::vector<ParamInfo> info_;
};

std::unique_ptr<ObjectTransform> MakeUtmTransform();
std::unique_ptr<ObjectTransform> MakeTransverseMercatorTransform();
std::unique_ptr<ObjectTransform> MakeGeodeticTransform();
std::unique_ptr<ObjectTransform> MakeGeocentricTransform();
std::unique_ptr<ObjectTransform> MakeUtmGeodeticTransform();
std::unique_ptr<ObjectTransform> MakeTransverseMercatorGeodeticTransform();

// A UTM zone designator for the project reader: "33N", "33S" (1..60, the
// hemisphere letter in either case; NOT MGRS latitude bands), "UPS-N", "UPS-S"
// (also "UPSN", "UPSS", either case) → zone (0 = UPS) and north. Otherwise
// false with *error = "unknown UTM zone '61X'".
bool ParseUtmZone(const std::string& designator, int* zone, bool* north, std::string* error);

// WGS84 Gaussian radius of curvature √(M·N) at geodetic latitude lat (rad), m
// (the sphere radius of the paper's curvature correction).
double GaussianRadiusOfCurvature(double lat_rad);

// Geodetic latitude and longitude (rad) of UTM/UPS easting, northing (m) in
// zone (1..60, 0 = UPS) and hemisphere. False for an invalid zone or a
// non-finite input.
bool UtmToGeodetic(int zone, bool north, double easting_m, double northing_m, double* lat_rad,
                   double* lon_rad);

}  // namespace uniat::models

#endif  // UNIAT_MODELS_MAP_PROJECTION_TRANSFORM_H_
