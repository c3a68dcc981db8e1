// A library with the interface version but without the entry point
// uniat_plugin_register.
#include "models/plugin.h"

extern "C" __attribute__((visibility("default"))) int uniat_plugin_interface_version() {
  return uniat::models::kPluginInterfaceVersion;
}
