#pragma once
// Thin RAII layer over the HDF5 C API. Every failure throws std::runtime_error naming the
// file and the object, so callers can report one clear line.
#include <hdf5.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "io/posix_file.hpp"

namespace dustdem::h5 {

class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  ~Handle();
  hid_t id() const { return id_; }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// A file opened for reading, or created for writing. `where` is used in error messages.
class File {
 public:
  // Fails if the file exists. The file is built in memory and written to `path` by save()
  // (or flush(), the same), or by the destructor if never saved and no exception is in flight.
  static File create(const std::string& path);
  // Throws FileUnavailable when the file cannot be opened at all or another program holds it
  // locked, std::runtime_error when it is not a readable HDF5 file.
  static File open_read(const std::string& path);
  File(File&& o) noexcept
      : path_(std::move(o.path_)), file_(std::move(o.file_)), in_memory_(o.in_memory_), unsaved_(o.unsaved_) {
    o.unsaved_ = false;
  }
  File& operator=(File&&) = delete;
  File(const File&) = delete;
  ~File();
  const std::string& path() const { return path_; }
  hid_t id() const { return file_.id(); }
  // Writes the whole file to `path` with plain POSIX writes; a failure (ENOSPC, EIO) throws
  // std::runtime_error naming the path and the errno text.
  void save() const;
  void flush() const;

  // Groups ("a/b" paths are created one level at a time by the caller).
  void create_group(const std::string& name) const;
  // Names of the objects in a group, in name order (throws if it is not a group).
  std::vector<std::string> list(const std::string& group) const;

  void write(const std::string& name, std::span<const double> data, std::size_t cols) const;
  void write(const std::string& name, std::span<const std::int64_t> data, std::size_t cols) const;
  // Reads a 2-D (or, with cols = 1, 1-D) dataset; checks the column count.
  // The first dimension of a dataset, without reading it (to check it before allocating).
  std::size_t rows(const std::string& name) const;
  std::vector<double> read_doubles(const std::string& name, std::size_t cols, std::size_t* rows = nullptr) const;
  std::vector<std::int64_t> read_int64s(const std::string& name, std::size_t cols, std::size_t* rows = nullptr) const;

  // Attributes on the root group ("/") or on a named object.
  void set(const std::string& key, double v, const std::string& on = "/") const;
  void set(const std::string& key, std::int64_t v, const std::string& on = "/") const;
  void set(const std::string& key, const std::string& v, const std::string& on = "/") const;
  double get_double(const std::string& key, const std::string& on = "/") const;
  std::int64_t get_int(const std::string& key, const std::string& on = "/") const;
  std::string get_string(const std::string& key, const std::string& on = "/") const;
  bool has_attribute(const std::string& key, const std::string& on = "/") const;

 private:
  File(std::string path, Handle h) : path_(std::move(path)), file_(std::move(h)) {}
  [[noreturn]] void fail(const std::string& what) const;
  std::string path_;
  Handle file_;
  bool in_memory_ = false;
  mutable bool unsaved_ = false;
};

// Silences HDF5's own error printing once per process (we report errors ourselves).
void quiet_errors();

}  // namespace dustdem::h5
