// Sensor-model plugins (docs/PLUGINS.md): shared libraries, loaded at run
// time, that register U, F or G models into a ModelRegistry.
//
// A plugin exports exactly two extern "C" functions; UNIAT_PLUGIN(fn) below
// defines both:
//
//   int  uniat_plugin_interface_version();   // returns kPluginInterfaceVersion
//                                            // of the headers it was built with
//   bool uniat_plugin_register(uniat::models::ModelRegistry* registry,
//                              std::string* error);   // THE entry point
//
// The loader compares the version first and calls the entry point only if it
// equals this uniat's kPluginInterfaceVersion; the entry point adds models
// with ModelRegistry::AddTransform / AddTakingModel / AddCorrection and
// returns false (with *error) if it cannot. Everything a plugin registers is
// committed together or not at all: a plugin whose model name is already
// registered adds nothing.
//
// Symbols: a plugin resolves the few non-inline uniat functions it uses
// (Model::ParamIndex, DefaultParams, quaternion_offsets, the typeinfo of the
// model classes, ModelRegistry::Add*) from the program that loads it; the
// `uniat` executable exports them (CMake ENABLE_EXPORTS). A plugin links only
// the header-only target uniat::plugin_sdk (with Ceres and Eigen) and must be
// built with the same compiler, C++ standard library, Ceres and Eigen as
// uniat (the interface passes std::string and C++ classes).
//
// Libraries are never unloaded: the registered factories live in them.

#ifndef UNIAT_MODELS_PLUGIN_H_
#define UNIAT_MODELS_PLUGIN_H_

#include <string>
#include <vector>

#include "models/registry.h"

namespace uniat::models {

// The plugin interface version. Bump it whenever a change to model.h,
// generated_model.h, registry.h, rotation.h, scalar.h or this file changes
// what a compiled plugin sees (a virtual added, a struct's layout, a
// signature, a constant such as kMaxModelParams): plugins built against
// another version are refused, not called.
// 2: TakingModel::EvaluateAtTau and TakingDerivatives' τ fields (implicit variables).
// 3: TakingModel::has_validity_domain, InValidityDomain and bias_params (reports ask
//    the model, not its class).
// 4: ImageCorrection::corrects_observation and EvaluateObservation (backward
//    lens models such as brown-backward).
inline constexpr int kPluginInterfaceVersion = 4;

// The exported names.
inline constexpr const char* kPluginVersionSymbol = "uniat_plugin_interface_version";
inline constexpr const char* kPluginEntrySymbol = "uniat_plugin_register";

using PluginVersionFunction = int (*)();
using PluginEntryFunction = bool (*)(ModelRegistry* registry, std::string* error);

// What one loaded plugin registered.
struct LoadedPlugin {
  std::string path;                // as given
  std::vector<std::string> models; // "F fisheye", "G my-distortion", ...
};

// Loads the shared library at `path` and registers its models into
// `registry`. A path without '/' is taken relative to the working directory
// (not searched for on the library path). Loading the same library again
// (the same file, however named) does nothing and succeeds. Returns false
// with one line in *error ("plugin PATH: what went wrong") for: a missing
// file, a file that is not a loadable library (or has unresolved symbols),
// no uniat_plugin_interface_version or uniat_plugin_register, another
// interface version, a model name already registered, an entry point that
// fails or throws. Never exits the process.
bool LoadPlugin(const std::string& path, ModelRegistry* registry, std::string* error,
                LoadedPlugin* loaded = nullptr);

// Loads every regular file named *.so in each directory of `path_list`
// (colon-separated, as UNIAT_PLUGIN_PATH; empty entries ignored), directory
// by directory, files in name order. A directory that does not exist is an
// error. Stops at the first error.
bool LoadPluginDirectories(const std::string& path_list, ModelRegistry* registry,
                           std::string* error, std::vector<LoadedPlugin>* loaded = nullptr);

}  // namespace uniat::models

// Defines both exported functions of a plugin, in ONE source file of it:
//   bool RegisterMyModels(uniat::models::ModelRegistry* registry, std::string* error);
//   UNIAT_PLUGIN(RegisterMyModels)
#define UNIAT_PLUGIN(register_function)                                                    \
  extern "C" __attribute__((visibility("default"))) int uniat_plugin_interface_version() { \
    return ::uniat::models::kPluginInterfaceVersion;                                       \
  }                                                                                        \
  extern "C" __attribute__((visibility("default"))) bool uniat_plugin_register(            \
      ::uniat::models::ModelRegistry* registry, std::string* error) {                      \
    return register_function(registry, error);                                             \
  }

#endif  // UNIAT_MODELS_PLUGIN_H_
