#include "sim/simulate_object_systems.h"

#include <cmath>
#include <memory>
#include <random>
#include <sstream>

#include <Eigen/Geometry>

#include "models/transforms/cylinder_transform.h"
#include "models/taking/frame_model.h"
#include "models/transforms/map_projection_transform.h"
#include "models/rotation.h"
#include "models/registry.h"

namespace uniat::adjust {
namespace {

// Prepends U to every image chain of `block` (the chains keep F and G).
void PrependObjectSystem(const std::vector<models::Stage<models::ObjectTransform>>& U,
                         Block* block) {
  for (Image& image : block->images) {
    std::vector<models::Stage<models::ObjectTransform>> stages = U;
    for (const auto& s : image.chain.U()) stages.push_back(s);
    image.chain = models::ImageChain(stages, image.chain.F(), image.chain.G());
  }
}

void HeightRangeOfPoints(Block* block, double margin) {
  block->height_min = 1e300;
  block->height_max = -1e300;
  for (const ObjectPoint& p : block->points) {
    block->height_min = std::min(block->height_min, p.Xbar[2]);
    block->height_max = std::max(block->height_max, p.Xbar[2]);
  }
  block->height_min -= margin;
  block->height_max += margin;
}

// Moves every image centre and point of `block` by `shift` (x, m).
void Shift(Block* block, const Eigen::Vector3d& shift) {
  for (Image& image : block->images) {
    auto& F = image.chain.F();
    Eigen::Vector3d centre;
    if (F.model->ProjectionCentre(F.params.data(), &centre, nullptr)) {
      F.model->SetProjectionCentre(image.chain.mutable_F_params().data(), centre + shift);
      image.chain.Refresh();
    }
  }
  for (ObjectPoint& p : block->points) {
    p.Xbar += shift;
    p.reference += shift;
  }
}

}  // namespace

UtmBlockOptions::UtmBlockOptions() {
  // 5 strips × 9 images at 4500 m with a 100 mm / 6 µm camera: ~11.9 × 7.3 km.
  frame.strips = 5;
  frame.images_per_strip = 9;
  frame.flying_height_m = 4500.0;
  frame.terrain_min_m = 200.0;
  frame.terrain_max_m = 500.0;
  frame.tie_points = 1200;
  frame.check_points = 16;
  frame.control_sigma_m = 0.03;
  frame.image_sigma_px = 0.3;  // a modern digital aerial camera's matching
  // Control at the four corners only and no GNSS: the block's heights between
  // them come from its geometry, where treating UTM as cartesian shows.
  frame.gnss = false;
  frame.seed = 7;
}

SimulatedBlock SimulateUtmBlock(const UtmBlockOptions& o) {
  std::mt19937 rng(o.frame.seed);
  Block truth = FrameBlockTruth(o.frame, &rng);
  // The layout's cartesian system, moved so that the block centre (of the
  // image centres, horizontally) is the origin: east-north-up at the tangent
  // point below it.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Image& image : truth.images) {
    Eigen::Vector3d eye;
    image.chain.F().model->ProjectionCentre(image.chain.F().params.data(), &eye, nullptr);
    centre += eye;
  }
  centre /= static_cast<double>(truth.images.size());
  Shift(&truth, Eigen::Vector3d(-centre[0], -centre[1], 0.0));
  // Control at the corners (GCP1, 3, 6, 8 of the layout); the edge-midpoint
  // GCPs become tie points.
  for (ObjectPoint& p : truth.points) {
    if (p.kind == PointKind::kControl && p.id != "GCP1" && p.id != "GCP3" && p.id != "GCP6" &&
        p.id != "GCP8") {
      p.kind = PointKind::kTie;
      p.id = "T" + p.id.substr(1);  // "TCP2": a tie point where a GCP was
    }
  }

  double lat0 = 0.0, lon0 = 0.0;
  models::UtmToGeodetic(o.zone, o.north, o.centre_easting_m, o.centre_northing_m, &lat0, &lon0);
  std::shared_ptr<const models::ObjectTransform> utm = models::MakeUtmTransform();
  std::vector<double> params = utm->DefaultParams();
  params[utm->ParamIndex("zone")] = o.zone;
  params[utm->ParamIndex("north")] = o.north ? 1.0 : 0.0;
  params[utm->ParamIndex("lat0")] = lat0;
  params[utm->ParamIndex("lon0")] = lon0;
  params[utm->ParamIndex("h0")] = 0.0;
  // The truth's points in UTM: X̄ = U⁻¹(x), exactly.
  for (ObjectPoint& p : truth.points) {
    Eigen::Vector3d Xbar;
    utm->Inverse(params.data(), nullptr, p.Xbar, &Xbar);
    p.Xbar = p.reference = Xbar;
  }
  PrependObjectSystem({{utm, params}}, &truth);
  HeightRangeOfPoints(&truth, 20.0);
  SimulatedBlock sim = ObserveTruth(std::move(truth), ObservationOptionsOf(o.frame), &rng);
  std::ostringstream d;
  d << "utm-block: " << o.frame.strips << " strips x " << o.frame.images_per_strip
    << " images, H = " << o.frame.flying_height_m << " m, UTM zone " << o.zone
    << (o.north ? "N" : "S") << " around E " << o.centre_easting_m << " N "
    << o.centre_northing_m << ", ellipsoidal heights; sigma = " << o.frame.image_sigma_px
    << " px, seed " << o.frame.seed;
  sim.description = d.str();
  return sim;
}

TwoMediaBlockOptions::TwoMediaBlockOptions() {
  // A drone camera (8.8 mm, 2.4 µm, 5472 × 3648 px) 40 m above the water.
  frame.c_mm = 8.8;
  frame.pixel_mm = 0.0024;
  frame.width_px = 5472;
  frame.height_px = 3648;
  frame.xp_H_px = 6.0;
  frame.yp_H_px = -4.0;
  frame.k1 = frame.k2 = frame.k3 = frame.p1 = frame.p2 = 0.0;
  frame.strips = 3;
  frame.images_per_strip = 8;
  frame.forward_overlap = 0.8;
  frame.side_overlap = 0.6;
  frame.terrain_min_m = 90.0;
  frame.terrain_max_m = 102.0;
  frame.flying_height_m = 44.0;  // above the mean terrain (96 m): 40 m above the water
  frame.tie_points = 600;
  frame.check_points = 15;
  frame.control_sigma_m = 0.01;
  frame.gnss_sigma_m = 0.03;
  frame.start_position_sigma_m = 0.5;
  frame.start_angle_sigma_deg = 1.0;
  frame.start_point_sigma_m = 0.3;
  frame.seed = 11;
}

SimulatedBlock SimulateTwoMediaBlock(const TwoMediaBlockOptions& o) {
  std::mt19937 rng(o.frame.seed);
  Block truth = FrameBlockTruth(o.frame, &rng);
  // The pond: an ellipse over the middle of the block, half its size; a bowl
  // from depth_min at the shore to depth_max in the middle; land around it
  // rising gently from the shore, where the control is.
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const ObjectPoint& p : truth.points) {
    lo = lo.cwiseMin(p.Xbar.head<2>());
    hi = hi.cwiseMax(p.Xbar.head<2>());
  }
  const Eigen::Vector2d mid = 0.5 * (lo + hi), semi = 0.25 * (hi - lo);
  auto radius = [&](double x, double y) {
    return std::hypot((x - mid[0]) / semi[0], (y - mid[1]) / semi[1]);
  };
  auto surface = [&](double x, double y) {
    const double r = radius(x, y);
    if (r < 1.0) {
      return o.water_level_m - (o.depth_min_m + (o.depth_max_m - o.depth_min_m) * (1.0 - r * r));
    }
    return o.water_level_m + 0.3 + std::min(2.0, 1.5 * (r - 1.0));
  };
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (ObjectPoint& p : truth.points) {
    if (p.kind == PointKind::kCheck) {
      // Check points on the bottom, away from the shore.
      double x, y;
      do {
        x = mid[0] + semi[0] * (2.0 * uniform(rng) - 1.0);
        y = mid[1] + semi[1] * (2.0 * uniform(rng) - 1.0);
      } while (radius(x, y) > 0.9);
      p.Xbar.head<2>() = Eigen::Vector2d(x, y);
    }
    p.Xbar[2] = surface(p.Xbar[0], p.Xbar[1]);
    p.reference = p.Xbar;
  }
  std::shared_ptr<const models::ObjectTransform> water =
      models::DefaultRegistry().MakeTransform("two-media");
  std::vector<double> params = water->DefaultParams();
  params[water->ParamIndex("z_w")] = o.water_level_m;
  params[water->ParamIndex("n_a")] = 1.0;
  params[water->ParamIndex("n_b")] = o.refractive_index;
  PrependObjectSystem({{water, params}}, &truth);
  HeightRangeOfPoints(&truth, 0.5);
  SimulatedBlock sim = ObserveTruth(std::move(truth), ObservationOptionsOf(o.frame), &rng);
  std::ostringstream d;
  d << "two-media: drone block " << o.frame.strips << " strips x " << o.frame.images_per_strip
    << " images, 40 m above a pond (z_w = " << o.water_level_m << " m, n = "
    << o.refractive_index << ", depth " << o.depth_min_m << "-" << o.depth_max_m
    << " m); check points on the bottom; sigma = " << o.frame.image_sigma_px << " px, seed "
    << o.frame.seed;
  sim.description = d.str();
  return sim;
}

SimulatedBlock SimulateCylinderBlock(const CylinderBlockOptions& o) {
  constexpr double kDeg = M_PI / 180.0;
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::shared_ptr<const models::ObjectTransform> cylinder = models::MakeCylinderTransform();
  const std::vector<double> U_truth = {o.axis_point_m[0], o.axis_point_m[1], o.axis_point_m[2],
                                       o.radius_m,        o.omega_deg * kDeg, o.phi_deg * kDeg,
                                       o.kappa_deg * kDeg};
  double E[9];
  models::RotationFromOmegaPhiKappa(U_truth[4], U_truth[5], U_truth[6], E);
  const Eigen::Vector3d e1(E[0], E[3], E[6]), e2(E[1], E[4], E[7]), e3(E[2], E[5], E[8]);

  Block truth;
  Camera camera;
  camera.id = "cam";
  camera.unit = "px";
  camera.extent = Eigen::Vector4d(-0.5 * o.width_px, -0.5 * o.height_px, 0.5 * o.width_px,
                                  0.5 * o.height_px);
  camera.has_extent = true;
  truth.cameras.push_back(camera);
  auto F = std::make_shared<models::FrameModel>();
  for (size_t ring = 0; ring < o.ring_heights_m.size(); ++ring) {
    for (int k = 0; k < o.images_per_ring; ++k) {
      const double azimuth = 2.0 * M_PI * (k + 0.5 * (ring % 2)) / o.images_per_ring;
      const Eigen::Vector3d radial = std::cos(azimuth) * e1 + std::sin(azimuth) * e2;
      const Eigen::Vector3d centre =
          o.axis_point_m + o.ring_radius_m * radial + o.ring_heights_m[ring] * e3;
      // Looking at the axis (−z' towards it), y' along the axis, within ~2°.
      const Eigen::Vector3d target = o.axis_point_m + o.ring_heights_m[ring] * e3 +
                                     0.6 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
      const Eigen::Vector3d z_axis = (centre - target).normalized();
      const Eigen::Vector3d x_axis = e3.cross(z_axis).normalized();
      const Eigen::Vector3d y_axis = z_axis.cross(x_axis);
      Eigen::Matrix3d R;
      R << x_axis, y_axis, z_axis;  // image vectors -> object
      const Eigen::Quaterniond q(R);
      std::vector<double> p = {centre[0], centre[1], centre[2], q.w(), q.x(), q.y(), q.z(),
                               o.c_px,    0.0,       0.0};
      Image image;
      image.id = std::to_string(101 + 100 * static_cast<int>(ring) + k);
      image.camera = 0;
      image.chain = models::ImageChain({{cylinder, U_truth}}, {F, p}, {});
      truth.images.push_back(std::move(image));
    }
  }
  // Targets on the surface (a few standing off it: bolts, brackets).
  const double circumference = 2.0 * M_PI * o.radius_m;
  auto point = [&](const std::string& id, PointKind kind) {
    ObjectPoint p;
    p.id = id;
    p.kind = kind;
    const double d = uniform(rng) < 0.15 ? 0.1 * (2.0 * uniform(rng) - 1.0) : 0.0;
    p.Xbar = Eigen::Vector3d((uniform(rng) - 0.5) * circumference, uniform(rng) * o.height_m, d);
    p.reference = p.Xbar;
    return p;
  };
  for (int i = 0; i < o.control_points; ++i) {
    truth.points.push_back(point("GCP" + std::to_string(i + 1), PointKind::kControl));
  }
  for (int i = 0; i < o.check_points; ++i) {
    truth.points.push_back(point("CHK" + std::to_string(i + 1), PointKind::kCheck));
  }
  for (int i = 0; i < o.surface_points; ++i) {
    truth.points.push_back(point("T" + std::to_string(i + 1), PointKind::kTie));
  }
  // The third object coordinate is d, the offset from the surface.
  truth.height_min = -0.2;
  truth.height_max = 0.2;

  // A target is measured where it faces the camera within max_incidence.
  const double cos_max = std::cos(o.max_incidence_deg * kDeg);
  auto visible = [&](const ObjectPoint& p, const Image& image) {
    Eigen::Vector3d x, x_out, eye;
    const double* U = image.chain.U()[0].params.data();
    if (!cylinder->Apply(U, nullptr, p.Xbar, &x) ||
        !cylinder->Apply(U, nullptr, p.Xbar + Eigen::Vector3d(0.0, 0.0, 1.0), &x_out) ||
        !image.chain.F().model->ProjectionCentre(image.chain.F().params.data(), &eye, nullptr)) {
      return false;
    }
    const Eigen::Vector3d normal = (x_out - x).normalized();
    return normal.dot((eye - x).normalized()) >= cos_max;
  };
  ObservationOptions observe;
  observe.image_sigma = o.image_sigma_px;
  observe.control_sigma_m = o.control_sigma_m;
  observe.gnss = false;
  observe.start_position_sigma_m = 0.1;
  observe.start_angle_sigma_deg = 1.0;
  observe.start_point_sigma_m = 0.05;
  SimulatedBlock sim = ObserveTruth(std::move(truth), observe, &rng, visible);

  // The cartesian datum: the first image fixed at its true orientation.
  Image& first = sim.block.images[0];
  first.chain.mutable_F_params() = sim.truth.images[0].chain.F().params;
  first.chain.Refresh();
  first.freedom.fixed = {"X0", "Y0", "Z0", "rotation"};
  // The cylinder adjusted: every parameter free, started off the truth.
  std::vector<double> U_start = U_truth;
  for (int a = 0; a < 3; ++a) U_start[a] += o.start_axis_offset_m * (a == 1 ? -1.0 : 1.0);
  U_start[3] += o.start_radius_offset_m;
  for (int a = 4; a < 7; ++a) U_start[a] += o.start_angle_offset_deg * kDeg * (a == 5 ? -1.0 : 1.0);
  for (Image& image : sim.block.images) {
    image.chain.mutable_U_params(0) = U_start;
    image.chain.Refresh();
  }
  ParamFreedom freedom;
  freedom.free = {"Cx", "Cy", "Cz", "rho", "Omega", "Phi", "Kappa"};
  sim.block.object_system_freedom = {freedom};
  std::ostringstream d;
  d << "cylinder: " << o.ring_heights_m.size() << " rings x " << o.images_per_ring
    << " images around a cylinder of radius " << o.radius_m << " m, " << o.height_m
    << " m high, targets in developed coordinates (s, h, d); axis, radius and zero azimuth "
       "free; sigma = "
    << o.image_sigma_px << " px, seed " << o.seed;
  sim.description = d.str();
  return sim;
}

}  // namespace uniat::adjust
