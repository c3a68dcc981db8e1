// Test chains with a pushbroom F (the reference vectors' SPOT-like nadir case
// spot_nadir_00, tests/data/pushbroom.json) for the tests of what is built on
// the chain (chain, Taylor segments, segment tables, the evaluation choice):
//   PushbroomChain()     F alone, in its cartesian system;
//   PushbroomUtmChain()  F behind U = "utm" (zone 33 N, tangent point at
//                        E 500 000, N 5 300 000, h 0): X̄ in UTM metres and
//                        ellipsoidal height, x the east-north-up system there.
// PushbroomFootprint(chain) is the box the 6000 × 6000 px image sees over
// heights 0..3000 m.

#ifndef UNIAT_TESTS_MODELS_PUSHBROOM_CHAINS_H_
#define UNIAT_TESTS_MODELS_PUSHBROOM_CHAINS_H_

#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "universal/chain.h"
#include "models/transforms/map_projection_transform.h"
#include "models/taking/line_scanner/pushbroom_model.h"
#include "models/registry.h"
#include "universal/segment_table.h"
#include "test_util.h"

namespace uniat::testing {

inline constexpr double kPushbroomUtmEasting = 500000.0, kPushbroomUtmNorthing = 5300000.0;

inline std::vector<double> PushbroomVectorParams(bool ratio_form = true) {
  const Json file = LoadVectors("pushbroom.json");
  const models::PushbroomModel F(ratio_form);
  std::vector<double> p;
  for (const models::ParamInfo& info : F.params_info()) {
    p.push_back(file["cases"][0]["params"].at(info.name).get<double>());
  }
  return p;
}

inline models::ImageChain PushbroomChain(bool ratio_form = true) {
  return models::ImageChain({}, {std::make_shared<models::PushbroomModel>(ratio_form),
                                 PushbroomVectorParams(ratio_form)},
                            {});
}

inline models::ImageChain PushbroomUtmChain(bool ratio_form = true) {
  models::Stage<models::ObjectTransform> utm;
  utm.model = models::DefaultRegistry().MakeTransform("utm");
  double lat0, lon0;
  EXPECT_TRUE(models::UtmToGeodetic(33, true, kPushbroomUtmEasting, kPushbroomUtmNorthing, &lat0,
                                    &lon0));
  utm.params = {33.0, 1.0, lat0, lon0, 0.0};
  models::ImageChain chain({utm},
                           {std::make_shared<models::PushbroomModel>(ratio_form),
                            PushbroomVectorParams(ratio_form)},
                           {});
  std::string error;
  EXPECT_TRUE(chain.Check(&error)) << error;
  return chain;
}

inline models::Box PushbroomFootprint(const models::ImageChain& chain) {
  models::Box box;
  const Eigen::Vector3d start = chain.U().empty()
                                    ? Eigen::Vector3d(0.0, 0.0, 1000.0)
                                    : Eigen::Vector3d(kPushbroomUtmEasting, kPushbroomUtmNorthing,
                                                      1000.0);
  EXPECT_TRUE(models::FootprintBox(chain, Eigen::Vector4d(0.0, 0.0, 5999.0, 5999.0), 0.0, 3000.0,
                                   start, &box));
  return box;
}

}  // namespace uniat::testing

#endif  // UNIAT_TESTS_MODELS_PUSHBROOM_CHAINS_H_
