#include "models/plugin.h"

#include <dirent.h>
#include <dlfcn.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <set>
#include <utility>

namespace uniat::models {
namespace {

// Loaded libraries stay loaded (their factories are in the registries), and
// the staging registries their factories forward to stay alive with them.
struct LoaderState {
  std::mutex mutex;
  std::set<std::pair<void*, const ModelRegistry*>> registered;  // (library, registry)
  std::vector<std::shared_ptr<ModelRegistry>> staged;
};

LoaderState& State() {
  static LoaderState* state = new LoaderState;  // never destroyed: outlives static models
  return *state;
}

bool Fail(const std::string& path, const std::string& what, std::string* error) {
  *error = "plugin " + path + ": " + what;
  return false;
}

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// dlerror() text on one line.
std::string DlError() {
  const char* e = dlerror();
  std::string text = e != nullptr ? e : "unknown error";
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

bool LoadPlugin(const std::string& path, ModelRegistry* registry, std::string* error,
                LoadedPlugin* loaded) {
  if (path.empty()) return Fail("''", "empty path", error);
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    return Fail(path, std::string("cannot open the library (") + std::strerror(errno) + ")", error);
  }
  if (!S_ISREG(st.st_mode)) return Fail(path, "not a regular file", error);
  // dlopen searches the library path for a name without '/'.
  const std::string open_path = path.find('/') == std::string::npos ? "./" + path : path;

  LoaderState& state = State();
  std::lock_guard<std::mutex> lock(state.mutex);
  dlerror();
  void* library = dlopen(open_path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (library == nullptr) return Fail(path, "cannot load the library: " + DlError(), error);
  if (state.registered.count({library, registry}) != 0) {
    if (loaded != nullptr) *loaded = LoadedPlugin{path, {}};
    return true;  // this library's models are in this registry already
  }

  dlerror();
  auto version = reinterpret_cast<PluginVersionFunction>(dlsym(library, kPluginVersionSymbol));
  if (version == nullptr) {
    return Fail(path,
                std::string("not a uniat plugin (no ") + kPluginVersionSymbol +
                    "(); define the entry points with UNIAT_PLUGIN, see docs/PLUGINS.md)",
                error);
  }
  auto entry = reinterpret_cast<PluginEntryFunction>(dlsym(library, kPluginEntrySymbol));
  if (entry == nullptr) {
    return Fail(path,
                std::string("not a uniat plugin (no entry point ") + kPluginEntrySymbol +
                    "; define it with UNIAT_PLUGIN, see docs/PLUGINS.md)",
                error);
  }
  const int plugin_version = version();
  if (plugin_version != kPluginInterfaceVersion) {
    return Fail(path,
                "built for plugin interface version " + std::to_string(plugin_version) +
                    ", this uniat has version " + std::to_string(kPluginInterfaceVersion) +
                    " (rebuild the plugin against this uniat's installed headers)",
                error);
  }

  // Register into a staging registry first: all or nothing.
  auto staged = std::make_shared<ModelRegistry>();
  std::string entry_error;
  bool ok = false;
  try {
    ok = entry(staged.get(), &entry_error);
  } catch (const std::exception& e) {
    return Fail(path, std::string("the entry point threw: ") + e.what(), error);
  } catch (...) {
    return Fail(path, "the entry point threw an exception", error);
  }
  if (!ok) {
    return Fail(path,
                "registering its models failed: " +
                    (entry_error.empty() ? std::string("(no reason given)") : entry_error),
                error);
  }
  const std::vector<std::string> U = staged->TransformNames();
  const std::vector<std::string> F = staged->TakingModelNames();
  const std::vector<std::string> G = staged->CorrectionNames();
  if (U.empty() && F.empty() && G.empty()) return Fail(path, "registered no model", error);
  const std::vector<std::string> U_have = registry->TransformNames();
  const std::vector<std::string> F_have = registry->TakingModelNames();
  const std::vector<std::string> G_have = registry->CorrectionNames();
  for (const auto& n : U) {
    if (Contains(U_have, n)) return Fail(path, "a transform (U) named '" + n + "' is already registered", error);
  }
  for (const auto& n : F) {
    if (Contains(F_have, n)) return Fail(path, "a taking model (F) named '" + n + "' is already registered", error);
  }
  for (const auto& n : G) {
    if (Contains(G_have, n)) return Fail(path, "an image correction (G) named '" + n + "' is already registered", error);
  }
  LoadedPlugin result{path, {}};
  std::string add_error;
  ModelRegistry* s = staged.get();
  for (const auto& n : U) {
    registry->AddTransform(n, [s, n] { return s->MakeTransform(n); }, &add_error);
    result.models.push_back("U " + n);
  }
  for (const auto& n : F) {
    registry->AddTakingModel(n, [s, n] { return s->MakeTakingModel(n); }, &add_error);
    result.models.push_back("F " + n);
  }
  for (const auto& n : G) {
    registry->AddCorrection(n, [s, n] { return s->MakeCorrection(n); }, &add_error);
    result.models.push_back("G " + n);
  }
  state.staged.push_back(std::move(staged));
  state.registered.insert({library, registry});
  if (loaded != nullptr) *loaded = std::move(result);
  return true;
}

bool LoadPluginDirectories(const std::string& path_list, ModelRegistry* registry,
                           std::string* error, std::vector<LoadedPlugin>* loaded) {
  size_t start = 0;
  while (start <= path_list.size()) {
    size_t end = path_list.find(':', start);
    if (end == std::string::npos) end = path_list.size();
    const std::string dir = path_list.substr(start, end - start);
    start = end + 1;
    if (dir.empty()) continue;
    DIR* d = opendir(dir.c_str());
    if (d == nullptr) {
      *error = "plugin directory " + dir + " (UNIAT_PLUGIN_PATH): cannot open (" +
               std::strerror(errno) + ")";
      return false;
    }
    std::vector<std::string> files;
    while (const dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (!EndsWith(name, ".so")) continue;
      const std::string file = dir + (EndsWith(dir, "/") ? "" : "/") + name;
      struct stat st;
      if (stat(file.c_str(), &st) == 0 && S_ISREG(st.st_mode)) files.push_back(file);
    }
    closedir(d);
    std::sort(files.begin(), files.end());
    for (const std::string& file : files) {
      LoadedPlugin one;
      if (!LoadPlugin(file, registry, error, &one)) return false;
      if (loaded != nullptr) loaded->push_back(std::move(one));
    }
  }
  return true;
}

}  // namespace uniat::models
