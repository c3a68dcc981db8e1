// The model registry (registry.h): built-ins, plugins, duplicates, unknowns.

#include "models/registry.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "models/transforms/identity_transform.h"

namespace uniat::models {
namespace {

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

TEST(ModelRegistry, BuiltinsArePresent) {
  const ModelRegistry& r = DefaultRegistry();
  EXPECT_EQ(r.TransformNames(),
            (std::vector<std::string>{"curvature-refraction", "cylinder", "geocentric", "geodetic",
                                      "helmert", "identity", "transverse-mercator",
                                      "transverse-mercator-geodetic", "two-media",
                                      "two-media-interface", "two-media-one-step", "utm",
                                      "utm-geodetic"}));
  EXPECT_EQ(r.TakingModelNames(),
            (std::vector<std::string>{"circular-orbit-pushbroom", "frame", "polynomial-1",
                                      "polynomial-2", "polynomial-3", "pushbroom", "rpc",
                                      "rpc-affine"}));
  EXPECT_EQ(r.CorrectionNames(),
            (std::vector<std::string>{"affine", "brown", "brown-backward"}));
  // Each makes a model of its name with the documented parameter count.
  const std::vector<std::pair<std::string, int>> transforms = {
      {"identity", 0},       {"helmert", 7},   {"curvature-refraction", 4},
      {"two-media", 3},      {"two-media-interface", 3}, {"two-media-one-step", 3},
      {"cylinder", 7},       {"utm", 5},       {"transverse-mercator", 8},
      {"geodetic", 3},       {"geocentric", 3},
      {"utm-geodetic", 2},   {"transverse-mercator-geodetic", 5}};
  for (const auto& [name, n] : transforms) {
    const auto U = r.MakeTransform(name);
    ASSERT_NE(U, nullptr) << name;
    EXPECT_EQ(U->name(), name);
    EXPECT_EQ(U->num_params(), n) << name;
  }
  const std::vector<std::pair<std::string, int>> taking = {
      {"frame", 10}, {"pushbroom", 26}, {"rpc", 96}, {"rpc-affine", 96},
      {"circular-orbit-pushbroom", 17}, {"polynomial-1", 14}, {"polynomial-2", 26},
      {"polynomial-3", 46}};
  for (const auto& [name, n] : taking) {
    const auto F = r.MakeTakingModel(name);
    ASSERT_NE(F, nullptr) << name;
    EXPECT_EQ(F->name(), name);
    EXPECT_EQ(F->num_params(), n) << name;
  }
  const auto F = r.MakeTakingModel("frame");
  ASSERT_NE(F, nullptr);
  EXPECT_EQ(F->name(), "frame");
  EXPECT_EQ(F->num_params(), 10);
  const std::vector<std::pair<std::string, int>> corrections = {
      {"affine", 6}, {"brown", 7}, {"brown-backward", 9}};
  for (const auto& [name, n] : corrections) {
    const auto G = r.MakeCorrection(name);
    ASSERT_NE(G, nullptr) << name;
    EXPECT_EQ(G->name(), name);
    EXPECT_EQ(G->num_params(), n) << name;
  }
  // Every call makes a new model.
  EXPECT_NE(r.MakeTakingModel("frame").get(), F.get());
  // The default registry is one object.
  EXPECT_EQ(&DefaultRegistry(), &r);
}

TEST(ModelRegistry, UnknownNamesGiveNull) {
  const ModelRegistry& r = DefaultRegistry();
  EXPECT_EQ(r.MakeTransform("mercator"), nullptr);
  EXPECT_EQ(r.MakeTransform("Helmert"), nullptr);  // names are case-sensitive
  EXPECT_EQ(r.MakeTakingModel("panoramic"), nullptr);
  EXPECT_EQ(r.MakeCorrection(""), nullptr);
  // A name of another kind is unknown to this kind.
  EXPECT_EQ(r.MakeTakingModel("helmert"), nullptr);
  EXPECT_EQ(r.MakeTransform("frame"), nullptr);
  EXPECT_EQ(r.MakeCorrection("frame"), nullptr);
  EXPECT_EQ(ModelRegistry().MakeTakingModel("frame"), nullptr);  // an empty registry
}

TEST(ModelRegistry, DuplicateNamesAreRejectedWithAMessage) {
  ModelRegistry r;
  RegisterBuiltinModels(&r);
  std::string error;
  EXPECT_FALSE(r.AddTransform("helmert", [] { return std::make_unique<IdentityTransform>(); },
                              &error));
  EXPECT_NE(error.find("'helmert'"), std::string::npos) << error;
  EXPECT_NE(error.find("already registered"), std::string::npos) << error;
  error.clear();
  EXPECT_FALSE(r.AddTakingModel("frame", [] { return DefaultRegistry().MakeTakingModel("frame"); },
                                &error));
  EXPECT_NE(error.find("'frame'"), std::string::npos) << error;
  error.clear();
  EXPECT_FALSE(r.AddCorrection("brown", [] { return DefaultRegistry().MakeCorrection("affine"); },
                               &error));
  EXPECT_NE(error.find("'brown'"), std::string::npos) << error;
  // The original stays.
  EXPECT_EQ(r.MakeTransform("helmert")->name(), "helmert");
  EXPECT_EQ(r.MakeCorrection("brown")->name(), "brown");
}

TEST(ModelRegistry, PluginsAddTheirModels) {
  ModelRegistry r;
  RegisterBuiltinModels(&r);
  std::string error;
  ASSERT_TRUE(r.AddTransform("my-identity", [] { return std::make_unique<IdentityTransform>(); },
                             &error))
      << error;
  EXPECT_TRUE(Contains(r.TransformNames(), "my-identity"));
  ASSERT_NE(r.MakeTransform("my-identity"), nullptr);
  EXPECT_EQ(r.MakeTransform("my-identity")->name(), "identity");  // what the factory makes
  // A second registration of the plugin's name fails; the registry is per object.
  EXPECT_FALSE(r.AddTransform("my-identity", [] { return std::make_unique<IdentityTransform>(); },
                              &error));
  EXPECT_FALSE(Contains(DefaultRegistry().TransformNames(), "my-identity"));
}

TEST(ModelRegistry, EmptyNameOrFactoryIsRejected) {
  ModelRegistry r;
  std::string error;
  EXPECT_FALSE(r.AddTransform("", [] { return std::make_unique<IdentityTransform>(); }, &error));
  EXPECT_FALSE(error.empty());
  error.clear();
  EXPECT_FALSE(r.AddTransform("x", ModelRegistry::TransformFactory(), &error));
  EXPECT_FALSE(error.empty());
  EXPECT_FALSE(r.AddTakingModel("x", nullptr, &error));
  EXPECT_FALSE(r.AddCorrection("x", nullptr, &error));
  EXPECT_TRUE(r.TransformNames().empty());
}

TEST(ModelRegistryDeathTest, RegisteringTheBuiltinsTwiceIsAnInvariantViolation) {
  ModelRegistry r;
  RegisterBuiltinModels(&r);
  EXPECT_DEATH(RegisterBuiltinModels(&r), "already registered");
}

}  // namespace
}  // namespace uniat::models
