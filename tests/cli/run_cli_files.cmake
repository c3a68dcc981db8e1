# run_cli.cmake with files around the run: prepares inputs and an output
# folder before it, checks files after it.
#
#   cmake [-D<check>=<value>]... -P run_cli_files.cmake -- <program> [args...]
#
# Before the run (all optional):
#   COPY_FROM, COPY_TO  COPY_TO is removed and made a copy of folder COPY_FROM
#   EDIT_FILE, EDIT_LINE, EDIT_TEXT
#                       line EDIT_LINE (1-based) of EDIT_FILE becomes EDIT_TEXT
#   APPEND_FILE, APPEND_TEXT
#                       APPEND_TEXT and a newline appended to APPEND_FILE
#   REMOVE_DIR          a folder removed (an earlier run's output)
#   KEEP_DIR            made afresh holding marker.txt; afterwards it must hold
#                       exactly that file with the same content (a failed run
#                       leaves an existing output folder as it was)
# Then every check of run_cli.cmake (EXPECT_EXIT, STDOUT_REGEX_<n>, ...).
# After the run:
#   FILES_EXIST         '|'-separated paths that must exist
#   FILE_REGEX_FILE, FILE_REGEX
#                       the content of FILE_REGEX_FILE must match FILE_REGEX

if(DEFINED COPY_FROM AND DEFINED COPY_TO)
  file(REMOVE_RECURSE "${COPY_TO}")
  file(COPY "${COPY_FROM}/" DESTINATION "${COPY_TO}")
endif()
if(DEFINED EDIT_FILE)
  file(STRINGS "${EDIT_FILE}" lines)
  list(LENGTH lines n)
  if(EDIT_LINE LESS 1 OR EDIT_LINE GREATER n)
    message(FATAL_ERROR "run_cli_files: ${EDIT_FILE} has ${n} lines, cannot edit line ${EDIT_LINE}")
  endif()
  math(EXPR index "${EDIT_LINE} - 1")
  list(REMOVE_AT lines ${index})
  list(INSERT lines ${index} "${EDIT_TEXT}")
  string(REPLACE ";" "\n" text "${lines}")
  file(WRITE "${EDIT_FILE}" "${text}\n")
endif()
if(DEFINED APPEND_FILE)
  file(APPEND "${APPEND_FILE}" "${APPEND_TEXT}\n")
endif()
if(DEFINED REMOVE_DIR)
  file(REMOVE_RECURSE "${REMOVE_DIR}")
endif()
set(marker "an existing output folder: a failed run must leave it as it was\n")
if(DEFINED KEEP_DIR)
  file(REMOVE_RECURSE "${KEEP_DIR}")
  file(MAKE_DIRECTORY "${KEEP_DIR}")
  file(WRITE "${KEEP_DIR}/marker.txt" "${marker}")
endif()

include("${CMAKE_CURRENT_LIST_DIR}/run_cli.cmake")  # runs the command; stops on its failures

set(file_failures "")
if(DEFINED FILES_EXIST)
  string(REPLACE "|" ";" paths "${FILES_EXIST}")
  foreach(path IN LISTS paths)
    if(NOT EXISTS "${path}")
      string(APPEND file_failures "  ${path} was not written\n")
    endif()
  endforeach()
endif()
if(DEFINED FILE_REGEX_FILE)
  if(NOT EXISTS "${FILE_REGEX_FILE}")
    string(APPEND file_failures "  ${FILE_REGEX_FILE} was not written\n")
  else()
    file(READ "${FILE_REGEX_FILE}" content)
    if(NOT content MATCHES "${FILE_REGEX}")
      string(APPEND file_failures "  ${FILE_REGEX_FILE} does not match '${FILE_REGEX}'\n")
    endif()
  endif()
endif()
if(DEFINED KEEP_DIR)
  file(GLOB_RECURSE entries LIST_DIRECTORIES true RELATIVE "${KEEP_DIR}" "${KEEP_DIR}/*")
  if(NOT entries STREQUAL "marker.txt")
    string(APPEND file_failures "  ${KEEP_DIR} now holds: ${entries} (expected only marker.txt)\n")
  else()
    file(READ "${KEEP_DIR}/marker.txt" content)
    if(NOT content STREQUAL marker)
      string(APPEND file_failures "  ${KEEP_DIR}/marker.txt was changed\n")
    endif()
  endif()
endif()
if(file_failures)
  string(REPLACE ";" " " shown "${command}")
  message(FATAL_ERROR "${shown}\n${file_failures}--- exit code: ${rc}\n--- stdout:\n${out}--- stderr:\n${err}")
endif()
