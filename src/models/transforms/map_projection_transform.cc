#include "models/transforms/map_projection_transform.h"

#include <array>
#include <cctype>
#include <cmath>
#include <sstream>

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/Math.hpp>
#include <GeographicLib/PolarStereographic.hpp>
#include <GeographicLib/TransverseMercator.hpp>

namespace uniat::models {
namespace {

namespace GL = GeographicLib;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr double kRadPerDeg = kPi / 180.0;

// UTM/UPS constants (GeographicLib UTMUPS).
constexpr double kUtmFalseEasting_m = 500000.0;
constexpr double kUtmSouthFalseNorthing_m = 10000000.0;
constexpr double kUpsFalseOrigin_m = 2000000.0;

double Wgs84A() { return GL::Constants::WGS84_a(); }
double Wgs84E2() {
  const double f = GL::Constants::WGS84_f();
  return f * (2.0 - f);
}
// Prime-vertical radius N(φ) and meridional radius M(φ) of WGS84 (m).
double PrimeVerticalRadius(double sin_phi) {
  return Wgs84A() / std::sqrt(1.0 - Wgs84E2() * sin_phi * sin_phi);
}
double MeridionalRadius(double sin_phi) {
  const double w = 1.0 - Wgs84E2() * sin_phi * sin_phi;
  return Wgs84A() * (1.0 - Wgs84E2()) / (w * std::sqrt(w));
}

// Transverse Mercator with k0 = 1 (a general k0 scales its x, y and k).
const GL::TransverseMercator& UnitTransverseMercator() {
  static const GL::TransverseMercator tm(GL::Constants::WGS84_a(), GL::Constants::WGS84_f(),
                                         1.0);
  return tm;
}

bool IsInteger(double v) { return std::isfinite(v) && v == std::floor(v); }

// Kinds whose output x is geodetic (lat deg, lon deg, h m) instead of ENU.
bool GeodeticOutput(MapProjectionKind kind) {
  return kind == MapProjectionKind::kUtmGeodetic ||
         kind == MapProjectionKind::kTransverseMercatorGeodetic;
}
bool UtmParamsKind(MapProjectionKind kind) {
  return kind == MapProjectionKind::kUtm || kind == MapProjectionKind::kUtmGeodetic;
}

// ---------------------------------------------------------------------------
// The grid (map projection) of a utm / transverse-mercator transform.
struct Grid {
  bool ups = false;  // polar stereographic (UTM zone 0)
  bool north = true;
  const GL::TransverseMercator* tm = nullptr;
  double scale = 1.0;  // k0 applied outside tm (1 for UTM, whose tm has it)
  double lon_cm_deg = 0.0;
  double false_easting = 0.0, false_northing = 0.0;
  double y_origin = 0.0;  // unit-scale TM northing of (lat_origin, lon_cm)
  double lat_origin_deg = 0.0;
};

bool MakeGrid(MapProjectionKind kind, const double* p, Grid* g) {
  if (UtmParamsKind(kind)) {
    const double zone = p[0], north = p[1];
    if (!IsInteger(zone) || zone < 0 || zone > 60) return false;
    if (!(north == 0.0 || north == 1.0)) return false;
    g->north = north == 1.0;
    if (zone == 0) {
      g->ups = true;
      g->false_easting = g->false_northing = kUpsFalseOrigin_m;
      return true;
    }
    g->tm = &GL::TransverseMercator::UTM();
    g->lon_cm_deg = 6.0 * zone - 183.0;
    g->false_easting = kUtmFalseEasting_m;
    g->false_northing = g->north ? 0.0 : kUtmSouthFalseNorthing_m;
    return true;
  }
  const double lon_cm = p[0], k0 = p[1], lat_origin = p[4];
  if (!(std::isfinite(lon_cm) && std::isfinite(k0) && k0 > 0 && std::isfinite(p[2]) &&
        std::isfinite(p[3]) && std::abs(lat_origin) <= kPi / 2)) {
    return false;
  }
  g->tm = &UnitTransverseMercator();
  g->scale = k0;
  g->lon_cm_deg = lon_cm * kDegPerRad;
  g->false_easting = p[2];
  g->false_northing = p[3];
  g->lat_origin_deg = lat_origin * kDegPerRad;
  if (lat_origin != 0.0) {
    double x, y;
    g->tm->Forward(g->lon_cm_deg, g->lat_origin_deg, g->lon_cm_deg, x, y);
    g->y_origin = y;
  }
  return true;
}

// (E, N) -> geodetic (deg), meridian convergence γ (deg) and point scale k.
void GridReverse(const Grid& g, double E, double N, double* lat, double* lon, double* gamma,
                 double* k) {
  if (g.ups) {
    GL::PolarStereographic::UPS().Reverse(g.north, E - g.false_easting, N - g.false_northing,
                                          *lat, *lon, *gamma, *k);
    return;
  }
  g.tm->Reverse(g.lon_cm_deg, (E - g.false_easting) / g.scale,
                (N - g.false_northing) / g.scale + g.y_origin, *lat, *lon, *gamma, *k);
  *k *= g.scale;
}

void GridForward(const Grid& g, double lat, double lon, double* E, double* N) {
  double x, y, gamma, k;
  if (g.ups) {
    GL::PolarStereographic::UPS().Forward(g.north, lat, lon, x, y, gamma, k);
    *E = x + g.false_easting;
    *N = y + g.false_northing;
    return;
  }
  g.tm->Forward(g.lon_cm_deg, lat, lon, x, y, gamma, k);
  *E = g.false_easting + g.scale * x;
  *N = g.false_northing + g.scale * (y - g.y_origin);
}

// ---------------------------------------------------------------------------
// East, north, up axes at (lat, lon) (deg) as the columns of a matrix in ECEF.
Eigen::Matrix3d EnuAxes(double lat_deg, double lon_deg) {
  double sphi, cphi, slam, clam;
  GL::Math::sincosd(lat_deg, sphi, cphi);
  GL::Math::sincosd(lon_deg, slam, clam);
  Eigen::Matrix3d R;
  R << -slam, -sphi * clam, cphi * clam,  //
      clam, -sphi * slam, cphi * slam,    //
      0.0, cphi, sphi;
  return R;
}

// The tangent point: the origin of x (LocalCartesian's origin).
struct Origin {
  double lat_deg = 0.0, lon_deg = 0.0, h = 0.0;
  double sin_phi = 0.0, cos_phi = 1.0;
  double N = 0.0, M = 0.0;  // radii at the origin (m)
  Eigen::Vector3d P0;       // ECEF (m)
  Eigen::Matrix3d R0;       // [ê0 n̂0 û0] in ECEF
};

bool ComputeOrigin(const double* t, Origin* o) {
  if (!(std::isfinite(t[0]) && std::isfinite(t[1]) && std::isfinite(t[2]) &&
        std::abs(t[0]) <= kPi / 2)) {
    return false;
  }
  o->lat_deg = t[0] * kDegPerRad;
  o->lon_deg = t[1] * kDegPerRad;
  o->h = t[2];
  GL::Math::sincosd(o->lat_deg, o->sin_phi, o->cos_phi);
  o->N = PrimeVerticalRadius(o->sin_phi);
  o->M = MeridionalRadius(o->sin_phi);
  GL::Geocentric::WGS84().Forward(o->lat_deg, o->lon_deg, o->h, o->P0[0], o->P0[1], o->P0[2]);
  o->R0 = EnuAxes(o->lat_deg, o->lon_deg);
  return true;
}

// The origin of the tangent point t = (lat0, lon0, h0), remembered per thread
// for the last t (bitwise): a block evaluates millions of points with one
// tangent point, and the origin's trigonometry is ~1/4 of an Apply.
bool MakeOrigin(const double* t, Origin* o) {
  struct Cache {
    bool valid = false;
    double t[3] = {0.0, 0.0, 0.0};
    Origin origin;
  };
  thread_local Cache cache;
  if (cache.valid && cache.t[0] == t[0] && cache.t[1] == t[1] && cache.t[2] == t[2] &&
      std::signbit(cache.t[0]) == std::signbit(t[0]) &&
      std::signbit(cache.t[1]) == std::signbit(t[1])) {
    *o = cache.origin;
    return true;
  }
  if (!ComputeOrigin(t, o)) return false;
  cache.valid = true;
  for (int i = 0; i < 3; ++i) cache.t[i] = t[i];
  cache.origin = *o;
  return true;
}

Eigen::Vector3d LocalFromGeodetic(const Origin& o, double lat_deg, double lon_deg, double h) {
  Eigen::Vector3d P;
  GL::Geocentric::WGS84().Forward(lat_deg, lon_deg, h, P[0], P[1], P[2]);
  return o.R0.transpose() * (P - o.P0);
}

// What a point's first derivatives leave for the parameter Jacobian and the
// Hessian.
struct PointState {
  double lat_deg = 0.0, lon_deg = 0.0, h = 0.0;
  double gamma_deg = 0.0, k = 1.0;  // grid kinds
  double N = 0.0, M = 0.0;          // radii at the point (m)
  double sin_phi = 0.0, cos_phi = 1.0;
  Eigen::Matrix3d M_rot;  // the point's ENU axes in the origin's ENU frame
};

// Grid point X̄ = (E, N, h): value x and, if U_X is given, its exact Jacobian.
void GridPoint(const Grid& g, const Origin& o, const Eigen::Vector3d& X, Eigen::Vector3d* x,
               Eigen::Matrix3d* U_X, PointState* st) {
  PointState local;
  PointState& s = st != nullptr ? *st : local;
  GridReverse(g, X[0], X[1], &s.lat_deg, &s.lon_deg, &s.gamma_deg, &s.k);
  s.h = X[2];
  if (x != nullptr) *x = LocalFromGeodetic(o, s.lat_deg, s.lon_deg, s.h);
  if (U_X == nullptr) return;
  GL::Math::sincosd(s.lat_deg, s.sin_phi, s.cos_phi);
  s.N = PrimeVerticalRadius(s.sin_phi);
  s.M = MeridionalRadius(s.sin_phi);
  s.M_rot = o.R0.transpose() * EnuAxes(s.lat_deg, s.lon_deg);
  double sg, cg;
  GL::Math::sincosd(s.gamma_deg, sg, cg);
  const double a = (s.N + s.h) / (s.N * s.k), b = (s.M + s.h) / (s.M * s.k);
  Eigen::Matrix3d A;  // ∂(east, north, up displacement at the point)/∂(E, N, h)
  A << a * cg, a * sg, 0.0,  //
      -b * sg, b * cg, 0.0,  //
      0.0, 0.0, 1.0;
  *U_X = s.M_rot * A;
}

// ∂x/∂(lat0, lon0, h0) (per rad, rad, m) at x = (e, n, u), from x = R0ᵀ(P − P0):
//   ∂x/∂lat0 = (0, −u − (M0 + h0), n),
//   ∂x/∂lon0 = (sin φ0·n − cos φ0·u − (N0 + h0)cos φ0, −sin φ0·e, cos φ0·e),
//   ∂x/∂h0   = (0, 0, −1).
Eigen::Matrix3d TangentPointJacobian(const Origin& o, const Eigen::Vector3d& x) {
  const double e = x[0], n = x[1], u = x[2];
  Eigen::Matrix3d J;
  J << 0.0, o.sin_phi * n - o.cos_phi * u - (o.N + o.h) * o.cos_phi, 0.0,  //
      -u - (o.M + o.h), -o.sin_phi * e, 0.0,                               //
      n, o.cos_phi * e, -1.0;
  return J;
}

std::string Format(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

bool CheckLatitude(const std::string& model, const char* param, double lat_rad,
                   std::string* error) {
  if (std::isfinite(lat_rad) && std::abs(lat_rad) <= kPi / 2) return true;
  *error = model + ": " + param + " must lie in [-pi/2, pi/2] rad, got " + Format(lat_rad) +
           " rad (" + Format(lat_rad * kDegPerRad) + " deg)";
  return false;
}

std::vector<ParamInfo> TangentPointParams() {
  return {
      {"lat0", "rad", 0.0, false, "tangent point (origin of x) geodetic latitude",
       ParamScope::kBlock},
      {"lon0", "rad", 0.0, false, "tangent point geodetic longitude", ParamScope::kBlock},
      {"h0", "m", 0.0, false, "tangent point ellipsoidal height", ParamScope::kBlock},
  };
}

std::vector<ParamInfo> MakeParams(MapProjectionKind kind) {
  std::vector<ParamInfo> p;
  switch (kind) {
    case MapProjectionKind::kUtm:
    case MapProjectionKind::kUtmGeodetic:
      p = {{"zone", "1", -1.0, false, "UTM zone 1..60, 0 = UPS (integer; required)",
            ParamScope::kBlock},
           {"north", "1", 1.0, false, "1 = northern hemisphere (UPS: north pole), 0 = southern",
            ParamScope::kBlock}};
      break;
    case MapProjectionKind::kTransverseMercator:
    case MapProjectionKind::kTransverseMercatorGeodetic:
      p = {{"lon_cm", "rad", 0.0, false, "central meridian", ParamScope::kBlock},
           {"k0", "1", 1.0, false, "scale on the central meridian", ParamScope::kBlock},
           {"false_easting", "m", 0.0, false, "easting of the central meridian",
            ParamScope::kBlock},
           {"false_northing", "m", 0.0, false, "northing of lat_origin on the central meridian",
            ParamScope::kBlock},
           {"lat_origin", "rad", 0.0, false, "latitude of origin", ParamScope::kBlock}};
      break;
    case MapProjectionKind::kGeodetic:
    case MapProjectionKind::kGeocentric:
      break;
  }
  if (GeodeticOutput(kind)) return p;  // no tangent point: x is geodetic
  for (ParamInfo& info : TangentPointParams()) p.push_back(info);
  return p;
}

// Grid point X̄ = (E, N, h) -> x = (lat deg, lon deg, h m) and, if U_X is
// given, its exact Jacobian. With the meridian convergence γ and point scale
// k the ellipsoid displacement is east = (cos γ dE + sin γ dN)/k, north =
// (−sin γ dE + cos γ dN)/k, and dφ = north/M, dλ = east/(N cos φ) (rad; the
// height does not enter). The longitude is continued across ±180° from the
// central meridian (lon_cm + AngDiff): x is smooth over a zone at the
// antimeridian (the RPC wraps lon − LONG_OFF itself).
void GridGeodeticPoint(const Grid& g, const Eigen::Vector3d& X, Eigen::Vector3d* x,
                       Eigen::Matrix3d* U_X) {
  double lat, lon, gamma, k;
  GridReverse(g, X[0], X[1], &lat, &lon, &gamma, &k);
  if (!g.ups) lon = g.lon_cm_deg + GL::Math::AngDiff(g.lon_cm_deg, lon);
  if (x != nullptr) *x = Eigen::Vector3d(lat, lon, X[2]);
  if (U_X == nullptr) return;
  double sphi, cphi, sg, cg;
  GL::Math::sincosd(lat, sphi, cphi);
  GL::Math::sincosd(gamma, sg, cg);
  const double lat_per = kDegPerRad / (k * MeridionalRadius(sphi));
  const double lon_per = kDegPerRad / (k * PrimeVerticalRadius(sphi) * cphi);
  *U_X << -sg * lat_per, cg * lat_per, 0.0,  //
      cg * lon_per, sg * lon_per, 0.0,       //
      0.0, 0.0, 1.0;
}

// The whole Evaluate of utm-geodetic / transverse-mercator-geodetic.
bool EvaluateGridGeodetic(MapProjectionKind kind, const double* params, const Eigen::Vector3d& X,
                          Order order, int num_params, TransformDerivatives* d) {
  Grid g;
  if (!MakeGrid(kind, params, &g)) return false;
  const bool first = order != Order::kValue;
  GridGeodeticPoint(g, X, &d->x, first ? &d->U_X : nullptr);
  if (!d->x.allFinite()) return false;
  if (!first) return true;
  if (!d->U_X.allFinite()) return false;
  d->U_p.setZero(3, num_params);
  if (kind == MapProjectionKind::kTransverseMercatorGeodetic) {
    // As for the ENU kind: (E, N) enter through x1 = (E − FE)/k0,
    // y1 = (N − FN)/k0 + y1(lat_origin); lon = lon_cm + λ(x1, y1).
    const double dE = X[0] - g.false_easting, dN = X[1] - g.false_northing, k0 = g.scale;
    d->U_p(1, 0) = kDegPerRad;  // per rad of lon_cm
    d->U_p.col(1) = -(d->U_X.col(0) * dE + d->U_X.col(1) * dN) / k0;
    d->U_p.col(2) = -d->U_X.col(0);
    d->U_p.col(3) = -d->U_X.col(1);
    double k_origin = 1.0;
    if (g.lat_origin_deg != 0.0) {
      double xo, yo, gamma_o;
      g.tm->Forward(g.lon_cm_deg, g.lat_origin_deg, g.lon_cm_deg, xo, yo, gamma_o, k_origin);
    }
    d->U_p.col(4) = d->U_X.col(1) * k0 * k_origin * MeridionalRadius(std::sin(params[4]));
  }
  d->U_eye.setZero();
  if (order == Order::kFirst) return true;
  // U_XX: the (E, N) block by Richardson-extrapolated central differences of
  // the exact Jacobian (as for the ENU kinds); lat and lon do not depend on
  // h and h = X̄3: every height row and column is 0.
  for (auto& H : d->U_XX) H.setZero();
  const double step = MapProjectionTransform::kHessianStep_m;
  Eigen::Matrix3d D[2];
  for (int i = 0; i < 2; ++i) {
    Eigen::Matrix3d Jp, Jm, Jp2, Jm2;
    Eigen::Vector3d Xs = X;
    Xs[i] = X[i] + step;
    GridGeodeticPoint(g, Xs, nullptr, &Jp);
    Xs[i] = X[i] - step;
    GridGeodeticPoint(g, Xs, nullptr, &Jm);
    Xs[i] = X[i] + 0.5 * step;
    GridGeodeticPoint(g, Xs, nullptr, &Jp2);
    Xs[i] = X[i] - 0.5 * step;
    GridGeodeticPoint(g, Xs, nullptr, &Jm2);
    D[i] = (4.0 * (Jp2 - Jm2) / step - (Jp - Jm) / (2.0 * step)) / 3.0;
  }
  if (!(D[0].allFinite() && D[1].allFinite())) return false;
  for (int m = 0; m < 2; ++m) {
    Eigen::Matrix3d& H = d->U_XX[m];
    H(0, 0) = D[0](m, 0);
    H(1, 1) = D[1](m, 1);
    H(0, 1) = H(1, 0) = 0.5 * (D[0](m, 1) + D[1](m, 0));
  }
  return true;
}


}  // namespace

// ---------------------------------------------------------------------------
MapProjectionTransform::MapProjectionTransform(MapProjectionKind kind)
    : kind_(kind), info_(MakeParams(kind)) {
  tangent_offset_ = GeodeticOutput(kind) ? -1 : static_cast<int>(info_.size()) - 3;
}

std::string MapProjectionTransform::name() const {
  switch (kind_) {
    case MapProjectionKind::kUtm:
      return "utm";
    case MapProjectionKind::kTransverseMercator:
      return "transverse-mercator";
    case MapProjectionKind::kGeodetic:
      return "geodetic";
    case MapProjectionKind::kGeocentric:
      return "geocentric";
    case MapProjectionKind::kUtmGeodetic:
      return "utm-geodetic";
    case MapProjectionKind::kTransverseMercatorGeodetic:
      return "transverse-mercator-geodetic";
  }
  return "";
}

std::string MapProjectionTransform::description() const {
  switch (kind_) {
    case MapProjectionKind::kUtm:
      return "UTM/UPS (E, N, h) on WGS84 -> local ENU at the tangent point (GeographicLib)";
    case MapProjectionKind::kTransverseMercator:
      return "transverse Mercator (E, N, h) on WGS84 -> local ENU at the tangent point "
             "(GeographicLib)";
    case MapProjectionKind::kGeodetic:
      return "geodetic (lat deg, lon deg, h) on WGS84 -> local ENU at the tangent point";
    case MapProjectionKind::kGeocentric:
      return "geocentric ECEF (X, Y, Z) on WGS84 -> local ENU at the tangent point";
    case MapProjectionKind::kUtmGeodetic:
      return "UTM/UPS (E, N, h) on WGS84 -> geodetic (lat deg, lon deg, h) (GeographicLib)";
    case MapProjectionKind::kTransverseMercatorGeodetic:
      return "transverse Mercator (E, N, h) on WGS84 -> geodetic (lat deg, lon deg, h) "
             "(GeographicLib)";
  }
  return "";
}

bool MapProjectionTransform::CheckParams(const double* p, std::string* error) const {
  const std::string model = name();
  if (UtmParamsKind(kind_)) {
    if (!IsInteger(p[0]) || p[0] < 0 || p[0] > 60) {
      *error = model + ": zone must be an integer 1..60 or 0 (UPS), got " + Format(p[0]);
      return false;
    }
    if (!(p[1] == 0.0 || p[1] == 1.0)) {
      *error = model + ": north must be 1 (northern hemisphere) or 0 (southern), got " +
               Format(p[1]);
      return false;
    }
  } else if (kind_ == MapProjectionKind::kTransverseMercator ||
             kind_ == MapProjectionKind::kTransverseMercatorGeodetic) {
    if (!(std::isfinite(p[1]) && p[1] > 0)) {
      *error = model + ": k0 must be > 0, got " + Format(p[1]);
      return false;
    }
    if (!CheckLatitude(model, "lat_origin", p[4], error)) return false;
  }
  if (tangent_offset_ < 0) return true;
  return CheckLatitude(model, "lat0", p[tangent_offset_], error);
}

bool MapProjectionTransform::ToGeodetic(const double* params, const Eigen::Vector3d& X,
                                        double* lat_rad, double* lon_rad, double* h_m) const {
  if (!X.allFinite()) return false;
  double lat = 0.0, lon = 0.0, h = 0.0;
  switch (kind_) {
    case MapProjectionKind::kUtm:
    case MapProjectionKind::kTransverseMercator:
    case MapProjectionKind::kUtmGeodetic:
    case MapProjectionKind::kTransverseMercatorGeodetic: {
      Grid g;
      if (!MakeGrid(kind_, params, &g)) return false;
      double gamma, k;
      GridReverse(g, X[0], X[1], &lat, &lon, &gamma, &k);
      h = X[2];
      break;
    }
    case MapProjectionKind::kGeodetic:
      if (std::abs(X[0]) > 90.0) return false;
      lat = X[0];
      lon = X[1];
      h = X[2];
      break;
    case MapProjectionKind::kGeocentric:
      GL::Geocentric::WGS84().Reverse(X[0], X[1], X[2], lat, lon, h);
      break;
  }
  *lat_rad = lat * kRadPerDeg;
  *lon_rad = lon * kRadPerDeg;
  *h_m = h;
  return std::isfinite(*lat_rad) && std::isfinite(*lon_rad) && std::isfinite(h);
}

bool MapProjectionTransform::Apply(const double* params, const double* /*eye*/,
                                   const Eigen::Vector3d& X, Eigen::Vector3d* x) const {
  if (!X.allFinite()) return false;
  if (GeodeticOutput(kind_)) {
    Grid g;
    if (!MakeGrid(kind_, params, &g)) return false;
    GridGeodeticPoint(g, X, x, nullptr);
    return x->allFinite();
  }
  Origin o;
  if (!MakeOrigin(params + tangent_offset_, &o)) return false;
  switch (kind_) {
    case MapProjectionKind::kUtm:
    case MapProjectionKind::kTransverseMercator: {
      Grid g;
      if (!MakeGrid(kind_, params, &g)) return false;
      GridPoint(g, o, X, x, nullptr, nullptr);
      break;
    }
    case MapProjectionKind::kGeodetic:
      if (std::abs(X[0]) > 90.0) return false;
      *x = LocalFromGeodetic(o, X[0], X[1], X[2]);
      break;
    case MapProjectionKind::kUtmGeodetic:
    case MapProjectionKind::kTransverseMercatorGeodetic:
      return false;  // geodetic output: handled above
    case MapProjectionKind::kGeocentric:
      *x = o.R0.transpose() * (X - o.P0);
      break;
  }
  return x->allFinite();
}

bool MapProjectionTransform::Evaluate(const double* params, const double* /*eye*/,
                                      const Eigen::Vector3d& X, Order order,
                                      TransformDerivatives* d) const {
  if (!X.allFinite()) return false;
  if (GeodeticOutput(kind_)) {
    return EvaluateGridGeodetic(kind_, params, X, order, num_params(), d);
  }
  Origin o;
  if (!MakeOrigin(params + tangent_offset_, &o)) return false;
  const bool first = order != Order::kValue;
  PointState s;
  Grid g;
  switch (kind_) {
    case MapProjectionKind::kUtm:
    case MapProjectionKind::kTransverseMercator:
      if (!MakeGrid(kind_, params, &g)) return false;
      GridPoint(g, o, X, &d->x, first ? &d->U_X : nullptr, &s);
      break;
    case MapProjectionKind::kGeodetic: {
      if (std::abs(X[0]) > 90.0) return false;
      d->x = LocalFromGeodetic(o, X[0], X[1], X[2]);
      if (!first) break;
      s.lat_deg = X[0];
      s.lon_deg = X[1];
      s.h = X[2];
      GL::Math::sincosd(s.lat_deg, s.sin_phi, s.cos_phi);
      s.N = PrimeVerticalRadius(s.sin_phi);
      s.M = MeridionalRadius(s.sin_phi);
      s.M_rot = o.R0.transpose() * EnuAxes(s.lat_deg, s.lon_deg);
      Eigen::Matrix3d A;  // ∂(east, north, up displacement)/∂(lat deg, lon deg, h)
      A << 0.0, (s.N + s.h) * s.cos_phi * kRadPerDeg, 0.0,  //
          (s.M + s.h) * kRadPerDeg, 0.0, 0.0,               //
          0.0, 0.0, 1.0;
      d->U_X = s.M_rot * A;
      break;
    }
    case MapProjectionKind::kUtmGeodetic:
    case MapProjectionKind::kTransverseMercatorGeodetic:
      return false;  // geodetic output: handled above
    case MapProjectionKind::kGeocentric:
      d->x = o.R0.transpose() * (X - o.P0);
      if (first) d->U_X = o.R0.transpose();
      break;
  }
  if (!d->x.allFinite()) return false;
  if (!first) return true;
  if (!d->U_X.allFinite()) return false;

  // U_p: the tangent point, the TM constants; zone and north are discrete (0).
  d->U_p.setZero(3, num_params());
  d->U_p.middleCols(tangent_offset_, 3) = TangentPointJacobian(o, d->x);
  if (kind_ == MapProjectionKind::kTransverseMercator) {
    // x depends on (E, N) through x1 = (E − FE)/k0, y1 = (N − FN)/k0 + y1(lat_origin)
    // and on lon_cm through λ = lon_cm + λ(x1, y1).
    const double dE = X[0] - g.false_easting, dN = X[1] - g.false_northing, k0 = g.scale;
    d->U_p.col(0) = (s.N + s.h) * s.cos_phi * s.M_rot.col(0);
    d->U_p.col(1) = -(d->U_X.col(0) * dE + d->U_X.col(1) * dN) / k0;
    d->U_p.col(2) = -d->U_X.col(0);
    d->U_p.col(3) = -d->U_X.col(1);
    // ∂y1/∂lat_origin = k·M(lat_origin) on the central meridian (γ = 0).
    double k_origin = 1.0;
    if (g.lat_origin_deg != 0.0) {
      double xo, yo, gamma_o;
      g.tm->Forward(g.lon_cm_deg, g.lat_origin_deg, g.lon_cm_deg, xo, yo, gamma_o, k_origin);
    }
    const double sin_o = std::sin(params[4]);
    d->U_p.col(4) = d->U_X.col(1) * k0 * k_origin * MeridionalRadius(sin_o);
  }
  d->U_eye.setZero();
  if (order == Order::kFirst) return true;

  // U_XX.
  for (auto& H : d->U_XX) H.setZero();
  switch (kind_) {
    case MapProjectionKind::kUtm:
    case MapProjectionKind::kTransverseMercator: {
      // (E, N) block: Richardson-extrapolated central differences of the exact
      // Jacobian, D_i = ∂U_X/∂X̄_i, symmetrised.
      const double step = kHessianStep_m;
      Eigen::Matrix3d D[2];
      for (int i = 0; i < 2; ++i) {
        Eigen::Matrix3d Jp, Jm, Jp2, Jm2;
        Eigen::Vector3d Xs = X;
        Xs[i] = X[i] + step;
        GridPoint(g, o, Xs, nullptr, &Jp, nullptr);
        Xs[i] = X[i] - step;
        GridPoint(g, o, Xs, nullptr, &Jm, nullptr);
        Xs[i] = X[i] + 0.5 * step;
        GridPoint(g, o, Xs, nullptr, &Jp2, nullptr);
        Xs[i] = X[i] - 0.5 * step;
        GridPoint(g, o, Xs, nullptr, &Jm2, nullptr);
        const Eigen::Matrix3d D_full = (Jp - Jm) / (2.0 * step);
        const Eigen::Matrix3d D_half = (Jp2 - Jm2) / step;
        D[i] = (4.0 * D_half - D_full) / 3.0;
      }
      // Height: U_X(:, E), U_X(:, N) are linear in h, U_X(:, h) = û does not
      // depend on h: ∂U_X(:, E)/∂h = M_rot·(cos γ/(kN), −sin γ/(kM), 0) etc.
      double sg, cg;
      GL::Math::sincosd(s.gamma_deg, sg, cg);
      const Eigen::Vector3d dUE_dh =
          s.M_rot * Eigen::Vector3d(cg / (s.k * s.N), -sg / (s.k * s.M), 0.0);
      const Eigen::Vector3d dUN_dh =
          s.M_rot * Eigen::Vector3d(sg / (s.k * s.N), cg / (s.k * s.M), 0.0);
      if (!(D[0].allFinite() && D[1].allFinite())) return false;
      for (int m = 0; m < 3; ++m) {
        Eigen::Matrix3d& H = d->U_XX[m];
        H(0, 0) = D[0](m, 0);
        H(1, 1) = D[1](m, 1);
        H(0, 1) = H(1, 0) = 0.5 * (D[0](m, 1) + D[1](m, 0));
        H(0, 2) = H(2, 0) = dUE_dh[m];
        H(1, 2) = H(2, 1) = dUN_dh[m];
      }
      break;
    }
    case MapProjectionKind::kGeodetic: {
      // ∂²P in the point's ENU axes (φ, λ in rad), with M' = dM/dφ:
      //   P_φφ = M'·n̂ − (M+h)·û        P_φλ = −(M+h) sin φ·ê     P_φh = n̂
      //   P_λλ = (N+h) cos φ·(sin φ·n̂ − cos φ·û)                 P_λh = cos φ·ê
      //   P_hh = 0
      const double sp = s.sin_phi, cp = s.cos_phi, h = s.h;
      const double w = 1.0 - Wgs84E2() * sp * sp;
      const double dM = 3.0 * s.M * Wgs84E2() * sp * cp / w;
      std::array<Eigen::Matrix3d, 3> H_local;  // [east, north, up component]
      for (auto& H : H_local) H.setZero();
      H_local[0](0, 1) = H_local[0](1, 0) = -(s.M + h) * sp;
      H_local[0](1, 2) = H_local[0](2, 1) = cp;
      H_local[1](0, 0) = dM;
      H_local[1](1, 1) = (s.N + h) * cp * sp;
      H_local[1](0, 2) = H_local[1](2, 0) = 1.0;
      H_local[2](0, 0) = -(s.M + h);
      H_local[2](1, 1) = -(s.N + h) * cp * cp;
      const Eigen::Vector3d scale(kRadPerDeg, kRadPerDeg, 1.0);  // per degree in lat, lon
      for (int m = 0; m < 3; ++m) {
        Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
        for (int c = 0; c < 3; ++c) H += s.M_rot(m, c) * H_local[c];
        d->U_XX[m] = scale.asDiagonal() * H * scale.asDiagonal();
      }
      break;
    }
    case MapProjectionKind::kUtmGeodetic:
    case MapProjectionKind::kTransverseMercatorGeodetic:
      return false;  // geodetic output: handled above
    case MapProjectionKind::kGeocentric:
      break;  // affine
  }
  return true;
}

bool MapProjectionTransform::Inverse(const double* params, const double* /*eye*/,
                                     const Eigen::Vector3d& x, Eigen::Vector3d* Xbar) const {
  if (!x.allFinite()) return false;
  if (GeodeticOutput(kind_)) {
    Grid g;
    if (!MakeGrid(kind_, params, &g) || std::abs(x[0]) > 90.0) return false;
    double E, N;
    GridForward(g, x[0], x[1], &E, &N);
    *Xbar = Eigen::Vector3d(E, N, x[2]);
    return Xbar->allFinite();
  }
  Origin o;
  if (!MakeOrigin(params + tangent_offset_, &o)) return false;
  const Eigen::Vector3d P = o.P0 + o.R0 * x;
  if (kind_ == MapProjectionKind::kGeocentric) {
    *Xbar = P;
    return true;
  }
  double lat, lon, h;
  GL::Geocentric::WGS84().Reverse(P[0], P[1], P[2], lat, lon, h);
  switch (kind_) {
    case MapProjectionKind::kUtm:
    case MapProjectionKind::kTransverseMercator: {
      Grid g;
      if (!MakeGrid(kind_, params, &g)) return false;
      double E, N;
      GridForward(g, lat, lon, &E, &N);
      *Xbar = Eigen::Vector3d(E, N, h);
      break;
    }
    case MapProjectionKind::kGeodetic:
      // Longitude on the tangent point's side of the antimeridian.
      *Xbar = Eigen::Vector3d(lat, o.lon_deg + GL::Math::AngDiff(o.lon_deg, lon), h);
      break;
    case MapProjectionKind::kUtmGeodetic:
    case MapProjectionKind::kTransverseMercatorGeodetic:
      return false;  // geodetic output: handled above
    case MapProjectionKind::kGeocentric:
      break;
  }
  return Xbar->allFinite();
}

void MapProjectionTransform::SetBlockDefaults(const Eigen::Vector3d& Xbar_centre,
                                              const std::vector<bool>& given,
                                              double* params) const {
  if (tangent_offset_ < 0) return;  // geodetic output: no tangent point
  double lat, lon, h;
  if (!ToGeodetic(params, Xbar_centre, &lat, &lon, &h)) return;
  const double geodetic[3] = {lat, lon, h};
  for (int i = 0; i < 3; ++i) {
    const size_t q = static_cast<size_t>(tangent_offset_ + i);
    if (q >= given.size() || !given[q]) params[q] = geodetic[i];
  }
}

// ---------------------------------------------------------------------------
std::unique_ptr<ObjectTransform> MakeUtmTransform() {
  return std::make_unique<MapProjectionTransform>(MapProjectionKind::kUtm);
}
std::unique_ptr<ObjectTransform> MakeTransverseMercatorTransform() {
  return std::make_unique<MapProjectionTransform>(MapProjectionKind::kTransverseMercator);
}
std::unique_ptr<ObjectTransform> MakeGeodeticTransform() {
  return std::make_unique<MapProjectionTransform>(MapProjectionKind::kGeodetic);
}
std::unique_ptr<ObjectTransform> MakeGeocentricTransform() {
  return std::make_unique<MapProjectionTransform>(MapProjectionKind::kGeocentric);
}
std::unique_ptr<ObjectTransform> MakeUtmGeodeticTransform() {
  return std::make_unique<MapProjectionTransform>(MapProjectionKind::kUtmGeodetic);
}
std::unique_ptr<ObjectTransform> MakeTransverseMercatorGeodeticTransform() {
  return std::make_unique<MapProjectionTransform>(MapProjectionKind::kTransverseMercatorGeodetic);
}

bool ParseUtmZone(const std::string& designator, int* zone, bool* north, std::string* error) {
  std::string upper;
  for (char c : designator) upper += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (upper == "UPS-N" || upper == "UPSN" || upper == "UPS-S" || upper == "UPSS") {
    *zone = 0;
    *north = upper.back() == 'N';
    return true;
  }
  const size_t n = upper.size();
  if ((n == 2 || n == 3) && (upper.back() == 'N' || upper.back() == 'S')) {
    bool digits = true;
    int value = 0;
    for (size_t i = 0; i + 1 < n; ++i) {
      if (!std::isdigit(static_cast<unsigned char>(upper[i]))) digits = false;
      value = 10 * value + (upper[i] - '0');
    }
    if (digits && upper[0] != '0' && value >= 1 && value <= 60) {
      *zone = value;
      *north = upper.back() == 'N';
      return true;
    }
  }
  *error = "unknown UTM zone '" + designator + "'";
  return false;
}

double GaussianRadiusOfCurvature(double lat_rad) {
  const double s = std::sin(lat_rad);
  return std::sqrt(MeridionalRadius(s) * PrimeVerticalRadius(s));
}

bool UtmToGeodetic(int zone, bool north, double easting_m, double northing_m, double* lat_rad,
                   double* lon_rad) {
  const double p[2] = {static_cast<double>(zone), north ? 1.0 : 0.0};
  Grid g;
  if (!MakeGrid(MapProjectionKind::kUtm, p, &g)) return false;
  if (!(std::isfinite(easting_m) && std::isfinite(northing_m))) return false;
  double lat, lon, gamma, k;
  GridReverse(g, easting_m, northing_m, &lat, &lon, &gamma, &k);
  *lat_rad = lat * kRadPerDeg;
  *lon_rad = lon * kRadPerDeg;
  return std::isfinite(*lat_rad) && std::isfinite(*lon_rad);
}

}  // namespace uniat::models
