#pragma once
// Crash-safe output: write to a temporary name beside the target, fsync, then rename, so a
// reader sees either the old file or the complete new one, never a half-written file.
#include <functional>
#include <string>

namespace dustdem {

// Calls write_to(temporary_path); on success renames it to `path`. Refuses an existing `path`
// unless overwrite. On any exception the temporary file is removed and the exception rethrown.
void write_atomically(const std::string& path, bool overwrite, const std::function<void(const std::string&)>& write_to);

// fsync a file or a directory by path (throws std::runtime_error on failure).
void fsync_path(const std::string& path);

}  // namespace dustdem
