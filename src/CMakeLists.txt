# One library per layer: models <- adjust <- io <- apps.

add_library(uniat_models
  models/model.cc
  models/rotation.cc
  models/frame_model.cc
  models/identity_transform.cc
  models/helmert_transform.cc
  models/curvature_refraction_transform.cc
  models/affine_correction.cc
  models/brown_correction.cc
  models/registry.cc
  models/chain.cc
  models/taylor_form.cc
  models/segment_table.cc
)
target_include_directories(uniat_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uniat_models PUBLIC Ceres::ceres)
