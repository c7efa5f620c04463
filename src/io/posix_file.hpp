#pragma once
// Plain POSIX file operations whose failures must name the path and the errno text: writing a
// whole file, and telling a file that cannot be opened (missing, no permission, locked by
// another program) from one that opens but is corrupt.
#include <stdexcept>
#include <string>
#include <vector>

namespace dustdem {

// The file exists but cannot be used now: not corrupt, so never to be set aside or deleted.
struct FileUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws FileUnavailable if `path` cannot be opened for reading, or if another program holds
// an exclusive lock on it (HDF5 1.10+ takes flock(LOCK_EX) on a file opened for writing, e.g.
// h5py's File(path, 'r+')); a shared lock (another reader) is fine.
void refuse_if_unavailable(const std::string& path);

// Creates or truncates `path` and writes `bytes`; throws std::runtime_error "PATH: write
// failed: <strerror>" on a short write or a failing close (ENOSPC, EDQUOT, EIO).
void write_file_bytes(const std::string& path, const std::vector<char>& bytes);
void write_text_file(const std::string& path, const std::string& text);

}  // namespace dustdem
