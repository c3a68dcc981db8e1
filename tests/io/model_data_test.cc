// Data taking models (io/model_data.h): the camera-level description
// refuses to evaluate; an image's model comes from its file, in ECEF without
// an object system and in the tangent-point frame of a map projection;
// object systems that cannot carry it are refused with the reason.

#include "io/model_data.h"

#include <string>

#include <GeographicLib/Geocentric.hpp>
#include <gtest/gtest.h>

#include "io/read_error.h"
#include "models/transforms/map_projection_transform.h"
#include "models/taking/line_scanner/pushbroom_ephemeris_model.h"
#include "models/registry.h"

namespace uniat::io {
namespace {

std::string Minimal() { return std::string(UNIAT_SOURCE_DIR) + "/tests/data/dg/minimal.xml"; }

TEST(DataTakingModel, DescriptionNamesTheParametersAndEvaluatesNothing) {
  EXPECT_TRUE(IsDataTakingModel("pushbroom-ephemeris"));
  EXPECT_FALSE(IsDataTakingModel("pushbroom"));
  EXPECT_EQ(DataTakingModelNames(), std::vector<std::string>{"pushbroom-ephemeris"});
  EXPECT_EQ(DataTakingModelDescription("frame"), nullptr);
  const auto d = DataTakingModelDescription("pushbroom-ephemeris");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->name(), "pushbroom-ephemeris");
  ASSERT_EQ(d->num_params(), models::PushbroomEphemerisModel::kNumParams);
  EXPECT_EQ(d->params_info()[3].name, "roll");
  const std::vector<double> p = d->DefaultParams();
  Eigen::Vector2d xp;
  models::TakingDerivatives td;
  EXPECT_FALSE(d->Project(p.data(), Eigen::Vector3d(1, 2, 3), &xp));
  EXPECT_FALSE(d->Evaluate(p.data(), Eigen::Vector3d(1, 2, 3), models::Order::kFirst, &td));
  std::string why;
  EXPECT_FALSE(d->CheckParams(p.data(), &why));
  EXPECT_NE(why.find("needs its \"model_data\""), std::string::npos) << why;
}

TEST(DataTakingModel, ReadsTheImagesModelInTheObjectSystemsFrame) {
  std::string error;
  auto ecef = ReadDataTakingModel("pushbroom-ephemeris", Minimal(), {}, {}, &error);
  ASSERT_NE(ecef, nullptr) << error;
  const auto* m = dynamic_cast<const models::PushbroomEphemerisModel*>(ecef.get());
  ASSERT_NE(m, nullptr);
  EXPECT_FALSE(m->has_object_frame());

  models::Stage<models::ObjectTransform> utm;
  utm.model = models::DefaultRegistry().MakeTransform("utm");
  double lat0, lon0;
  ASSERT_TRUE(models::UtmToGeodetic(32, true, 578000.0, 4980000.0, &lat0, &lon0));
  utm.params = {32.0, 1.0, lat0, lon0, 100.0};
  auto local = ReadDataTakingModel("pushbroom-ephemeris", Minimal(), {utm}, {{}}, &error);
  ASSERT_NE(local, nullptr) << error;
  const auto* l = dynamic_cast<const models::PushbroomEphemerisModel*>(local.get());
  ASSERT_TRUE(l->has_object_frame());
  // x = 0 is the tangent point (lat0, lon0, h0 of the map projection).
  double X, Y, Z;
  GeographicLib::Geocentric::WGS84().Forward(lat0 * 180.0 / M_PI, lon0 * 180.0 / M_PI, 100.0, X,
                                             Y, Z);
  EXPECT_LT((l->ToEcef(Eigen::Vector3d::Zero()) - Eigen::Vector3d(X, Y, Z)).norm(), 1e-6);

  // Refused: a free tangent point, a transform without one, another model.
  adjust::ParamFreedom free_lat0;
  free_lat0.free = {"lat0"};
  EXPECT_EQ(ReadDataTakingModel("pushbroom-ephemeris", Minimal(), {utm}, {free_lat0}, &error),
            nullptr);
  EXPECT_NE(error.find("tangent point fixed ('lat0' is free)"), std::string::npos) << error;
  models::Stage<models::ObjectTransform> helmert;
  helmert.model = models::DefaultRegistry().MakeTransform("helmert");
  helmert.params = helmert.model->DefaultParams();
  EXPECT_EQ(ReadDataTakingModel("pushbroom-ephemeris", Minimal(), {helmert}, {{}}, &error),
            nullptr);
  EXPECT_NE(error.find("not 'helmert'"), std::string::npos) << error;
  EXPECT_EQ(ReadDataTakingModel("frame", Minimal(), {}, {}, &error), nullptr);
  EXPECT_NE(error.find("takes no \"model_data\""), std::string::npos) << error;
  // A file that is not there: the reader's error.
  EXPECT_THROW(ReadDataTakingModel("pushbroom-ephemeris", "/nonexistent/x.xml", {}, {}, &error),
               ReadError);
}

}  // namespace
}  // namespace uniat::io
