#include "models/registry.h"

#include <glog/logging.h>

#include "models/corrections/affine_correction.h"
#include "models/corrections/brown_backward_correction.h"
#include "models/corrections/brown_correction.h"
#include "models/transforms/curvature_refraction_transform.h"
#include "models/transforms/cylinder_transform.h"
#include "models/taking/frame_model.h"
#include "models/taking/line_scanner/pushbroom_model.h"
#include "models/taking/line_scanner/circular_orbit_pushbroom_model.h"
#include "models/taking/polynomial_model.h"
#include "models/transforms/helmert_transform.h"
#include "models/transforms/identity_transform.h"
#include "models/transforms/map_projection_transform.h"
#include "models/taking/rpc_model.h"
#include "models/transforms/two_media_transform.h"

namespace uniat::models {
namespace {

template <class Map, class Factory>
bool Add(Map* map, const char* kind, const std::string& name, Factory factory,
         std::string* error) {
  if (name.empty() || !factory) {
    *error = std::string("cannot register a ") + kind + " without a name and a factory";
    return false;
  }
  if (map->count(name) != 0) {
    *error = std::string("a ") + kind + " named '" + name + "' is already registered";
    return false;
  }
  (*map)[name] = std::move(factory);
  return true;
}

template <class Map>
auto Make(const Map& map, const std::string& name) -> decltype(map.begin()->second()) {
  auto it = map.find(name);
  if (it == map.end()) return nullptr;
  return it->second();
}

template <class Map>
std::vector<std::string> Names(const Map& map) {
  std::vector<std::string> names;
  for (const auto& [name, factory] : map) names.push_back(name);
  return names;
}

}  // namespace

bool ModelRegistry::AddTransform(const std::string& name, TransformFactory factory,
                                 std::string* error) {
  return Add(&transforms_, "transform (U)", name, std::move(factory), error);
}
bool ModelRegistry::AddTakingModel(const std::string& name, TakingFactory factory,
                                   std::string* error) {
  return Add(&taking_, "taking model (F)", name, std::move(factory), error);
}
bool ModelRegistry::AddCorrection(const std::string& name, CorrectionFactory factory,
                                  std::string* error) {
  return Add(&corrections_, "image correction (G)", name, std::move(factory), error);
}

std::unique_ptr<ObjectTransform> ModelRegistry::MakeTransform(const std::string& name) const {
  return Make(transforms_, name);
}
std::unique_ptr<TakingModel> ModelRegistry::MakeTakingModel(const std::string& name) const {
  return Make(taking_, name);
}
std::unique_ptr<ImageCorrection> ModelRegistry::MakeCorrection(const std::string& name) const {
  return Make(corrections_, name);
}

std::vector<std::string> ModelRegistry::TransformNames() const { return Names(transforms_); }
std::vector<std::string> ModelRegistry::TakingModelNames() const { return Names(taking_); }
std::vector<std::string> ModelRegistry::CorrectionNames() const { return Names(corrections_); }

void RegisterBuiltinModels(ModelRegistry* registry) {
  std::string error;
  bool ok = registry->AddTransform(
      "identity", [] { return std::make_unique<IdentityTransform>(); }, &error);
  ok = ok && registry->AddTransform("helmert", MakeHelmertTransform, &error);
  ok = ok && registry->AddTransform("curvature-refraction", MakeCurvatureRefractionTransform,
                                    &error);
  ok = ok && registry->AddTransform("two-media", MakeTwoMediaTransform, &error);
  ok = ok && registry->AddTransform("two-media-interface", MakeTwoMediaInterfaceTransform, &error);
  ok = ok && registry->AddTransform("two-media-one-step", MakeTwoMediaOneStepTransform, &error);
  ok = ok && registry->AddTransform("cylinder", MakeCylinderTransform, &error);
  ok = ok && registry->AddTransform("utm", MakeUtmTransform, &error);
  ok = ok && registry->AddTransform("transverse-mercator", MakeTransverseMercatorTransform,
                                    &error);
  ok = ok && registry->AddTransform("geodetic", MakeGeodeticTransform, &error);
  ok = ok && registry->AddTransform("geocentric", MakeGeocentricTransform, &error);
  ok = ok && registry->AddTransform("utm-geodetic", MakeUtmGeodeticTransform, &error);
  ok = ok && registry->AddTransform("transverse-mercator-geodetic",
                                    MakeTransverseMercatorGeodeticTransform, &error);
  ok = ok && registry->AddTakingModel(
                 "frame", [] { return std::make_unique<FrameModel>(); }, &error);
  ok = ok && registry->AddTakingModel(
                 "pushbroom", [] { return std::make_unique<PushbroomModel>(/*ratio_form=*/true); },
                 &error);
  ok = ok && registry->AddTakingModel("circular-orbit-pushbroom",
                                      MakeCircularOrbitPushbroomModel, &error);
  ok = ok && registry->AddTakingModel("polynomial-1", MakePolynomial1Model, &error);
  ok = ok && registry->AddTakingModel("polynomial-2", MakePolynomial2Model, &error);
  ok = ok && registry->AddTakingModel("polynomial-3", MakePolynomial3Model, &error);
  ok = ok && registry->AddTakingModel("rpc", MakeRpcModel, &error);
  ok = ok && registry->AddTakingModel("rpc-affine", MakeRpcAffineModel, &error);
  ok = ok && registry->AddCorrection(
                 "affine", [] { return std::make_unique<AffineCorrection>(); }, &error);
  ok = ok && registry->AddCorrection("brown", MakeBrownCorrection, &error);
  ok = ok && registry->AddCorrection("brown-backward", MakeBrownBackwardCorrection, &error);
  CHECK(ok) << "registering the built-in models: " << error;
}

ModelRegistry& DefaultRegistry() {
  static ModelRegistry* registry = [] {
    auto* r = new ModelRegistry;
    RegisterBuiltinModels(r);
    return r;
  }();
  return *registry;
}

}  // namespace uniat::models
