# One library per layer: models <- adjust <- io <- apps.

add_library(uniat_models
  models/model.cc
  models/rotation.cc
  models/frame_model.cc
  models/pushbroom_model.cc
  models/pushbroom_ephemeris_model.cc
  models/circular_orbit_pushbroom_model.cc
  models/polynomial_model.cc
  models/identity_transform.cc
  models/helmert_transform.cc
  models/curvature_refraction_transform.cc
  models/map_projection_transform.cc
  models/two_media_transform.cc
  models/cylinder_transform.cc
  models/affine_correction.cc
  models/brown_correction.cc
  models/rpc_model.cc
  models/registry.cc
  models/chain.cc
  models/taylor_form.cc
  models/segment_table.cc
  models/plugin.cc
  models/evaluation_choice.cc
)
target_include_directories(uniat_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uniat_models PUBLIC Ceres::ceres ${GeographicLib_LIBRARIES})
target_link_libraries(uniat_models PUBLIC ${CMAKE_DL_LIBS})  # plugin.cc: dlopen
target_include_directories(uniat_models SYSTEM PUBLIC ${GeographicLib_INCLUDE_DIRS})

add_library(uniat_adjust
  adjust/block.cc
  adjust/compare.cc
  adjust/segments.cc
  adjust/parameter_space.cc
  adjust/adjustment.cc
  adjust/plausibility.cc
  adjust/simulate.cc
  adjust/simulate_object_systems.cc
  adjust/simulate_satellite.cc
  adjust/simulate_rpc.cc
  adjust/simulate_convergent.cc
  adjust/universal_residual.cc
  adjust/rigorous_frame_residual.cc
)
target_include_directories(uniat_adjust PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uniat_adjust PUBLIC uniat_models Ceres::ceres)

add_library(uniat_io
  io/atomic_file.cc
  io/output_set.cc
  io/json_document.cc
  io/text_table.cc
  io/project.cc
  io/report.cc
  io/project_writer.cc
  io/bal.cc
  io/colmap.cc
  io/rpc_file.cc
  io/rpc_writer.cc
  io/dg_metadata.cc
  io/model_data.cc
)
target_include_directories(uniat_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uniat_io PUBLIC uniat_adjust nlohmann_json::nlohmann_json)
