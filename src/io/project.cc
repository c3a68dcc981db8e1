#include "io/project.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "io/json_document.h"
#include "io/model_data.h"
#include "io/read_error.h"
#include "io/rpc_file.h"
#include "io/text_table.h"
#include "universal/chain.h"
#include "models/rotation.h"
#include "models/rotation_convention.h"
#include "models/taking/rpc_model.h"

namespace uniat::io {
namespace {

using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

std::string Resolve(const std::string& project_path, const std::string& file) {
  const std::filesystem::path p(file);
  if (p.is_absolute()) return file;
  return (std::filesystem::path(project_path).parent_path() / p).string();
}

double Number(const JsonDocument& doc, const json& v, const std::string& ptr,
              const std::string& what) {
  if (!v.is_number()) doc.Fail(ptr, what + " must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) doc.Fail(ptr, what + " is not finite");
  return x;
}

std::string String(const JsonDocument& doc, const json& obj, const std::string& ptr,
                   const std::string& key) {
  if (!obj.contains(key)) doc.Fail(ptr, "missing \"" + key + "\"");
  if (!obj[key].is_string() || obj[key].get<std::string>().empty()) {
    doc.Fail(ptr + "/" + key, "\"" + key + "\" must be a non-empty string");
  }
  return obj[key].get<std::string>();
}

// Named parameter values as given in a file (already in code units).
using GivenParams = std::map<std::string, double>;

GivenParams ReadParams(const JsonDocument& doc, const json& obj, const std::string& ptr,
                       const models::Model& model, AngleUnit unit, bool allow_rotation) {
  GivenParams given;
  if (!obj.contains("params")) return given;
  const json& params = obj["params"];
  const std::string pptr = ptr + "/params";
  if (!params.is_object()) doc.Fail(pptr, "\"params\" must be an object of name: value");
  for (auto it = params.begin(); it != params.end(); ++it) {
    const std::string& name = it.key();
    const std::string vptr = pptr + "/" + name;
    const bool rotation = allow_rotation && (name == "omega" || name == "phi" || name == "kappa");
    const int index = model.ParamIndex(name);
    if (index < 0 && !rotation) {
      std::string names;
      for (const auto& p : model.params_info()) names += (names.empty() ? "" : " ") + p.name;
      if (allow_rotation) names += " omega phi kappa";
      doc.Fail(vptr, "model '" + model.name() + "' has no parameter '" + name +
                         "' (it has: " + names + ")");
    }
    double v = Number(doc, it.value(), vptr, "parameter '" + name + "'");
    if (rotation || model.params_info()[index].unit == "rad") v *= RadiansPer(unit);
    given[name] = v;
  }
  return given;
}

bool HasQuaternion(const models::Model& m) {
  return m.ParamIndex("qw") >= 0 && m.ParamIndex("qx") >= 0 && m.ParamIndex("qy") >= 0 &&
         m.ParamIndex("qz") >= 0;
}

// Defaults, then the given values; ω φ κ become the quaternion.
std::vector<double> ResolveParams(
    const JsonDocument& doc, const std::string& ptr, const models::Model& model,
    const GivenParams& given,
    models::RotationConvention convention = models::RotationConvention::kOmegaPhiKappa) {
  std::vector<double> values = model.DefaultParams();
  for (const auto& [name, v] : given) {
    const int index = model.ParamIndex(name);
    if (index >= 0) values[index] = v;
  }
  const int n_opk = static_cast<int>(given.count("omega") + given.count("phi") + given.count("kappa"));
  if (n_opk > 0) {
    if (n_opk != 3) doc.Fail(ptr, "give all of omega, phi, kappa (or none)");
    if (given.count("qw") || given.count("qx") || given.count("qy") || given.count("qz")) {
      doc.Fail(ptr, "give the rotation either as omega phi kappa or as qw qx qy qz, not both");
    }
    // The three angles in the project's convention (models/rotation_convention.h).
    const std::array<std::string, 3> names = models::AngleNames(convention);
    const double a[3] = {given.at(names[0]), given.at(names[1]), given.at(names[2])};
    double q[4];
    models::QuaternionFromAngles(convention, a, q);
    for (int i = 0; i < 4; ++i) values[model.ParamIndex(std::string("q") + "wxyz"[i])] = q[i];
  } else if (HasQuaternion(model)) {
    const double n = std::sqrt(values[model.ParamIndex("qw")] * values[model.ParamIndex("qw")] +
                               values[model.ParamIndex("qx")] * values[model.ParamIndex("qx")] +
                               values[model.ParamIndex("qy")] * values[model.ParamIndex("qy")] +
                               values[model.ParamIndex("qz")] * values[model.ParamIndex("qz")]);
    if (!(n > 0.0)) doc.Fail(ptr, "the quaternion qw qx qy qz must not be zero");
    for (const char* c : {"qw", "qx", "qy", "qz"}) values[model.ParamIndex(c)] /= n;
  }
  return values;
}

// Refuses keys a reader does not know (a typo would otherwise be ignored).
void CheckKeys(const JsonDocument& doc, const json& obj, const std::string& ptr,
               std::initializer_list<const char*> allowed, const std::string& what) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool known = false;
    for (const char* a : allowed) known = known || it.key() == a;
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      doc.Fail(ptr + "/" + it.key(), "unknown " + what + " key \"" + it.key() + "\" (known: " + list + ")");
    }
  }
}

// Whether points can fix a similarity datum (inner constraints): at least
// three, not all on one line (relative to their extent).
bool FixesASimilarity(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 3) return false;
  const Eigen::Vector3d& a = points[0];
  size_t far = 0;
  for (size_t i = 1; i < points.size(); ++i) {
    if ((points[i] - a).norm() > (points[far] - a).norm()) far = i;
  }
  const double length = (points[far] - a).norm();
  if (!(length > 0.0)) return false;
  const Eigen::Vector3d axis = (points[far] - a) / length;
  double off = 0.0;
  for (const Eigen::Vector3d& p : points) off = std::max(off, (p - a).cross(axis).norm());
  return off > 1e-6 * length;
}

std::vector<std::string> StringList(const JsonDocument& doc, const json& obj,
                                    const std::string& ptr, const std::string& key) {
  std::vector<std::string> out;
  if (!obj.contains(key)) return out;
  const json& list = obj[key];
  if (!list.is_array()) doc.Fail(ptr + "/" + key, "\"" + key + "\" must be a list of names");
  for (size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_string()) {
      doc.Fail(ptr + "/" + key + "/" + std::to_string(i), "\"" + key + "\" must list names");
    }
    out.push_back(list[i].get<std::string>());
  }
  return out;
}

// "free" and "fixed" name parameters of `models` (or "rotation").
adjust::ParamFreedom ReadFreedom(const JsonDocument& doc, const json& obj, const std::string& ptr,
                                 const std::vector<const models::Model*>& models) {
  adjust::ParamFreedom f;
  f.free = StringList(doc, obj, ptr, "free");
  f.fixed = StringList(doc, obj, ptr, "fixed");
  for (const char* key : {"free", "fixed"}) {
    const auto& names = std::string(key) == "free" ? f.free : f.fixed;
    for (size_t i = 0; i < names.size(); ++i) {
      bool known = names[i] == "rotation";
      for (const models::Model* m : models) known = known || m->ParamIndex(names[i]) >= 0;
      if (!known) {
        doc.Fail(ptr + "/" + key + "/" + std::to_string(i),
                 "\"" + std::string(key) + "\": no parameter named '" + names[i] + "'");
      }
    }
  }
  return f;
}

struct CameraSpec {
  adjust::Camera camera;
  std::shared_ptr<const models::TakingModel> F;
  GivenParams F_given;
  std::string ptr;
  std::vector<std::shared_ptr<const models::ImageCorrection>> G;
  std::vector<GivenParams> G_given;
  std::vector<std::string> G_ptr;
  Eigen::Vector2d sigma = Eigen::Vector2d::Ones();
  const json* object = nullptr;
};

CameraSpec ReadCamera(const JsonDocument& doc, const json& c, const std::string& ptr,
                      const models::ModelRegistry& registry, AngleUnit unit) {
  if (!c.is_object()) doc.Fail(ptr, "a camera must be an object");
  CheckKeys(doc, c, ptr, {"id", "description", "model", "unit", "extent", "params", "corrections", "sigma", "free", "fixed"}, "camera");
  CameraSpec spec;
  spec.ptr = ptr;
  spec.camera.id = String(doc, c, ptr, "id");
  const std::string model = c.contains("model") ? String(doc, c, ptr, "model") : "frame";
  spec.F = registry.MakeTakingModel(model);
  // A model whose images bring their own data (model_data.h): the camera
  // holds its description.
  if (!spec.F) spec.F = DataTakingModelDescription(model);
  if (!spec.F) doc.Fail(ptr + "/model", "unknown taking model '" + model + "'");
  spec.camera.unit = c.contains("unit") ? String(doc, c, ptr, "unit") : "px";
  if (spec.camera.unit != "px" && spec.camera.unit != "mm" && spec.camera.unit != "um") {
    doc.Fail(ptr + "/unit", "camera unit must be px, mm or um, not '" + spec.camera.unit + "'");
  }
  // The format; absent for problems from BAL or COLMAP without one, whose
  // tables then cover the observed points.
  spec.camera.has_extent = c.contains("extent");
  if (spec.camera.has_extent) {
    const json& e = c["extent"];
    if (!e.is_array() || e.size() != 4) {
      doc.Fail(ptr + "/extent", "\"extent\" must be [xmin, ymin, xmax, ymax]");
    }
    for (int i = 0; i < 4; ++i) {
      spec.camera.extent[i] = Number(doc, e[i], ptr + "/extent/" + std::to_string(i), "extent");
    }
    if (!(spec.camera.extent[2] > spec.camera.extent[0] &&
          spec.camera.extent[3] > spec.camera.extent[1])) {
      doc.Fail(ptr + "/extent", "\"extent\" must have xmax > xmin and ymax > ymin");
    }
  }
  spec.F_given = ReadParams(doc, c, ptr, *spec.F, unit, HasQuaternion(*spec.F));
  if (c.contains("corrections")) {
    const json& list = c["corrections"];
    if (!list.is_array()) doc.Fail(ptr + "/corrections", "\"corrections\" must be a list");
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string gptr = ptr + "/corrections/" + std::to_string(i);
      if (!list[i].is_object()) doc.Fail(gptr, "a correction must be an object");
      CheckKeys(doc, list[i], gptr, {"model", "params"}, "correction");
      const std::string name = String(doc, list[i], gptr, "model");
      auto G = registry.MakeCorrection(name);
      if (!G) doc.Fail(gptr + "/model", "unknown image correction '" + name + "'");
      spec.G_given.push_back(ReadParams(doc, list[i], gptr, *G, unit, false));
      spec.G.push_back(std::move(G));
      spec.G_ptr.push_back(gptr);
    }
  }
  if (c.contains("sigma")) {
    const json& sg = c["sigma"];
    if (!sg.is_array() || sg.size() != 2) doc.Fail(ptr + "/sigma", "\"sigma\" must be [σx, σy]");
    for (int i = 0; i < 2; ++i) {
      spec.sigma[i] = Number(doc, sg[i], ptr + "/sigma/" + std::to_string(i), "sigma");
      if (!(spec.sigma[i] > 0.0)) doc.Fail(ptr + "/sigma", "\"sigma\" must be positive");
    }
  }
  std::vector<const models::Model*> all = {spec.F.get()};
  for (const auto& g : spec.G) all.push_back(g.get());
  spec.camera.freedom = ReadFreedom(doc, c, ptr, all);
  return spec;
}

std::vector<models::Stage<models::ObjectTransform>> ReadObjectSystem(
    const JsonDocument& doc, const json& root, const models::ModelRegistry& registry,
    AngleUnit unit, std::vector<adjust::ParamFreedom>* freedom,
    std::vector<std::vector<bool>>* given_out, std::vector<std::string>* pointers,
    const std::string& key = "object_system") {
  std::vector<models::Stage<models::ObjectTransform>> U;
  if (!root.contains(key)) return U;
  json list = root[key];
  std::string base = "/" + key;
  const bool single = list.is_object();
  if (single) list = json::array({list});
  if (!list.is_array()) doc.Fail(base, "\"" + key + "\" must be a transform or a list of them");
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string ptr = single ? base : base + "/" + std::to_string(i);
    if (!list[i].is_object()) doc.Fail(ptr, "a transform must be an object");
    CheckKeys(doc, list[i], ptr, {"model", "params", "free", "fixed"}, "object_system");
    const std::string name = String(doc, list[i], ptr, "model");
    auto model = registry.MakeTransform(name);
    if (!model) doc.Fail(ptr + "/model", "unknown object transform '" + name + "'");
    const GivenParams given = ReadParams(doc, list[i], ptr, *model, unit, false);
    freedom->push_back(ReadFreedom(doc, list[i], ptr, {model.get()}));
    std::vector<bool> given_flags;
    for (const auto& info : model->params_info()) given_flags.push_back(given.count(info.name) > 0);
    given_out->push_back(std::move(given_flags));
    pointers->push_back(ptr);
    models::Stage<models::ObjectTransform> stage;
    stage.params = ResolveParams(doc, ptr, *model, given);
    stage.model = std::move(model);
    U.push_back(std::move(stage));
  }
  return U;
}

struct ImageSpec {
  std::string id;
  std::string camera;
  GivenParams given;
  std::string ptr;   // JSON pointer, for inline images
  std::string file;  // table file, for tabulated images
  int line = 0;
  adjust::ParamFreedom freedom;
  // "rpc_file": the resolved path, and the image format it implies in
  // (line, sample): the file's image size, else LINE_OFF ± LINE_SCALE,
  // SAMP_OFF ± SAMP_SCALE (the fitted domain).
  std::string rpc_file;
  Eigen::Vector4d rpc_extent = Eigen::Vector4d::Zero();
  // "model_data": the resolved path of the file a data model's image brings.
  std::string model_data;
};

bool IsRpcModel(const models::TakingModel& F) {
  return F.name() == "rpc" || F.name() == "rpc-affine";
}

// The 90 RPC numbers of an image's "rpc_file" as given parameters (the six
// bias terms stay with "params"), and the format the file implies.
void ReadImageRpc(const std::string& path, const models::TakingModel& F, ImageSpec* s) {
  const RpcFile rpc = ReadRpcFile(path);  // ReadError "file:line: ..." passes through
  const std::vector<double> values = RpcModelParams(rpc);
  for (int q = models::RpcKernel::kNumBiasParams; q < models::RpcKernel::kNumParams; ++q) {
    s->given[F.params_info()[q].name] = values[q];
  }
  s->rpc_file = path;
  if (rpc.image_rows > 0 && rpc.image_cols > 0) {
    s->rpc_extent = Eigen::Vector4d(0.0, 0.0, rpc.image_rows - 1.0, rpc.image_cols - 1.0);
  } else {
    const double ls = std::abs(rpc.line_scale), ss = std::abs(rpc.samp_scale);
    s->rpc_extent = Eigen::Vector4d(rpc.line_off - ls, rpc.samp_off - ss, rpc.line_off + ls,
                                    rpc.samp_off + ss);
  }
}

std::vector<ImageSpec> ReadImageSpecs(const JsonDocument& doc, const json& root,
                                      const std::map<std::string, CameraSpec>& cameras,
                                      AngleUnit unit, models::RotationConvention convention) {
  std::vector<ImageSpec> out;
  if (!root.contains("images")) doc.Fail("", "missing \"images\" (a list, or a table file)");
  const json& images = root["images"];
  if (images.is_string()) {
    const std::string file = Resolve(doc.path(), images.get<std::string>());
    for (const TableRow& row : ReadTable(file)) {
      const std::array<std::string, 3> angles = models::AngleNames(convention);
      if (row.fields.size() < 8) {
        throw ReadError(file, row.line, "expected 'id camera X0 Y0 Z0 " + angles[0] + " " +
                                            angles[1] + " " + angles[2] + "'");
      }
      ImageSpec s;
      s.id = row.fields[0];
      s.camera = row.fields[1];
      s.file = file;
      s.line = row.line;
      const std::string names[6] = {"X0", "Y0", "Z0", angles[0], angles[1], angles[2]};
      for (int k = 0; k < 6; ++k) {
        double v = ParseNumber(file, row, 2 + k, names[k]);
        if (k >= 3) v *= RadiansPer(unit);
        s.given[names[k]] = v;
      }
      if (!cameras.count(s.camera)) {
        throw ReadError(file, row.line, "image '" + s.id + "': unknown camera '" + s.camera + "'");
      }
      out.push_back(s);
    }
    return out;
  }
  if (!images.is_array()) doc.Fail("/images", "\"images\" must be a list or a table file name");
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string ptr = "/images/" + std::to_string(i);
    const json& im = images[i];
    if (!im.is_object()) doc.Fail(ptr, "an image must be an object");
    CheckKeys(doc, im, ptr, {"id", "camera", "params", "free", "fixed", "rpc_file", "model_data"},
              "image");
    ImageSpec s;
    s.id = String(doc, im, ptr, "id");
    s.camera = String(doc, im, ptr, "camera");
    s.ptr = ptr;
    auto cam = cameras.find(s.camera);
    if (cam == cameras.end()) {
      doc.Fail(ptr + "/camera", "image '" + s.id + "': unknown camera '" + s.camera + "'");
    }
    // An RPC image: its 96 parameters are the file's 90 RPC numbers and the
    // six bias terms (defaults, or the camera's and image's "params").
    if (im.contains("rpc_file")) {
      const std::string rptr = ptr + "/rpc_file";
      if (!IsRpcModel(*cam->second.F)) {
        doc.Fail(rptr, "image '" + s.id + "': rpc_file needs an rpc or rpc-affine camera");
      }
      if (!im["rpc_file"].is_string() || im["rpc_file"].get<std::string>().empty()) {
        doc.Fail(rptr, "\"rpc_file\" must name an RPC file");
      }
      const std::string path = Resolve(doc.path(), im["rpc_file"].get<std::string>());
      if (!std::filesystem::is_regular_file(path)) {
        doc.Fail(rptr, "image '" + s.id + "': cannot open the RPC file '" + path + "'");
      }
      ReadImageRpc(path, *cam->second.F, &s);
    }
    // A data model's image: its metadata file (read once the object system
    // is final, for the model's object frame).
    if (im.contains("model_data")) {
      const std::string mptr = ptr + "/model_data";
      if (!IsDataTakingModel(cam->second.F->name())) {
        doc.Fail(mptr, "image '" + s.id + "': \"model_data\" needs a camera whose model takes "
                       "it (pushbroom-ephemeris), not '" + cam->second.F->name() + "'");
      }
      if (!im["model_data"].is_string() || im["model_data"].get<std::string>().empty()) {
        doc.Fail(mptr, "\"model_data\" must name the image's metadata file");
      }
      s.model_data = Resolve(doc.path(), im["model_data"].get<std::string>());
      if (!std::filesystem::is_regular_file(s.model_data)) {
        doc.Fail(mptr, "image '" + s.id + "': cannot open the model data file '" + s.model_data +
                           "'");
      }
    }
    for (const auto& [name, v] :
         ReadParams(doc, im, ptr, *cam->second.F, unit, HasQuaternion(*cam->second.F))) {
      s.given[name] = v;  // "params" override the file
    }
    s.freedom = ReadFreedom(doc, im, ptr, {cam->second.F.get()});
    out.push_back(s);
  }
  return out;
}

}  // namespace

bool CentreParams(const models::TakingModel& F, const std::vector<double>& params,
                  std::array<int, 3>* index) {
  // A data model's centre comes from its data: its position parameters are
  // corrections (pushbroom-ephemeris: dX dY dZ), not a centre in X̄.
  if (IsDataTakingModel(F.name())) return false;
  Eigen::Vector3d eye;
  models::ParamJacobian<3> eye_p;
  if (!F.ProjectionCentre(params.data(), &eye, &eye_p)) return false;
  std::vector<double> moved = params;
  if (!F.SetProjectionCentre(moved.data(), eye + Eigen::Vector3d(1.0, 2.0, 3.0))) return false;
  index->fill(-1);
  for (int p = 0; p < static_cast<int>(params.size()); ++p) {
    if (moved[p] == params[p]) continue;
    int axis = -1;
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(a);
      if (p < eye_p.cols() && eye_p.col(p) == e) axis = a;
    }
    if (axis < 0 || (*index)[axis] >= 0) return false;  // not a coordinate of the centre
    (*index)[axis] = p;
  }
  return (*index)[0] >= 0 && (*index)[1] >= 0 && (*index)[2] >= 0;
}

double RadiansPer(AngleUnit unit) {
  switch (unit) {
    case AngleUnit::kRad:
      return 1.0;
    case AngleUnit::kDeg:
      return kPi / 180.0;
    case AngleUnit::kGon:
      return kPi / 200.0;
  }
  return 1.0;
}

bool ParseAngleUnit(const std::string& text, AngleUnit* unit) {
  if (text == "rad") {
    *unit = AngleUnit::kRad;
  } else if (text == "deg") {
    *unit = AngleUnit::kDeg;
  } else if (text == "gon") {
    *unit = AngleUnit::kGon;
  } else {
    return false;
  }
  return true;
}

namespace {

// The distance table `point1 point2 distance sigma` (object units).
void ReadDistances(const std::string& file, const std::map<std::string, int>& point_index,
                   adjust::Block* block) {
  std::set<std::pair<int, int>> seen;
  block->distance_file = file;
  for (const TableRow& row : ReadTable(file)) {
    if (row.fields.size() != 4) {
      throw ReadError(file, row.line, "expected 'point1 point2 distance sigma'");
    }
    adjust::DistanceObservation d;
    d.line = row.line;
    for (int k = 0; k < 2; ++k) {
      auto it = point_index.find(row.fields[k]);
      if (it == point_index.end()) {
        throw ReadError(file, row.line, "unknown point '" + row.fields[k] + "'");
      }
      (k == 0 ? d.point1 : d.point2) = it->second;
    }
    if (d.point1 == d.point2) throw ReadError(file, row.line, "a distance needs two points");
    if (!seen.insert(std::minmax(d.point1, d.point2)).second) {
      throw ReadError(file, row.line, "duplicate distance " + row.fields[0] + " " + row.fields[1]);
    }
    d.distance = ParseNumber(file, row, 2, "distance");
    d.sigma = ParseNumber(file, row, 3, "sigma");
    if (!(d.distance > 0.0)) throw ReadError(file, row.line, "'distance' must be > 0");
    if (!(d.sigma > 0.0)) throw ReadError(file, row.line, "'sigma' must be > 0");
    block->distances.push_back(d);
  }
}

Project ProjectFromDocument(const JsonDocument& doc, const models::ModelRegistry& registry) {
  const std::string& path = doc.path();
  Project project;
  project.path = path;
  const json& root = doc.root();
  if (!root.is_object()) doc.Fail("", "a project must be a JSON object");
  if (!root.contains("uniat_project")) {
    doc.Fail("", "missing \"uniat_project\": 1 (is this a uniat project file?)");
  }
  if (!root["uniat_project"].is_number_integer() || root["uniat_project"].get<int64_t>() != 1) {
    doc.Fail("/uniat_project", "unsupported project version (this uniat reads version 1)");
  }
  CheckKeys(doc, root, "",
            {"uniat_project", "description", "angle_unit", "object_system",
             "reference_object_system", "height_range", "segments",
             "cameras", "images", "points", "observations", "control", "gnss", "priors", "attitude",
             "distances", "rotation", "adjustment"},
            "project");
  if (!root.contains("angle_unit")) doc.Fail("", "missing \"angle_unit\" (deg, gon or rad)");
  if (!root["angle_unit"].is_string() ||
      !ParseAngleUnit(root["angle_unit"].get<std::string>(), &project.angle_unit)) {
    doc.Fail("/angle_unit", "\"angle_unit\" must be deg, gon or rad");
  }
  const AngleUnit unit = project.angle_unit;
  if (root.contains("rotation") &&
      !(root["rotation"].is_string() &&
        models::ParseRotationConvention(root["rotation"].get<std::string>(), &project.rotation))) {
    doc.Fail("/rotation", "\"rotation\" must be omega-phi-kappa, phi-omega-kappa or kappa-phi-omega");
  }
  adjust::Block& block = project.block;

  std::vector<std::vector<bool>> U_given;
  std::vector<std::string> U_pointers;
  auto U = ReadObjectSystem(doc, root, registry, unit, &block.object_system_freedom, &U_given,
                            &U_pointers);
  // A reference object system (optional): the map grid the coordinates are
  // in, for U's defaults (the latitude) and the report's comparison.
  if (root.contains("reference_object_system")) {
    std::vector<adjust::ParamFreedom> ignored_freedom;
    std::vector<std::vector<bool>> ignored_given;
    std::vector<std::string> ref_pointers;
    project.reference_object_system =
        ReadObjectSystem(doc, root, registry, unit, &ignored_freedom, &ignored_given, &ref_pointers,
                         "reference_object_system");
    for (const auto& stage : project.reference_object_system) {
      std::string why;
      if (stage.model->uses_eye()) {
        doc.Fail("/reference_object_system",
                 "a reference object system must not depend on the viewpoint ('" +
                     stage.model->name() + "')");
      }
      if (!stage.model->CheckParams(stage.params.data(), &why)) {
        doc.Fail("/reference_object_system", why);
      }
    }
  }
  std::string point_file;
  std::vector<int> point_lines;
  if (root.contains("points")) {
    const json& pts = root["points"];
    if (!pts.is_string()) doc.Fail("/points", "\"points\" must name a table file 'id X Y Z'");
    point_file = Resolve(path, pts.get<std::string>());
    block.points = ReadPointTable(point_file, &point_lines);
  }
  if (!root.contains("cameras") || !root["cameras"].is_array() || root["cameras"].empty()) {
    doc.Fail(root.contains("cameras") ? "/cameras" : "", "\"cameras\" must be a non-empty list");
  }
  std::map<std::string, CameraSpec> cameras;
  for (size_t i = 0; i < root["cameras"].size(); ++i) {
    const std::string ptr = "/cameras/" + std::to_string(i);
    CameraSpec spec = ReadCamera(doc, root["cameras"][i], ptr, registry, unit);
    if (cameras.count(spec.camera.id)) {
      doc.Fail(ptr + "/id", "duplicate camera id '" + spec.camera.id + "'");
    }
    block.cameras.push_back(spec.camera);
    cameras.emplace(spec.camera.id, std::move(spec));
  }

  // Block-dependent defaults of U (a tangent point at the block centre, a
  // radius at its latitude, a refraction constant for its flying height).
  const std::vector<ImageSpec> image_specs =
      ReadImageSpecs(doc, root, cameras, unit, project.rotation);
  // RPC cameras: px only; an extent not given is the union of its images'
  // RPC formats (each image's from its file).
  for (auto& [id, spec] : cameras) {
    if (!IsRpcModel(*spec.F)) continue;
    if (spec.camera.unit != "px") {
      doc.Fail(spec.ptr + "/unit", "an " + spec.F->name() + " camera measures in px, not '" +
                                       spec.camera.unit + "'");
    }
    if (spec.camera.has_extent) continue;
    bool any = false;
    Eigen::Vector4d e = Eigen::Vector4d::Zero();
    for (const ImageSpec& s : image_specs) {
      if (s.camera != id || s.rpc_file.empty()) continue;
      if (!any) {
        e = s.rpc_extent;
      } else {
        e.head<2>() = e.head<2>().cwiseMin(s.rpc_extent.head<2>());
        e.tail<2>() = e.tail<2>().cwiseMax(s.rpc_extent.tail<2>());
      }
      any = true;
    }
    if (!any || !(e[2] > e[0] && e[3] > e[1])) continue;
    spec.camera.has_extent = true;
    spec.camera.extent = e;
    block.cameras[block.FindCamera(id)] = spec.camera;
  }
  for (const ImageSpec& s : image_specs) {
    if (!s.rpc_file.empty()) project.input_files.push_back(s.rpc_file);
    if (!s.model_data.empty()) project.input_files.push_back(s.model_data);
  }
  models::BlockSummary summary;
  if (!block.points.empty()) {
    Eigen::Vector3d lo = block.points[0].Xbar, hi = lo;
    for (const auto& p : block.points) {
      lo = lo.cwiseMin(p.Xbar);
      hi = hi.cwiseMax(p.Xbar);
    }
    summary.Xbar_centre = 0.5 * (lo + hi);
    double sum = 0.0;
    int n = 0;
    for (const ImageSpec& s : image_specs) {
      auto z = s.given.find("Z0");
      if (z != s.given.end()) {
        sum += z->second;
        ++n;
      }
    }
    if (n > 0) summary.mean_centre_height = sum / n;
    double lon, h;
    if (!project.reference_object_system.empty()) {
      const auto& ref = project.reference_object_system[0];
      ref.model->ToGeodetic(ref.params.data(), summary.Xbar_centre, &summary.latitude_rad, &lon, &h);
    }
    for (size_t i = 0; i < U.size(); ++i) {
      U[i].model->SetBlockDefaults(summary, U_given[i], U[i].params.data());
    }
  }
  for (size_t i = 0; i < U.size(); ++i) {
    std::string why;
    if (!U[i].model->CheckParams(U[i].params.data(), &why)) doc.Fail(U_pointers[i], why);
    // The viewpoint handed to every stage is F's centre in the final x: a
    // viewpoint-dependent stage (two-media, curvature-refraction) must come
    // after every stage that moves points.
    if (!U[i].model->uses_eye()) continue;
    for (size_t j = i + 1; j < U.size(); ++j) {
      if (!U[j].model->uses_eye() && U[j].model->name() != "identity") {
        doc.Fail(U_pointers[j], "'" + U[i].model->name() + "' depends on the viewpoint and must "
                                "be the last transform of the object system (after '" +
                                    U[j].model->name() + "')");
      }
    }
  }
  const bool centres_cartesian = models::CentresAreCartesian(U);
  // Every point must lie where the object system is defined and regular
  // (not on a cylinder's axis, inside a map projection's domain).
  for (size_t i = 0; i < block.points.size() && !centres_cartesian; ++i) {
    Eigen::Vector3d v = block.points[i].Xbar;
    for (const auto& stage : U) {
      if (stage.model->uses_eye()) continue;
      models::TransformDerivatives d;
      std::string why = stage.model->name() + ": the transform is undefined there";
      if (!stage.model->Evaluate(stage.params.data(), nullptr, v, models::Order::kFirst, &d)) {
        throw ReadError(point_file, point_lines[i], "point '" + block.points[i].id + "': " + why);
      }
      // Scale-free (Hadamard's ratio): the object axes need not share a
      // unit (degrees and metres).
      const double volume = d.U_X.col(0).norm() * d.U_X.col(1).norm() * d.U_X.col(2).norm();
      if (!(std::abs(d.U_X.determinant()) > 1e-9 * volume)) {
        throw ReadError(point_file, point_lines[i],
                        "point '" + block.points[i].id + "': the object system '" +
                            stage.model->name() +
                            "' is singular there (its Jacobian has no inverse; a cylinder's "
                            "axis)");
      }
      v = d.x;
    }
  }


  struct ImageSource {
    std::string ptr, file;
    int line = 0;
  };
  std::vector<ImageSource> image_sources;
  std::set<std::string> image_ids;
  for (const ImageSpec& s : image_specs) {
    image_sources.push_back({s.ptr, s.file, s.line});
    auto fail = [&](const std::string& message) {
      if (!s.file.empty()) throw ReadError(s.file, s.line, message);
      doc.Fail(s.ptr, message);
    };
    if (!image_ids.insert(s.id).second) fail("duplicate image id '" + s.id + "'");
    const CameraSpec& cam = cameras.at(s.camera);
    if (IsRpcModel(*cam.F) && s.rpc_file.empty()) {
      // Without a file every RPC number must be given (a table image has none).
      for (int q = models::RpcKernel::kNumBiasParams; q < models::RpcKernel::kNumParams; ++q) {
        const std::string& name = cam.F->params_info()[q].name;
        if (!s.given.count(name) && !cam.F_given.count(name)) {
          fail("image '" + s.id + "': an " + cam.F->name() +
               " camera's image needs \"rpc_file\" (or all 90 RPC numbers in \"params\"; "
               "missing " + name + ")");
        }
      }
    }
    // The image's own rotation (either form) replaces a camera-level one
    // entirely; both forms at one level are refused by ResolveParams.
    const char* kRotationNames[7] = {"omega", "phi", "kappa", "qw", "qx", "qy", "qz"};
    bool image_rotation = false;
    for (const char* n : kRotationNames) image_rotation = image_rotation || s.given.count(n);
    GivenParams F_given = cam.F_given;
    if (image_rotation) {
      for (const char* n : kRotationNames) F_given.erase(n);
    }
    for (const auto& [name, v] : s.given) F_given[name] = v;
    models::Stage<models::TakingModel> F;
    F.model = cam.F;
    const bool data_model = IsDataTakingModel(cam.F->name());
    if (data_model) {
      if (s.model_data.empty()) {
        fail("image '" + s.id + "': a " + cam.F->name() + " camera's image needs \"model_data\" "
             "(its metadata file; inline images only)");
      }
      std::string why;
      F.model = ReadDataTakingModel(cam.F->name(), s.model_data, U, block.object_system_freedom,
                                    &why);  // ReadError "file:line: ..." passes through
      if (!F.model) fail("image '" + s.id + "': " + why);
    }
    F.params = ResolveParams(doc, s.ptr.empty() ? cam.ptr : s.ptr, *cam.F, F_given, project.rotation);
    if (IsRpcModel(*cam.F) && s.rpc_file.empty()) {
      // RPC numbers given in "params" get the physical checks of an RPC file.
      for (int k = 0; k < 10; ++k) {
        const int q = models::RpcKernel::kLineOff + k;
        const std::string& name = cam.F->params_info()[q].name;
        std::string why;
        if (!CheckRpcScalar(k, F.params[q], &why)) {
          doc.Fail((s.given.count(name) ? s.ptr : cam.ptr) + "/params/" + name,
                   "image '" + s.id + "': " + name + " " + why);
        }
      }
    }
    std::vector<models::Stage<models::ImageCorrection>> G;
    for (size_t g = 0; g < cam.G.size(); ++g) {
      GivenParams given = cam.G_given[g];
      for (const auto& info : cam.G[g]->params_info()) {
        const int fi = cam.F->ParamIndex(info.name);
        if (fi >= 0 && !given.count(info.name)) given[info.name] = F.params[fi];
      }
      models::Stage<models::ImageCorrection> stage;
      stage.model = cam.G[g];
      stage.params = ResolveParams(doc, cam.G_ptr[g], *cam.G[g], given);
      G.push_back(std::move(stage));
    }
    // The centre is given in X̄, like the points: F holds it in x (a data
    // model's comes from its data).
    Eigen::Vector3d centre, centre_x;
    if (!centres_cartesian && !data_model &&
        F.model->ProjectionCentre(F.params.data(), &centre, nullptr)) {
      if (!models::CentreToCartesian(U, centre, &centre_x) ||
          !F.model->SetProjectionCentre(F.params.data(), centre_x)) {
        fail("image '" + s.id + "': its projection centre cannot be brought into the cartesian "
             "system of the object transforms");
      }
    }
    adjust::Image image;
    image.freedom = s.freedom;
    if (IsRpcModel(*cam.F)) {
      // The bias terms are image-scope: a camera's "free"/"fixed" naming them
      // applies to each of its images (unless the image's own lists name them),
      // so that one list turns the bias model on or off for all of them.
      auto listed = [&](const std::string& n) {
        for (const auto* l : {&s.freedom.free, &s.freedom.fixed}) {
          if (std::find(l->begin(), l->end(), n) != l->end()) return true;
        }
        return false;
      };
      for (const std::string& n : cam.camera.freedom.free) {
        if (!listed(n)) image.freedom.free.push_back(n);
      }
      for (const std::string& n : cam.camera.freedom.fixed) {
        if (!listed(n)) image.freedom.fixed.push_back(n);
      }
    }
    image.id = s.id;
    image.camera = block.FindCamera(s.camera);
    image.chain = models::ImageChain(U, F, G);
    std::string error;
    if (!image.chain.Check(&error)) fail("image '" + s.id + "': " + error);
    for (const auto& stage : U) {
      if (stage.model->uses_eye() &&
          !stage.model->CheckEye(stage.params.data(), image.chain.eye(), &error)) {
        fail("image '" + s.id + "': " + error);
      }
    }
    block.images.push_back(std::move(image));
  }
  if (block.images.empty()) doc.Fail("/images", "the project has no images");

  if (root.contains("height_range")) {
    const json& h = root["height_range"];
    if (!h.is_array() || h.size() != 2) {
      doc.Fail("/height_range", "\"height_range\" must be [min, max] (object units)");
    }
    block.height_min = Number(doc, h[0], "/height_range/0", "height_range");
    block.height_max = Number(doc, h[1], "/height_range/1", "height_range");
    if (!(block.height_max >= block.height_min)) {
      doc.Fail("/height_range", "\"height_range\" must have max >= min");
    }
  } else if (!block.points.empty()) {
    block.height_min = block.height_max = block.points[0].Xbar[2];
    for (const auto& p : block.points) {
      block.height_min = std::min(block.height_min, p.Xbar[2]);
      block.height_max = std::max(block.height_max, p.Xbar[2]);
    }
  } else {
    doc.Fail("", "missing \"height_range\" [min, max] (and no points to take it from)");
  }

  block.table_options.tolerance = 0.0;  // the camera unit's default
  if (root.contains("segments")) {
    const json& s = root["segments"];
    if (!s.is_object()) doc.Fail("/segments", "\"segments\" must be an object");
    for (auto it = s.begin(); it != s.end(); ++it) {
      const std::string ptr = "/segments/" + it.key();
      if (it.key() == "tolerance") {
        block.table_options.tolerance = Number(doc, it.value(), ptr, "tolerance");
        if (!(block.table_options.tolerance > 0.0)) doc.Fail(ptr, "tolerance must be > 0");
      } else if (it.key() == "max_segments") {
        if (!it.value().is_number_integer() || it.value().get<int64_t>() < 1 ||
            it.value().get<int64_t>() > 1000000) {
          doc.Fail(ptr, "max_segments must be an integer in [1, 1000000]");
        }
        block.table_options.max_segments = it.value().get<int>();
      } else if (it.key() == "verify_scale") {
        block.table_options.verify_scale = Number(doc, it.value(), ptr, "verify_scale");
        if (!(block.table_options.verify_scale >= 1.0 && block.table_options.verify_scale <= 4.0)) {
          doc.Fail(ptr, "verify_scale must lie in [1, 4]");
        }
      } else if (it.key() == "evaluation") {
        if (!it.value().is_string() ||
            !models::ParseEvaluationMode(it.value().get<std::string>(), &block.evaluation_mode)) {
          doc.Fail(ptr, "evaluation must be \"auto\", \"table\" or \"direct\"");
        }
      } else {
        doc.Fail(ptr, "unknown segments setting '" + it.key() +
                          "' (tolerance, max_segments, verify_scale, evaluation)");
      }
    }
  }

  // --- adjustment inputs -------------------------------------------------
  std::map<std::string, int> point_index;
  for (int i = 0; i < static_cast<int>(block.points.size()); ++i) point_index[block.points[i].id] = i;
  std::map<std::string, int> image_index;
  for (int j = 0; j < static_cast<int>(block.images.size()); ++j) image_index[block.images[j].id] = j;
  auto table_path = [&](const std::string& key) -> std::string {
    if (!root.contains(key)) return "";
    if (!root[key].is_string()) doc.Fail("/" + key, "\"" + key + "\" must name a table file");
    project.input_files.push_back(Resolve(path, root[key].get<std::string>()));
    return project.input_files.back();
  };
  project.input_files.push_back(path);
  for (const char* key : {"images", "points"}) {
    if (root.contains(key) && root[key].is_string()) {
      project.input_files.push_back(Resolve(path, root[key].get<std::string>()));
    }
  }
  auto positive = [](const std::string& file, const TableRow& row, int field, const std::string& name) {
    const double v = ParseNumber(file, row, field, name);
    if (!(v > 0.0)) throw ReadError(file, row.line, "'" + name + "' must be > 0, got " + row.fields[field]);
    return v;
  };
  auto nonnegative = [](const std::string& file, const TableRow& row, int field,
                        const std::string& name) {
    const double v = ParseNumber(file, row, field, name);
    if (!(v >= 0.0)) {
      throw ReadError(file, row.line, "'" + name + "' must be >= 0 (0 fixes the coordinate), got " +
                                          row.fields[field]);
    }
    return v;
  };
  auto find_image = [&](const std::string& file, const TableRow& row) {
    auto it = image_index.find(row.fields[0]);
    if (it == image_index.end()) throw ReadError(file, row.line, "unknown image '" + row.fields[0] + "'");
    return it->second;
  };

  if (const std::string file = table_path("control"); !file.empty()) {
    std::set<std::string> seen;
    for (const TableRow& row : ReadTable(file)) {
      if (row.fields.size() < 7 || row.fields.size() > 8) {
        throw ReadError(file, row.line, "expected 'point X Y Z sigmaX sigmaY sigmaZ [check]'");
      }
      const std::string& id = row.fields[0];
      if (!seen.insert(id).second) throw ReadError(file, row.line, "duplicate control point '" + id + "'");
      const Eigen::Vector3d X(ParseNumber(file, row, 1, "X"), ParseNumber(file, row, 2, "Y"),
                              ParseNumber(file, row, 3, "Z"));
      // σ = 0 fixes that coordinate (a constant of the adjustment).
      const Eigen::Vector3d sigma(nonnegative(file, row, 4, "sigmaX"),
                                  nonnegative(file, row, 5, "sigmaY"),
                                  nonnegative(file, row, 6, "sigmaZ"));
      bool check = false;
      if (row.fields.size() == 8) {
        if (row.fields[7] != "check") {
          throw ReadError(file, row.line, "the 8th column may only be 'check', not '" + row.fields[7] + "'");
        }
        check = true;
      }
      auto it = point_index.find(id);
      if (it == point_index.end()) {
        adjust::ObjectPoint p;
        p.id = id;
        p.Xbar = X;
        it = point_index.emplace(id, static_cast<int>(block.points.size())).first;
        block.points.push_back(p);
      }
      adjust::ObjectPoint& p = block.points[it->second];
      p.kind = check ? adjust::PointKind::kCheck : adjust::PointKind::kControl;
      p.reference = X;
      p.sigma = sigma;
    }
  }

  if (const std::string file = table_path("observations"); !file.empty()) {
    std::set<std::pair<int, int>> seen;
    block.observation_file = file;
    for (const TableRow& row : ReadTable(file)) {
      if (row.fields.size() != 4 && row.fields.size() != 6) {
        throw ReadError(file, row.line, "expected 'image point x y [sigma_x sigma_y]'");
      }
      adjust::Observation o;
      o.line = row.line;
      o.image = find_image(file, row);
      auto pt = point_index.find(row.fields[1]);
      if (pt == point_index.end()) {
        throw ReadError(file, row.line, "unknown point '" + row.fields[1] +
                                            "' (give its start values in the points table)");
      }
      o.point = pt->second;
      if (!seen.insert({o.image, o.point}).second) {
        throw ReadError(file, row.line, "point '" + row.fields[1] + "' observed twice in image '" +
                                            row.fields[0] + "'");
      }
      o.xp = Eigen::Vector2d(ParseNumber(file, row, 2, "x"), ParseNumber(file, row, 3, "y"));
      const adjust::Image& image = block.images[o.image];
      o.sigma = cameras.at(block.cameras[image.camera].id).sigma;
      if (row.fields.size() == 6) {
        o.sigma = Eigen::Vector2d(positive(file, row, 4, "sigma_x"), positive(file, row, 5, "sigma_y"));
      }
      block.observations.push_back(o);
    }
  }

  if (const std::string file = table_path("distances"); !file.empty()) {
    ReadDistances(file, point_index, &block);
  }

  // Priors on F's parameters (block.param_priors) from the gnss and priors
  // tables, each with the row it came from (checked against the freedom
  // once the "adjustment" settings are read: fixed_images fixes more).
  struct PriorSource {
    std::string file;
    int line = 0;
    bool from_priors_table = false;  // (else a GNSS row: one line, three priors)
  };
  std::vector<PriorSource> prior_sources;  // parallel to block.param_priors
  // A centre given in X̄ becomes priors on F's centre in x through the start
  // values of U: a viewpoint-free U that is itself adjusted would move x
  // under it. Refused rather than silently biased.
  auto refuse_adjusted_U = [&](const std::string& key, const std::string& what) {
    for (size_t i = 0; i < U.size() && !centres_cartesian; ++i) {
      if (U[i].model->uses_eye() || i >= block.object_system_freedom.size()) continue;
      for (const auto& info : U[i].model->params_info()) {
        if (block.object_system_freedom[i].IsFree(info.name, info.adjustable)) {
          doc.Fail("/" + key, what + " cannot be combined with the adjusted object-system "
                            "parameter '" + info.name + "' of '" + U[i].model->name() +
                            "' (the priors are given in the object system): fix it");
        }
      }
    }
  };
  // Priors on the centre parameters of image j (CentreParams) for the
  // centre Xbar given in X̄ (like the images' centres), σ in m along the
  // axes of x: block.param_priors[at .. at + 2] (appended at the end).
  auto put_centre_priors = [&](const std::string& file, const std::array<int, 3>& lines, int j,
                               const std::string& id, const Eigen::Vector3d& Xbar,
                               const Eigen::Vector3d& sigma, bool from_priors_table, size_t at) {
    const int line = lines[0];
    const models::Stage<models::TakingModel>& F = block.images[j].chain.F();
    std::array<int, 3> index;
    if (!CentreParams(*F.model, F.params, &index)) {
      throw ReadError(file, line, "image '" + id + "': its taking model '" + F.model->name() +
                                      "' has no projection centre for a prior");
    }
    Eigen::Vector3d x = Xbar;
    std::vector<double> values = F.params;
    if ((!centres_cartesian && !models::CentreToCartesian(U, Xbar, &x)) ||
        !F.model->SetProjectionCentre(values.data(), x)) {
      throw ReadError(file, line, "image '" + id + "': the prior's centre is outside the object system");
    }
    for (int a = 0; a < 3; ++a) {
      const adjust::ParamPrior prior = {j, F.model->params_info()[index[a]].name, values[index[a]],
                                        sigma[a]};
      const PriorSource source = {file, lines[a], from_priors_table};
      if (at + a < block.param_priors.size()) {
        block.param_priors[at + a] = prior;
        prior_sources[at + a] = source;
      } else {
        block.param_priors.push_back(prior);
        prior_sources.push_back(source);
      }
    }
  };

  std::map<int, int> gnss_line;  // image -> its GNSS row
  std::string gnss_file;
  if (const std::string file = table_path("gnss"); !file.empty()) {
    refuse_adjusted_U("gnss", "GNSS priors");
    gnss_file = file;
    for (const TableRow& row : ReadTable(file)) {
      if (row.fields.size() != 7) throw ReadError(file, row.line, "expected 'image X0 Y0 Z0 sigmaX sigmaY sigmaZ'");
      const int j = find_image(file, row);
      if (!gnss_line.emplace(j, row.line).second) {
        throw ReadError(file, row.line, "duplicate GNSS prior for image '" + row.fields[0] + "'");
      }
      const char* names[3] = {"X0", "Y0", "Z0"};
      Eigen::Vector3d value, sigma;
      for (int a = 0; a < 3; ++a) value[a] = ParseNumber(file, row, 1 + a, names[a]);
      for (int a = 0; a < 3; ++a) sigma[a] = positive(file, row, 4 + a, std::string("sigma") + "XYZ"[a]);
      put_centre_priors(file, {row.line, row.line, row.line}, j, row.fields[0], value, sigma, false,
                        block.param_priors.size());
    }
  }

  if (const std::string file = table_path("priors"); !file.empty()) {
    // One row per parameter; the centre parameters of an image come as a
    // complete triple (a centre in X̄), converted together once all rows are
    // read, and take the place of the triple's first row.
    struct CentreRows {
      Eigen::Vector3d value = Eigen::Vector3d::Zero(), sigma = Eigen::Vector3d::Zero();
      std::array<int, 3> line = {0, 0, 0};
      int first_line = 0;
      size_t at = 0;  // where in block.param_priors
    };
    std::map<int, CentreRows> centres;
    std::vector<int> centre_order;  // images in the order of their first centre row
    std::map<std::pair<std::string, std::string>, int> seen;  // (owner, param) -> line
    for (const TableRow& row : ReadTable(file)) {
      if (row.fields.size() != 4) throw ReadError(file, row.line, "expected 'image param value sigma'");
      const int j = find_image(file, row);
      const std::string& id = row.fields[0];
      const std::string& name = row.fields[1];
      const models::Stage<models::TakingModel>& F = block.images[j].chain.F();
      const models::TakingModel& model = *F.model;
      const int index = model.ParamIndex(name);
      const bool quaternion = name == "qw" || name == "qx" || name == "qy" || name == "qz";
      if ((HasQuaternion(model) && (quaternion || name == "omega" || name == "phi" || name == "kappa"))) {
        throw ReadError(file, row.line, "image '" + id + "': a prior on the rotation ('" + name +
                                            "') goes in the attitude table (omega phi kappa)");
      }
      if (index < 0) {
        std::string names;
        for (const auto& p : model.params_info()) names += (names.empty() ? "" : " ") + p.name;
        throw ReadError(file, row.line, "image '" + id + "': taking model '" + model.name() +
                                            "' has no parameter '" + name + "' (it has: " + names + ")");
      }
      const models::ParamInfo& info = model.params_info()[index];
      // A camera-level parameter is one unknown for all images of the camera.
      const std::string owner = info.scope == models::ParamScope::kCamera
                                    ? "camera '" + block.cameras[block.images[j].camera].id + "'"
                                    : "image '" + id + "'";
      if (auto [it, inserted] = seen.emplace(std::make_pair(owner, name), row.line); !inserted) {
        throw ReadError(file, row.line, "duplicate prior on '" + name + "' of " + owner +
                                            " (line " + std::to_string(it->second) + ")");
      }
      double value = ParseNumber(file, row, 2, "value");
      double sigma = positive(file, row, 3, "sigma");
      std::array<int, 3> centre_index;
      int axis = -1;
      if (CentreParams(model, F.params, &centre_index)) {
        for (int a = 0; a < 3; ++a) axis = centre_index[a] == index ? a : axis;
      }
      if (axis >= 0) {
        if (auto g = gnss_line.find(j); g != gnss_line.end()) {
          throw ReadError(file, row.line, "image '" + id + "': the prior on its projection centre '" +
                                              name + "' duplicates its GNSS row (" + gnss_file + ":" +
                                              std::to_string(g->second) + ")");
        }
        auto [c, first] = centres.emplace(j, CentreRows{});
        if (first) {
          c->second.first_line = row.line;
          c->second.at = block.param_priors.size();
          centre_order.push_back(j);
          block.param_priors.resize(block.param_priors.size() + 3);  // filled below
          prior_sources.resize(prior_sources.size() + 3);
        }
        c->second.value[axis] = value;  // F's parameter as the files give it (X̄)
        c->second.sigma[axis] = sigma;  // m along x
        c->second.line[axis] = row.line;
        continue;
      }
      if (info.unit == "rad") {  // value and σ in the file's angle unit
        value *= RadiansPer(unit);
        sigma *= RadiansPer(unit);
      }
      block.param_priors.push_back({j, name, value, sigma});
      prior_sources.push_back({file, row.line, true});
    }
    if (!centres.empty()) refuse_adjusted_U("priors", "projection-centre priors");
    for (const int j : centre_order) {
      const CentreRows& c = centres.at(j);
      const models::Stage<models::TakingModel>& F = block.images[j].chain.F();
      std::array<int, 3> index;
      CentreParams(*F.model, F.params, &index);
      std::string missing;
      for (int a = 0; a < 3; ++a) {
        if (c.line[a] == 0) missing += (missing.empty() ? "" : " ") + F.model->params_info()[index[a]].name;
      }
      if (!missing.empty()) {
        throw ReadError(file, c.first_line,
                        "image '" + block.images[j].id + "': a prior on the projection centre needs all of " +
                            F.model->params_info()[index[0]].name + " " +
                            F.model->params_info()[index[1]].name + " " +
                            F.model->params_info()[index[2]].name +
                            " (a centre in the object system; missing " + missing + ")");
      }
      // The values are F's centre parameters as the files give them (X̄).
      std::vector<double> given = F.params;
      for (int a = 0; a < 3; ++a) given[index[a]] = c.value[a];
      Eigen::Vector3d Xbar;
      F.model->ProjectionCentre(given.data(), &Xbar, nullptr);
      put_centre_priors(file, c.line, j, block.images[j].id, Xbar, c.sigma, true, c.at);
    }
  }

  if (const std::string file = table_path("attitude"); !file.empty()) {
    std::set<int> seen;
    for (const TableRow& row : ReadTable(file)) {
      const std::array<std::string, 3> angles = models::AngleNames(project.rotation);
      if (row.fields.size() != 7) {
        throw ReadError(file, row.line, "expected 'image " + angles[0] + " " + angles[1] + " " +
                                            angles[2] + " sigma_omega sigma_phi sigma_kappa'");
      }
      adjust::AttitudePrior prior;
      prior.image = find_image(file, row);
      if (!seen.insert(prior.image).second) {
        throw ReadError(file, row.line, "duplicate attitude prior for image '" + row.fields[0] + "'");
      }
      const double k = RadiansPer(unit);
      double q[4];
      const double a[3] = {k * ParseNumber(file, row, 1, angles[0]),
                           k * ParseNumber(file, row, 2, angles[1]),
                           k * ParseNumber(file, row, 3, angles[2])};
      models::QuaternionFromAngles(project.rotation, a, q);
      prior.q = Eigen::Vector4d(q[0], q[1], q[2], q[3]);
      prior.sigma = k * Eigen::Vector3d(positive(file, row, 4, "sigma_omega"),
                                        positive(file, row, 5, "sigma_phi"),
                                        positive(file, row, 6, "sigma_kappa"));
      block.attitude_priors.push_back(prior);
    }
  }

  if (root.contains("adjustment")) {
    const json& a = root["adjustment"];
    if (!a.is_object()) doc.Fail("/adjustment", "\"adjustment\" must be an object");
    adjust::AdjustOptions& o = project.adjust_options;
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string ptr = "/adjustment/" + it.key();
      const std::string& key = it.key();
      auto text = [&]() {
        if (!it.value().is_string()) doc.Fail(ptr, "\"" + key + "\" must be a string");
        return it.value().get<std::string>();
      };
      if (key == "residual") {
        if (!adjust::ParseResidualKind(text(), &o.residual)) doc.Fail(ptr, "residual must be universal or rigorous");
      } else if (key == "linear_solver" || key == "preconditioner") {
        (key == "linear_solver" ? o.linear_solver : o.preconditioner) = text();
        std::string why;
        if (!o.Check(&why)) doc.Fail(ptr, why);
      } else if (key == "robustify") {
        if (!adjust::ParseLossKind(text(), &o.loss)) doc.Fail(ptr, "robustify must be none, huber or cauchy");
      } else if (key == "robust_scale" || key == "flag_threshold") {
        const double v = Number(doc, it.value(), ptr, key);
        if (!(v > 0.0)) doc.Fail(ptr, "\"" + key + "\" must be > 0 (units of sigma)");
        (key == "robust_scale" ? o.loss_scale : o.flag_threshold) = v;
      } else if (key == "alpha0" || key == "beta0" || key == "alpha_global") {
        const double v = Number(doc, it.value(), ptr, key);
        if (!(v > 0.0 && v < 1.0)) doc.Fail(ptr, "\"" + key + "\" must be in (0, 1)");
        (key == "alpha0" ? o.alpha0 : key == "beta0" ? o.beta0 : o.alpha_global) = v;
      } else if (key == "num_iterations" || key == "num_threads") {
        if (!it.value().is_number_integer() || it.value().get<int64_t>() < 0 ||
            it.value().get<int64_t>() > 1000000) {
          doc.Fail(ptr, "\"" + key + "\" must be an integer in [0, 1000000]");
        }
        (key == "num_iterations" ? o.num_iterations : o.num_threads) = it.value().get<int>();
      } else if (key == "variance_components") {
        if (!it.value().is_boolean()) doc.Fail(ptr, "\"variance_components\" must be true or false");
        o.variance_components = it.value().get<bool>();
      } else if (key == "covariance") {
        if (!it.value().is_boolean()) doc.Fail(ptr, "\"covariance\" must be true or false");
        o.compute_covariance = it.value().get<bool>();
      } else if (key == "datum") {
        const std::string d = text();
        if (d != "inner-constraints" && d != "minimal-constraints") {
          doc.Fail(ptr, "datum must be inner-constraints or minimal-constraints, not '" + d + "'");
        }
        o.inner_constraints = d == "inner-constraints";
      } else if (key == "datum_points") {
        o.datum_points = StringList(doc, a, "/adjustment", "datum_points");
        std::vector<Eigen::Vector3d> at;
        for (const std::string& id : o.datum_points) {
          const auto p = std::find_if(block.points.begin(), block.points.end(),
                                      [&](const adjust::ObjectPoint& q) { return q.id == id; });
          if (p == block.points.end()) doc.Fail(ptr, "datum_points: unknown point '" + id + "'");
          at.push_back(p->Xbar);
        }
        if (!FixesASimilarity(at)) {
          doc.Fail(ptr, "datum_points cannot fix the datum: they need at least 3 points not on one line");
        }
      } else if (key == "fixed_images") {
        for (const std::string& id : StringList(doc, a, "/adjustment", "fixed_images")) {
          auto im = image_index.find(id);
          if (im == image_index.end()) doc.Fail(ptr, "fixed_images: unknown image '" + id + "'");
          auto& fixed = block.images[im->second].freedom.fixed;
          for (const char* n : {"X0", "Y0", "Z0", "rotation"}) fixed.push_back(n);
        }
      } else {
        doc.Fail(ptr, "unknown adjustment setting '" + key + "'");
      }
    }
    std::string error;
    if (!o.Check(&error)) doc.Fail("/adjustment", error);
  }

  // A prior on a parameter the adjustment keeps fixed would weigh nothing
  // (Adjust refuses it): refused at its row, after fixed_images. A GNSS row
  // (three priors on one line) names the centre parameters that are fixed.
  for (size_t k = 0; k < block.param_priors.size(); ++k) {
    if (prior_sources[k].from_priors_table || prior_sources[k].file.empty()) continue;
    std::string fixed;
    size_t end = k;
    for (; end < block.param_priors.size() && !prior_sources[end].from_priors_table &&
           prior_sources[end].file == prior_sources[k].file &&
           prior_sources[end].line == prior_sources[k].line;
         ++end) {
      const adjust::ParamPrior& prior = block.param_priors[end];
      const adjust::Image& image = block.images[prior.image];
      const models::TakingModel& model = *image.chain.F().model;
      const models::ParamInfo& info = model.params_info()[model.ParamIndex(prior.param)];
      if (!image.freedom.IsFree(prior.param, info.adjustable)) {
        fixed += (fixed.empty() ? "" : " ") + prior.param;
      }
    }
    if (!fixed.empty()) {
      throw ReadError(prior_sources[k].file, prior_sources[k].line,
                      "image '" + block.images[block.param_priors[k].image].id + "' is fixed in " +
                          fixed + " (a \"fixed\" list or fixed_images names it): a GNSS prior on "
                          "its projection centre would weigh nothing");
    }
    k = end - 1;
  }
  for (size_t k = 0; k < block.param_priors.size(); ++k) {
    if (!prior_sources[k].from_priors_table) continue;
    const adjust::ParamPrior& prior = block.param_priors[k];
    const adjust::Image& image = block.images[prior.image];
    const models::TakingModel& model = *image.chain.F().model;
    const models::ParamInfo& info = model.params_info()[model.ParamIndex(prior.param)];
    const bool camera_scope = info.scope == models::ParamScope::kCamera;
    const adjust::ParamFreedom& freedom =
        camera_scope ? block.cameras[image.camera].freedom : image.freedom;
    if (!freedom.IsFree(prior.param, info.adjustable)) {
      throw ReadError(prior_sources[k].file, prior_sources[k].line,
                      "image '" + image.id + "': a prior on '" + prior.param +
                          "', which the adjustment keeps fixed (" +
                          (info.adjustable ? "a \"fixed\" list or fixed_images names it"
                                           : "fixed by default: free it in the " +
                                                 std::string(camera_scope ? "camera's" : "image's") +
                                                 " \"free\" list") +
                          ")");
    }
  }

  if (root.contains("observations") && block.observations.empty()) {
    throw ReadError(table_path("observations"), 0, "the observation table has no observations");
  }
  if (!block.observations.empty()) {
    // Points seen in fewer than two images (and not control) are dropped
    // with a warning; then every image needs observations.
    std::vector<int> views(block.points.size(), 0);
    for (const auto& o : block.observations) ++views[o.point];
    std::vector<int> new_index(block.points.size(), -1);
    std::vector<adjust::ObjectPoint> kept;
    int dropped = 0;
    std::string example;
    for (size_t i = 0; i < block.points.size(); ++i) {
      const adjust::ObjectPoint& p = block.points[i];
      const bool keep = views[i] >= 2 || (views[i] == 1 && p.kind == adjust::PointKind::kControl) ||
                        (views[i] == 0 && p.kind != adjust::PointKind::kTie);
      if (!keep && views[i] > 0) {
        ++dropped;
        if (example.empty()) example = p.id;
        continue;
      }
      if (!keep) continue;  // a tie point nobody observes
      new_index[i] = static_cast<int>(kept.size());
      kept.push_back(p);
    }
    if (dropped > 0) {
      project.warnings.push_back(path + ": " + std::to_string(dropped) +
                                 " point(s) seen in fewer than two images were dropped (e.g. " +
                                 example + ")");
    }
    std::vector<adjust::Observation> obs;
    for (auto o : block.observations) {
      if (new_index[o.point] < 0) continue;
      o.point = new_index[o.point];
      obs.push_back(o);
    }
    for (adjust::DistanceObservation& d : block.distances) {
      for (int* point : {&d.point1, &d.point2}) {
        if (new_index[*point] < 0) {
          throw ReadError(block.distance_file, d.line,
                          "point '" + block.points[*point].id +
                              "' of the distance is seen in fewer than two images");
        }
        *point = new_index[*point];
      }
    }
    block.points = std::move(kept);
    block.observations = std::move(obs);
    if (block.observations.empty()) doc.Fail("", "the block is empty: no usable observations");
    std::vector<int> per_image(block.images.size(), 0);
    for (const auto& o : block.observations) ++per_image[o.image];
    for (size_t j = 0; j < block.images.size(); ++j) {
      if (per_image[j] > 0) continue;
      const std::string message = "image '" + block.images[j].id + "' has no observations" +
                                  (dropped > 0 ? " (after dropping points seen only once)" : "");
      const ImageSource& src = image_sources[j];
      if (!src.file.empty()) throw ReadError(src.file, src.line, message);
      doc.Fail(src.ptr, message);
    }
  }
  return project;
}

}  // namespace

Project ReadProject(const std::string& path, const models::ModelRegistry& registry) {
  return ProjectFromDocument(JsonDocument::Read(path), registry);
}

Project ParseProject(const std::string& text, const std::string& path,
                     const models::ModelRegistry& registry) {
  return ProjectFromDocument(JsonDocument::Parse(text, path), registry);
}

}  // namespace uniat::io
