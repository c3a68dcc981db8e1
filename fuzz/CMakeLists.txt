# libFuzzer targets, one per reader (fuzz/README.md), built only in a
# UNIAT_FUZZ=ON configuration (clang; `make fuzz`, build-fuzz/). Each is
# build-fuzz/fuzz/<name>_fuzzer; its seeds are fuzz/corpus/<name>/, its
# dictionary fuzz/dict/<name>.dict where there is one.

function(uniat_add_fuzzer name source)
  add_executable(${name}_fuzzer ${source})
  target_link_libraries(${name}_fuzzer PRIVATE uniat_io nlohmann_json::nlohmann_json)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name}_fuzzer PRIVATE
    UNIAT_FUZZ_BASE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/base" ${ARGN})
endfunction()

uniat_add_fuzzer(project_json project_json_fuzzer.cc)
foreach(table images points observations control gnss priors attitude)
  uniat_add_fuzzer(table_${table} project_table_fuzzer.cc UNIAT_FUZZ_TABLE="${table}")
endforeach()
uniat_add_fuzzer(bal bal_fuzzer.cc)
uniat_add_fuzzer(colmap colmap_fuzzer.cc)
uniat_add_fuzzer(colmap_binary colmap_binary_fuzzer.cc)
uniat_add_fuzzer(photomodeler photomodeler_fuzzer.cc)
uniat_add_fuzzer(rpc_file rpc_file_fuzzer.cc)
uniat_add_fuzzer(dg_metadata dg_metadata_fuzzer.cc)
