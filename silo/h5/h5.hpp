#pragma once
// Thin RAII layer over the HDF5 C API for janssen's HDF5 files (internal: janssen::silo and the
// command line).
// Every failure throws std::runtime_error naming the file and the object; the HDF5 error stack is
// silenced while these helpers run (the library never prints).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <hdf5.h>

namespace janssen::silo::h5 {

// Owns one hid_t and closes it with the matching H5*close.
class Handle {
 public:
  enum class Kind { file, group, dataset, dataspace, datatype, attribute, plist };
  Handle() = default;
  Handle(hid_t id, Kind kind) : id_(id), kind_(kind) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), kind_(o.kind_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  ~Handle();
  hid_t id() const { return id_; }
  bool valid() const { return id_ >= 0; }
  hid_t release() {
    hid_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  hid_t id_ = -1;
  Kind kind_ = Kind::file;
};

// Saves the HDF5 automatic error printer, turns it off, restores it on destruction.
class Quiet {
 public:
  Quiet();
  ~Quiet();
  Quiet(const Quiet&) = delete;
  Quiet& operator=(const Quiet&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// Seal: files made by File::create keep their first kSealBytes as an HDF5 user block (HDF5 skips it);
// close() writes there "janssen-h5-seal v1\nsize N\nfnv1a64 H\n" (N = file size, H = 64-bit FNV-1a
// of every byte after the block). open_read checks the seal before HDF5 parses anything (the HDF5
// parser can crash on corrupted metadata: docs/reliability.md), so a truncated or corrupted file
// is refused first. A file without a seal is refused too.
constexpr std::size_t kSealBytes = 512;

class File {
 public:
  // create: truncates/creates `path` (sealed on close()); otherwise opens read-only after checking the seal.
  static File create(const std::string& path);
  static File open_read(const std::string& path);
  const std::string& path() const { return path_; }
  hid_t id() const { return handle_.id(); }
  void close();  // flushes and closes; throws on failure

  // Groups: "a/b" creates intermediate groups when writing.
  void create_group(const std::string& name);
  bool exists(const std::string& name) const;

  // Datasets: 1D (dims = {n}) or 2D (dims = {n, m}) row-major.
  void write(const std::string& name, const std::vector<double>& data, std::vector<hsize_t> dims = {});
  void write(const std::string& name, const std::vector<std::uint32_t>& data);
  void write(const std::string& name, const std::vector<std::uint8_t>& data);
  void write(const std::string& name, const std::vector<std::int64_t>& data);
  void write_string(const std::string& name, const std::string& text);  // scalar UTF-8 variable-length string

  std::vector<double> read_doubles(const std::string& name, std::vector<hsize_t>* dims = nullptr) const;
  std::vector<std::uint32_t> read_u32(const std::string& name) const;
  std::vector<std::uint8_t> read_u8(const std::string& name) const;
  std::vector<std::int64_t> read_i64(const std::string& name) const;
  std::string read_string(const std::string& name) const;

  // Attributes on an object (group or dataset; "/" for the root).
  void attr(const std::string& object, const std::string& name, double value);
  void attr(const std::string& object, const std::string& name, std::int64_t value);
  void attr(const std::string& object, const std::string& name, const std::string& value);
  // A fixed-length ASCII string (H5T_C_S1 of value.size() bytes, null-terminated); value not empty.
  void attr_fixed_string(const std::string& object, const std::string& name, const std::string& value);
  double attr_double(const std::string& object, const std::string& name) const;
  std::int64_t attr_int(const std::string& object, const std::string& name) const;
  std::string attr_string(const std::string& object, const std::string& name) const;
  bool has_attr(const std::string& object, const std::string& name) const;

 private:
  File(Handle h, std::string path, bool created) : handle_(std::move(h)), path_(std::move(path)), created_(created) {}
  [[noreturn]] void fail(const std::string& what) const;
  void write_raw(const std::string& name, hid_t file_type, hid_t mem_type, const void* data,
                 const std::vector<hsize_t>& dims);
  void write_attr_raw(const std::string& object, const std::string& name, hid_t file_type, hid_t mem_type,
                      const void* data);
  template <class T>
  std::vector<T> read_raw(const std::string& name, hid_t mem_type, std::vector<hsize_t>* dims) const;

  Handle handle_;
  std::string path_;
  bool created_ = false;
};

// Writes `path` through File::create on a temporary beside it (path + ".tmp." + pid), renamed onto
// `path` only after body and close() succeed; on any failure the temporary is removed, an existing
// `path` is left as it was, and the exception propagates.
void write_atomically(const std::string& path, const std::function<void(File&)>& body);

}  // namespace janssen::silo::h5
