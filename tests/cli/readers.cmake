# Hostile inputs to the readers (issue 11, "Nothing lost, nothing crashes"):
# each run exits 1 with one line naming the file (and the line where the
# fault is in a line), leaves its input byte-identical (UNCHANGED) and an
# existing output folder as it was (KEEP_DIR). Big inputs are made at test
# time (WRITE_FILE), small ones are in data/cli/readers. Included at the end
# of the cli section of tests/CMakeLists.txt.

set(UNIAT_CLI_READERS_DATA "${CMAKE_CURRENT_SOURCE_DIR}/data/cli/readers")
set(UNIAT_CLI_READERS_OUT "${UNIAT_CLI_OUT}/readers")
file(MAKE_DIRECTORY "${UNIAT_CLI_READERS_OUT}")

# uniat_cli_readers_test(<name> CHECKS <check>=<value>... ARGS <uniat arguments>...)
# runs cli/readers_run.cmake (see its header); tests are named "cli.<name>".
function(uniat_cli_readers_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "" "" "CHECKS;ARGS")
  set(defines "")
  foreach(check IN LISTS T_CHECKS)
    list(APPEND defines "-D${check}")
  endforeach()
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} ${defines} -P "${CMAKE_CURRENT_SOURCE_DIR}/cli/readers_run.cmake"
            -- $<TARGET_FILE:uniat> ${T_ARGS}
    WORKING_DIRECTORY "${UNIAT_CLI_OUT}")
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 60)
endfunction()

# A 150 kB project whose "description" opens 50 000 arrays (it crashed
# `uniat segments` by SIGSEGV): refused at the line where the nesting
# passes 256, by every command that reads a project.
set(deep "${UNIAT_CLI_READERS_OUT}/deep.json")
foreach(command segments compare)
  uniat_cli_readers_test(${command}_deeply_nested_project
    CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
           "WRITE_FILE=${deep}"
           "WRITE_HEAD={\\n  \"uniat_project\": 1,\\n  \"angle_unit\": \"deg\",\\n  \"description\":\\n"
           "WRITE_REPEAT=%5B" WRITE_TIMES=50000 "WRITE_TAIL=\\n}\\n"
           "UNCHANGED=${deep}"
           "STDERR_REGEX_1=^uniat: [^\n]*/readers/deep.json:5: nesting deeper than 256 [^\n]*\n$"
    ARGS ${command} "${deep}")
endforeach()
uniat_cli_readers_test(adjust_deeply_nested_project
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "WRITE_FILE=${UNIAT_CLI_READERS_OUT}/deep_adjust.json"
         "WRITE_HEAD={\"description\": " "WRITE_REPEAT={\"a\":%5B" WRITE_TIMES=30000 "WRITE_TAIL=\\n"
         "UNCHANGED=${UNIAT_CLI_READERS_OUT}/deep_adjust.json"
         "KEEP_DIR=${UNIAT_CLI_READERS_OUT}/keep_deep"
         "STDERR_REGEX_1=^uniat: [^\n]*/readers/deep_adjust.json:1: nesting deeper than 256 [^\n]*\n$"
  ARGS adjust "${UNIAT_CLI_READERS_OUT}/deep_adjust.json" "--out=${UNIAT_CLI_READERS_OUT}/keep_deep")

# A BAL header announcing a billion observations over a 3 kB file (it gave
# std::bad_alloc): refused at the header before anything is allocated.
set(bal "${UNIAT_CLI_READERS_OUT}/huge_header.bal")
uniat_cli_readers_test(adjust_bal_header_beyond_the_file
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "WRITE_FILE=${bal}" "WRITE_HEAD=3 7 999999999\\n" "WRITE_REPEAT=0 1 10.5 20.5\\n"
         WRITE_TIMES=220
         "UNCHANGED=${bal}" "KEEP_DIR=${UNIAT_CLI_READERS_OUT}/keep_bal_header"
         "STDERR_REGEX_1=^uniat: [^\n]*/readers/huge_header.bal:1: the header announces 3 cameras, 7 points and 999999999 observations, which take at least [0-9]+ bytes; the file has [0-9]+\n$"
  ARGS adjust "${bal}" --input_format=bal "--out=${UNIAT_CLI_READERS_OUT}/keep_bal_header")

# Images nothing observes (they reached the adjustment: "image 1: no
# observed point and no format to build a table over", no file): refused by
# the reader at the image's line. BAL: camera 1's parameters start on line
# 12; COLMAP: image 9 is line 11 of images.txt.
set(bal "${UNIAT_CLI_READERS_DATA}/camera_without_observations.bal")
uniat_cli_readers_test(adjust_bal_camera_without_observations
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "UNCHANGED=${bal}" "KEEP_DIR=${UNIAT_CLI_READERS_OUT}/keep_bal_camera"
         "STDERR_REGEX_1=^uniat: [^\n]*/camera_without_observations.bal:12: image '1' \\(camera 1\\) has no observations\n$"
  ARGS adjust "${bal}" --input_format=bal "--out=${UNIAT_CLI_READERS_OUT}/keep_bal_camera")
set(colmap "${UNIAT_CLI_READERS_DATA}/colmap_image_without_observations")
uniat_cli_readers_test(adjust_colmap_image_without_observations
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "UNCHANGED=${colmap}/cameras.txt|${colmap}/images.txt|${colmap}/points3D.txt"
         "KEEP_DIR=${UNIAT_CLI_READERS_OUT}/keep_colmap_image"
         "STDERR_REGEX_1=^uniat: [^\n]*/colmap_image_without_observations/images.txt:11: image '9' has no observations \\(its POINTS2D line, 12, has no entry with a 3-D point\\)\n$"
  ARGS adjust "${colmap}" --input_format=colmap "--out=${UNIAT_CLI_READERS_OUT}/keep_colmap_image")

# RPC offsets and scales outside their physical range (they were accepted):
# refused at their line of the RPC file (the rpc-pair block, one line edited).
set(UNIAT_CLI_RPC_PAIR "${PROJECT_SOURCE_DIR}/data/synthetic/rpc-pair")
foreach(case "height_scale;10;HEIGHT_SCALE: -750 meters;HEIGHT_SCALE must lie in \\(0, 100 km\\] \\(m\\), got -750"
             "lat_off;3;LAT_OFF: 200 degrees;LAT_OFF must lie in \\[-90, 90\\] \\(degrees\\), got 200")
  list(GET case 0 what)
  list(GET case 1 line)
  list(GET case 2 text)
  list(GET case 3 message)
  set(folder "${UNIAT_CLI_READERS_OUT}/rpc_${what}")
  uniat_cli_readers_test(compare_rpc_implausible_${what}
    CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
           "COPY_FROM=${UNIAT_CLI_RPC_PAIR}" "COPY_TO=${folder}"
           "EDIT_FILE=${folder}/west_RPC.TXT" "EDIT_LINE=${line}" "EDIT_TEXT=${text}"
           "UNCHANGED=${folder}/west_RPC.TXT|${folder}/project.json"
           "STDERR_REGEX_1=^uniat: [^\n]*/rpc_${what}/west_RPC.TXT:${line}: ${message}\n$"
    ARGS compare "${folder}/project.json")
endforeach()

# A GNSS prior on a fixed image (refused by the adjustment without naming
# gnss.txt): refused at its gnss.txt row. Line 47 of the frame block's
# project.json is its last member.
set(folder "${UNIAT_CLI_READERS_OUT}/gnss_fixed_image")
uniat_cli_readers_test(adjust_gnss_prior_on_a_fixed_image
  CHECKS EXPECT_EXIT=1 STDERR_ONE_LINE=ON STDOUT_LINES=0
         "COPY_FROM=${PROJECT_SOURCE_DIR}/data/synthetic/frame-block" "COPY_TO=${folder}"
         "EDIT_FILE=${folder}/project.json" EDIT_LINE=47
         "EDIT_TEXT=  \"uniat_project\": 1, \"adjustment\": {\"fixed_images\": [\"101\"]}"
         "UNCHANGED=${folder}/project.json|${folder}/gnss.txt"
         "KEEP_DIR=${UNIAT_CLI_READERS_OUT}/keep_gnss_fixed"
         "STDERR_REGEX_1=^uniat: [^\n]*/gnss_fixed_image/gnss.txt:2: image '101' is fixed in X0 Y0 Z0 \\(a \"fixed\" list or fixed_images names it\\): a GNSS prior on its projection centre would weigh nothing\n$"
  ARGS adjust "${folder}/project.json" "--out=${UNIAT_CLI_READERS_OUT}/keep_gnss_fixed")
