#include "sim/simulate_satellite.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>

#include <Eigen/Geometry>

#include "models/taking/frame_model.h"
#include "models/transforms/map_projection_transform.h"
#include "models/taking/line_scanner/pushbroom_model.h"
#include "models/rotation.h"

namespace uniat::adjust {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kGM = 3.986004418e14;  // m³/s², WGS84

using PB = models::PushbroomKernel;

// Ellipsoidal height (m) of the terrain at (dE, dN) from the scene centre (m):
// hills of ~10–25 km between lo and hi.
double Terrain(double dE, double dN, double lo, double hi) {
  const double t = 0.5 + 0.25 * std::sin(dE / 7000.0) +
                   0.25 * std::cos(dN / 9000.0 + 0.3 * std::sin(dE / 4000.0));
  return lo + (hi - lo) * t;
}

// The 26 pushbroom parameters of one pass (see the header): `side` −1 puts
// the satellite west of the scene (looking east), +1 east.
std::vector<double> PushbroomTruth(const PushbroomPairOptions& o, double R, double side,
                                   const Eigen::Vector3d& target) {
  const double r = R + o.altitude_m;
  const double v = std::sqrt(kGM / r);
  // Off-nadir angle η = roll; the earth-central angle λ between the
  // sub-satellite point and the scene: sin(η + λ) = (r/R)·sin η.
  const double eta = o.roll_deg * kDeg;
  const double lambda = std::asin(r / R * std::sin(eta)) - eta;
  const Eigen::Vector3d earth_centre(0.0, 0.0, -R);
  const Eigen::Vector3d radial(side * std::sin(lambda), 0.0, std::cos(lambda));
  const Eigen::Vector3d north(0.0, 1.0, 0.0);
  std::vector<double> p(PB::kNumParams, 0.0);
  const Eigen::Vector3d C0 = earth_centre + r * radial;
  const Eigen::Vector3d C1 = v * north;
  const Eigen::Vector3d C2 = -(v * v / (2.0 * r)) * radial;
  const Eigen::Vector3d C3 = -(v * v * v / (6.0 * r * r)) * north;
  for (int a = 0; a < 3; ++a) {
    p[PB::kC0x + a] = C0[a];
    p[PB::kC1x + a] = C1[a];
    p[PB::kC2x + a] = C2[a];
    p[PB::kC3x + a] = C3[a];
  }
  // Attitude at t = 0: x' along the flight, the sensor looking along −z'
  // at the target, y' = z' × x' across track (the detector line).
  const Eigen::Vector3d z_axis = (C0 - target).normalized();
  const Eigen::Vector3d x_axis = (north - north.dot(z_axis) * z_axis).normalized();
  const Eigen::Vector3d y_axis = z_axis.cross(x_axis);
  Eigen::Matrix3d R0;
  R0 << x_axis, y_axis, z_axis;  // R_object_from_image
  // Following the orbit: a rotation about the orbit normal at v/r.
  const Eigen::Vector3d normal = radial.cross(north).normalized();
  const double T = 0.5 * o.lines * o.dt_s;
  double f[3][3];  // [t = −T, 0, T][ω φ κ]
  for (int k = 0; k < 3; ++k) {
    const double t = (k - 1) * T;
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rt =
        Eigen::AngleAxisd(v * t / r, normal).toRotationMatrix() * R0;
    models::OmegaPhiKappaFromRotation(Rt.data(), &f[k][0], &f[k][1], &f[k][2]);
  }
  for (int a = 0; a < 3; ++a) {
    const int i0 = PB::kOmega0 + 3 * a;
    p[i0] = f[1][a];
    p[i0 + 1] = (f[2][a] - f[0][a]) / (2.0 * T);
    p[i0 + 2] = (f[2][a] - 2.0 * f[1][a] + f[0][a]) / (2.0 * T * T);
  }
  p[PB::kC] = o.c_m;
  p[PB::kP] = o.p_m;
  p[PB::kDt] = o.dt_s;
  p[PB::kLineC] = 0.5 * (o.lines - 1);
  p[PB::kSampleC] = 0.5 * (o.samples - 1);
  return p;
}

void HeightRange(Block* block, double margin) {
  block->height_min = 1e300;
  block->height_max = -1e300;
  for (const ObjectPoint& p : block->points) {
    block->height_min = std::min(block->height_min, p.Xbar[2]);
    block->height_max = std::max(block->height_max, p.Xbar[2]);
  }
  block->height_min -= margin;
  block->height_max += margin;
}

// U: UTM E, N, ellipsoidal h -> east-north-up at the scene centre (h0 = 0).
std::vector<double> UtmParams(const PushbroomPairOptions& o,
                              const models::ObjectTransform& utm, double* lat0) {
  double lon0 = 0.0;
  models::UtmToGeodetic(o.zone, o.north, o.centre_easting_m, o.centre_northing_m, lat0, &lon0);
  std::vector<double> U = utm.DefaultParams();
  U[utm.ParamIndex("zone")] = o.zone;
  U[utm.ParamIndex("north")] = o.north ? 1.0 : 0.0;
  U[utm.ParamIndex("lat0")] = *lat0;
  U[utm.ParamIndex("lon0")] = lon0;
  U[utm.ParamIndex("h0")] = 0.0;
  return U;
}

// An object point in UTM (E, N, h) at (dE, dN) from the scene centre, on the terrain.
ObjectPoint ScenePoint(const PushbroomPairOptions& o, const std::string& id, double dE, double dN,
                       PointKind kind) {
  ObjectPoint p;
  p.id = id;
  p.kind = kind;
  p.Xbar = Eigen::Vector3d(o.centre_easting_m + dE, o.centre_northing_m + dN,
                           Terrain(dE, dN, o.terrain_min_m, o.terrain_max_m));
  p.reference = p.Xbar;
  return p;
}

// `count` points "<prefix>1".. uniform in |dE| <= f·ex, |dN| <= f·ey.
void AddUniformPoints(const PushbroomPairOptions& o, const std::string& prefix, int count,
                      double f, double ex, double ey, PointKind kind, std::mt19937* rng,
                      Block* truth) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);  // stateless
  const double span = 2.0 * f;  // (span·u − f) is, to the bit, the literal form (1.4·u − 0.7)
  for (int i = 0; i < count; ++i) {
    truth->points.push_back(ScenePoint(o, prefix + std::to_string(i + 1),
                                       (span * uniform(*rng) - f) * ex,
                                       (span * uniform(*rng) - f) * ey, kind));
  }
}

// The camera "hrv" and the images "west" and "east" looking at the scene centre.
void AddPushbroomPair(const PushbroomPairOptions& o,
                      const std::shared_ptr<const models::ObjectTransform>& utm,
                      const std::vector<double>& U, double R, Block* truth) {
  Camera hrv;
  hrv.id = "hrv";
  hrv.unit = "px";
  hrv.extent = Eigen::Vector4d(-0.5, -0.5, o.lines - 0.5, o.samples - 0.5);  // (line, sample)
  truth->cameras.push_back(hrv);
  // As the registry makes "pushbroom" (the ratio form), so that the block
  // in memory is the block its files describe.
  auto F = std::make_shared<models::PushbroomModel>(/*ratio_form=*/true);
  const Eigen::Vector3d target(0.0, 0.0, Terrain(0.0, 0.0, o.terrain_min_m, o.terrain_max_m));
  const char* ids[2] = {"west", "east"};
  for (int k = 0; k < 2; ++k) {
    Image image;
    image.id = ids[k];
    image.camera = 0;
    image.chain =
        models::ImageChain({{utm, U}}, {F, PushbroomTruth(o, R, k == 0 ? -1.0 : 1.0, target)}, {});
    truth->images.push_back(std::move(image));
  }
}

// Control on a ring at ±0.85·a (corners and edge midpoints first), check
// and tie points uniform over the scene.
void AddScenePoints(const PushbroomPairOptions& o, std::mt19937* rng, Block* truth) {
  const double a = o.half_size_m;
  const double ring[8][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}, {0, -1}, {1, 0}, {0, 1}, {-1, 0}};
  for (int i = 0; i < o.control_points; ++i) {
    const double* c = ring[i % 8];
    const double shrink = 0.85 - 0.2 * (i / 8);
    truth->points.push_back(ScenePoint(o, "GCP" + std::to_string(i + 1), shrink * a * c[0],
                                       shrink * a * c[1], PointKind::kControl));
  }
  AddUniformPoints(o, "CHK", o.check_points, 0.7, a, a, PointKind::kCheck, rng, truth);
  AddUniformPoints(o, "T", o.tie_points, 1.0, a, a, PointKind::kTie, rng, truth);
}

// The mixed block: two strips of aerial frame images over the scene centre
// (camera "frame"), with check and tie points where a strip's images overlap.
void AddFrameStrips(const PushbroomPairOptions& o,
                    const std::shared_ptr<const models::ObjectTransform>& utm,
                    const std::vector<double>& U, std::mt19937* rng,
                    std::normal_distribution<double>* gauss_of, Block* truth) {
  // One normal distribution for the whole block: it keeps a second value.
  auto gauss = [gauss_of](std::mt19937& g) { return (*gauss_of)(g); };
  const double h_centre = Terrain(0.0, 0.0, o.terrain_min_m, o.terrain_max_m);
  const double c_px = 100.0 / 0.006;
  const int width = 11000, height = 7500;
  Camera dmc;
  dmc.id = "frame";
  dmc.unit = "px";
  dmc.extent = Eigen::Vector4d(-0.5 * width, -0.5 * height, 0.5 * width, 0.5 * height);
  truth->cameras.push_back(dmc);
  const double scale = o.frame_height_m / c_px;  // m per px
  const double foot_x = width * scale, foot_y = height * scale;
  const double base = 0.4 * foot_x;     // 60 % forward overlap
  const double spacing = 0.7 * foot_y;  // 30 % side overlap
  auto Ff = std::make_shared<models::FrameModel>();
  const int per_strip = (o.frame_images + 1) / 2;
  const double half_strip = 0.5 * (per_strip - 1) * base;
  for (int k = 0; k < o.frame_images; ++k) {
    // Two strips (centres not on one line: GNSS then fixes the roll too).
    const int strip = k / per_strip, i = k % per_strip;
    std::vector<double> p(models::FrameKernel::kNumParams);
    p[0] = -half_strip + i * base + 5.0 * gauss(*rng);
    p[1] = (strip - 0.5) * spacing + 5.0 * gauss(*rng);
    p[2] = h_centre + o.frame_height_m + 5.0 * gauss(*rng);
    models::QuaternionFromOmegaPhiKappa(1.0 * kDeg * gauss(*rng), 1.0 * kDeg * gauss(*rng),
                                        1.5 * kDeg * gauss(*rng), &p[3]);
    p[7] = c_px;
    p[8] = p[9] = 0.0;
    Image image;
    image.id = "F" + std::to_string(101 + 100 * strip + i);
    image.camera = 1;
    image.chain = models::ImageChain({{utm, U}}, {Ff, p}, {});
    truth->images.push_back(std::move(image));
  }
  // Points where two or more images of a strip overlap (between the first
  // and the last centre), in ENU ≈ (dE, dN) near the centre (the grid
  // convergence, ~2°, moves them by ~1 % of the distance).
  const double ex = half_strip + 0.05 * foot_x, ey = 0.5 * spacing + 0.4 * foot_y;
  AddUniformPoints(o, "FCHK", o.frame_check_points, 0.8, ex, ey, PointKind::kCheck, rng, truth);
  AddUniformPoints(o, "FT", o.frame_tie_points, 1.0, ex, ey, PointKind::kTie, rng, truth);
}

// Ephemeris and attitude noise on the pushbroom's adjustable coefficients
// (C0 C1 fixed at the ephemeris where asked).
void DisturbEphemeris(const PushbroomPairOptions& o, std::mt19937* rng,
                      std::normal_distribution<double>* gauss_of, Block* block) {
  auto gauss = [gauss_of](std::mt19937& g) { return (*gauss_of)(g); };
  for (Image& image : block->images) {
    if (image.chain.F().model->name() != PB::kName) continue;
    std::vector<double>& p = image.chain.mutable_F_params();
    for (int a = 0; a < 3; ++a) {
      p[PB::kC0x + a] += o.start_position_sigma_m * gauss(*rng);
      p[PB::kC1x + a] += o.start_velocity_sigma_mps * gauss(*rng);
      p[PB::kOmega0 + 3 * a] += o.start_angle_sigma_rad * gauss(*rng);
      p[PB::kOmega1 + 3 * a] += o.start_rate_sigma_radps * gauss(*rng);
    }
    image.chain.Refresh();
    if (o.fix_ephemeris) {
      image.freedom.fixed = {"C0x", "C0y", "C0z", "C1x", "C1y", "C1z"};
    }
  }
}

// The observed ephemeris: the start values with their σ (the truth is
// start − noise, so these priors are statistically exact).
void AddEphemerisPriors(const PushbroomPairOptions& o, Block* block) {
  for (int j = 0; j < static_cast<int>(block->images.size()); ++j) {
    const Image& image = block->images[j];
    if (image.chain.F().model->name() != PB::kName) continue;
    const models::TakingModel& F = *image.chain.F().model;
    const std::vector<double>& p = image.chain.F().params;
    const struct {
      int first, stride;
      double sigma;
      bool position;
    } groups[4] = {{PB::kC0x, 1, o.start_position_sigma_m, true},
                   {PB::kC1x, 1, o.start_velocity_sigma_mps, true},
                   {PB::kOmega0, 3, o.start_angle_sigma_rad, false},
                   {PB::kOmega1, 3, o.start_rate_sigma_radps, false}};
    for (const auto& g : groups) {
      if (o.fix_ephemeris && g.position) continue;
      for (int a = 0; a < 3; ++a) {
        const int i = g.first + g.stride * a;
        block->param_priors.push_back({j, F.params_info()[i].name, p[i], g.sigma});
      }
    }
  }
}

std::string DescribePushbroomPair(const PushbroomPairOptions& o) {
  std::ostringstream d;
  d.precision(10);
  d << "pushbroom-pair: across-track stereo at +/-" << o.roll_deg << " deg from "
    << o.altitude_m / 1000.0 << " km, " << o.lines << " lines x " << o.samples
    << " samples (c = " << o.c_m << " m, p = " << o.p_m * 1e6 << " um, dt = " << o.dt_s * 1e3
    << " ms), UTM zone " << o.zone << (o.north ? "N" : "S") << " around E " << o.centre_easting_m
    << " N " << o.centre_northing_m << ", ellipsoidal heights " << o.terrain_min_m << "-"
    << o.terrain_max_m << " m; start: C0 " << o.start_position_sigma_m << " m, C1 "
    << o.start_velocity_sigma_mps << " m/s, angles " << o.start_angle_sigma_rad << " rad, rates "
    << o.start_rate_sigma_radps << " rad/s; sigma = " << o.image_sigma_px << " px";
  d << (o.ephemeris_priors ? "; ephemeris and attitude observed with those sigma" : "")
    << (o.fix_ephemeris ? "; C0 C1 fixed at the ephemeris" : "");
  if (o.frame_images > 0) {
    d << "; plus " << o.frame_images << " frame images at " << o.frame_height_m << " m";
  }
  d << ", seed " << o.seed;
  return d.str();
}

}  // namespace

SimulatedBlock SimulatePushbroomPair(const PushbroomPairOptions& o) {
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::shared_ptr<const models::ObjectTransform> utm = models::MakeUtmTransform();
  double lat0 = 0.0;
  const std::vector<double> U = UtmParams(o, *utm, &lat0);
  const double R = models::GaussianRadiusOfCurvature(lat0);

  Block truth;
  AddPushbroomPair(o, utm, U, R, &truth);
  AddScenePoints(o, &rng, &truth);
  if (o.frame_images > 0) AddFrameStrips(o, utm, U, &rng, &gauss, &truth);
  HeightRange(&truth, 50.0);

  ObservationOptions observe;
  observe.image_sigma = o.image_sigma_px;
  observe.control_sigma_m = o.control_sigma_m;
  observe.gnss = o.frame_images > 0;  // only models with X0 Y0 Z0 get priors: the frames
  observe.gnss_sigma_m = 0.05;
  observe.start_position_sigma_m = 3.0;  // frame images only
  observe.start_angle_sigma_deg = 0.3;
  observe.start_point_sigma_m = o.start_point_sigma_m;
  SimulatedBlock sim = ObserveTruth(std::move(truth), observe, &rng);
  DisturbEphemeris(o, &rng, &gauss, &sim.block);
  if (o.ephemeris_priors) AddEphemerisPriors(o, &sim.block);
  sim.description = DescribePushbroomPair(o);
  return sim;
}

}  // namespace uniat::adjust
