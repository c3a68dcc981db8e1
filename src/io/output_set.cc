#include "io/output_set.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>  // renameat2 (glibc >= 2.28)
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "io/atomic_file.h"

namespace uniat::io {
namespace {

namespace fs = std::filesystem;

// The absolute path with symbolic links and `..` resolved as far as the path
// exists (the rest kept lexically).
fs::path Resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) p = fs::absolute(path).lexically_normal();
  return p;
}

// Whether `inner` lies strictly inside the folder `outer`.
bool IsInside(const fs::path& inner, const fs::path& outer) {
  auto o = outer.begin(), i = inner.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (i == inner.end() || *o != *i) return false;
  }
  return i != inner.end();
}

bool SameFile(const std::string& a, const std::string& b, const fs::path& ra, const fs::path& rb) {
  std::error_code ec;
  if (ra == rb) return true;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec) && !ec;
}

// The file names of the previous set (its manifest), empty if none.
std::set<std::string> PreviousSet(const fs::path& target) {
  std::set<std::string> names;
  std::ifstream in(target / kOutputManifest);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') names.insert(line);
  }
  if (in.is_open() || fs::exists(target / kOutputManifest)) names.insert(kOutputManifest);
  return names;
}

// Hard-links (or, across devices, copies) `from` to `to`.
bool CarryOver(const fs::path& from, const fs::path& to, std::string* error) {
  std::error_code ec;
  fs::create_hard_link(from, to, ec);
  if (!ec) return true;
  ec.clear();
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (!ec) return true;
  *error = from.string() + ": cannot carry it over into the new output set (" + ec.message() + ")";
  return false;
}

// Swaps the folders `a` and `b` (both exist) atomically where the file system
// can; otherwise with two renames, `b` kept under a side name until `a` is in
// its place. Afterwards `a`'s path holds what `b` held and the old `b` is at
// *old (to be removed).
bool SwapIn(const fs::path& staging, const fs::path& target, fs::path* old, std::string* error) {
  if (::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
    *old = staging;
    return true;
  }
  if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP) {
    *error = target.string() + ": cannot replace the output set (" + std::strerror(errno) + ")";
    return false;
  }
  *old = target.parent_path() / ("." + target.filename().string() + ".uniat-old-" +
                                 std::to_string(::getpid()));
  if (std::rename(target.c_str(), old->c_str()) != 0) {
    *error = target.string() + ": cannot move the old output set aside (" + std::strerror(errno) + ")";
    return false;
  }
  if (std::rename(staging.c_str(), target.c_str()) != 0) {
    *error = target.string() + ": cannot put the new output set in place (" + std::strerror(errno) + ")";
    std::rename(old->c_str(), target.c_str());
    return false;
  }
  return true;
}

// Staging and side folders of runs of `target` that were killed (their
// process is gone): PARENT/.NAME.uniat-new-PID and .NAME.uniat-old-PID.
void RemoveStaleStaging(const fs::path& target) {
  std::error_code ec;
  const std::string prefix = "." + target.filename().string() + ".uniat-";
  for (const auto& entry : fs::directory_iterator(target.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    if (rest.rfind("new-", 0) != 0 && rest.rfind("old-", 0) != 0) continue;
    const std::string pid_text = rest.substr(4);
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::stol(pid_text);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      fs::remove_all(entry.path(), ec);
    }
  }
}

}  // namespace

bool CheckOutputPath(const std::string& output, const std::vector<std::string>& inputs,
                     std::string* error) {
  const fs::path out = Resolved(output);
  for (const std::string& input : inputs) {
    if (input.empty()) continue;
    const fs::path in = Resolved(input);
    std::error_code ec;
    if (SameFile(output, input, out, in)) {
      *error = output + ": is the input " + input + "; choose another --out";
      return false;
    }
    if (fs::is_directory(input, ec) && IsInside(out, in)) {
      *error = output + ": lies inside the input folder " + input + "; choose another --out";
      return false;
    }
    if (IsInside(in, out)) {
      *error = output + ": contains the input " + input + "; choose another --out";
      return false;
    }
  }
  return true;
}

OutputSet::~OutputSet() {
  if (!committed_ && !staging_.empty()) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

bool OutputSet::Begin(const std::string& target, const std::vector<std::string>& inputs,
                      std::string* error) {
  if (target.empty()) {
    *error = "the output folder is empty";
    return false;
  }
  if (!CheckOutputPath(target, inputs, error)) return false;
  const fs::path t = Resolved(target);
  std::error_code ec;
  if (fs::exists(t, ec) && !fs::is_directory(t, ec)) {
    *error = target + ": exists and is not a folder; choose another --out";
    return false;
  }
  if (fs::is_directory(t, ec)) {
    const std::set<std::string> previous = PreviousSet(t);
    for (const auto& entry : fs::directory_iterator(t, ec)) {
      const std::string name = entry.path().filename().string();
      if (!previous.count(name) && !entry.is_regular_file(ec)) {
        *error = entry.path().string() +
                 ": is not a file of a previous output set and cannot be kept; choose a new or "
                 "empty --out";
        return false;
      }
    }
    if (ec) {
      *error = target + ": cannot list the output folder (" + ec.message() + ")";
      return false;
    }
  }
  fs::create_directories(t.parent_path(), ec);
  RemoveStaleStaging(t);
  const fs::path staging =
      t.parent_path() / ("." + t.filename().string() + ".uniat-new-" + std::to_string(::getpid()));
  fs::remove_all(staging, ec);
  ec.clear();
  if (!fs::create_directory(staging, ec) || ec) {
    *error = target + ": cannot make the staging folder " + staging.string() + " (" +
             (ec ? ec.message() : "exists") + ")";
    return false;
  }
  target_ = t.string();
  staging_ = staging.string();
  committed_ = false;
  return true;
}

bool OutputSet::Commit(std::string* error) {
  const fs::path staging(staging_), target(target_);
  std::error_code ec;
  // The manifest: the files of this run, written last into staging.
  std::ostringstream manifest;
  manifest << "# uniat output set: the files of one run (the folder is replaced as a whole)\n";
  std::set<std::string> written;
  for (const auto& entry : fs::directory_iterator(staging, ec)) {
    written.insert(entry.path().filename().string());
  }
  for (const std::string& name : written) manifest << name << "\n";
  try {
    WriteFileAtomically((staging / kOutputManifest).string(), manifest.str());
  } catch (const std::exception& e) {
    *error = e.what();
    return false;
  }
  if (!fs::exists(target, ec)) {
    if (std::rename(staging.c_str(), target.c_str()) != 0) {
      *error = target_ + ": cannot put the output set in place (" + std::strerror(errno) + ")";
      return false;
    }
    committed_ = true;
    return true;
  }
  // Files of the old folder that were not its output set: kept.
  const std::set<std::string> previous = PreviousSet(target);
  for (const auto& entry : fs::directory_iterator(target, ec)) {
    const std::string name = entry.path().filename().string();
    if (previous.count(name) || written.count(name)) continue;
    if (!CarryOver(entry.path(), staging / name, error)) return false;
  }
  fs::path old;
  if (!SwapIn(staging, target, &old, error)) return false;
  committed_ = true;
  fs::remove_all(old, ec);
  return true;
}

}  // namespace uniat::io
