// Output-set discipline for every command that writes (issue "nothing
// lost"): a command's outputs are one set, and a reader sees the old set or
// the new one, never a mix; a failed or killed run leaves the old set as it
// was; no output path is, contains or lies inside one of the command's
// inputs.
//
// How a set is written:
//   1. CheckOutputPath refuses a target that overlaps an input.
//   2. OutputSet::Begin makes a staging folder beside the target
//      (PARENT/.NAME.uniat-new-PID). The writers write into staging().
//   3. Commit() writes the manifest (`.uniat-output`, the set's file names,
//      written last), carries over, by hard link, the files of the old
//      target that are not part of its previous set (a user's notes, a
//      README), and swaps the staging folder in with one
//      renameat2(RENAME_EXCHANGE) (or, where the file system lacks it, two
//      renames with the old set kept until the new one is in place); the old
//      set is then removed.
//   Without Commit (an exception, a failed write) the destructor removes the
//   staging folder, and the target is untouched. A run killed outright
//   leaves its staging folder; the next Begin for the same target removes
//   those whose process is gone.
//
// A single-file output (BAL, --json) needs only CheckOutputPath: the file is
// written atomically by WriteFileAtomically.

#ifndef UNIAT_IO_OUTPUT_SET_H_
#define UNIAT_IO_OUTPUT_SET_H_

#include <string>
#include <vector>

namespace uniat::io {

// The manifest's name inside an output set folder.
inline constexpr const char* kOutputManifest = ".uniat-output";

// False with *error ("OUTPUT: is the input INPUT; choose another --out", ...)
// if `output` (a file or folder, existing or not) is one of `inputs`, lies
// inside an input that is a folder, or is a folder that contains an input.
// Paths are compared after resolving symbolic links and `..`; hard links to
// the same file count as the same file.
bool CheckOutputPath(const std::string& output, const std::vector<std::string>& inputs,
                     std::string* error);

class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();  // removes the staging folder unless committed

  // Prepares the set for the folder `target`. False with *error if the target
  // overlaps an input (CheckOutputPath), exists and is not a folder, holds a
  // folder that is not part of a previous output set (it could not be carried
  // over), or if the staging folder cannot be made.
  bool Begin(const std::string& target, const std::vector<std::string>& inputs, std::string* error);

  // The folder the writers write into.
  const std::string& staging() const { return staging_; }

  // Puts the staged set in place of the target (see the file comment).
  // False with *error (the target untouched) if it cannot.
  bool Commit(std::string* error);

 private:
  std::string target_;
  std::string staging_;
  bool committed_ = false;
};

}  // namespace uniat::io

#endif  // UNIAT_IO_OUTPUT_SET_H_
