#include "io/project_writer.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/project.h"
#include "models/rotation.h"
#include "models/rotation_convention.h"

namespace uniat::io {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

void MakeDir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw std::runtime_error(dir + ": cannot create the folder");
}

std::string Path(const std::string& dir, const char* name) { return (fs::path(dir) / name).string(); }

void ImageRow(std::ostream& out, const adjust::Image& image, bool with_camera,
              const adjust::Block& block,
              models::RotationConvention convention = models::RotationConvention::kOmegaPhiKappa) {
  const auto& F = image.chain.F();
  const int qw = F.model->ParamIndex("qw");
  double opk[3] = {0, 0, 0};
  if (qw >= 0) models::AnglesFromQuaternion(convention, &F.params[qw], opk);
  out << image.id << " ";
  if (with_camera) out << block.cameras[image.camera].id << " ";
  const Eigen::Vector3d centre = adjust::ObjectCentre(image);  // X̄, as files give it
  out << centre[0] << " " << centre[1] << " " << centre[2] << " " << opk[0] / kDeg << " " << opk[1] / kDeg << " "
      << opk[2] / kDeg << "\n";
}

// Whether the image table ('id camera X0 Y0 Z0 omega phi kappa') can carry
// the image: its taking model has X0 Y0 Z0 and a rotation (qw qx qy qz or
// omega phi kappa) and no other image-scope parameter.
bool FitsImageTable(const adjust::Image& image) {
  const models::TakingModel& F = *image.chain.F().model;
  const bool quaternion = F.ParamIndex("qw") >= 0 && F.ParamIndex("qx") >= 0 &&
                          F.ParamIndex("qy") >= 0 && F.ParamIndex("qz") >= 0;
  const bool angles = F.ParamIndex("omega") >= 0 && F.ParamIndex("phi") >= 0 && F.ParamIndex("kappa") >= 0;
  if (F.ParamIndex("X0") < 0 || F.ParamIndex("Y0") < 0 || F.ParamIndex("Z0") < 0 || !(quaternion || angles)) {
    return false;
  }
  for (const auto& info : F.params_info()) {
    if (info.scope == models::ParamScope::kCamera) continue;
    static const char* kTable[] = {"X0", "Y0", "Z0", "qw", "qx", "qy", "qz", "omega", "phi", "kappa"};
    bool in_table = false;
    for (const char* name : kTable) in_table = in_table || info.name == name;
    if (!in_table) return false;
  }
  return true;
}

// An image inline: all of F's image-scope parameters, the centre in X̄ (as
// files give it), angles (unit "rad") in degrees (the project's angle_unit).
nlohmann::json ImageJson(const adjust::Image& image, const adjust::Block& block, bool with_camera) {
  const auto& F = image.chain.F();
  std::vector<double> values = F.params;
  if (!models::CentresAreCartesian(image.chain.U())) {
    F.model->SetProjectionCentre(values.data(), adjust::ObjectCentre(image));
  }
  nlohmann::json params = nlohmann::json::object();
  const auto& info = F.model->params_info();
  for (size_t i = 0; i < info.size(); ++i) {
    if (info[i].scope == models::ParamScope::kCamera) continue;
    params[info[i].name] = info[i].unit == "rad" ? values[i] / kDeg : values[i];
  }
  nlohmann::json im = {{"id", image.id}};
  if (with_camera) im["camera"] = block.cameras[image.camera].id;
  im["params"] = params;
  if (!image.freedom.free.empty()) im["free"] = image.freedom.free;
  if (!image.freedom.fixed.empty()) im["fixed"] = image.freedom.fixed;
  return im;
}

nlohmann::json CameraJson(const adjust::Block& block, int c) {
  nlohmann::json cam;
  const adjust::Camera& camera = block.cameras[c];
  cam["id"] = camera.id;
  int first = -1;
  for (int j = 0; j < static_cast<int>(block.images.size()); ++j) {
    if (block.images[j].camera == c) {
      first = j;
      break;
    }
  }
  cam["unit"] = camera.unit;
  if (camera.has_extent) {
    cam["extent"] = {camera.extent[0], camera.extent[1], camera.extent[2], camera.extent[3]};
  }
  if (!camera.freedom.free.empty()) cam["free"] = camera.freedom.free;
  if (!camera.freedom.fixed.empty()) cam["fixed"] = camera.freedom.fixed;
  if (first < 0) return cam;
  const models::ImageChain& chain = block.images[first].chain;
  cam["model"] = chain.F().model->name();
  nlohmann::json params = nlohmann::json::object();
  const auto& info = chain.F().model->params_info();
  for (size_t i = 0; i < info.size(); ++i) {
    if (info[i].scope == models::ParamScope::kCamera) params[info[i].name] = chain.F().params[i];
  }
  cam["params"] = params;
  nlohmann::json corrections = nlohmann::json::array();
  for (const auto& g : chain.G()) {
    nlohmann::json gp = nlohmann::json::object();
    const auto& ginfo = g.model->params_info();
    for (size_t i = 0; i < ginfo.size(); ++i) {
      if (chain.F().model->ParamIndex(ginfo[i].name) >= 0) continue;  // tied to F
      gp[ginfo[i].name] = g.params[i];
    }
    corrections.push_back({{"model", g.model->name()}, {"params", gp}});
  }
  if (!corrections.empty()) cam["corrections"] = corrections;
  return cam;
}

}  // namespace

void WriteProject(const std::string& dir, const adjust::Block& block, const std::string& description,
                  models::RotationConvention rotation) {
  MakeDir(dir);
  nlohmann::json project;
  project["uniat_project"] = 1;
  project["description"] = description;
  project["angle_unit"] = "deg";
  if (rotation != models::RotationConvention::kOmegaPhiKappa) {
    project["rotation"] = models::ToString(rotation);
  }
  project["height_range"] = {block.height_min, block.height_max};
  if (!block.images.empty() && !block.images[0].chain.U().empty()) {
    // Object-system parameters are the block's: any image holds them.
    nlohmann::json list = nlohmann::json::array();
    const auto& U = block.images[0].chain.U();
    for (size_t i = 0; i < U.size(); ++i) {
      nlohmann::json params = nlohmann::json::object();
      const auto& info = U[i].model->params_info();
      for (size_t q = 0; q < info.size(); ++q) {
        params[info[q].name] = info[q].unit == "rad" ? U[i].params[q] / kDeg : U[i].params[q];
      }
      nlohmann::json stage = {{"model", U[i].model->name()}, {"params", params}};
      if (i < block.object_system_freedom.size()) {
        const adjust::ParamFreedom& freedom = block.object_system_freedom[i];
        if (!freedom.free.empty()) stage["free"] = freedom.free;
        if (!freedom.fixed.empty()) stage["fixed"] = freedom.fixed;
      }
      list.push_back(stage);
    }
    project["object_system"] = list.size() == 1 ? list[0] : list;
  }
  nlohmann::json cameras = nlohmann::json::array();
  for (size_t c = 0; c < block.cameras.size(); ++c) {
    nlohmann::json cam = CameraJson(block, static_cast<int>(c));
    for (const auto& o : block.observations) {
      if (block.images[o.image].camera == static_cast<int>(c)) {
        cam["sigma"] = {o.sigma[0], o.sigma[1]};
        break;
      }
    }
    cameras.push_back(cam);
  }
  project["cameras"] = cameras;
  // Images as a table, or inline when some carry free/fixed lists or have
  // parameters the table has no column for (a pushbroom's orbit and
  // attitude polynomials, ...).
  bool inline_images = false;
  for (const auto& image : block.images) {
    inline_images = inline_images || !image.freedom.free.empty() || !image.freedom.fixed.empty() ||
                    !FitsImageTable(image);
  }
  if (inline_images) {
    nlohmann::json images = nlohmann::json::array();
    for (const auto& image : block.images) images.push_back(ImageJson(image, block, true));
    project["images"] = images;
  } else {
    project["images"] = "images.txt";
  }
  project["points"] = "points.txt";
  project["observations"] = "observations.txt";

  std::ostringstream images, points, observations, control, gnss, priors;
  for (auto* s : {&images, &points, &observations, &control, &gnss, &priors}) *s << std::setprecision(12);
  const std::array<std::string, 3> angles = models::AngleNames(rotation);
  images << "# start values; angles in deg"
         << (rotation == models::RotationConvention::kOmegaPhiKappa
                 ? std::string()
                 : ", rotation " + models::ToString(rotation))
         << "\n# id camera X0 Y0 Z0 " << angles[0] << " " << angles[1] << " " << angles[2] << "\n";
  for (const auto& image : block.images) ImageRow(images, image, true, block, rotation);
  points << "# start values\n# id X Y Z\n";
  bool has_control = false;
  control << "# point X Y Z sigma_X sigma_Y sigma_Z [check]\n";
  for (const auto& p : block.points) {
    points << p.id << " " << p.Xbar[0] << " " << p.Xbar[1] << " " << p.Xbar[2] << "\n";
    if (p.kind == adjust::PointKind::kControl) {
      control << p.id << " " << p.reference[0] << " " << p.reference[1] << " " << p.reference[2] << " "
              << p.sigma[0] << " " << p.sigma[1] << " " << p.sigma[2] << "\n";
      has_control = true;
    } else if (p.kind == adjust::PointKind::kCheck) {
      const Eigen::Vector3d s = p.sigma.maxCoeff() > 0 ? p.sigma : Eigen::Vector3d::Constant(0.01);
      control << p.id << " " << p.reference[0] << " " << p.reference[1] << " " << p.reference[2] << " "
              << s[0] << " " << s[1] << " " << s[2] << " check\n";
      has_control = true;
    }
  }
  observations << "# image point x y sigma_x sigma_y\n";
  for (const auto& o : block.observations) {
    observations << block.images[o.image].id << " " << block.points[o.point].id << " " << o.xp[0] << " "
                 << o.xp[1] << " " << o.sigma[0] << " " << o.sigma[1] << "\n";
  }
  // Priors: a complete triple on an image's centre parameters (CentreParams)
  // as its centre in X̄ — a frame's X0 Y0 Z0 in gnss.txt, another model's
  // (a pushbroom's C0x C0y C0z) as three rows of priors.txt — and every
  // other prior as a row of priors.txt in the file's units (angles in deg).
  gnss << "# image X0 Y0 Z0 sigma_X sigma_Y sigma_Z\n";
  priors << "# image param value sigma   (angles in deg; a centre in the object system, sigma in m)\n";
  bool has_gnss = false, has_priors = false;
  std::vector<bool> written(block.param_priors.size(), false);
  for (size_t k = 0; k < block.param_priors.size(); ++k) {
    if (written[k]) continue;
    const adjust::ParamPrior& prior = block.param_priors[k];
    const adjust::Image& image = block.images[prior.image];
    const auto& F = image.chain.F();
    const int index = F.model->ParamIndex(prior.param);
    if (index < 0) {
      throw std::runtime_error("WriteProject: image " + image.id + " has no parameter '" + prior.param +
                               "' for a prior");
    }
    std::array<int, 3> centre;
    int axis = -1;
    if (CentreParams(*F.model, F.params, &centre)) {
      for (int a = 0; a < 3; ++a) axis = centre[a] == index ? a : axis;
    }
    if (axis < 0) {
      const auto& info = F.model->params_info()[index];
      const double to_file = info.unit == "rad" ? 1.0 / kDeg : 1.0;
      priors << image.id << " " << prior.param << " " << prior.value * to_file << " "
             << prior.sigma * to_file << "\n";
      has_priors = true;
      written[k] = true;
      continue;
    }
    // The triple: the image's priors on all three centre parameters.
    std::array<size_t, 3> member;
    member.fill(block.param_priors.size());
    for (size_t m = k; m < block.param_priors.size(); ++m) {
      const adjust::ParamPrior& q = block.param_priors[m];
      if (q.image != prior.image || written[m]) continue;
      for (int a = 0; a < 3; ++a) {
        if (q.param == F.model->params_info()[centre[a]].name && member[a] == block.param_priors.size()) {
          member[a] = m;
        }
      }
    }
    std::vector<double> values = F.params;
    for (int a = 0; a < 3; ++a) {
      if (member[a] == block.param_priors.size()) {
        throw std::runtime_error("WriteProject: image " + image.id + ": a prior on " + prior.param +
                                 " without one on " + F.model->params_info()[centre[a]].name +
                                 " (the files give a projection centre as a complete triple)");
      }
      values[centre[a]] = block.param_priors[member[a]].value;
      written[member[a]] = true;
    }
    Eigen::Vector3d x;
    F.model->ProjectionCentre(values.data(), &x, nullptr);
    const Eigen::Vector3d Xbar = adjust::ObjectCentre(image, x);  // as files give it
    if (!Xbar.allFinite() || !F.model->SetProjectionCentre(values.data(), Xbar)) {
      throw std::runtime_error("WriteProject: image " + image.id +
                               ": its centre prior has no place in the object system");
    }
    const bool frame_like = F.model->params_info()[centre[0]].name == "X0" &&
                            F.model->params_info()[centre[1]].name == "Y0" &&
                            F.model->params_info()[centre[2]].name == "Z0";
    if (frame_like) {
      gnss << image.id << " " << Xbar[0] << " " << Xbar[1] << " " << Xbar[2];
      for (int a = 0; a < 3; ++a) gnss << " " << block.param_priors[member[a]].sigma;
      gnss << "\n";
      has_gnss = true;
    } else {
      for (int a = 0; a < 3; ++a) {
        priors << image.id << " " << F.model->params_info()[centre[a]].name << " " << values[centre[a]]
               << " " << block.param_priors[member[a]].sigma << "\n";
      }
      has_priors = true;
    }
  }
  if (has_control) project["control"] = "control.txt";
  if (has_gnss) project["gnss"] = "gnss.txt";
  if (has_priors) project["priors"] = "priors.txt";
  if (!inline_images) WriteFileAtomically(Path(dir, "images.txt"), images.str());
  WriteFileAtomically(Path(dir, "points.txt"), points.str());
  WriteFileAtomically(Path(dir, "observations.txt"), observations.str());
  if (has_control) WriteFileAtomically(Path(dir, "control.txt"), control.str());
  if (has_gnss) WriteFileAtomically(Path(dir, "gnss.txt"), gnss.str());
  if (has_priors) WriteFileAtomically(Path(dir, "priors.txt"), priors.str());
  if (!block.distances.empty()) {
    std::ostringstream distances;
    distances << std::setprecision(17) << "# point1 point2 distance sigma   (object units)\n";
    for (const adjust::DistanceObservation& d : block.distances) {
      distances << block.points[d.point1].id << " " << block.points[d.point2].id << " "
                << d.distance << " " << d.sigma << "\n";
    }
    project["distances"] = "distances.txt";
    WriteFileAtomically(Path(dir, "distances.txt"), distances.str());
  }
  WriteFileAtomically(Path(dir, "project.json"), project.dump(2) + "\n");
}

void WriteTruth(const std::string& dir, const adjust::Block& truth) {
  MakeDir(dir);
  std::ostringstream images, points;
  images << std::setprecision(12) << "# true orientations; angles in deg\n# id X0 Y0 Z0 omega phi kappa\n";
  int without_row = 0;
  for (const auto& image : truth.images) {
    // A taking model without a centre and rotation of its own (RPC,
    // pushbroom) has no row: its parameters are in truth_images.json.
    if (!adjust::ObjectCentre(image).allFinite() || image.chain.F().model->ParamIndex("qw") < 0) {
      ++without_row;
      continue;
    }
    ImageRow(images, image, false, truth);
  }
  if (without_row > 0) {
    images << "# " << without_row
           << " image(s) whose taking model has no centre and rotation of its own (RPC, "
              "pushbroom): see truth_images.json\n";
  }
  points << std::setprecision(12) << "# true object points\n# id X Y Z kind\n";
  for (const auto& p : truth.points) {
    points << p.id << " " << p.Xbar[0] << " " << p.Xbar[1] << " " << p.Xbar[2] << " "
           << (p.kind == adjust::PointKind::kControl ? "control"
               : p.kind == adjust::PointKind::kCheck ? "check"
                                                     : "tie")
           << "\n";
  }
  nlohmann::json cameras = nlohmann::json::array();
  for (size_t c = 0; c < truth.cameras.size(); ++c) cameras.push_back(CameraJson(truth, static_cast<int>(c)));
  // Images the table cannot carry (FitsImageTable): all their parameters in
  // truth_images.json, as the project's inline images give them (centre in
  // X̄, angles in degrees).
  nlohmann::json inline_images = nlohmann::json::array();
  for (const auto& image : truth.images) {
    if (!FitsImageTable(image)) inline_images.push_back(ImageJson(image, truth, true));
  }
  if (!inline_images.empty()) {
    nlohmann::json doc = {{"angle_unit", "deg"}, {"images", inline_images}};
    WriteFileAtomically(Path(dir, "truth_images.json"), doc.dump(2) + "\n");
  }
  WriteFileAtomically(Path(dir, "truth_images.txt"), images.str());
  WriteFileAtomically(Path(dir, "truth_points.txt"), points.str());
  WriteFileAtomically(Path(dir, "truth_cameras.json"), cameras.dump(2) + "\n");
}

}  // namespace uniat::io
