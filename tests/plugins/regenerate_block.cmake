# Runs the block generator into OUT and checks that every file it writes is
# byte for byte the shipped one in SHIPPED (the shipped block is what its
# generator and seed make).
#   cmake -DGENERATOR=... -DPLUGIN=... -DSHIPPED=... -DOUT=... -P regenerate_block.cmake
file(REMOVE_RECURSE "${OUT}")
execute_process(COMMAND "${GENERATOR}" "${PLUGIN}" "${OUT}" RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "generator failed (${rc}): ${out}${err}")
endif()
file(GLOB written RELATIVE "${OUT}" "${OUT}/*")
list(LENGTH written n)
if(n LESS 8)
  message(FATAL_ERROR "the generator wrote only: ${written}")
endif()
set(differ "")
foreach(f IN LISTS written)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${OUT}/${f}" "${SHIPPED}/${f}"
                  RESULT_VARIABLE same)
  if(NOT same EQUAL 0)
    list(APPEND differ "${f}")
  endif()
endforeach()
if(differ)
  message(FATAL_ERROR "${SHIPPED}: differs from what the generator writes: ${differ} "
                      "(regenerate: ${GENERATOR} ${PLUGIN} ${SHIPPED})")
endif()
message(STATUS "${n} files as shipped: ${written}")
