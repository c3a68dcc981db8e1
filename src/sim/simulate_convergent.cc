#include "sim/simulate_convergent.h"

#include <cmath>
#include <random>
#include <sstream>

#include <Eigen/Geometry>

#include "models/rotation.h"

namespace uniat::adjust {
namespace {

constexpr double kDeg = M_PI / 180.0;
const char* const kExteriorNames[7] = {"X0", "Y0", "Z0", "qw", "qx", "qy", "qz"};

bool Inside(const Eigen::Vector4d& e, const Eigen::Vector2d& xp) {
  return xp[0] >= e[0] && xp[0] <= e[2] && xp[1] >= e[1] && xp[1] <= e[3];
}

// R_object_from_image of a camera at `eye` looking at `target` (along −z'),
// y' as close to object Z (up) as possible, then rolled by `roll` about z'.
Eigen::Matrix3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double roll) {
  const Eigen::Vector3d z = (eye - target).normalized();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d y = (up - up.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d R;
  R.col(0) = std::cos(roll) * x + std::sin(roll) * y;
  R.col(1) = -std::sin(roll) * x + std::cos(roll) * y;
  R.col(2) = z;
  return R;
}

void SetQuaternion(const Eigen::Matrix3d& R, double* q) {
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rr = R;
  models::QuaternionFromRotation(Rr.data(), q);
}

}  // namespace

bool SimulateConvergentBlock(const ConvergentBlockOptions& o,
                             std::shared_ptr<const models::TakingModel> F, SimulatedBlock* sim,
                             std::string* error) {
  if (F == nullptr) {
    *error = "no taking model";
    return false;
  }
  int ext[7];
  for (int i = 0; i < 7; ++i) {
    ext[i] = F->ParamIndex(kExteriorNames[i]);
    if (ext[i] < 0) {
      *error = "taking model '" + F->name() + "' has no parameter '" + kExteriorNames[i] + "'";
      return false;
    }
  }
  for (const auto* values : {&o.camera_truth, &o.camera_start}) {
    for (const auto& [name, value] : *values) {
      if (F->ParamIndex(name) < 0) {
        *error = "taking model '" + F->name() + "' has no parameter '" + name + "'";
        return false;
      }
    }
  }
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  Block truth;
  Camera camera;
  camera.id = o.camera_id;
  camera.unit = o.unit;
  camera.extent = o.extent;
  camera.freedom.free = o.free_camera_params;
  truth.cameras.push_back(camera);
  truth.height_min = 0.0;
  truth.height_max = std::max(o.wall_height_m, o.object_centre[2] + o.object_half_size[2]);

  std::vector<double> camera_params = F->DefaultParams();
  for (const auto& [name, value] : o.camera_truth) camera_params[F->ParamIndex(name)] = value;
  for (size_t r = 0; r < o.ring_heights_m.size(); ++r) {
    for (int k = 0; k < o.images_per_ring; ++k) {
      const double azimuth = 2.0 * M_PI * (k + 0.5 * (r % 2)) / o.images_per_ring;
      const Eigen::Vector3d eye(o.ring_radius_m * std::cos(azimuth),
                                o.ring_radius_m * std::sin(azimuth), o.ring_heights_m[r]);
      const Eigen::Vector3d aim =
          o.target + eye.norm() * std::tan(o.aim_jitter_deg * kDeg) *
                         Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
      const double roll = (k % 2 == 1 ? 90.0 : 0.0) * kDeg + o.aim_jitter_deg * kDeg * gauss(rng);
      std::vector<double> p = camera_params;
      for (int a = 0; a < 3; ++a) p[ext[a]] = eye[a];
      double q[4];
      SetQuaternion(LookAt(eye, aim, roll), q);
      for (int a = 0; a < 4; ++a) p[ext[3 + a]] = q[a];
      Image image;
      std::ostringstream id;
      id << (r + 1) << (k + 1 < 10 ? "0" : "") << (k + 1);
      image.id = id.str();
      image.camera = 0;
      image.chain = models::ImageChain({}, {F, p}, {});
      truth.images.push_back(std::move(image));
    }
  }

  auto add_point = [&](const std::string& id, const Eigen::Vector3d& X, PointKind kind) {
    ObjectPoint p;
    p.id = id;
    p.Xbar = X;
    p.reference = X;
    p.kind = kind;
    truth.points.push_back(p);
  };
  // Control: 8 on the wall (two heights), 4 on the ground.
  for (int k = 0; k < 8; ++k) {
    const double a = 2.0 * M_PI * k / 8.0;
    add_point("C" + std::to_string(k + 1),
              Eigen::Vector3d(o.wall_radius_m * std::cos(a), o.wall_radius_m * std::sin(a),
                              (k % 2 == 0 ? 0.25 : 0.75) * o.wall_height_m),
              PointKind::kControl);
  }
  for (int k = 0; k < 4; ++k) {
    const double a = 2.0 * M_PI * (k + 0.5) / 4.0;
    add_point("C" + std::to_string(9 + k),
              Eigen::Vector3d(0.6 * o.ring_radius_m * std::cos(a),
                              0.6 * o.ring_radius_m * std::sin(a), 0.0),
              PointKind::kControl);
  }
  for (int i = 0; i < o.object_points; ++i) {
    const Eigen::Vector3d u(2.0 * uniform(rng) - 1.0, 2.0 * uniform(rng) - 1.0, 2.0 * uniform(rng) - 1.0);
    add_point((i < o.check_points ? "K" : "O") + std::to_string(i + 1),
              o.object_centre + o.object_half_size.cwiseProduct(u),
              i < o.check_points ? PointKind::kCheck : PointKind::kTie);
  }
  for (int i = 0; i < o.ground_points; ++i) {
    const double rad = o.ground_radius_m * std::sqrt(uniform(rng)), a = 2.0 * M_PI * uniform(rng);
    add_point("G" + std::to_string(i + 1), Eigen::Vector3d(rad * std::cos(a), rad * std::sin(a), 0.0),
              PointKind::kTie);
  }
  for (int i = 0; i < o.wall_points; ++i) {
    const double a = 2.0 * M_PI * uniform(rng), h = o.wall_height_m * uniform(rng);
    add_point("W" + std::to_string(i + 1),
              Eigen::Vector3d(o.wall_radius_m * std::cos(a), o.wall_radius_m * std::sin(a), h),
              PointKind::kTie);
  }

  // Observations of the truth with noise; keep points seen at least twice.
  Block& block = sim->block;
  block = Block();
  block.cameras = truth.cameras;
  block.height_min = truth.height_min;
  block.height_max = truth.height_max;
  std::vector<ObjectPoint> kept;
  for (const ObjectPoint& p : truth.points) {
    std::vector<Observation> obs;
    for (int j = 0; j < static_cast<int>(truth.images.size()); ++j) {
      const models::ImageChain& chain = truth.images[j].chain;
      Eigen::Vector2d xp;
      if (!chain.InFront(p.Xbar) || !chain.Project(p.Xbar, &xp) || !Inside(o.extent, xp)) continue;
      Observation ob;
      ob.image = j;
      ob.xp = xp + o.image_sigma * Eigen::Vector2d(gauss(rng), gauss(rng));
      ob.sigma = Eigen::Vector2d::Constant(o.image_sigma);
      obs.push_back(ob);
    }
    if (obs.size() < 2) continue;
    for (Observation& ob : obs) {
      ob.point = static_cast<int>(kept.size());
      block.observations.push_back(ob);
    }
    kept.push_back(p);
  }
  truth.points = kept;

  // Start values and measured control.
  for (const ObjectPoint& t : truth.points) {
    ObjectPoint p = t;
    if (p.kind == PointKind::kControl) {
      p.reference = t.Xbar + o.control_sigma_m * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
      p.sigma = Eigen::Vector3d::Constant(o.control_sigma_m);
    }
    p.Xbar = t.Xbar + o.start_point_sigma_m * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    block.points.push_back(p);
  }
  for (const Image& ti : truth.images) {
    Image image = ti;
    std::vector<double>& p = image.chain.mutable_F_params();
    for (int a = 0; a < 3; ++a) p[ext[a]] += o.start_position_sigma_m * gauss(rng);
    const Eigen::Vector3d angles = o.start_angle_sigma_deg * kDeg *
                                   Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    const Eigen::Quaterniond q_true(p[ext[3]], p[ext[4]], p[ext[5]], p[ext[6]]);
    const Eigen::Quaterniond q =
        Eigen::Quaterniond(Eigen::AngleAxisd(angles.norm(), angles.normalized())) * q_true;
    p[ext[3]] = q.w();
    p[ext[4]] = q.x();
    p[ext[5]] = q.y();
    p[ext[6]] = q.z();
    for (const auto& [name, value] : o.camera_start) p[F->ParamIndex(name)] = value;
    image.chain.Refresh();
    block.images.push_back(std::move(image));
  }
  sim->truth = std::move(truth);
  std::ostringstream d;
  d << "convergent block (" << F->name() << "): " << o.ring_heights_m.size() << " rings x "
    << o.images_per_ring << " images at r = " << o.ring_radius_m << " m around an object, ground "
    << "and wall, sigma = " << o.image_sigma << " " << o.unit << ", seed " << o.seed;
  sim->description = d.str();
  return true;
}

}  // namespace uniat::adjust
