# --- cli: nothing lost (issue "nothing lost, nothing crashes")
# Every command keeps its inputs byte-identical (UNCHANGED_DIRS), refuses an
# output that is, contains or lies inside an input, keeps an earlier output
# set whole when a run fails, and refuses meaningless start values and
# unbounded flags with one line and a non-zero exit. Included from
# tests/CMakeLists.txt after uniat_cli_files_test is defined.

set(NL "${UNIAT_CLI_OUT}/nothing_lost")
set(NL_FB "${NL}/frame-block")  # a copy of the frame block the runs may not change
set(NL_ONE_LINE EXPECT_EXIT=1 STDERR_ONE_LINE=ON)

# Outputs onto inputs: refused, inputs unchanged.
uniat_cli_files_test(nothing_lost_compare_json_onto_a_table
  CHECKS ${NL_ONE_LINE} "COPY_FROM=${UNIAT_CLI_FRAME_BLOCK}" "COPY_TO=${NL}/compare_json"
         "UNCHANGED_DIRS=${NL}/compare_json"
         "STDERR_REGEX_1=^uniat: [^\n]*/compare_json/points.txt: is the input [^\n]*points.txt; choose another --out\n$"
  ARGS compare "${NL}/compare_json/project.json" "--json=${NL}/compare_json/points.txt")
uniat_cli_files_test(nothing_lost_segments_json_onto_the_project
  CHECKS ${NL_ONE_LINE} "COPY_FROM=${UNIAT_CLI_FRAME_BLOCK}" "COPY_TO=${NL}/segments_json"
         "UNCHANGED_DIRS=${NL}/segments_json"
         "STDERR_REGEX_1=^uniat: [^\n]*/segments_json/project.json: is the input"
  ARGS segments "${NL}/segments_json/project.json" "--json=${NL}/segments_json/project.json")
uniat_cli_files_test(nothing_lost_convert_project_into_its_folder
  CHECKS ${NL_ONE_LINE} "COPY_FROM=${UNIAT_CLI_FRAME_BLOCK}" "COPY_TO=${NL}/convert_project"
         "UNCHANGED_DIRS=${NL}/convert_project"
         "STDERR_REGEX_1=^uniat: [^\n]*/convert_project: contains the input [^\n]*; choose another --out\n$"
  ARGS convert "${NL}/convert_project/project.json" --output_format=project "--out=${NL}/convert_project")
uniat_cli_files_test(nothing_lost_convert_bal_onto_itself
  CHECKS ${NL_ONE_LINE} "COPY_FROM=${UNIAT_CLI_DATA}" "COPY_TO=${NL}/convert_bal"
         "UNCHANGED_DIRS=${NL}/convert_bal"
         "STDERR_REGEX_1=^uniat: [^\n]*/convert_bal/tiny.bal: is the input"
  ARGS convert "${NL}/convert_bal/tiny.bal" --input_format=bal --output_format=bal
       "--out=${NL}/convert_bal/tiny.bal")
uniat_cli_files_test(nothing_lost_convert_colmap_into_its_folder
  CHECKS ${NL_ONE_LINE} "COPY_FROM=${CMAKE_CURRENT_SOURCE_DIR}/data/colmap/model" "COPY_TO=${NL}/colmap"
         "UNCHANGED_DIRS=${NL}/colmap"
         "STDERR_REGEX_1=^uniat: [^\n]*/colmap: is the input [^\n]*/colmap; choose another --out\n$"
  ARGS convert "${NL}/colmap" --input_format=colmap --output_format=colmap "--out=${NL}/colmap")
uniat_cli_files_test(nothing_lost_convert_colmap_inside_its_folder
  CHECKS ${NL_ONE_LINE} "COPY_FROM=${CMAKE_CURRENT_SOURCE_DIR}/data/colmap/model" "COPY_TO=${NL}/colmap_sub"
         "UNCHANGED_DIRS=${NL}/colmap_sub"
         "STDERR_REGEX_1=^uniat: [^\n]*/colmap_sub/converted: lies inside the input folder"
  ARGS convert "${NL}/colmap_sub" --input_format=colmap --output_format=project
       "--out=${NL}/colmap_sub/converted")
uniat_cli_files_test(nothing_lost_adjust_into_the_project_folder
  CHECKS ${NL_ONE_LINE} STDOUT_LINES=0 "COPY_FROM=${UNIAT_CLI_FRAME_BLOCK}" "COPY_TO=${NL}/adjust_into"
         "UNCHANGED_DIRS=${NL}/adjust_into"
         "STDERR_REGEX_1=^uniat: adjust: [^\n]*/adjust_into: contains the input"
  ARGS adjust "${NL}/adjust_into/project.json" "--out=${NL}/adjust_into")

# An earlier output set survives a failed run whole, and a user's own files
# in the output folder survive a successful one.
uniat_cli_files_test(nothing_lost_first_output_set
  CHECKS EXPECT_EXIT=0 "REMOVE_DIR=${NL}/set"
         "FILES_EXIST=${NL}/set/report.json|${NL}/set/.uniat-output"
         "ABSENT_GLOB=${NL}/.set.uniat-*"
  ARGS adjust "${UNIAT_CLI_FRAME_BLOCK}/project.json" "--out=${NL}/set" --covariance=false)
set_tests_properties(cli.nothing_lost_first_output_set PROPERTIES FIXTURES_SETUP uniat_nl_set)
uniat_cli_files_test(nothing_lost_failed_run_keeps_the_set
  CHECKS ${NL_ONE_LINE} "COPY_FROM=${UNIAT_CLI_FRAME_BLOCK}" "COPY_TO=${NL}/below"
         "REPLACE_FILE=${NL}/below/images.txt" "REPLACE_FROM=5400000.04725 1597.4883244"
         "REPLACE_TO=5400000.04725 -1597.4883244"
         "UNCHANGED_DIRS=${NL}/set|${NL}/below"
         "STDERR_REGEX_1=^uniat: [^\n]*/below/observations.txt:[0-9]+: point [^\n]*: every point image 101 observes \\([0-9]+\\) lies behind it at the start values\n$"
         "ABSENT_GLOB=${NL}/.set.uniat-*"
  ARGS adjust "${NL}/below/project.json" "--out=${NL}/set")
set_tests_properties(cli.nothing_lost_failed_run_keeps_the_set PROPERTIES FIXTURES_REQUIRED uniat_nl_set)
uniat_cli_files_test(nothing_lost_rerun_keeps_a_users_notes
  CHECKS EXPECT_EXIT=0 "APPEND_FILE=${NL}/set/notes.txt" "APPEND_TEXT=my notes on this block"
         "FILE_REGEX_FILE=${NL}/set/notes.txt" "FILE_REGEX=^my notes on this block\n$"
         "FILES_EXIST=${NL}/set/report.json|${NL}/set/residuals.txt"
         "ABSENT_GLOB=${NL}/.set.uniat-*"
  ARGS adjust "${UNIAT_CLI_FRAME_BLOCK}/project.json" "--out=${NL}/set" --covariance=false)
set_tests_properties(cli.nothing_lost_rerun_keeps_a_users_notes PROPERTIES
  FIXTURES_REQUIRED uniat_nl_set DEPENDS cli.nothing_lost_failed_run_keeps_the_set)
uniat_cli_files_test(nothing_lost_out_holds_a_foreign_folder
  CHECKS ${NL_ONE_LINE} STDOUT_LINES=0 "UNCHANGED_DIRS=${UNIAT_CLI_DATA}"
         "STDERR_REGEX_1=^uniat: adjust: [^\n]* is not a file of a previous output set and cannot be kept; choose a new or empty --out\n$"
  ARGS adjust "${UNIAT_CLI_FRAME_BLOCK}/project.json" "--out=${CMAKE_CURRENT_SOURCE_DIR}/data")

# Meaningless start values: one line naming the file and line, no output.
function(nl_bad_start name file from to regex)
  uniat_cli_files_test(nothing_lost_${name}
    CHECKS ${NL_ONE_LINE} STDOUT_LINES=1
           "COPY_FROM=${UNIAT_CLI_FRAME_BLOCK}" "COPY_TO=${NL}/${name}"
           "REPLACE_FILE=${NL}/${name}/${file}" "REPLACE_FROM=${from}" "REPLACE_TO=${to}"
           "KEEP_DIR=${NL}/keep_${name}" "STDERR_REGEX_1=${regex}"
    ARGS adjust "${NL}/${name}/project.json" "--out=${NL}/keep_${name}")
endfunction()
nl_bad_start(observation_1e300 observations.txt "101 GCP1 1947.31350141" "101 GCP1 1e300"
  "^uniat: [^\n]*/observation_1e300/observations.txt:2: point GCP1 in image 101: the observation lies [0-9.e+]+ σ from its projection")
nl_bad_start(tiny_sigma observations.txt "101 GCP1 1947.31350141 -410.784129779 0.5 0.5"
  "101 GCP1 1e150 -410.784129779 1e-300 1e-300"
  "^uniat: [^\n]*/tiny_sigma/observations.txt:2: point GCP1 in image 101: the observation lies")
nl_bad_start(control_1e300 control.txt "GCP1 500198.004476" "GCP1 1e300"
  "^uniat: [^\n]*point GCP1: a coordinate is not finite or beyond 1e9")
nl_bad_start(principal_distance_1e308 project.json "\"c\": 16666.666666666668" "\"c\": 1e308"
  "^uniat: image 101: frame parameter c = 1e\\+308 is absurd")

# Bounds on numeric flags.
uniat_cli_test(nothing_lost_compare_grid_unbounded
  CHECKS ${NL_ONE_LINE} STDOUT_LINES=0
         "STDERR_REGEX_1=^uniat: compare: --grid must be >= 2 and <= 201, not 100000\n$"
  ARGS compare "${UNIAT_CLI_DEMO}" --grid=100000)
uniat_cli_test(nothing_lost_adjust_iterations_unbounded
  CHECKS ${NL_ONE_LINE} STDOUT_LINES=0 "ABSENT=${NL}/never"
         "STDERR_REGEX_1=^uniat: adjust: num_iterations must be in \\[0, 100000\\], not 2000000000\n$"
  ARGS adjust "${UNIAT_CLI_DEMO}" "--out=${NL}/never" --num_iterations=2000000000)
uniat_cli_test(nothing_lost_adjust_threads_unbounded
  CHECKS ${NL_ONE_LINE} STDOUT_LINES=0 "ABSENT=${NL}/never"
         "STDERR_REGEX_1=^uniat: adjust: num_threads must be in \\[0, 1024\\]"
  ARGS adjust "${UNIAT_CLI_DEMO}" "--out=${NL}/never" --num_threads=100000)
uniat_cli_test(nothing_lost_adjust_flag_threshold_infinite
  CHECKS ${NL_ONE_LINE} STDOUT_LINES=0 "ABSENT=${NL}/never"
         "STDERR_REGEX_1=^uniat: adjust: the robust loss scale and the flag threshold must be finite"
  ARGS adjust "${UNIAT_CLI_DEMO}" "--out=${NL}/never" --flag_threshold=inf)
uniat_cli_test(nothing_lost_simulate_negative_seed
  CHECKS ${NL_ONE_LINE} STDOUT_LINES=0 "ABSENT=${NL}/never"
         "STDERR_REGEX_1=^uniat: simulate: --seed must be >= 0, not -3\n$"
  ARGS simulate frame-block "--out=${NL}/never" --seed=-3)
