#pragma once
// Test helpers that damage HDF5 files the way a bad disk, a foreign tool or a hand edit would:
// replace a dataset (another type or shape), declare a huge one, flip a byte inside one, or
// change a root attribute. Plain HDF5 C API, opened read-write in place.
#include <hdf5.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/file_seal.hpp"

namespace surgery {

// Recomputes the whole-file seal (io/file_seal.hpp) over the damaged content, as if dustdem
// had written it so: the damage then reaches HDF5 and dustdem's own checks behind the seal.
inline void reseal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  dustdem::seal_image(bytes);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline hid_t open_rw(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0) throw std::runtime_error("surgery: cannot open " + path);
  return f;
}

// Replaces dataset `name` by one of type `type` and shape rows x cols (data may be null: never written).
inline void replace_dataset(const std::string& path, const std::string& name, hid_t type, const void* data, hsize_t rows,
                            hsize_t cols) {
  const hid_t f = open_rw(path);
  if (H5Lexists(f, name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(f, name.c_str(), H5P_DEFAULT);
  const hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr);
  const hid_t set = H5Dcreate2(f, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (set < 0) throw std::runtime_error("surgery: cannot create " + name);
  if (data) H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  H5Dclose(set);
  H5Sclose(space);
  H5Fclose(f);
  reseal(path);
}

inline void set_int_attribute(const std::string& path, const std::string& key, std::int64_t v) {
  const hid_t f = open_rw(path);
  const hid_t a = H5Aopen(f, key.c_str(), H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT64, &v);
  H5Aclose(a);
  H5Fclose(f);
  reseal(path);
}

inline void delete_attribute(const std::string& path, const std::string& key) {
  const hid_t f = open_rw(path);
  H5Adelete(f, key.c_str());
  H5Fclose(f);
  reseal(path);
}

// Byte offset of a contiguous dataset's data in the file.
inline std::uint64_t data_offset(const std::string& path, const std::string& name) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t set = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  const haddr_t at = H5Dget_offset(set);
  H5Dclose(set);
  H5Fclose(f);
  if (at == HADDR_UNDEF) throw std::runtime_error("surgery: no offset for " + name);
  return at;
}

inline void xor_byte(const std::string& path, std::uint64_t at, unsigned char mask) {
  std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
  io.seekg(static_cast<std::streamoff>(at));
  char b = 0;
  io.read(&b, 1);
  b = static_cast<char>(b ^ static_cast<char>(mask));
  io.seekp(static_cast<std::streamoff>(at));
  io.write(&b, 1);
}

}  // namespace surgery
