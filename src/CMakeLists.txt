# One library per layer, as the paper draws it (README "Layout"):
#   models (U, F, G behind one interface) <- universal (chain, Taylor form,
#   segment tables) <- adjust (the block adjustment) <- io <- apps;
#   sim (synthetic blocks) beside io, on adjust.

add_library(uniat_models
  models/model.cc
  models/rotation.cc
  models/rotation_convention.cc
  models/taking/frame_model.cc
  models/taking/line_scanner/pushbroom_model.cc
  models/taking/line_scanner/pushbroom_ephemeris_model.cc
  models/taking/line_scanner/circular_orbit_pushbroom_model.cc
  models/taking/polynomial_model.cc
  models/transforms/identity_transform.cc
  models/transforms/helmert_transform.cc
  models/transforms/curvature_refraction_transform.cc
  models/transforms/map_projection_transform.cc
  models/transforms/two_media_transform.cc
  models/transforms/cylinder_transform.cc
  models/corrections/affine_correction.cc
  models/corrections/brown_correction.cc
  models/corrections/brown_backward_correction.cc
  models/corrections/observation_correction.cc
  models/corrections/lens_fit.cc
  models/taking/rpc_model.cc
  models/registry.cc
  models/plugin.cc
)
target_include_directories(uniat_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uniat_models PUBLIC Ceres::ceres ${GeographicLib_LIBRARIES})
target_link_libraries(uniat_models PUBLIC ${CMAKE_DL_LIBS})  # plugin.cc: dlopen
target_include_directories(uniat_models SYSTEM PUBLIC ${GeographicLib_INCLUDE_DIRS})

# The paper's engine: x'_k = G(F(U(X̄))) and its second-order Taylor form
# around segment centres, the segment tables, the table-or-direct choice.
add_library(uniat_universal
  universal/chain.cc
  universal/taylor_form.cc
  universal/segment_table.cc
  universal/evaluation_choice.cc
)
target_include_directories(uniat_universal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uniat_universal PUBLIC uniat_models)

add_library(uniat_adjust
  adjust/block.cc
  adjust/compare.cc
  adjust/segments.cc
  adjust/parameter_space.cc
  adjust/adjustment.cc
  adjust/plausibility.cc
  adjust/precision.cc
  adjust/table_refresh.cc
  adjust/statistics.cc
  adjust/universal_residual.cc
  adjust/rigorous_frame_residual.cc
)
target_include_directories(uniat_adjust PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uniat_adjust PUBLIC uniat_universal Ceres::ceres)

# Synthetic blocks with their truth (uniat simulate, tests, benchmarks).
add_library(uniat_sim
  sim/simulate.cc
  sim/simulate_object_systems.cc
  sim/simulate_satellite.cc
  sim/simulate_rpc.cc
  sim/simulate_convergent.cc
)
target_include_directories(uniat_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uniat_sim PUBLIC uniat_adjust)

add_library(uniat_io
  io/atomic_file.cc
  io/output_set.cc
  io/json_document.cc
  io/text_table.cc
  io/text_util.cc
  io/xml.cc
  io/project.cc
  io/report.cc
  io/project_writer.cc
  io/bal.cc
  io/colmap.cc
  io/colmap_binary.cc
  io/photomodeler.cc
  io/rpc_file.cc
  io/rpc_writer.cc
  io/dg_metadata.cc
  io/model_data.cc
)
target_include_directories(uniat_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uniat_io PUBLIC uniat_adjust nlohmann_json::nlohmann_json)
