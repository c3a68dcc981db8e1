# GoogleTest programs, one per source file they test (../shared/STYLE.md):
#   uniat_add_test(models taking/frame_model_test)  ->  tests/models/taking/frame_model_test.cc,
# built as build/tests/models/frame_model_test, linked to GTest::gtest_main,
# uniat_<layer> and nlohmann_json (test_util.h reads the vector files) plus any
# further libraries given, its tests registered with ctest as
# "<layer>.<Suite>.<Test>" so that `ctest -R models` selects a layer. Data files
# are found through UNIAT_TEST_DATA_DIR (tests/data), not the working directory.

include(GoogleTest)

function(uniat_add_test layer path)
  get_filename_component(name "${path}" NAME)
  set(target "${layer}_${name}")
  add_executable(${target} "${layer}/${path}.cc")
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME "${name}"
    RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/${layer}")
  target_include_directories(${target} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_definitions(${target} PRIVATE
    UNIAT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  target_link_libraries(${target} PRIVATE
    GTest::gtest_main uniat_${layer} nlohmann_json::nlohmann_json ${ARGN})
  gtest_discover_tests(${target}
    TEST_PREFIX "${layer}."
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
    DISCOVERY_TIMEOUT 60)
endfunction()

# --- models (U in transforms/, F in taking/, G in corrections/)
# Some model tests run their model through the chain (universal).
foreach(path rotation_test rotation_convention_test
             taking/frame_model_test taking/polynomial_model_test taking/rpc_model_test
             taking/line_scanner/pushbroom_model_test
             taking/line_scanner/pushbroom_ephemeris_model_test
             taking/line_scanner/circular_orbit_pushbroom_model_test
             transforms/identity_transform_test transforms/helmert_transform_test
             transforms/curvature_refraction_transform_test transforms/map_projection_transform_test
             transforms/two_media_transform_test transforms/cylinder_transform_test
             corrections/affine_correction_test corrections/brown_correction_test
             corrections/brown_backward_correction_test corrections/lens_fit_test
             generated_model_test registry_test every_model_test)
  uniat_add_test(models ${path} uniat_universal)
endforeach()
uniat_add_test(models plugin_test uniat_universal)  # its libraries and settings: plugins/CMakeLists.txt

# --- universal: the chain, the Taylor form, segment tables, the choice
foreach(name chain_test taylor_form_test segment_table_test evaluation_choice_test)
  uniat_add_test(universal ${name})
endforeach()

# --- io
# The io and adjust tests read the demo block (data/synthetic/frame-demo)
# through UNIAT_SOURCE_DIR (io_test_util.h).
foreach(name text_table_test text_util_test xml_test json_document_test project_test atomic_file_test output_set_test
             bal_test report_test project_writer_test project_adjustment_test colmap_test
             colmap_binary_test
             model_data_test)
  uniat_add_test(io ${name} uniat_sim)  # some adjust simulated blocks
  target_compile_definitions(io_${name} PRIVATE UNIAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# Real third-party BAL problems, read from ../shared/data beside the
# checkout (never copied here); the tests skip where that folder is absent.
target_compile_definitions(io_bal_test PRIVATE
  UNIAT_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
# RPC files: real ones from ../shared/data/rpc (skipped where absent),
# synthetic and malformed ones in tests/data/rpc.
uniat_add_test(io rpc_file_test)
uniat_add_test(io rpc_writer_test)
target_compile_definitions(io_rpc_file_test PRIVATE
  UNIAT_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
# PhotoModeler exports: synthetic ones written by the test, the public DBAT
# projects from ../shared/data/dbat (skipped where absent).
uniat_add_test(io photomodeler_test)
target_compile_definitions(io_photomodeler_test PRIVATE
  UNIAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  UNIAT_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
# DigitalGlobe/Maxar metadata + the sampled-ephemeris pushbroom on the real
# rpc_WV3.xml (skipped where absent); malformed files in tests/data/dg.
uniat_add_test(io dg_metadata_test)
target_compile_definitions(io_dg_metadata_test PRIVATE
  UNIAT_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

# --- adjust
# uniat_io reads the demo block the adjust tests run on.
foreach(name block_test compare_test segments_test universal_residual_test adjustment_test
             parameter_space_test plausibility_test
             precision_test table_refresh_test statistics_test)
  uniat_add_test(adjust ${name} uniat_io uniat_sim)
  target_compile_definitions(adjust_${name} PRIVATE UNIAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# --- sim: the synthetic blocks (their tests adjust them and read their files)
foreach(name simulate_test simulate_object_systems_test simulate_satellite_test simulate_rpc_test
             simulate_convergent_test)
  uniat_add_test(sim ${name} uniat_io)
  target_compile_definitions(sim_${name} PRIVATE UNIAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# --- cli
# The real `uniat` binary through CTest. uniat_cli_test(<name> CHECKS <check>=<value>...
# ARGS <uniat arguments>...) runs cli/run_cli.cmake, which checks the exit code,
# stdout, stderr and files (see its header); tests are named "cli.<name>".
set(UNIAT_CLI_DEMO "${PROJECT_SOURCE_DIR}/data/synthetic/frame-demo/project.json")
set(UNIAT_CLI_DATA "${CMAKE_CURRENT_SOURCE_DIR}/data/cli")
set(UNIAT_CLI_OUT "${CMAKE_CURRENT_BINARY_DIR}/cli")
file(MAKE_DIRECTORY "${UNIAT_CLI_OUT}")

function(uniat_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "" "" "CHECKS;ARGS")
  set(defines "")
  foreach(check IN LISTS T_CHECKS)
    list(APPEND defines "-D${check}")
  endforeach()
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} ${defines} -P "${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli.cmake"
            -- $<TARGET_FILE:uniat> ${T_ARGS}
    WORKING_DIRECTORY "${UNIAT_CLI_OUT}")
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 60)
endfunction()

# The demo block: every image within tolerance (PASS_REGULAR_EXPRESSION alone
# ignores the exit code, so a failing image must not print its verdict either).
add_test(NAME cli.compare_demo COMMAND uniat compare "${UNIAT_CLI_DEMO}")
set_tests_properties(cli.compare_demo PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "18 image\\(s\\), [0-9]+ segment\\(s\\); worst [0-9.e-]+ of the tolerance; all within tolerance"
  FAIL_REGULAR_EXPRESSION "ABOVE TOLERANCE|not ok")

uniat_cli_test(compare_json
  CHECKS EXPECT_EXIT=0
         "STDOUT_REGEX_1=^\\| image \\| segments \\| points \\| grid \\|"
         "STDOUT_REGEX_2=\\| 306 \\| [0-9]+ \\| [0-9]+ \\| [0-9]+ \\| [0-9.e-]+ \\| [0-9.e-]+ \\| 0.001 \\| px \\| ok \\|"
         "STDOUT_REGEX_3=all within tolerance"
         STDERR_EMPTY=ON
         "REMOVE=${UNIAT_CLI_OUT}/compare.json"
         "JSON_FILE=${UNIAT_CLI_OUT}/compare.json" JSON_IMAGES=18 JSON_OK=ON
         "ABSENT_GLOB=${UNIAT_CLI_OUT}/compare.json.tmp*"
  ARGS compare "${UNIAT_CLI_DEMO}" "--json=${UNIAT_CLI_OUT}/compare.json")
uniat_cli_test(compare_json_into_missing_directory
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: [^\n]*/no_such_dir/compare.json: cannot write \\(No such file or directory\\)"
         "ABSENT=${UNIAT_CLI_OUT}/no_such_dir"
  ARGS compare "${UNIAT_CLI_DEMO}" "--json=${UNIAT_CLI_OUT}/no_such_dir/compare.json")
uniat_cli_test(compare_grid_too_small
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON "STDERR_REGEX_1=^uniat: compare: --grid must be >= 2"
  ARGS compare "${UNIAT_CLI_DEMO}" --grid=1)
uniat_cli_test(compare_two_projects
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: compare: expected exactly one PROJECT file"
  ARGS compare "${UNIAT_CLI_DEMO}" "${UNIAT_CLI_DEMO}")

# `uniat segments`: the frame block (cartesian) is one exact segment per
# image; the demo block's curvature + refraction is a closed form cheaper
# than a table: evaluated directly unless a table is asked for.
set(UNIAT_CLI_BLOCK "${PROJECT_SOURCE_DIR}/data/synthetic/frame-block/project.json")
uniat_cli_test(segments_frame_block
  CHECKS EXPECT_EXIT=0
         "STDOUT_REGEX_1=^\\| image \\| evaluation \\| segments \\|"
         "STDOUT_REGEX_2=\\| 101 \\| table \\(exact\\) \\| 1 \\|"
         "STDOUT_REGEX_3=24 image\\(s\\): 24 tabulated, 0 evaluated directly; 24 segment\\(s\\)"
         "REMOVE=${UNIAT_CLI_OUT}/segments.json"
         "JSON_FILE=${UNIAT_CLI_OUT}/segments.json" JSON_IMAGES=24 JSON_OK=ON
  ARGS segments "${UNIAT_CLI_BLOCK}" "--json=${UNIAT_CLI_OUT}/segments.json")
uniat_cli_test(segments_demo_table_requested
  CHECKS EXPECT_EXIT=0
         "STDOUT_REGEX_1=\\| 101 \\| table \\| [0-9]+ \\| [0-9.e+]+ × [0-9.e+]+ × 250 \\|"
         "STDOUT_REGEX_2=1 image\\(s\\): 1 tabulated, 0 evaluated directly; every table within tolerance"
  ARGS segments "${UNIAT_CLI_DEMO}" --image=101 --evaluation=table)
uniat_cli_test(segments_demo_direct
  CHECKS EXPECT_EXIT=0
         "STDOUT_REGEX_1=\\| 101 \\| direct \\| 0 \\|"
  ARGS segments "${UNIAT_CLI_DEMO}" --image=101 --evaluation=direct)
uniat_cli_test(segments_unknown_image
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON "STDERR_REGEX_1=^uniat: segments: no image 'X' in "
  ARGS segments "${UNIAT_CLI_DEMO}" --image=X)
uniat_cli_test(segments_bad_evaluation
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: --evaluation must be auto, table or direct, not 'fast'"
  ARGS segments "${UNIAT_CLI_DEMO}" --evaluation=fast)

# `uniat project`: one line "id x y" per point, in the file's order. The
# universal values are within the table tolerance (1e-3 px) of the rigorous
# ones, P005 rigorous = 2829.58059118 2015.12298895 px.
set(UNIAT_CLI_LINE "^P[0-9]+ -?[0-9][0-9.e+-]* -?[0-9][0-9.e+-]*$")
uniat_cli_test(project_image
  CHECKS EXPECT_EXIT=0 STDOUT_LINES=5 "STDOUT_LINE_REGEX=${UNIAT_CLI_LINE}"
         "STDOUT_REGEX_1=^P005 2829\\.5[78][0-9]* 2015\\.12[0-9]*\n"
         "STDOUT_REGEX_2=^P005 [^\n]*\nP020 [^\n]*\nP078 [^\n]*\nP110 [^\n]*\nP128 [^\n]*\n$"
         "STDERR_REGEX_1=^image 101: [0-9]+ segment\\(s\\), max sampled error [0-9.e-]+ px\n$"
  ARGS project "${UNIAT_CLI_DEMO}" --image=101 "--points=${UNIAT_CLI_DATA}/points.txt")
uniat_cli_test(project_image_rigorous
  CHECKS EXPECT_EXIT=0 STDOUT_LINES=5 "STDOUT_LINE_REGEX=${UNIAT_CLI_LINE}"
         "STDOUT_REGEX_1=^P005 2829\\.58059118 2015\\.12298895\n"
         STDERR_EMPTY=ON
  ARGS project "${UNIAT_CLI_DEMO}" --image=101 "--points=${UNIAT_CLI_DATA}/points.txt" --rigorous)
uniat_cli_test(project_backward_lens_model
  CHECKS EXPECT_EXIT=0 STDOUT_LINES=5 "STDOUT_LINE_REGEX=${UNIAT_CLI_LINE}"
         "STDERR_REGEX_1=image 101: correction 'brown-backward' corrects the observation \\(backward\\); projecting inverts it by Newton to 1e-10 px\n"
  ARGS project "${UNIAT_CLI_DATA}/backward.json" --image=101 "--points=${UNIAT_CLI_DATA}/points.txt")
uniat_cli_test(project_unprojectable_point
  CHECKS EXPECT_EXIT=3 STDOUT_LINES=1 "STDOUT_REGEX_1=^P005 "
         "STDERR_REGEX_1=uniat: point P999 does not project into image 101\n"
  ARGS project "${UNIAT_CLI_DEMO}" --image=101 "--points=${UNIAT_CLI_DATA}/points_unprojectable.txt")

uniat_cli_test(models
  CHECKS EXPECT_EXIT=0
         "STDOUT_REGEX_1=\nF frame: frame central perspective"
         "STDOUT_REGEX_2=\nG brown: Brown radial"
         "STDOUT_REGEX_5=\n  G brown-backward is backward: corrects the observation"
         "STDOUT_REGEX_6=\n  G brown is forward: evaluated at the ideal point"
         "STDOUT_REGEX_3=\nU helmert: "
         "STDOUT_REGEX_4=\n  F frame c \\[iu\\] default 1 fixed"
  ARGS models)
uniat_cli_test(help
  CHECKS EXPECT_EXIT=0 "STDOUT_REGEX_1=usage:.*uniat project PROJECT --image=ID --points=FILE"
  ARGS help)

# Bad inputs: a non-zero exit and one line on stderr that says what and where.
uniat_cli_test(no_arguments
  CHECKS EXPECT_EXIT=1 "STDERR_REGEX_1=usage:" STDOUT_LINES=0)
uniat_cli_test(junk_flag
  CHECKS EXPECT_EXIT=nonzero STDERR_ONE_LINE=ON "STDERR_REGEX_1=unknown command line flag 'junk'"
  ARGS --junk)
uniat_cli_test(unknown_command
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: unknown command 'frobnicate' \\(project, compare, [^)]*models\\)"
  ARGS frobnicate "${UNIAT_CLI_DEMO}")
uniat_cli_test(missing_project_file
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: [^\n]*/does_not_exist.json: cannot open the file"
  ARGS compare "${UNIAT_CLI_OUT}/does_not_exist.json")
uniat_cli_test(malformed_json
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: [^\n]*/malformed.json:5: malformed JSON: [^\n]*expected '}'"
  ARGS compare "${UNIAT_CLI_DATA}/malformed.json")
uniat_cli_test(unknown_parameter
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: [^\n]*/bad_param.json:8: model 'frame' has no parameter 'focal'"
  ARGS compare "${UNIAT_CLI_DATA}/bad_param.json")
uniat_cli_test(bad_prior_row
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: [^\n]*/bad_priors.txt:2: 'sigma' must be > 0, got -1"
  ARGS compare "${PROJECT_SOURCE_DIR}/tests/io/data/bad_priors.json")
uniat_cli_test(number_overflow_in_json
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: [^\n]*/overflow.json:7: "
  ARGS compare "${UNIAT_CLI_DATA}/overflow.json")
uniat_cli_test(unknown_image
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "STDERR_REGEX_1=^uniat: project: no image '999' in [^\n]*/frame-demo/project.json"
  ARGS project "${UNIAT_CLI_DEMO}" --image=999 "--points=${UNIAT_CLI_DATA}/points.txt")
uniat_cli_test(project_without_image
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON "STDERR_REGEX_1=^uniat: project: --image=ID is required"
  ARGS project "${UNIAT_CLI_DEMO}" "--points=${UNIAT_CLI_DATA}/points.txt")
uniat_cli_test(points_with_nan
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "STDERR_REGEX_1=^uniat: [^\n]*/points_nan.txt:3: column 'Y': 'nan' is not finite"
  ARGS project "${UNIAT_CLI_DEMO}" --image=101 "--points=${UNIAT_CLI_DATA}/points_nan.txt")
uniat_cli_test(points_short_row
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "STDERR_REGEX_1=^uniat: [^\n]*/points_short.txt:4: expected 'id X Y Z', got 3 field\\(s\\)"
  ARGS project "${UNIAT_CLI_DEMO}" --image=101 "--points=${UNIAT_CLI_DATA}/points_short.txt")
uniat_cli_test(points_duplicate_id
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: [^\n]*/points_duplicate.txt:3: duplicate point id 'P005'"
  ARGS project "${UNIAT_CLI_DEMO}" --image=101 "--points=${UNIAT_CLI_DATA}/points_duplicate.txt")
uniat_cli_test(points_file_missing
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: [^\n]*/no_points.txt: cannot open the file"
  ARGS project "${UNIAT_CLI_DEMO}" --image=101 "--points=${UNIAT_CLI_OUT}/no_points.txt")

# --- cli: adjust, simulate, convert
# uniat_cli_files_test(<name> CHECKS ... ARGS ...) is uniat_cli_test through
# cli/run_cli_files.cmake, which also prepares inputs and output folders and
# checks written files (see its header). A run that must fail gets an
# existing output folder (KEEP_DIR, holding a marker file) and must leave it
# exactly as it was. cli/tiny.bal: 4 cameras x 12 points, every point in
# every camera, BAL's projection + N(0, 0.3 px), start values perturbed.
set(UNIAT_CLI_FRAME_BLOCK "${PROJECT_SOURCE_DIR}/data/synthetic/frame-block")
set(UNIAT_CLI_ADJUST_FILES "report.md|report.json|images.txt|points.txt|residuals.txt")
function(uniat_cli_files_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "" "" "CHECKS;ARGS")
  set(defines "")
  foreach(check IN LISTS T_CHECKS)
    list(APPEND defines "-D${check}")
  endforeach()
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} ${defines} -P "${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli_files.cmake"
            -- $<TARGET_FILE:uniat> ${T_ARGS}
    WORKING_DIRECTORY "${UNIAT_CLI_OUT}")
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 60)
endfunction()
# "a|b" -> "dir/a|dir/b"
function(uniat_cli_in dir files out)
  string(REPLACE "|" "|${dir}/" joined "${dir}/${files}")
  set(${out} "${joined}" PARENT_SCOPE)
endfunction()

# simulate, then adjust what it wrote (a CTest fixture).
uniat_cli_files_test(simulate_frame_block
  CHECKS EXPECT_EXIT=0 STDERR_EMPTY=ON "REMOVE_DIR=${UNIAT_CLI_OUT}/sim5"
         "STDOUT_REGEX_1=seed 5: 24 images, [0-9]+ points, [0-9]+ observations -> [^\n]*/sim5/project.json\n"
         "FILES_EXIST=${UNIAT_CLI_OUT}/sim5/project.json|${UNIAT_CLI_OUT}/sim5/observations.txt|${UNIAT_CLI_OUT}/sim5/truth_points.txt"
         "ABSENT_GLOB=${UNIAT_CLI_OUT}/sim5/*.tmp*"
  ARGS simulate frame-block "--out=${UNIAT_CLI_OUT}/sim5" --seed=5)
set_tests_properties(cli.simulate_frame_block PROPERTIES FIXTURES_SETUP uniat_cli_sim5)
uniat_cli_in("${UNIAT_CLI_OUT}/adjust_sim5" "${UNIAT_CLI_ADJUST_FILES}" files)
uniat_cli_files_test(adjust_simulated
  CHECKS EXPECT_EXIT=0 "REMOVE_DIR=${UNIAT_CLI_OUT}/adjust_sim5"
         "STDOUT_REGEX_1=^uniat adjust: 24 images, [0-9]+ points, [0-9]+ observations; universal residual\n"
         "STDOUT_REGEX_2=Termination: CONVERGENCE"
         "STDOUT_REGEX_3=\ndatum: control points and projection-centre priors\n"
         "FILES_EXIST=${files}"
         "JSON_FILE=${UNIAT_CLI_OUT}/adjust_sim5/report.json" JSON_IMAGES=24
         "ABSENT_GLOB=${UNIAT_CLI_OUT}/adjust_sim5/*.tmp*"
  ARGS adjust "${UNIAT_CLI_OUT}/sim5/project.json" "--out=${UNIAT_CLI_OUT}/adjust_sim5")
uniat_cli_in("${UNIAT_CLI_OUT}/adjust_sim5_rigorous" "${UNIAT_CLI_ADJUST_FILES}" files)
uniat_cli_files_test(adjust_simulated_rigorous
  CHECKS EXPECT_EXIT=0 "REMOVE_DIR=${UNIAT_CLI_OUT}/adjust_sim5_rigorous"
         "STDOUT_REGEX_1=observations; rigorous residual\n"
         "STDOUT_REGEX_2=Termination: CONVERGENCE"
         "FILES_EXIST=${files}"
         "FILE_REGEX_FILE=${UNIAT_CLI_OUT}/adjust_sim5_rigorous/report.json"
         "FILE_REGEX=\"residual\": \"rigorous\""
  ARGS adjust "${UNIAT_CLI_OUT}/sim5/project.json" "--out=${UNIAT_CLI_OUT}/adjust_sim5_rigorous"
       --residual=rigorous)
set_tests_properties(cli.adjust_simulated cli.adjust_simulated_rigorous PROPERTIES
  FIXTURES_REQUIRED uniat_cli_sim5)
# The reliability columns and figures (issue 13); a bad --snooping.
uniat_cli_files_test(adjust_simulated_reliability
  CHECKS EXPECT_EXIT=0 "REMOVE_DIR=${UNIAT_CLI_OUT}/adjust_sim5_reliability"
         "FILE_REGEX_FILE=${UNIAT_CLI_OUT}/adjust_sim5_reliability/residuals.txt"
         "FILE_REGEX=\n# image point vx vy normalised flag r_x r_y w_x w_y [^\n]*\n[^ ]+ [^ ]+ [^ ]+ [^ ]+ [^ ]+ [01] 0\\.[0-9]+ 0\\.[0-9]+ -?[0-9.e-]+ -?[0-9.e-]+\n"
  ARGS adjust "${UNIAT_CLI_OUT}/sim5/project.json" "--out=${UNIAT_CLI_OUT}/adjust_sim5_reliability")
uniat_cli_files_test(adjust_simulated_reliability_json
  CHECKS EXPECT_EXIT=0 "REMOVE_DIR=${UNIAT_CLI_OUT}/adjust_sim5_reliability_json"
         "FILE_REGEX_FILE=${UNIAT_CLI_OUT}/adjust_sim5_reliability_json/report.json"
         "FILE_REGEX=\"reliability\": {[^}]*\"computed\": true[^$]*\"timing\": {\n *\"precision_s\": [0-9.e-]+,\n *\"read_s\""
  ARGS adjust "${UNIAT_CLI_OUT}/sim5/project.json" "--out=${UNIAT_CLI_OUT}/adjust_sim5_reliability_json")
uniat_cli_files_test(adjust_bad_snooping
  CHECKS EXPECT_EXIT=1 "STDERR_REGEX_1=--snooping must be flag or iterate"
  ARGS adjust "${UNIAT_CLI_OUT}/sim5/project.json" "--out=${UNIAT_CLI_OUT}/adjust_sim5_bad_snooping"
       --snooping=sometimes)
set_tests_properties(cli.adjust_simulated_reliability cli.adjust_simulated_reliability_json
  cli.adjust_bad_snooping PROPERTIES FIXTURES_REQUIRED uniat_cli_sim5)


# The shipped frame block (data/synthetic/frame-block).
uniat_cli_in("${UNIAT_CLI_OUT}/adjust_frame_block" "${UNIAT_CLI_ADJUST_FILES}" files)
uniat_cli_files_test(adjust_frame_block
  CHECKS EXPECT_EXIT=0 "REMOVE_DIR=${UNIAT_CLI_OUT}/adjust_frame_block"
         "STDOUT_REGEX_1=Termination: CONVERGENCE"
         "STDOUT_REGEX_2=\ncheck points: 12, RMSE X "
         "FILES_EXIST=${files}"
         "JSON_FILE=${UNIAT_CLI_OUT}/adjust_frame_block/report.json" JSON_IMAGES=24
  ARGS adjust "${UNIAT_CLI_FRAME_BLOCK}/project.json" "--out=${UNIAT_CLI_OUT}/adjust_frame_block")

# The shipped object-system blocks, adjusted as shipped: UTM and cylinder
# (developed coordinates) also write their points as cartesian x = U(X̄);
# two-media's object system is cartesian already (U bends rays, not axes).
# pushbroom-pair: satellite images in UTM (data/synthetic/pushbroom-pair/README.md).
# rpc-pair: the same pair as RPC files with a bias (data/synthetic/rpc-pair/README.md).
foreach(kind utm-block two-media cylinder pushbroom-pair rpc-pair)
  set(out "${UNIAT_CLI_OUT}/adjust_${kind}")
  if(kind STREQUAL "two-media")
    uniat_cli_in("${out}" "${UNIAT_CLI_ADJUST_FILES}" files)
    set(wrote "STDOUT_REGEX_3=\nwrote [^\n]*residuals.txt}\n")
  else()
    uniat_cli_in("${out}" "${UNIAT_CLI_ADJUST_FILES}|points_cartesian.txt" files)
    set(wrote "STDOUT_REGEX_3=\nwrote [^\n]*points_cartesian.txt}\n")
  endif()
  # pushbroom-pair: its ephemeris (C0) comes as priors (priors.txt).
  set(datum "")
  if(kind STREQUAL "pushbroom-pair")
    set(datum "STDOUT_REGEX_4=\ndatum: control points and projection-centre priors\n")
  endif()
  uniat_cli_files_test(adjust_${kind}
    CHECKS EXPECT_EXIT=0 "REMOVE_DIR=${out}"
           "STDOUT_REGEX_1=Termination: CONVERGENCE"
           "STDOUT_REGEX_2=\nsigma0 (0\\.9[0-9]*|1\\.0[0-9]*|1), "
           "${wrote}"
           ${datum}
           "FILES_EXIST=${files}"
           "FILE_REGEX_FILE=${out}/report.md"
           "FILE_REGEX=## Object system"
    ARGS adjust "${PROJECT_SOURCE_DIR}/data/synthetic/${kind}/project.json" "--out=${out}")
endforeach()
uniat_cli_test(simulate_unknown_kind
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON
         "STDERR_REGEX_1=^uniat: simulate: unknown block 'moon' \\(frame-block, utm-block, two-media, cylinder, pushbroom-pair, rpc-pair\\)"
  ARGS simulate moon "--out=${UNIAT_CLI_OUT}/moon")

# BAL: adjust it directly, and convert bal -> project -> bal.
uniat_cli_in("${UNIAT_CLI_OUT}/adjust_tiny_bal" "${UNIAT_CLI_ADJUST_FILES}" files)
uniat_cli_files_test(adjust_bal
  CHECKS EXPECT_EXIT=0 STDERR_EMPTY=ON "REMOVE_DIR=${UNIAT_CLI_OUT}/adjust_tiny_bal"
         "STDOUT_REGEX_1=^uniat adjust: 4 images, 12 points, 48 observations; universal residual\n"
         "STDOUT_REGEX_2=Termination: CONVERGENCE"
         "FILES_EXIST=${files}"
         "JSON_FILE=${UNIAT_CLI_OUT}/adjust_tiny_bal/report.json" JSON_IMAGES=4
  ARGS adjust "${UNIAT_CLI_DATA}/tiny.bal" --input_format=bal "--out=${UNIAT_CLI_OUT}/adjust_tiny_bal")
uniat_cli_files_test(convert_bal_to_project
  CHECKS EXPECT_EXIT=0 STDERR_EMPTY=ON "REMOVE_DIR=${UNIAT_CLI_OUT}/tiny_bal_project"
         "STDOUT_REGEX_1=^wrote [^\n]*/tiny_bal_project\n$"
         "FILES_EXIST=${UNIAT_CLI_OUT}/tiny_bal_project/project.json|${UNIAT_CLI_OUT}/tiny_bal_project/observations.txt"
  ARGS convert "${UNIAT_CLI_DATA}/tiny.bal" --input_format=bal --output_format=project
       "--out=${UNIAT_CLI_OUT}/tiny_bal_project")
set_tests_properties(cli.convert_bal_to_project PROPERTIES FIXTURES_SETUP uniat_cli_tiny_project)
uniat_cli_files_test(convert_project_to_bal
  CHECKS EXPECT_EXIT=0 STDERR_EMPTY=ON "REMOVE=${UNIAT_CLI_OUT}/tiny_roundtrip.bal"
         "STDOUT_REGEX_1=^wrote [^\n]*/tiny_roundtrip.bal\n$"
         "FILE_REGEX_FILE=${UNIAT_CLI_OUT}/tiny_roundtrip.bal" "FILE_REGEX=^4 12 48\n0 0 "
         "ABSENT_GLOB=${UNIAT_CLI_OUT}/tiny_roundtrip.bal.tmp*"
  ARGS convert "${UNIAT_CLI_OUT}/tiny_bal_project/project.json" --input_format=project
       --output_format=bal "--out=${UNIAT_CLI_OUT}/tiny_roundtrip.bal")
set_tests_properties(cli.convert_project_to_bal PROPERTIES FIXTURES_REQUIRED uniat_cli_tiny_project)

# COLMAP binary: transcoded to text (exactly), and a truncated file named
# with its offset.
uniat_cli_files_test(convert_colmap_binary_to_text
  CHECKS EXPECT_EXIT=0 "REMOVE_DIR=${UNIAT_CLI_OUT}/colmap_text"
         "STDERR_REGEX_1=model_bin/cameras.bin:152: camera 7 is used by no image; dropped"
         "FILES_EXIST=${UNIAT_CLI_OUT}/colmap_text/cameras.txt|${UNIAT_CLI_OUT}/colmap_text/images.txt|${UNIAT_CLI_OUT}/colmap_text/points3D.txt"
         "FILE_REGEX_FILE=${UNIAT_CLI_OUT}/colmap_text/cameras.txt"
         "FILE_REGEX=\n1 OPENCV 1920 1080 1500 1500 960.5 540.25 -0.081000000000000003 "
         "UNCHANGED_DIRS=${CMAKE_CURRENT_SOURCE_DIR}/data/colmap/model_bin"
  ARGS convert "${CMAKE_CURRENT_SOURCE_DIR}/data/colmap/model_bin" --input_format=colmap-binary
       --output_format=colmap "--out=${UNIAT_CLI_OUT}/colmap_text")
uniat_cli_files_test(adjust_colmap_binary
  CHECKS EXPECT_EXIT=0 "REMOVE_DIR=${UNIAT_CLI_OUT}/adjust_colmap_binary"
         "STDOUT_REGEX_1=uniat adjust: 4 images, 6 points"
  ARGS adjust "${CMAKE_CURRENT_SOURCE_DIR}/data/colmap/model_bin" --input_format=colmap-binary
       "--out=${UNIAT_CLI_OUT}/adjust_colmap_binary")

# A lens model fitted to another: forward Brown of the frame block as
# backward Brown, the fit's RMS printed.
uniat_cli_files_test(convert_fit_lens_model
  CHECKS EXPECT_EXIT=0 STDERR_EMPTY=ON "REMOVE_DIR=${UNIAT_CLI_OUT}/fit_lens_model"
         "STDOUT_REGEX_1=^camera cam: brown -> brown-backward, fit RMS 0\\.000[0-9]+ max 0\\.00[0-9]+ px\n"
         "FILE_REGEX_FILE=${UNIAT_CLI_OUT}/fit_lens_model/project.json"
         "FILE_REGEX=\"model\": \"brown-backward\""
  ARGS convert "${PROJECT_SOURCE_DIR}/data/synthetic/frame-block/project.json"
       --fit_lens_model=brown-backward "--out=${UNIAT_CLI_OUT}/fit_lens_model")

# Bad flags: exit 1, one line, the output folder untouched.
uniat_cli_files_test(adjust_without_out
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "STDERR_REGEX_1=^uniat: adjust: --out=DIR is required\n$"
  ARGS adjust "${UNIAT_CLI_FRAME_BLOCK}/project.json")
uniat_cli_files_test(convert_without_out
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "STDERR_REGEX_1=^uniat: convert: --out is required"
  ARGS convert "${UNIAT_CLI_DATA}/tiny.bal" --input_format=bal --output_format=project)
uniat_cli_files_test(adjust_unknown_residual
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0 "KEEP_DIR=${UNIAT_CLI_OUT}/keep_residual"
         "STDERR_REGEX_1=^uniat: adjust: --residual must be universal or rigorous\n$"
  ARGS adjust "${UNIAT_CLI_FRAME_BLOCK}/project.json" "--out=${UNIAT_CLI_OUT}/keep_residual"
       --residual=exact)
uniat_cli_files_test(adjust_unknown_linear_solver
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0 "KEEP_DIR=${UNIAT_CLI_OUT}/keep_solver"
         "STDERR_REGEX_1=^uniat: adjust: unknown linear_solver 'magic' \\("
  ARGS adjust "${UNIAT_CLI_FRAME_BLOCK}/project.json" "--out=${UNIAT_CLI_OUT}/keep_solver"
       --linear_solver=magic)
uniat_cli_files_test(adjust_unknown_robustify
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0 "KEEP_DIR=${UNIAT_CLI_OUT}/keep_robustify"
         "STDERR_REGEX_1=^uniat: adjust: --robustify must be none, huber or cauchy\n$"
  ARGS adjust "${UNIAT_CLI_FRAME_BLOCK}/project.json" "--out=${UNIAT_CLI_OUT}/keep_robustify"
       --robustify=l1)
uniat_cli_files_test(adjust_unknown_input_format
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0 "KEEP_DIR=${UNIAT_CLI_OUT}/keep_format"
         "STDERR_REGEX_1=^uniat: --input_format must be project, bal, colmap, colmap-binary or photomodeler, not 'nvm'\n$"
  ARGS adjust "${UNIAT_CLI_FRAME_BLOCK}/project.json" "--out=${UNIAT_CLI_OUT}/keep_format"
       --input_format=nvm)
# BAL -> COLMAP -> adjust: the COLMAP model reads back and adjusts.
uniat_cli_test(convert_bal_to_colmap
  CHECKS EXPECT_EXIT=0 "STDOUT_REGEX_1=wrote "
  ARGS convert "${UNIAT_CLI_DATA}/tiny.bal" --input_format=bal --output_format=colmap
       "--out=${UNIAT_CLI_OUT}/tiny_colmap")
uniat_cli_test(adjust_colmap
  CHECKS EXPECT_EXIT=0 "STDOUT_REGEX_1=CONVERGENCE"
  ARGS adjust "${UNIAT_CLI_OUT}/tiny_colmap" --input_format=colmap
       "--out=${UNIAT_CLI_OUT}/tiny_colmap_out")
set_tests_properties(cli.convert_bal_to_colmap PROPERTIES FIXTURES_SETUP tiny_colmap)
set_tests_properties(cli.adjust_colmap PROPERTIES FIXTURES_REQUIRED tiny_colmap)

# Bad project inputs: a copy of the frame block with one line edited; exit
# 1 with one line "file:line: ...", the output folder untouched. Line 6 of
# observations.txt is "107 CHK1 -2417.29330255 3360.74029178 0.5 0.5".
foreach(case malformed negative_sigma unknown_image)
  set(UNIAT_CLI_BAD_${case} "${UNIAT_CLI_OUT}/bad_${case}")
endforeach()
uniat_cli_files_test(adjust_malformed_observation
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "COPY_FROM=${UNIAT_CLI_FRAME_BLOCK}" "COPY_TO=${UNIAT_CLI_BAD_malformed}"
         "EDIT_FILE=${UNIAT_CLI_BAD_malformed}/observations.txt" EDIT_LINE=6
         "EDIT_TEXT=107 CHK1 -2417.29330255"
         "KEEP_DIR=${UNIAT_CLI_OUT}/keep_malformed"
         "STDERR_REGEX_1=^uniat: [^\n]*/bad_malformed/observations.txt:6: expected 'image point x y \\[sigma_x sigma_y\\]'\n$"
  ARGS adjust "${UNIAT_CLI_BAD_malformed}/project.json" "--out=${UNIAT_CLI_OUT}/keep_malformed")
uniat_cli_files_test(adjust_negative_sigma
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "COPY_FROM=${UNIAT_CLI_FRAME_BLOCK}" "COPY_TO=${UNIAT_CLI_BAD_negative_sigma}"
         "EDIT_FILE=${UNIAT_CLI_BAD_negative_sigma}/observations.txt" EDIT_LINE=6
         "EDIT_TEXT=107 CHK1 -2417.29330255 3360.74029178 -0.5 0.5"
         "KEEP_DIR=${UNIAT_CLI_OUT}/keep_negative_sigma"
         "STDERR_REGEX_1=^uniat: [^\n]*/bad_negative_sigma/observations.txt:6: 'sigma_x' must be > 0, got -0.5\n$"
  ARGS adjust "${UNIAT_CLI_BAD_negative_sigma}/project.json" "--out=${UNIAT_CLI_OUT}/keep_negative_sigma")
uniat_cli_files_test(adjust_observation_of_unknown_image
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "COPY_FROM=${UNIAT_CLI_FRAME_BLOCK}" "COPY_TO=${UNIAT_CLI_BAD_unknown_image}"
         "EDIT_FILE=${UNIAT_CLI_BAD_unknown_image}/observations.txt" EDIT_LINE=6
         "EDIT_TEXT=999 CHK1 -2417.29330255 3360.74029178 0.5 0.5"
         "KEEP_DIR=${UNIAT_CLI_OUT}/keep_unknown_image"
         "STDERR_REGEX_1=^uniat: [^\n]*/bad_unknown_image/observations.txt:6: unknown image '999'\n$"
  ARGS adjust "${UNIAT_CLI_BAD_unknown_image}/project.json" "--out=${UNIAT_CLI_OUT}/keep_unknown_image")
uniat_cli_files_test(adjust_image_without_observations
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "COPY_FROM=${UNIAT_CLI_FRAME_BLOCK}" "COPY_TO=${UNIAT_CLI_OUT}/bad_image_without_observations"
         "APPEND_FILE=${UNIAT_CLI_OUT}/bad_image_without_observations/images.txt"
         "APPEND_TEXT=999 cam 500000 5400000 1600 0 0 0"
         "KEEP_DIR=${UNIAT_CLI_OUT}/keep_image_without_observations"
         "STDERR_REGEX_1=^uniat: [^\n]*/bad_image_without_observations/(project\\.json|images\\.txt):[0-9]+: image '999' has no observations\n$"
  ARGS adjust "${UNIAT_CLI_OUT}/bad_image_without_observations/project.json"
       "--out=${UNIAT_CLI_OUT}/keep_image_without_observations")
include(cli/readers.cmake)

include(cli/nothing_lost.cmake)

# --- plugins (docs/PLUGINS.md): test libraries, the fisheye block, the walkthrough
add_subdirectory(plugins)
