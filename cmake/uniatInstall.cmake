# Installation and the CMake package for out-of-tree plugins (docs/PLUGINS.md):
#
#   <prefix>/bin/uniat                         the program (exports its symbols)
#   <prefix>/include/uniat/models/**.h         the model interfaces: a plugin
#                                              writes #include "models/generated_model.h"
#   <prefix>/lib/cmake/uniat/uniatConfig.cmake find_package(uniat) -> uniat::plugin_sdk
#
# uniat::plugin_sdk is header-only (INTERFACE): the include folder, C++17 and
# Ceres (with Eigen). A plugin resolves the few non-inline uniat symbols it
# uses (Model::ParamIndex, ModelRegistry::AddTakingModel, ...) from the uniat
# executable at load time, which is why uniat is linked with ENABLE_EXPORTS.

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The plugin interface version (models/plugin.h), recorded in the package.
file(STRINGS "${PROJECT_SOURCE_DIR}/src/models/plugin.h" _uniat_version_line
     REGEX "kPluginInterfaceVersion = [0-9]+;")
string(REGEX REPLACE ".*= ([0-9]+);.*" "\\1" UNIAT_PLUGIN_INTERFACE_VERSION "${_uniat_version_line}")

set_target_properties(uniat PROPERTIES ENABLE_EXPORTS ON)

add_library(uniat_plugin_sdk INTERFACE)
add_library(uniat::plugin_sdk ALIAS uniat_plugin_sdk)
set_target_properties(uniat_plugin_sdk PROPERTIES EXPORT_NAME plugin_sdk)
target_include_directories(uniat_plugin_sdk INTERFACE
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/uniat>")
target_compile_features(uniat_plugin_sdk INTERFACE cxx_std_17)
target_link_libraries(uniat_plugin_sdk INTERFACE Ceres::ceres)

install(TARGETS uniat RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
# The interfaces and every built-in model (transforms/, taking/, corrections/),
# so that a plugin may build on one.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/src/models/" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/uniat/models"
        FILES_MATCHING PATTERN "*.h")
install(TARGETS uniat_plugin_sdk EXPORT uniatTargets)

set(_uniat_cmake_dir "${CMAKE_INSTALL_LIBDIR}/cmake/uniat")
install(EXPORT uniatTargets NAMESPACE uniat:: DESTINATION "${_uniat_cmake_dir}")
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/uniatConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/uniatConfig.cmake" INSTALL_DESTINATION "${_uniat_cmake_dir}"
  PATH_VARS CMAKE_INSTALL_BINDIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/uniatConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/uniatConfig.cmake" "${PROJECT_BINARY_DIR}/uniatConfigVersion.cmake"
  DESTINATION "${_uniat_cmake_dir}")
