#pragma once
// A whole-file checksum in the HDF5 user block (the first 512 bytes, which HDF5 leaves to the
// application and skips when it looks for the superblock; h5py and ParaView read such files
// as usual). Every HDF5 file dustdem writes is sealed, and the seal is verified with plain
// C++ before HDF5 parses a byte: a flipped bit or a cut file is then one clear line, never
// input to the HDF5 1.10 parser, which can overrun buffers or hang on corrupt metadata
// (found by fuzzing, tests/fuzz/README.md). Files without a seal (written before it existed,
// or by another program) are passed on to HDF5 unverified.
//   bytes 0..15  "dustdem-sealed1\n"
//   bytes 16..23 the file length, little-endian uint64
//   bytes 24..31 FNV-1a of bytes 512..end (less the superblock's consistency flags, 532..535),
//                little-endian uint64
#include <cstddef>
#include <string>
#include <vector>

namespace dustdem {

inline constexpr std::size_t kSealBytes = 512;  // the HDF5 user block size (a power of 2, >= 512)

// Writes the seal into the first kSealBytes of a complete file image (which must be zeros there).
void seal_image(std::vector<char>& image);

// Throws std::runtime_error naming the file when its seal does not match (cut, extended or
// changed after it was written) or when it starts with neither a seal nor an HDF5 superblock;
// returns false for an unsealed HDF5 file (superblock at byte 0).
bool verify_seal(const std::string& path);

}  // namespace dustdem
