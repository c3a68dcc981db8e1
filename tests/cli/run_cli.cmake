# Runs one command line and checks its exit code, stdout, stderr and files.
#
#   cmake [-D<check>=<value>]... -P run_cli.cmake -- <program> [args...]
#
# Checks (all optional):
#   EXPECT_EXIT        exit code: a number (default 0) or "nonzero"
#   STDOUT_REGEX_<n>   n = 1..8: stdout must match (CMake regex; '.' matches newlines)
#   STDERR_REGEX_<n>   n = 1..8: stderr must match
#   STDOUT_NOT_REGEX   stdout must not match
#   STDERR_NOT_REGEX   stderr must not match
#   STDERR_ONE_LINE    ON: stderr is exactly one line ending in a newline
#   STDERR_EMPTY       ON: stderr is empty
#   STDOUT_LINES       the number of stdout lines
#   STDOUT_LINE_REGEX  every stdout line must match
#   REMOVE             a file removed before the run (an earlier run's output)
#   JSON_FILE          must exist afterwards and parse as JSON; then
#     JSON_IMAGES      the length of its "images" array
#     JSON_OK          the value of its "ok" member (ON/OFF)
#   ABSENT             a path that must not exist afterwards
#   ABSENT_GLOB        a glob that must match nothing afterwards (temporaries)
#   WORKING_DIRECTORY  where to run (default: the current directory)

set(command "")
set(after_separator FALSE)
math(EXPR last "${CMAKE_ARGC} - 1")
foreach(i RANGE 0 ${last})
  if(after_separator)
    list(APPEND command "${CMAKE_ARGV${i}}")
  elseif("${CMAKE_ARGV${i}}" STREQUAL "--")
    set(after_separator TRUE)
  endif()
endforeach()
if(NOT command)
  message(FATAL_ERROR "run_cli.cmake: no command after --")
endif()

if(DEFINED REMOVE)
  file(REMOVE "${REMOVE}")
endif()
if(NOT DEFINED WORKING_DIRECTORY)
  set(WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
endif()

execute_process(COMMAND ${command}
                WORKING_DIRECTORY "${WORKING_DIRECTORY}"
                RESULT_VARIABLE rc
                OUTPUT_VARIABLE out
                ERROR_VARIABLE err)

set(failures "")
function(fail text)  # a function: its argument is not re-parsed (regexes keep their backslashes)
  set(failures "${failures}  ${text}\n" PARENT_SCOPE)
endfunction()

if(NOT DEFINED EXPECT_EXIT)
  set(EXPECT_EXIT 0)
endif()
if(EXPECT_EXIT STREQUAL "nonzero")
  if(rc STREQUAL "0" OR NOT rc MATCHES "^[0-9]+$")
    fail("exit code ${rc}, expected a non-zero exit code")
  endif()
elseif(NOT rc STREQUAL "${EXPECT_EXIT}")
  fail("exit code ${rc}, expected ${EXPECT_EXIT}")
endif()

foreach(n 1 2 3 4 5 6 7 8)
  if(DEFINED STDOUT_REGEX_${n} AND NOT out MATCHES "${STDOUT_REGEX_${n}}")
    fail("stdout does not match '${STDOUT_REGEX_${n}}'")
  endif()
  if(DEFINED STDERR_REGEX_${n} AND NOT err MATCHES "${STDERR_REGEX_${n}}")
    fail("stderr does not match '${STDERR_REGEX_${n}}'")
  endif()
endforeach()
if(DEFINED STDOUT_NOT_REGEX AND out MATCHES "${STDOUT_NOT_REGEX}")
  fail("stdout matches '${STDOUT_NOT_REGEX}'")
endif()
if(DEFINED STDERR_NOT_REGEX AND err MATCHES "${STDERR_NOT_REGEX}")
  fail("stderr matches '${STDERR_NOT_REGEX}'")
endif()
if(STDERR_EMPTY AND NOT err STREQUAL "")
  fail("stderr is not empty")
endif()
if(STDERR_ONE_LINE)
  string(REGEX MATCHALL "\n" newlines "${err}")
  list(LENGTH newlines n_newlines)
  if(NOT n_newlines EQUAL 1 OR NOT err MATCHES "\n$")
    fail("stderr is not exactly one line (${n_newlines} newline(s))")
  endif()
endif()

if(DEFINED STDOUT_LINES OR DEFINED STDOUT_LINE_REGEX)
  string(REGEX REPLACE "\n$" "" body "${out}")
  if(body STREQUAL "")
    set(lines "")
  else()
    string(REPLACE ";" "\\;" body "${body}")
    string(REPLACE "\n" ";" lines "${body}")
  endif()
  list(LENGTH lines n_lines)
  if(DEFINED STDOUT_LINES AND NOT n_lines EQUAL STDOUT_LINES)
    fail("stdout has ${n_lines} line(s), expected ${STDOUT_LINES}")
  endif()
  if(DEFINED STDOUT_LINE_REGEX)
    foreach(line IN LISTS lines)
      if(NOT line MATCHES "${STDOUT_LINE_REGEX}")
        fail("stdout line '${line}' does not match '${STDOUT_LINE_REGEX}'")
      endif()
    endforeach()
  endif()
endif()

if(DEFINED JSON_FILE)
  if(NOT EXISTS "${JSON_FILE}")
    fail("${JSON_FILE} was not written")
  else()
    file(READ "${JSON_FILE}" json)
    string(JSON type ERROR_VARIABLE json_error TYPE "${json}")
    if(json_error)
      fail("${JSON_FILE} is not valid JSON: ${json_error}")
    else()
      if(DEFINED JSON_IMAGES)
        string(JSON n_images ERROR_VARIABLE json_error LENGTH "${json}" images)
        if(json_error OR NOT n_images EQUAL JSON_IMAGES)
          fail("${JSON_FILE}: 'images' has ${n_images} entries, expected ${JSON_IMAGES}")
        endif()
      endif()
      if(DEFINED JSON_OK)
        string(JSON ok ERROR_VARIABLE json_error GET "${json}" ok)
        if(json_error OR NOT ok STREQUAL JSON_OK)
          fail("${JSON_FILE}: 'ok' is '${ok}', expected ${JSON_OK}")
        endif()
      endif()
    endif()
  endif()
endif()
if(DEFINED ABSENT AND EXISTS "${ABSENT}")
  fail("${ABSENT} exists")
endif()
if(DEFINED ABSENT_GLOB)
  file(GLOB leftovers "${ABSENT_GLOB}")
  if(leftovers)
    fail("left behind: ${leftovers}")
  endif()
endif()

if(failures)
  string(REPLACE ";" " " shown "${command}")
  message(FATAL_ERROR "${shown}\n${failures}--- exit code: ${rc}\n--- stdout:\n${out}--- stderr:\n${err}")
endif()
