// A plugin built against another interface version: the loader must refuse
// it before calling its entry point (which would abort the test).
#include <cstdlib>
#include <string>

#include "models/plugin.h"

extern "C" __attribute__((visibility("default"))) int uniat_plugin_interface_version() {
  return uniat::models::kPluginInterfaceVersion + 1;
}
extern "C" __attribute__((visibility("default"))) bool uniat_plugin_register(
    uniat::models::ModelRegistry* registry, std::string* error) {
  std::abort();
}
