#include "sim/simulate.h"

#include <cmath>
#include <random>
#include <sstream>

#include "models/corrections/brown_correction.h"
#include "models/taking/frame_model.h"
#include "models/rotation.h"

namespace uniat::adjust {
namespace {

constexpr double kDeg = M_PI / 180.0;

bool Inside(const Camera& c, const Eigen::Vector2d& xp) {
  return xp[0] >= c.extent[0] && xp[0] <= c.extent[2] && xp[1] >= c.extent[1] &&
         xp[1] <= c.extent[3];
}

double Terrain(double x, double y, double lo, double hi) {
  // Rolling terrain between lo and hi.
  const double t = 0.5 + 0.25 * std::sin(x / 700.0) + 0.25 * std::cos(y / 900.0 + 0.3 * std::sin(x / 400.0));
  return lo + (hi - lo) * t;
}

}  // namespace

ObservationOptions ObservationOptionsOf(const FrameBlockOptions& o) {
  ObservationOptions out;
  out.image_sigma = o.image_sigma_px;
  out.control_sigma_m = o.control_sigma_m;
  out.gnss = o.gnss;
  out.gnss_sigma_m = o.gnss_sigma_m;
  out.start_position_sigma_m = o.start_position_sigma_m;
  out.start_angle_sigma_deg = o.start_angle_sigma_deg;
  out.start_point_sigma_m = o.start_point_sigma_m;
  return out;
}

Block FrameBlockTruth(const FrameBlockOptions& o, std::mt19937* random) {
  std::mt19937& rng = *random;
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  const double c_px = o.c_mm / o.pixel_mm;
  const double mean_terrain = 0.5 * (o.terrain_min_m + o.terrain_max_m);
  const double Z0 = mean_terrain + o.flying_height_m;
  const double scale = o.flying_height_m / c_px;  // m per px at mean terrain
  const double foot_x = o.width_px * scale, foot_y = o.height_px * scale;
  const double base = (1.0 - o.forward_overlap) * foot_x;
  const double strip_spacing = (1.0 - o.side_overlap) * foot_y;
  const double x0 = 500000.0, y0 = 5400000.0;

  Block truth;
  Camera camera;
  camera.id = "cam";
  camera.unit = "px";
  camera.extent = Eigen::Vector4d(-0.5 * o.width_px, -0.5 * o.height_px, 0.5 * o.width_px,
                                  0.5 * o.height_px);
  truth.cameras.push_back(camera);
  truth.height_min = o.terrain_min_m;
  truth.height_max = o.terrain_max_m;
  auto F = std::make_shared<models::FrameModel>();
  std::shared_ptr<const models::ImageCorrection> G = models::MakeBrownCorrection();

  for (int s = 0; s < o.strips; ++s) {
    for (int i = 0; i < o.images_per_strip; ++i) {
      // Alternate flight direction strip by strip (kappa 0 / 180 deg).
      const bool reverse = (s % 2) == 1;
      const int k = reverse ? o.images_per_strip - 1 - i : i;
      std::vector<double> p(models::FrameKernel::kNumParams);
      p[0] = x0 + k * base + 2.0 * gauss(rng);
      p[1] = y0 + s * strip_spacing + 2.0 * gauss(rng);
      p[2] = Z0 + 3.0 * gauss(rng);
      const double omega = 1.0 * kDeg * gauss(rng), phi = 1.0 * kDeg * gauss(rng);
      const double kappa = (reverse ? 180.0 : 0.0) * kDeg + 1.5 * kDeg * gauss(rng);
      models::QuaternionFromOmegaPhiKappa(omega, phi, kappa, &p[3]);
      p[7] = c_px;
      p[8] = o.xp_H_px;
      p[9] = o.yp_H_px;
      const std::vector<double> g = {o.xp_H_px, o.yp_H_px, o.k1, o.k2, o.k3, o.p1, o.p2};
      Image image;
      std::ostringstream id;
      id << (s + 1) << (k + 1 < 10 ? "0" : "") << (k + 1);
      image.id = id.str();
      image.camera = 0;
      image.chain = models::ImageChain({}, {F, p}, {{G, g}});
      truth.images.push_back(std::move(image));
    }
  }

  // Object points: tie points scattered over the block, control around it,
  // check points inside.
  const double xmin = x0 - 0.4 * foot_x, xmax = x0 + (o.images_per_strip - 1) * base + 0.4 * foot_x;
  const double ymin = y0 - 0.4 * foot_y, ymax = y0 + (o.strips - 1) * strip_spacing + 0.4 * foot_y;
  auto make_point = [&](const std::string& id, double x, double y, PointKind kind) {
    ObjectPoint p;
    p.id = id;
    p.Xbar = Eigen::Vector3d(x, y, Terrain(x, y, o.terrain_min_m, o.terrain_max_m));
    p.kind = kind;
    p.reference = p.Xbar;
    return p;
  };
  int n = 0;
  // Control at the block's corners and edge midpoints, where the outer
  // images still overlap (so that every GCP is seen by two or more images).
  const double gx0 = x0 + 0.5 * base, gx1 = x0 + (o.images_per_strip - 1.5) * base;
  const double gy0 = y0, gy1 = y0 + (o.strips - 1) * strip_spacing;
  const double cx[3] = {gx0, 0.5 * (gx0 + gx1), gx1};
  const double cy[3] = {gy0, 0.5 * (gy0 + gy1), gy1};
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      if (a == 1 && b == 1) continue;
      truth.points.push_back(make_point("GCP" + std::to_string(++n), cx[a], cy[b], PointKind::kControl));
    }
  }
  for (int i = 0; i < o.check_points; ++i) {
    const double x = xmin + (0.2 + 0.6 * uniform(rng)) * (xmax - xmin);
    const double y = ymin + (0.2 + 0.6 * uniform(rng)) * (ymax - ymin);
    truth.points.push_back(make_point("CHK" + std::to_string(i + 1), x, y, PointKind::kCheck));
  }
  for (int i = 0; i < o.tie_points; ++i) {
    const double x = xmin + uniform(rng) * (xmax - xmin);
    const double y = ymin + uniform(rng) * (ymax - ymin);
    truth.points.push_back(make_point("T" + std::to_string(i + 1), x, y, PointKind::kTie));
  }

  return truth;
}

SimulatedBlock ObserveTruth(Block truth, const ObservationOptions& o, std::mt19937* random,
                            const std::function<bool(const ObjectPoint&, const Image&)>& accept) {
  std::mt19937& rng = *random;
  std::normal_distribution<double> gauss(0.0, 1.0);
  // Observations of the truth, with noise; keep points seen at least twice.
  SimulatedBlock sim;
  Block& block = sim.block;
  block.cameras = truth.cameras;
  block.height_min = truth.height_min;
  block.height_max = truth.height_max;
  std::vector<ObjectPoint> kept_truth;
  for (const ObjectPoint& p : truth.points) {
    std::vector<Observation> obs;
    for (int j = 0; j < static_cast<int>(truth.images.size()); ++j) {
      Eigen::Vector2d xp;
      if (!truth.images[j].chain.Project(p.Xbar, &xp) ||
          !Inside(truth.cameras[truth.images[j].camera], xp) ||
          !truth.images[j].chain.InFront(p.Xbar) || (accept && !accept(p, truth.images[j]))) {
        continue;
      }
      Observation ob;
      ob.image = j;
      ob.xp = xp + o.image_sigma * Eigen::Vector2d(gauss(rng), gauss(rng));
      ob.sigma = Eigen::Vector2d::Constant(o.image_sigma);
      obs.push_back(ob);
    }
    if (obs.size() < 2) continue;
    const int index = static_cast<int>(kept_truth.size());
    for (Observation& ob : obs) {
      ob.point = index;
      block.observations.push_back(ob);
    }
    kept_truth.push_back(p);
  }
  truth.points = kept_truth;

  // Start values and measured reference coordinates.
  for (const ObjectPoint& t : truth.points) {
    ObjectPoint p = t;
    if (p.kind == PointKind::kControl) {
      p.reference = t.Xbar + o.control_sigma_m * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
      p.sigma = Eigen::Vector3d::Constant(o.control_sigma_m);
    }
    p.Xbar = t.Xbar + o.start_point_sigma_m * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    block.points.push_back(p);
  }
  for (int j = 0; j < static_cast<int>(truth.images.size()); ++j) {
    const Image& ti = truth.images[j];
    Image image = ti;
    // The taking model's centre X0 Y0 Z0 and rotation qw qx qy qz, by name.
    const models::TakingModel& F = *ti.chain.F().model;
    const int X0 = F.ParamIndex("X0"), qw = F.ParamIndex("qw");
    std::vector<double>& p = image.chain.mutable_F_params();
    const std::vector<double>& tp = ti.chain.F().params;
    if (X0 >= 0) {
      for (int a = 0; a < 3; ++a) p[X0 + a] = tp[X0 + a] + o.start_position_sigma_m * gauss(rng);
    }
    if (qw >= 0) {
      double omega, phi, kappa;
      models::OmegaPhiKappaFromQuaternion(&tp[qw], &omega, &phi, &kappa);
      omega += o.start_angle_sigma_deg * kDeg * gauss(rng);
      phi += o.start_angle_sigma_deg * kDeg * gauss(rng);
      kappa += o.start_angle_sigma_deg * kDeg * gauss(rng);
      models::QuaternionFromOmegaPhiKappa(omega, phi, kappa, &p[qw]);
    }
    image.chain.Refresh();
    block.images.push_back(std::move(image));
    if (o.gnss && X0 >= 0) {
      const char* names[3] = {"X0", "Y0", "Z0"};
      for (int a = 0; a < 3; ++a) {
        block.param_priors.push_back(
            {j, names[a], tp[X0 + a] + o.gnss_sigma_m * gauss(rng), o.gnss_sigma_m});
      }
    }
  }
  sim.truth = std::move(truth);
  return sim;
}

SimulatedBlock SimulateFrameBlock(const FrameBlockOptions& o) {
  std::mt19937 rng(o.seed);
  SimulatedBlock sim = ObserveTruth(FrameBlockTruth(o, &rng), ObservationOptionsOf(o), &rng);
  std::ostringstream d;
  d << "frame block " << o.strips << " strips x " << o.images_per_strip << " images, "
    << o.forward_overlap * 100 << "/" << o.side_overlap * 100 << " % overlap, H = "
    << o.flying_height_m << " m, c = " << o.c_mm << " mm (" << o.c_mm / o.pixel_mm << " px), sigma = "
    << o.image_sigma_px << " px, seed " << o.seed;
  sim.description = d.str();
  return sim;
}

}  // namespace uniat::adjust
