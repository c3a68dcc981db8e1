#include "io/model_data.h"

#include "io/dg_metadata.h"
#include "models/taking/line_scanner/pushbroom_ephemeris_model.h"

namespace uniat::io {
namespace {

constexpr const char* kEphemeris = models::PushbroomEphemerisModel::kName;

// A data model without its data: the name and parameters a camera's
// "params", "free" and "fixed" refer to; it evaluates nothing.
class DataModelDescription final : public models::TakingModel {
 public:
  DataModelDescription(std::string name, std::string description,
                       std::vector<models::ParamInfo> info)
      : name_(std::move(name)), description_(std::move(description)), info_(std::move(info)) {}
  std::string name() const override { return name_; }
  std::string description() const override { return description_; }
  const std::vector<models::ParamInfo>& params_info() const override { return info_; }
  bool Project(const double*, const Eigen::Vector3d&, Eigen::Vector2d*) const override {
    return false;
  }
  bool Evaluate(const double*, const Eigen::Vector3d&, models::Order,
                models::TakingDerivatives*) const override {
    return false;
  }
  bool ProjectionCentre(const double*, Eigen::Vector3d*,
                        models::ParamJacobian<3>*) const override {
    return false;
  }
  bool CheckParams(const double*, std::string* error) const override {
    *error = "a " + name_ + " image needs its \"model_data\" (the image's metadata file)";
    return false;
  }

 private:
  std::string name_, description_;
  std::vector<models::ParamInfo> info_;
};

}  // namespace

bool IsDataTakingModel(const std::string& name) { return name == kEphemeris; }

std::vector<std::string> DataTakingModelNames() { return {kEphemeris}; }

std::shared_ptr<const models::TakingModel> DataTakingModelDescription(const std::string& name) {
  if (name != kEphemeris) return nullptr;
  return std::make_shared<DataModelDescription>(
      name,
      "pushbroom with sampled ephemeris and attitude from the image's metadata (DigitalGlobe "
      "XML: \"model_data\")",
      models::PushbroomEphemerisModel::Params());
}

std::shared_ptr<const models::TakingModel> ReadDataTakingModel(
    const std::string& name, const std::string& path,
    const std::vector<models::Stage<models::ObjectTransform>>& U,
    const std::vector<adjust::ParamFreedom>& U_freedom, std::string* error) {
  if (name != kEphemeris) {
    *error = "'" + name + "' takes no \"model_data\"";
    return nullptr;
  }
  // The object frame: ECEF without an object system, else the tangent
  // point of its one map projection (x = east-north-up there).
  double lat0 = 0.0, lon0 = 0.0, h0 = 0.0;
  const bool local = !U.empty();
  if (local) {
    const models::ObjectTransform& T = *U[0].model;
    const int i_lat = T.ParamIndex("lat0"), i_lon = T.ParamIndex("lon0"), i_h = T.ParamIndex("h0");
    if (U.size() != 1 || i_lat < 0 || i_lon < 0 || i_h < 0 || T.uses_eye()) {
      *error = "a " + name +
               " image needs no object system (ECEF) or one map projection with a tangent point "
               "(utm, transverse-mercator, geodetic, geocentric), not '" + T.name() +
               (U.size() > 1 ? "' and more" : "'");
      return nullptr;
    }
    for (int i : {i_lat, i_lon, i_h}) {
      const models::ParamInfo& info = T.params_info()[i];
      if (!U_freedom.empty() && U_freedom[0].IsFree(info.name, info.adjustable)) {
        *error = "a " + name + " image needs the object system's tangent point fixed ('" +
                 info.name + "' is free)";
        return nullptr;
      }
    }
    lat0 = U[0].params[i_lat];
    lon0 = U[0].params[i_lon];
    h0 = U[0].params[i_h];
  }
  const DgMetadata dg = ReadDgMetadata(path);  // ReadError "path:line: ..." passes through
  std::unique_ptr<models::PushbroomEphemerisModel> model =
      models::PushbroomEphemerisModel::Create(SampledEphemerisFromDg(dg), error);
  if (!model) {
    *error = path + ": " + *error;
    return nullptr;
  }
  if (local) model->SetObjectFrame(lat0, lon0, h0);
  return std::shared_ptr<const models::TakingModel>(std::move(model));
}

}  // namespace uniat::io
