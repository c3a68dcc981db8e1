# Sensor-model plugins (docs/PLUGINS.md):
#   - broken libraries for the loader's error paths (models/plugin_test, cli),
#   - the fisheye block: its generator, a test that it regenerates the
#     shipped data, the adjustment of it (library and `uniat adjust`),
#   - the walkthrough of docs/PLUGINS.md, run literally.
# Tests here are named "plugins.*" and "cli.plugin_*".

# --- broken plugins, built into this folder (their names sort
# libuniat_test_duplicate.so first: models/plugin_test relies on it).
foreach(name no_version no_entry wrong_version duplicate failing)
  add_library(uniat_test_${name} MODULE ${name}_plugin.cc)
  target_link_libraries(uniat_test_${name} PRIVATE uniat::plugin_sdk)
endforeach()
add_library(uniat_test_throwing MODULE failing_plugin.cc)
target_compile_definitions(uniat_test_throwing PRIVATE UNIAT_TEST_THROW)
target_link_libraries(uniat_test_throwing PRIVATE uniat::plugin_sdk)
set(UNIAT_TEST_PLUGINS uniat_fisheye uniat_test_no_version uniat_test_no_entry
    uniat_test_wrong_version uniat_test_duplicate uniat_test_failing uniat_test_throwing)

# --- the loader's unit test (declared in ../CMakeLists.txt): it loads the
# libraries into itself, so it exports uniat's symbols as `uniat` does.
set_target_properties(models_plugin_test PROPERTIES ENABLE_EXPORTS ON)
add_dependencies(models_plugin_test ${UNIAT_TEST_PLUGINS})
target_compile_definitions(models_plugin_test PRIVATE
  UNIAT_FISHEYE_PLUGIN="$<TARGET_FILE:uniat_fisheye>"
  UNIAT_FISHEYE_PLUGIN_DIR="$<TARGET_FILE_DIR:uniat_fisheye>"
  UNIAT_TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  UNIAT_TEST_NO_VERSION_PLUGIN="$<TARGET_FILE:uniat_test_no_version>"
  UNIAT_TEST_NO_ENTRY_PLUGIN="$<TARGET_FILE:uniat_test_no_entry>"
  UNIAT_TEST_WRONG_VERSION_PLUGIN="$<TARGET_FILE:uniat_test_wrong_version>"
  UNIAT_TEST_DUPLICATE_PLUGIN="$<TARGET_FILE:uniat_test_duplicate>"
  UNIAT_TEST_FAILING_PLUGIN="$<TARGET_FILE:uniat_test_failing>"
  UNIAT_TEST_THROWING_PLUGIN="$<TARGET_FILE:uniat_test_throwing>")

# --- the fisheye block (data/synthetic/fisheye-block)
set(UNIAT_FISHEYE_BLOCK "${PROJECT_SOURCE_DIR}/data/synthetic/fisheye-block")
add_executable(make_fisheye_block make_fisheye_block.cc)
target_link_libraries(make_fisheye_block PRIVATE uniat_io uniat_sim)
set_target_properties(make_fisheye_block PROPERTIES ENABLE_EXPORTS ON)
add_dependencies(make_fisheye_block uniat_fisheye)
add_test(NAME plugins.fisheye_block_regenerates
  COMMAND ${CMAKE_COMMAND} "-DGENERATOR=$<TARGET_FILE:make_fisheye_block>"
          "-DPLUGIN=$<TARGET_FILE:uniat_fisheye>" "-DSHIPPED=${UNIAT_FISHEYE_BLOCK}"
          "-DOUT=${CMAKE_CURRENT_BINARY_DIR}/fisheye-block-regenerated"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/regenerate_block.cmake")
set_tests_properties(plugins.fisheye_block_regenerates PROPERTIES TIMEOUT 120)

# The library adjustment of the shipped block, after loading the plugin.
add_executable(plugins_fisheye_block_test fisheye_block_test.cc)
set_target_properties(plugins_fisheye_block_test PROPERTIES OUTPUT_NAME fisheye_block_test
  ENABLE_EXPORTS ON)
target_link_libraries(plugins_fisheye_block_test PRIVATE GTest::gtest_main uniat_io uniat_sim
  nlohmann_json::nlohmann_json)
add_dependencies(plugins_fisheye_block_test uniat_fisheye)
target_compile_definitions(plugins_fisheye_block_test PRIVATE
  UNIAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" UNIAT_FISHEYE_PLUGIN="$<TARGET_FILE:uniat_fisheye>")
gtest_discover_tests(plugins_fisheye_block_test TEST_PREFIX "plugins."
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}" DISCOVERY_TIMEOUT 60)

# --- the command line: `uniat --plugin=PATH` and UNIAT_PLUGIN_PATH, through
# ../cli/run_cli.cmake as uniat_cli_test does (tests "cli.plugin_*").
# ENV=NAME=VALUE runs uniat under `cmake -E env`; FILES: through
# run_cli_files.cmake (output folders and files).
function(uniat_plugin_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "FILES" "ENV" "CHECKS;ARGS")
  set(defines "")
  foreach(check IN LISTS T_CHECKS)
    list(APPEND defines "-D${check}")
  endforeach()
  set(env "")
  if(T_ENV)
    set(env ${CMAKE_COMMAND} -E env "${T_ENV}")
  endif()
  set(script run_cli.cmake)
  if(T_FILES)
    set(script run_cli_files.cmake)
  endif()
  add_test(NAME cli.plugin_${name}
    COMMAND ${CMAKE_COMMAND} ${defines} -P "${PROJECT_SOURCE_DIR}/tests/cli/${script}"
            -- ${env} $<TARGET_FILE:uniat> ${T_ARGS}
    WORKING_DIRECTORY "${UNIAT_CLI_OUT}")
  set_tests_properties(cli.plugin_${name} PROPERTIES TIMEOUT 60)
endfunction()

set(UNIAT_CLI_FISHEYE "--plugin=$<TARGET_FILE:uniat_fisheye>")
uniat_plugin_cli_test(models
  CHECKS EXPECT_EXIT=0 STDERR_EMPTY=ON
         "STDOUT_REGEX_1=\nF fisheye: fisheye camera, equidistant projection r = c\\*theta\n"
         "STDOUT_REGEX_2=\n  F fisheye X0 \\[m\\] default 0 adjustable — projection centre X\n"
         "STDOUT_REGEX_3=\n  F fisheye c \\[iu\\] default 1 fixed — fisheye constant"
         "STDOUT_REGEX_4=\nF frame: frame central perspective"
  ARGS models "${UNIAT_CLI_FISHEYE}")
uniat_plugin_cli_test(path_models
  ENV "UNIAT_PLUGIN_PATH=/nonexistent-is-not-here-either:$<TARGET_FILE_DIR:uniat_fisheye>"
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: plugin directory /nonexistent-is-not-here-either \\(UNIAT_PLUGIN_PATH\\): cannot open \\(No such file or directory\\)\n$"
  ARGS models)
uniat_plugin_cli_test(path_loads_every_library
  ENV "UNIAT_PLUGIN_PATH=$<TARGET_FILE_DIR:uniat_fisheye>"
  CHECKS EXPECT_EXIT=0 STDERR_EMPTY=ON "STDOUT_REGEX_1=\nF fisheye: "
  ARGS models)
# Repeated: the same library twice is one registration; a second, bad
# library after it is loaded too (gflags alone would keep only the last).
uniat_plugin_cli_test(repeated_same_library
  CHECKS EXPECT_EXIT=0 STDERR_EMPTY=ON "STDOUT_REGEX_1=\nF fisheye: "
  ARGS models "${UNIAT_CLI_FISHEYE}" --plugin "$<TARGET_FILE:uniat_fisheye>")
uniat_plugin_cli_test(repeated_with_duplicate_model
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "STDERR_REGEX_1=^uniat: plugin [^\n]*/libuniat_test_duplicate.so: a taking model \\(F\\) named 'frame' is already registered\n$"
  ARGS models "${UNIAT_CLI_FISHEYE}" "--plugin=$<TARGET_FILE:uniat_test_duplicate>")
uniat_plugin_cli_test(missing_library
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "STDERR_REGEX_1=^uniat: plugin [^\n]*/no_such_plugin.so: cannot open the library \\(No such file or directory\\)\n$"
  ARGS models "--plugin=${UNIAT_CLI_OUT}/no_such_plugin.so")
uniat_plugin_cli_test(without_entry_point
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "STDERR_REGEX_1=^uniat: plugin [^\n]*/libuniat_test_no_entry.so: not a uniat plugin \\(no entry point uniat_plugin_register; "
  ARGS models "--plugin=$<TARGET_FILE:uniat_test_no_entry>")
uniat_plugin_cli_test(not_a_plugin
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "STDERR_REGEX_1=^uniat: plugin [^\n]*/libuniat_test_no_version.so: not a uniat plugin \\(no uniat_plugin_interface_version\\(\\); "
  ARGS models "--plugin=$<TARGET_FILE:uniat_test_no_version>")
uniat_plugin_cli_test(interface_version_mismatch
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "STDERR_REGEX_1=^uniat: plugin [^\n]*/libuniat_test_wrong_version.so: built for plugin interface version [0-9]+, this uniat has version [0-9]+ \\(rebuild the plugin against this uniat's installed headers\\)\n$"
  ARGS models "--plugin=$<TARGET_FILE:uniat_test_wrong_version>")
uniat_plugin_cli_test(flag_without_path
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "STDERR_REGEX_1=^uniat: --plugin needs a PATH \\(--plugin=PATH\\)\n$"
  ARGS models --plugin)
# Any command: the failing plugin stops `adjust` before it reads anything.
uniat_plugin_cli_test(failing_entry_point_before_adjust
  FILES
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0 "KEEP_DIR=${UNIAT_CLI_OUT}/keep_plugin_failing"
         "STDERR_REGEX_1=^uniat: plugin [^\n]*/libuniat_test_failing.so: registering its models failed: calibration file not found\n$"
  ARGS adjust "${UNIAT_FISHEYE_BLOCK}/project.json" "--out=${UNIAT_CLI_OUT}/keep_plugin_failing"
       "--plugin=$<TARGET_FILE:uniat_test_failing>")
# The shipped block: without the plugin its model is unknown; with it,
# `uniat adjust` converges (the truth comparison: plugins.FisheyeBlock.*).
uniat_plugin_cli_test(adjust_fisheye_block_without_plugin
  FILES
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0 "KEEP_DIR=${UNIAT_CLI_OUT}/keep_no_plugin"
         "STDERR_REGEX_1=^uniat: [^\n]*fisheye-block/project.json:[0-9]+: [^\n]*'fisheye'"
  ARGS adjust "${UNIAT_FISHEYE_BLOCK}/project.json" "--out=${UNIAT_CLI_OUT}/keep_no_plugin")
set(_out "${UNIAT_CLI_OUT}/adjust_fisheye_block")
uniat_plugin_cli_test(adjust_fisheye_block
  FILES
  CHECKS EXPECT_EXIT=0 STDERR_EMPTY=ON "REMOVE_DIR=${_out}"
         "STDOUT_REGEX_1=^uniat adjust: 16 images, 482 points, 6822 observations; universal residual\n"
         "STDOUT_REGEX_2=Termination: CONVERGENCE"
         "STDOUT_REGEX_3=\nsigma0 (0\\.9[5-9]|1\\.0[0-4])[0-9]*, "
         "STDOUT_REGEX_4=\ncheck points: 6, RMSE X 0\\.00[0-2][0-9]* Y 0\\.00[0-2][0-9]* Z 0\\.00[0-2]"
         "FILES_EXIST=${_out}/report.md|${_out}/report.json|${_out}/images.txt|${_out}/points.txt|${_out}/residuals.txt"
         "JSON_FILE=${_out}/report.json" JSON_IMAGES=16
  ARGS adjust "${UNIAT_CLI_FISHEYE}" "${UNIAT_FISHEYE_BLOCK}/project.json" "--out=${_out}")

# --- docs/PLUGINS.md, literally: install this build into a temporary
# prefix, build the plugin out of tree with find_package(uniat), load it,
# adjust the shipped block (needs the whole build, as `make test` has it).
add_test(NAME plugins.walkthrough
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/walkthrough_test.sh"
          "${PROJECT_SOURCE_DIR}/docs/PLUGINS.md" "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}")
set_tests_properties(plugins.walkthrough PROPERTIES TIMEOUT 600
  PASS_REGULAR_EXPRESSION "walkthrough: ok")
