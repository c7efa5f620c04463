#include "io/file_seal.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "io/fnv1a.hpp"

namespace dustdem {

namespace {

constexpr char kMagic[16] = {'d', 'u', 's', 't', 'd', 'e', 'm', '-', 's', 'e', 'a', 'l', 'e', 'd', '1', '\n'};

void put_u64(char* at, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) at[k] = static_cast<char>((v >> (8 * k)) & 0xff);
}
std::uint64_t get_u64(const char* at) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(at[k])) << (8 * k);
  return v;
}
// HDF5 sets the file-consistency flags of the superblock (version 0, which dustdem writes:
// bytes 20..23 after its signature) while another program holds the file open for writing,
// and a program killed meanwhile leaves them set. They are no data: the sum skips them.
constexpr std::size_t kFlagsAt = kSealBytes + 20, kFlagsEnd = kSealBytes + 24;

std::uint64_t body_sum(const char* data, std::size_t size) {
  Fnv1a sum;
  if (size <= kFlagsEnd) {
    sum.add(data + kSealBytes, size - kSealBytes);
  } else {
    sum.add(data + kSealBytes, kFlagsAt - kSealBytes);
    sum.add(data + kFlagsEnd, size - kFlagsEnd);
  }
  const std::int64_t v = sum.value();
  std::uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

}  // namespace

void seal_image(std::vector<char>& image) {
  if (image.size() < kSealBytes) throw std::logic_error("seal_image: image shorter than the user block");
  std::memcpy(image.data(), kMagic, sizeof kMagic);
  put_u64(image.data() + 16, image.size());
  put_u64(image.data() + 24, body_sum(image.data(), image.size()));
}

bool verify_seal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open", path));
  char head[32] = {};
  in.read(head, sizeof head);
  // Unsealed files (written before the seal) have their HDF5 superblock at byte 0. Anything
  // else must carry an intact seal: a damaged magic must not turn a sealed file into an
  // "unsealed" one that goes to HDF5 unchecked.
  if (in.gcount() >= 8 && std::memcmp(head, "\x89HDF\r\n\x1a\n", 8) == 0) return false;
  if (in.gcount() < static_cast<std::streamsize>(sizeof head) || std::memcmp(head, kMagic, sizeof kMagic) != 0)
    throw std::runtime_error(fmt::format("{}: not a readable HDF5 file (neither a dustdem seal nor an HDF5 superblock at its start: damaged, or another format)",
                                         path));
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  const std::uint64_t expected = get_u64(head + 16);
  if (size != expected)
    throw std::runtime_error(fmt::format("{}: file has {} bytes, {} were written (cut or extended after writing)", path, size, expected));
  if (size < kSealBytes) throw std::runtime_error(fmt::format("{}: file of {} bytes is shorter than its seal", path, size));
  std::vector<char> bytes(size);
  in.seekg(0);
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uint64_t>(in.gcount()) != size) throw std::runtime_error(fmt::format("{}: read failed", path));
  if (body_sum(bytes.data(), bytes.size()) != get_u64(head + 24))
    throw std::runtime_error(fmt::format("{}: file checksum mismatch (corrupt: changed after it was written)", path));
  return true;
}

}  // namespace dustdem
