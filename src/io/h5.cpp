#include "io/h5.hpp"

#include <unistd.h>

#include <cstring>
#include <exception>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "io/file_seal.hpp"
#include "io/posix_file.hpp"

namespace dustdem::h5 {

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    if (id_ >= 0 && close_) close_(id_);
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
  }
  return *this;
}

Handle::~Handle() {
  if (id_ >= 0 && close_) close_(id_);
}

void quiet_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

void File::fail(const std::string& what) const { throw std::runtime_error(fmt::format("{}: {}", path_, what)); }

File File::create(const std::string& path) {
  quiet_errors();
  if (::access(path.c_str(), F_OK) == 0) throw std::runtime_error(fmt::format("{}: cannot create HDF5 file (it exists)", path));
  // Built in memory (core driver, no backing store) and written out by save() with plain
  // POSIX writes: a full disk is then one error naming the path and errno, and HDF5 never
  // holds a half-written file that its exit handler would try (and fail) to flush.
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (fapl.id() < 0 || H5Pset_fapl_core(fapl.id(), 1 << 20, 0) < 0)
    throw std::runtime_error(fmt::format("{}: cannot set up an in-memory HDF5 file", path));
  // A user block for the whole-file seal (io/file_seal.hpp).
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  if (fcpl.id() < 0 || H5Pset_userblock(fcpl.id(), kSealBytes) < 0)
    throw std::runtime_error(fmt::format("{}: cannot set up the HDF5 user block", path));
  // No time stamps on the root group either (see untimed() below).
  if (H5Pset_obj_track_times(fcpl.id(), false) < 0) throw std::runtime_error(fmt::format("{}: cannot turn off HDF5 time stamps", path));
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.id(), fapl.id());
  if (id < 0) throw std::runtime_error(fmt::format("{}: cannot create HDF5 file", path));
  File f(path, Handle(id, H5Fclose));
  f.in_memory_ = true;
  f.unsaved_ = true;
  return f;
}

File File::open_read(const std::string& path) {
  quiet_errors();
  refuse_if_unavailable(path);
  verify_seal(path);  // before HDF5 parses a byte of a damaged file of ours
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw std::runtime_error(fmt::format("{}: not a readable HDF5 file (missing, truncated or another format)", path));
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw std::runtime_error(fmt::format("{}: cannot open HDF5 file (truncated or corrupt)", path));
  return File(path, Handle(id, H5Fclose));
}

File::~File() {
  // A file that the caller never save()d (test fixtures) is still written; a writer that
  // failed half way (an exception in flight) leaves nothing behind.
  if (unsaved_ && std::uncaught_exceptions() == 0) {
    try {
      save();
    } catch (const std::exception&) {
    }
  }
}

void File::flush() const { save(); }

void File::save() const {
  if (!in_memory_) return;
  if (H5Fflush(id(), H5F_SCOPE_GLOBAL) < 0) fail("cannot finish the in-memory HDF5 image");
  const ssize_t size = H5Fget_file_image(id(), nullptr, 0);
  if (size < 0) fail("cannot get the HDF5 file image");
  // The image starts at the superblock (HDF5 1.10 leaves the user block out of it): the
  // user block, with the seal, goes in front.
  std::vector<char> image(kSealBytes + static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(id(), image.data() + kSealBytes, static_cast<std::size_t>(size)) < 0) fail("cannot get the HDF5 file image");
  if (std::memcmp(image.data() + kSealBytes, "\x89HDF\r\n\x1a\n", 8) != 0) fail("unexpected HDF5 file image (no superblock first)");
  seal_image(image);
  write_file_bytes(path_, image);
  unsaved_ = false;
}

namespace {
// HDF5 stamps each object with its creation time by default; without the stamps the same
// contents give the same bytes (a file's checksum then says whether two runs wrote the same).
Handle untimed(hid_t plist_class) {
  Handle plist(H5Pcreate(plist_class), H5Pclose);
  if (plist.id() < 0 || H5Pset_obj_track_times(plist.id(), false) < 0) throw std::runtime_error("cannot set up an HDF5 property list");
  return plist;
}
}  // namespace

void File::create_group(const std::string& name) const {
  unsaved_ = in_memory_;
  const Handle gcpl = untimed(H5P_GROUP_CREATE);
  const hid_t g = H5Gcreate2(id(), name.c_str(), H5P_DEFAULT, gcpl.id(), H5P_DEFAULT);
  if (g < 0) fail(fmt::format("cannot create group '{}'", name));
  H5Gclose(g);
}

std::vector<std::string> File::list(const std::string& group) const {
  if (H5Lexists(id(), group.c_str(), H5P_DEFAULT) <= 0) fail(fmt::format("missing group '{}'", group));
  H5G_info_t info;
  if (H5Gget_info_by_name(id(), group.c_str(), &info, H5P_DEFAULT) < 0) fail(fmt::format("'{}' is not a group", group));
  std::vector<std::string> names;
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    const ssize_t len = H5Lget_name_by_idx(id(), group.c_str(), H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
    if (len < 0) fail(fmt::format("cannot list group '{}'", group));
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    H5Lget_name_by_idx(id(), group.c_str(), H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(len));
    names.push_back(name);
  }
  return names;
}

namespace {

void write_raw(const File& f, const std::string& name, hid_t type, const void* data, std::size_t rows, std::size_t cols) {
  const hsize_t dims[2] = {rows, cols};
  Handle space(H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr), H5Sclose);
  const Handle dcpl = untimed(H5P_DATASET_CREATE);
  Handle set(H5Dcreate2(f.id(), name.c_str(), type, space.id(), H5P_DEFAULT, dcpl.id(), H5P_DEFAULT), H5Dclose);
  if (set.id() < 0 || (rows > 0 && H5Dwrite(set.id(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0))
    throw std::runtime_error(fmt::format("{}: cannot write dataset '{}'", f.path(), name));
}

std::string type_name(hid_t type) {
  const std::size_t bits = 8 * H5Tget_size(type);
  switch (H5Tget_class(type)) {
    case H5T_INTEGER: return fmt::format("{}-bit integer", bits);
    case H5T_FLOAT: return fmt::format("{}-bit float", bits);
    case H5T_STRING: return "string";
    case H5T_COMPOUND: return "compound";
    default: return fmt::format("{}-bit non-numeric type", bits);
  }
}

// Integers must be stored as integers and reals as reals: HDF5 would convert a float64 bond
// list to int64 silently (truncating), which hides a foreign or hand-made file.
template <class T>
void check_stored_type(const File& f, const std::string& name, hid_t set) {
  Handle type(H5Dget_type(set), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.id());
  constexpr bool want_int = std::is_integral_v<T>;
  if ((want_int && cls != H5T_INTEGER) || (!want_int && cls != H5T_FLOAT))
    throw std::runtime_error(fmt::format("{}: dataset '{}' is stored as {}, expected {}", f.path(), name, type_name(type.id()),
                                         want_int ? "an integer type" : "a float type"));
}

// A dataset cannot hold more bytes than the file (times the best ratio of a compression
// filter, if it has one): checked before allocating, so a corrupt shape is one clear line
// rather than std::bad_alloc or an allocation of terabytes.
void check_declared_size(const File& f, const std::string& name, hid_t set, hsize_t rows, std::size_t cols) {
  hsize_t file_bytes = 0;
  if (H5Fget_filesize(f.id(), &file_bytes) < 0) throw std::runtime_error(fmt::format("{}: cannot get the file size", f.path()));
  Handle type(H5Dget_type(set), H5Tclose);
  const double elem = static_cast<double>(H5Tget_size(type.id()));
  Handle plist(H5Dget_create_plist(set), H5Pclose);
  const bool filtered = plist.id() >= 0 && H5Pget_nfilters(plist.id()) > 0;
  const double ratio = filtered ? 1100.0 : 1.0;  // deflate cannot beat ~1032:1
  const double declared = static_cast<double>(rows) * static_cast<double>(cols) * elem;
  if (declared > ratio * static_cast<double>(file_bytes) + 64.0)
    throw std::runtime_error(fmt::format("{}: dataset '{}' declares {} x {} values ({:.3g} bytes) but the file has only {} bytes "
                                         "(corrupt or truncated file)",
                                         f.path(), name, rows, cols, declared, file_bytes));
}

template <class T>
std::vector<T> read_raw(const File& f, const std::string& name, hid_t type, std::size_t cols, std::size_t* rows_out) {
  if (H5Lexists(f.id(), name.c_str(), H5P_DEFAULT) <= 0) throw std::runtime_error(fmt::format("{}: missing dataset '{}'", f.path(), name));
  Handle set(H5Dopen2(f.id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (set.id() < 0) throw std::runtime_error(fmt::format("{}: cannot open dataset '{}'", f.path(), name));
  Handle space(H5Dget_space(set.id()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.id());
  hsize_t dims[2] = {0, 1};
  if (rank < 1 || rank > 2 || H5Sget_simple_extent_dims(space.id(), dims, nullptr) < 0)
    throw std::runtime_error(fmt::format("{}: dataset '{}' has rank {}, expected 1 or 2", f.path(), name, rank));
  const std::size_t got_cols = rank == 2 ? dims[1] : 1;
  if (got_cols != cols)
    throw std::runtime_error(fmt::format("{}: dataset '{}' has {} columns, expected {}", f.path(), name, got_cols, cols));
  check_stored_type<T>(f, name, set.id());
  check_declared_size(f, name, set.id(), dims[0], got_cols);
  std::vector<T> out(dims[0] * got_cols);
  if (!out.empty() && H5Dread(set.id(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw std::runtime_error(fmt::format("{}: cannot read dataset '{}' (truncated or corrupt file)", f.path(), name));
  if (rows_out) *rows_out = dims[0];
  return out;
}

Handle open_object(const File& f, const std::string& on) {
  const hid_t o = H5Oopen(f.id(), on.c_str(), H5P_DEFAULT);
  if (o < 0) throw std::runtime_error(fmt::format("{}: missing object '{}'", f.path(), on));
  return Handle(o, H5Oclose);
}

void set_attr(const File& f, const std::string& key, const std::string& on, hid_t type, const void* v) {
  Handle obj = open_object(f, on);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  if (H5Aexists(obj.id(), key.c_str()) > 0) H5Adelete(obj.id(), key.c_str());
  Handle attr(H5Acreate2(obj.id(), key.c_str(), type, space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (attr.id() < 0 || H5Awrite(attr.id(), type, v) < 0)
    throw std::runtime_error(fmt::format("{}: cannot write attribute '{}'", f.path(), key));
}

Handle open_attr(const File& f, const std::string& key, const std::string& on) {
  Handle obj = open_object(f, on);
  if (H5Aexists(obj.id(), key.c_str()) <= 0)
    throw std::runtime_error(fmt::format("{}: missing attribute '{}' on '{}'", f.path(), key, on));
  return Handle(H5Aopen(obj.id(), key.c_str(), H5P_DEFAULT), H5Aclose);
}

}  // namespace

void File::write(const std::string& name, std::span<const double> data, std::size_t cols) const {
  unsaved_ = in_memory_;
  write_raw(*this, name, H5T_NATIVE_DOUBLE, data.data(), data.size() / cols, cols);
}
void File::write(const std::string& name, std::span<const std::int64_t> data, std::size_t cols) const {
  unsaved_ = in_memory_;
  write_raw(*this, name, H5T_NATIVE_INT64, data.data(), data.size() / cols, cols);
}
std::size_t File::rows(const std::string& name) const {
  if (H5Lexists(id(), name.c_str(), H5P_DEFAULT) <= 0) fail(fmt::format("missing dataset '{}'", name));
  Handle set(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (set.id() < 0) fail(fmt::format("cannot open dataset '{}'", name));
  Handle space(H5Dget_space(set.id()), H5Sclose);
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_ndims(space.id());
  if (rank < 1 || rank > 2 || H5Sget_simple_extent_dims(space.id(), dims, nullptr) < 0)
    fail(fmt::format("dataset '{}' has rank {}, expected 1 or 2", name, rank));
  return static_cast<std::size_t>(dims[0]);
}
std::vector<double> File::read_doubles(const std::string& name, std::size_t cols, std::size_t* rows) const {
  return read_raw<double>(*this, name, H5T_NATIVE_DOUBLE, cols, rows);
}
std::vector<std::int64_t> File::read_int64s(const std::string& name, std::size_t cols, std::size_t* rows) const {
  return read_raw<std::int64_t>(*this, name, H5T_NATIVE_INT64, cols, rows);
}

void File::set(const std::string& key, double v, const std::string& on) const {
  unsaved_ = in_memory_;
  set_attr(*this, key, on, H5T_NATIVE_DOUBLE, &v); }
void File::set(const std::string& key, std::int64_t v, const std::string& on) const {
  unsaved_ = in_memory_;
  set_attr(*this, key, on, H5T_NATIVE_INT64, &v); }
void File::set(const std::string& key, const std::string& v, const std::string& on) const {
  unsaved_ = in_memory_;
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.id(), v.size() + 1);
  set_attr(*this, key, on, type.id(), v.c_str());
}

bool File::has_attribute(const std::string& key, const std::string& on) const {
  if (on != "/" && H5Lexists(id(), on.c_str(), H5P_DEFAULT) <= 0) return false;
  Handle obj = open_object(*this, on);
  return H5Aexists(obj.id(), key.c_str()) > 0;
}

double File::get_double(const std::string& key, const std::string& on) const {
  Handle a = open_attr(*this, key, on);
  double v = 0;
  if (H5Aread(a.id(), H5T_NATIVE_DOUBLE, &v) < 0) fail(fmt::format("attribute '{}' is not a number", key));
  return v;
}
std::int64_t File::get_int(const std::string& key, const std::string& on) const {
  Handle a = open_attr(*this, key, on);
  std::int64_t v = 0;
  if (H5Aread(a.id(), H5T_NATIVE_INT64, &v) < 0) fail(fmt::format("attribute '{}' is not an integer", key));
  return v;
}
std::string File::get_string(const std::string& key, const std::string& on) const {
  Handle a = open_attr(*this, key, on);
  Handle type(H5Aget_type(a.id()), H5Tclose);
  if (H5Tget_class(type.id()) != H5T_STRING) fail(fmt::format("attribute '{}' is not a string", key));
  const std::size_t size = H5Tget_size(type.id());
  std::string s(size, '\0');
  if (H5Aread(a.id(), type.id(), s.data()) < 0) fail(fmt::format("cannot read attribute '{}'", key));
  s.resize(s.find('\0') == std::string::npos ? size : s.find('\0'));
  return s;
}

}  // namespace dustdem::h5
