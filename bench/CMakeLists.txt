# Google Benchmark programs (run by `make bench`; nothing here is installed).
#
# projection_benchmark: object -> image projections and the solver's residual
# evaluations (value + Jacobians), table vs rigorous vs textbook baseline; it
# prints a Markdown table of ratios against the baselines after the runs.

add_executable(projection_benchmark projection_benchmark.cc)
target_link_libraries(projection_benchmark PRIVATE uniat_adjust uniat_sim benchmark::benchmark)

# object_systems_benchmark: frame ∘ {UTM, curvature-refraction, two-media,
# cylinder}: rigorous chain vs the chosen evaluation vs a table, and the
# adjustment of each synthetic block with the universal vs rigorous residual.
add_executable(object_systems_benchmark object_systems_benchmark.cc)
target_link_libraries(object_systems_benchmark PRIVATE uniat_adjust uniat_sim benchmark::benchmark)

# sensor_benchmark: pushbroom (Newton on the scan time) and RPC00B, rigorous
# vs segment table, on the reference vectors' SPOT-like geometry.
add_executable(sensor_benchmark sensor_benchmark.cc)
target_link_libraries(sensor_benchmark PRIVATE uniat_io uniat_sim benchmark::benchmark)
target_compile_definitions(sensor_benchmark PRIVATE
  UNIAT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")

# precision_benchmark: precision (Schur complement, dense reduced system) and
# reliability against the solve's time and peak memory, 500 and 2500 images.
add_executable(precision_benchmark precision_benchmark.cc)
target_link_libraries(precision_benchmark PRIVATE uniat_adjust uniat_sim benchmark::benchmark)
