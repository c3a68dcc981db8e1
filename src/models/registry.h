// Models by name: the project file names each U, F and G of an image's chain,
// and the registry makes them. Built-ins are registered by
// RegisterBuiltinModels (explicitly, not by static initialisers, which a
// static library may drop); plugins add theirs through the same calls.

#ifndef UNIAT_MODELS_REGISTRY_H_
#define UNIAT_MODELS_REGISTRY_H_

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "models/model.h"

namespace uniat::models {

class ModelRegistry {
 public:
  using TransformFactory = std::function<std::unique_ptr<ObjectTransform>()>;
  using TakingFactory = std::function<std::unique_ptr<TakingModel>()>;
  using CorrectionFactory = std::function<std::unique_ptr<ImageCorrection>()>;

  // Each returns false (and says why in *error) if the name is taken.
  bool AddTransform(const std::string& name, TransformFactory factory, std::string* error);
  bool AddTakingModel(const std::string& name, TakingFactory factory, std::string* error);
  bool AddCorrection(const std::string& name, CorrectionFactory factory, std::string* error);

  // nullptr if there is no such model.
  std::unique_ptr<ObjectTransform> MakeTransform(const std::string& name) const;
  std::unique_ptr<TakingModel> MakeTakingModel(const std::string& name) const;
  std::unique_ptr<ImageCorrection> MakeCorrection(const std::string& name) const;

  std::vector<std::string> TransformNames() const;
  std::vector<std::string> TakingModelNames() const;
  std::vector<std::string> CorrectionNames() const;

 private:
  std::map<std::string, TransformFactory> transforms_;
  std::map<std::string, TakingFactory> taking_;
  std::map<std::string, CorrectionFactory> corrections_;
};

// U: identity, helmert, curvature-refraction, two-media (and -interface,
// -one-step), cylinder, utm, transverse-mercator, geodetic, geocentric;
// F: frame, pushbroom, circular-orbit-pushbroom, rpc, rpc-affine, polynomial-1..3;
// G: affine, brown.
void RegisterBuiltinModels(ModelRegistry* registry);

// A registry holding the built-ins, made on first use.
ModelRegistry& DefaultRegistry();

}  // namespace uniat::models

#endif  // UNIAT_MODELS_REGISTRY_H_
