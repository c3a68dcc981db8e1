add_executable(uniat uniat.cc)
target_link_libraries(uniat PRIVATE uniat_io uniat_sim gflags)
