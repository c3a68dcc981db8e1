// Outputs are written atomically: to a temporary file beside the target,
// then renamed over it, so that a failed or interrupted run never leaves a
// half-written result.

#ifndef UNIAT_IO_ATOMIC_FILE_H_
#define UNIAT_IO_ATOMIC_FILE_H_

#include <string>

namespace uniat::io {

// Writes `content` to `path` atomically; throws std::runtime_error naming
// the path if it cannot.
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace uniat::io

#endif  // UNIAT_IO_ATOMIC_FILE_H_
