# run_cli.cmake with files around the run: prepares inputs and an output
# folder before it, checks files after it.
#
#   cmake [-D<check>=<value>]... -P run_cli_files.cmake -- <program> [args...]
#
# Before the run (all optional):
#   COPY_FROM, COPY_TO  COPY_TO is removed and made a copy of folder COPY_FROM
#   EDIT_FILE, EDIT_LINE, EDIT_TEXT
#                       line EDIT_LINE (1-based) of EDIT_FILE becomes EDIT_TEXT
#   REPLACE_FILE, REPLACE_FROM, REPLACE_TO
#                       every REPLACE_FROM in REPLACE_FILE becomes REPLACE_TO
#                       (plain text: safe for JSON and for lines holding ';',
#                       which EDIT_LINE's CMake lists split)
#   APPEND_FILE, APPEND_TEXT
#                       APPEND_TEXT and a newline appended to APPEND_FILE
#   REMOVE_DIR          a folder removed (an earlier run's output)
#   KEEP_DIR            made afresh holding marker.txt; afterwards it must hold
#                       exactly that file with the same content (a failed run
#                       leaves an existing output folder as it was)
#   UNCHANGED_DIRS      '|'-separated folders whose every file (names and
#                       SHA-256 of the contents) must be the same afterwards:
#                       the inputs, and an earlier output set a run must keep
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
if(DEFINED REPLACE_FILE)
  file(READ "${REPLACE_FILE}" text)
  string(FIND "${text}" "${REPLACE_FROM}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "run_cli_files: '${REPLACE_FROM}' is not in ${REPLACE_FILE}")
  endif()
  string(REPLACE "${REPLACE_FROM}" "${REPLACE_TO}" text "${text}")
  file(WRITE "${REPLACE_FILE}" "${text}")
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

# "name=sha256;..." of every file under each UNCHANGED_DIRS folder.
function(uniat_dir_digest dirs out)
  set(digest "")
  string(REPLACE "|" ";" dir_list "${dirs}")
  foreach(dir IN LISTS dir_list)
    file(GLOB_RECURSE files LIST_DIRECTORIES false RELATIVE "${dir}" "${dir}/*" "${dir}/.*")
    list(SORT files)
    foreach(f IN LISTS files)
      file(SHA256 "${dir}/${f}" h)
      list(APPEND digest "${dir}/${f}=${h}")
    endforeach()
  endforeach()
  set(${out} "${digest}" PARENT_SCOPE)
endfunction()
if(DEFINED UNCHANGED_DIRS)
  uniat_dir_digest("${UNCHANGED_DIRS}" digest_before)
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
if(DEFINED UNCHANGED_DIRS)
  uniat_dir_digest("${UNCHANGED_DIRS}" digest_after)
  if(NOT digest_after STREQUAL digest_before)
    string(APPEND file_failures "  files changed under ${UNCHANGED_DIRS}:\n    before: ${digest_before}\n    after:  ${digest_after}\n")
  endif()
endif()
if(file_failures)
  string(REPLACE ";" " " shown "${command}")
  message(FATAL_ERROR "${shown}\n${file_failures}--- exit code: ${rc}\n--- stdout:\n${out}--- stderr:\n${err}")
endif()
