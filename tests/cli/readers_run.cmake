# run_cli_files.cmake for hostile reader inputs: makes the input, records
# its bytes, runs and checks as run_cli_files.cmake does, and then checks
# that the input is byte-identical (a reader that refuses must not touch it).
#
#   cmake [-D<check>=<value>]... -P readers_run.cmake -- <program> [args...]
#
# Before the run (all optional, in this order):
#   COPY_FROM, COPY_TO   COPY_TO is removed and made a copy of folder COPY_FROM
#   EDIT_FILE, EDIT_LINE, EDIT_TEXT
#                        line EDIT_LINE (1-based) of EDIT_FILE becomes EDIT_TEXT
#   WRITE_FILE, WRITE_HEAD, WRITE_REPEAT, WRITE_TIMES, WRITE_TAIL
#                        WRITE_FILE is written as WRITE_HEAD, WRITE_REPEAT
#                        WRITE_TIMES times, WRITE_TAIL (big inputs are made
#                        at test time, not committed); in these, \\n is a
#                        newline and %5B, %5D are '[', ']' (an unbalanced '['
#                        would stop CMake from splitting the test's arguments)
#   UNCHANGED            '|'-separated files whose SHA-256 must be the same
#                        after the run
# Then every check of run_cli_files.cmake (KEEP_DIR, EXPECT_EXIT, ...).

if(DEFINED COPY_FROM AND DEFINED COPY_TO)
  file(REMOVE_RECURSE "${COPY_TO}")
  file(COPY "${COPY_FROM}/" DESTINATION "${COPY_TO}")
endif()
if(DEFINED EDIT_FILE)
  # By string positions, not as a CMake list: a JSON line's '[' would stop
  # list operations from splitting the lines (and ';' would split them).
  file(READ "${EDIT_FILE}" rest)
  set(head "")
  set(n 1)
  while(n LESS EDIT_LINE)
    string(FIND "${rest}" "\n" newline)
    if(newline EQUAL -1)
      message(FATAL_ERROR "readers_run: ${EDIT_FILE} has ${n} lines, cannot edit line ${EDIT_LINE}")
    endif()
    math(EXPR after "${newline} + 1")
    string(SUBSTRING "${rest}" 0 ${after} line)
    string(APPEND head "${line}")
    string(SUBSTRING "${rest}" ${after} -1 rest)
    math(EXPR n "${n} + 1")
  endwhile()
  string(FIND "${rest}" "\n" newline)
  if(newline EQUAL -1)
    set(tail "\n")
  else()
    string(SUBSTRING "${rest}" ${newline} -1 tail)
  endif()
  file(WRITE "${EDIT_FILE}" "${head}${EDIT_TEXT}${tail}")
endif()
if(DEFINED WRITE_FILE)
  set(body "")
  if(DEFINED WRITE_REPEAT AND DEFINED WRITE_TIMES)
    string(REPEAT "${WRITE_REPEAT}" ${WRITE_TIMES} body)
  endif()
  set(text "${WRITE_HEAD}${body}${WRITE_TAIL}")
  string(REPLACE "\\n" "\n" text "${text}")
  string(REPLACE "%5B" "[" text "${text}")
  string(REPLACE "%5D" "]" text "${text}")
  file(WRITE "${WRITE_FILE}" "${text}")
endif()

set(hashes "")
if(DEFINED UNCHANGED)
  string(REPLACE "|" ";" unchanged "${UNCHANGED}")
  foreach(path IN LISTS unchanged)
    if(NOT EXISTS "${path}")
      message(FATAL_ERROR "readers_run: no input ${path}")
    endif()
    file(SHA256 "${path}" h)
    list(APPEND hashes "${h}")
  endforeach()
endif()

# run_cli_files.cmake must not prepare the inputs a second time.
unset(COPY_FROM)
unset(COPY_FROM CACHE)
unset(COPY_TO)
unset(COPY_TO CACHE)
unset(EDIT_FILE)
unset(EDIT_FILE CACHE)
include("${CMAKE_CURRENT_LIST_DIR}/run_cli_files.cmake")  # stops on its failures

if(DEFINED UNCHANGED)
  set(changed "")
  foreach(path IN LISTS unchanged)
    list(FIND unchanged "${path}" i)
    list(GET hashes ${i} before)
    if(NOT EXISTS "${path}")
      string(APPEND changed "  ${path} was removed\n")
    else()
      file(SHA256 "${path}" after)
      if(NOT after STREQUAL before)
        string(APPEND changed "  ${path} was changed\n")
      endif()
    endif()
  endforeach()
  if(changed)
    message(FATAL_ERROR "the run changed its input:\n${changed}")
  endif()
endif()
