// SPDX-License-Identifier: MIT
// Writing a file so that readers never see it half-written: the content goes to a temporary file
// beside the target, which is then renamed over it (rename is atomic within a directory on POSIX).
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>

namespace discsim {

/// Writes `path` atomically: `write` fills a stream on `path` + ".tmp-<pid>" in the same
/// directory, which is flushed, checked, synced to disk and renamed over `path`. A reader (or a
/// run killed mid-write) sees either the old file or the whole new one, never a partial one.
/// On failure the temporary file is removed and `path` is left untouched: an I/O error throws
/// std::runtime_error naming the file; an exception thrown by `write` itself is rethrown as is.
/// The stream is binary (no newline translation). Not meant for concurrent writers of one path
/// within one process (they would share the temporary name).
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write);

}  // namespace discsim
