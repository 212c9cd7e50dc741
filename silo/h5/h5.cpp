#include "h5.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <unistd.h>

namespace janssen::silo::h5 {

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    this->~Handle();
    id_ = o.id_;
    kind_ = o.kind_;
    o.id_ = -1;
  }
  return *this;
}

Handle::~Handle() {
  if (id_ < 0) return;
  switch (kind_) {
    case Kind::file: H5Fclose(id_); break;
    case Kind::group: H5Gclose(id_); break;
    case Kind::dataset: H5Dclose(id_); break;
    case Kind::dataspace: H5Sclose(id_); break;
    case Kind::datatype: H5Tclose(id_); break;
    case Kind::attribute: H5Aclose(id_); break;
    case Kind::plist: H5Pclose(id_); break;
  }
  id_ = -1;
}

Quiet::Quiet() {
  H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}
Quiet::~Quiet() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

namespace {

Handle string_type() {
  Handle t(H5Tcopy(H5T_C_S1), Handle::Kind::datatype);
  if (!t.valid() || H5Tset_size(t.id(), H5T_VARIABLE) < 0 || H5Tset_cset(t.id(), H5T_CSET_UTF8) < 0)
    throw std::runtime_error("HDF5: cannot build the variable-length string type");
  return t;
}

const char kSealMagic[] = "janssen-h5-seal v1\n";

// 64-bit FNV-1a of the bytes of `in` from its current position to the end; `size` gets the count.
std::uint64_t fnv1a64(std::istream& in, std::uint64_t& size) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  char buf[65536];
  size = 0;
  while (in) {
    in.read(buf, sizeof buf);
    const std::streamsize n = in.gcount();
    for (std::streamsize k = 0; k < n; ++k) h = (h ^ std::uint8_t(buf[k])) * 0x100000001b3ULL;
    size += std::uint64_t(n);
  }
  return h;
}

std::string seal_text(std::uint64_t size, std::uint64_t hash) {
  char line[96];
  std::snprintf(line, sizeof line, "size %llu\nfnv1a64 %016llx\n", (unsigned long long)size, (unsigned long long)hash);
  return std::string(kSealMagic) + line;
}

std::uint64_t fnv1a64(const unsigned char* p, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t k = 0; k < n; ++k) h = (h ^ p[k]) * 0x100000001b3ULL;
  return h;
}

void check_seal(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open the file for reading");
  std::string block(kSealBytes, '\0');
  f.read(&block[0], std::streamsize(kSealBytes));
  if (f.gcount() != std::streamsize(kSealBytes) || block.compare(0, sizeof kSealMagic - 1, kSealMagic) != 0)
    throw std::runtime_error(path + ": not an HDF5 file written by janssen (no janssen-h5-seal block at the start: "
                                    "a foreign file, an older janssen file or a damaged first block)");
  std::uint64_t size = 0;
  const std::uint64_t hash = fnv1a64(f, size);
  size += kSealBytes;
  const std::string expected = block.substr(0, block.find('\0'));
  if (expected == seal_text(size, hash)) return;
  unsigned long long sealed_size = 0, sealed_hash = 0;
  if (std::sscanf(expected.c_str() + sizeof kSealMagic - 1, "size %llu\nfnv1a64 %llx", &sealed_size, &sealed_hash) != 2)
    throw std::runtime_error(path + ": corrupted: unreadable janssen-h5-seal block");
  if (size < sealed_size)
    throw std::runtime_error(path + ": truncated: " + std::to_string(size) + " of " + std::to_string(sealed_size) +
                             " bytes");
  if (size > sealed_size)
    throw std::runtime_error(path + ": corrupted: " + std::to_string(size) + " bytes, the seal says " +
                             std::to_string(sealed_size));
  throw std::runtime_error(path + ": corrupted: the FNV-1a checksum of the " + std::to_string(size) +
                           " bytes differs from the seal's");
}

}  // namespace

File File::create(const std::string& path) {
  Quiet q;
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), Handle::Kind::plist);
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE), Handle::Kind::plist);
  if (H5Pset_userblock(fcpl.id(), kSealBytes) < 0) throw std::runtime_error("HDF5: cannot set the user block size");
  // Built in memory (core driver, no backing store) and written by close() with checked writes (a
  // failed HDF5 flush must not leave a half-closed file: docs/reliability.md).
  if (H5Pset_fapl_core(fapl.id(), 1 << 16, 0) < 0) throw std::runtime_error("HDF5: cannot select the core driver");
  // Latest format is not needed; keep files readable by HDF5 1.8 tools.
  hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.id(), fapl.id());
  if (id < 0) throw std::runtime_error("cannot create HDF5 file " + path);
  return File(Handle(id, Handle::Kind::file), path, true);
}

File File::open_read(const std::string& path) {
  Quiet q;
  check_seal(path);
  if (H5Fis_hdf5(path.c_str()) <= 0) throw std::runtime_error(path + ": not an HDF5 file (or not readable)");
  hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw std::runtime_error("cannot open HDF5 file " + path);
  return File(Handle(id, Handle::Kind::file), path, false);
}

void File::close() {
  Quiet q;
  if (!handle_.valid()) return;
  if (!created_) {
    if (H5Fclose(handle_.release()) < 0) fail("close");
    return;
  }
  // The in-memory image (the HDF5 data after the user block), then the seal and the image to path_.
  if (H5Fflush(handle_.id(), H5F_SCOPE_GLOBAL) < 0) fail("flush");
  const ssize_t size = H5Fget_file_image(handle_.id(), nullptr, 0);
  if (size <= 0) fail("getting the file image");
  std::vector<unsigned char> image(std::size_t(size), 0);
  if (H5Fget_file_image(handle_.id(), image.data(), image.size()) != size) fail("getting the file image");
  if (H5Fclose(handle_.release()) < 0) fail("close");
  std::string block = seal_text(kSealBytes + image.size(), fnv1a64(image.data(), image.size()));
  block.resize(kSealBytes, '\0');
  std::ofstream out(path_, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot create HDF5 file " + path_);
  out.write(block.data(), std::streamsize(block.size()));
  out.write(reinterpret_cast<const char*>(image.data()), std::streamsize(image.size()));
  out.close();
  if (!out) throw std::runtime_error("writing " + path_ + " failed (disk full or I/O error)");
}

void File::fail(const std::string& what) const { throw std::runtime_error(path_ + ": HDF5 " + what + " failed"); }

void File::create_group(const std::string& name) {
  Quiet q;
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), Handle::Kind::plist);
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  Handle g(H5Gcreate2(id(), name.c_str(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT), Handle::Kind::group);
  if (!g.valid()) fail("creating group " + name);
}

bool File::exists(const std::string& name) const {
  Quiet q;
  // Check each path component so that a missing intermediate group is not an error.
  std::string partial;
  std::size_t pos = 0;
  while (pos != std::string::npos) {
    const std::size_t next = name.find('/', pos + 1);
    partial = name.substr(0, next);
    if (!partial.empty() && partial != "/" && H5Lexists(id(), partial.c_str(), H5P_DEFAULT) <= 0) return false;
    pos = next;
  }
  return true;
}

void File::write_raw(const std::string& name, hid_t file_type, hid_t mem_type, const void* data,
                     const std::vector<hsize_t>& dims) {
  Quiet q;
  Handle space(H5Screate_simple(int(dims.size()), dims.data(), nullptr), Handle::Kind::dataspace);
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), Handle::Kind::plist);
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  Handle ds(H5Dcreate2(id(), name.c_str(), file_type, space.id(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT),
            Handle::Kind::dataset);
  if (!ds.valid()) fail("creating dataset " + name);
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total > 0 && H5Dwrite(ds.id(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) fail("writing dataset " + name);
}

void File::write(const std::string& name, const std::vector<double>& data, std::vector<hsize_t> dims) {
  if (dims.empty()) dims = {hsize_t(data.size())};
  write_raw(name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data.data(), dims);
}
void File::write(const std::string& name, const std::vector<std::uint32_t>& data) {
  write_raw(name, H5T_STD_U32LE, H5T_NATIVE_UINT32, data.data(), {hsize_t(data.size())});
}
void File::write(const std::string& name, const std::vector<std::uint8_t>& data) {
  write_raw(name, H5T_STD_U8LE, H5T_NATIVE_UINT8, data.data(), {hsize_t(data.size())});
}
void File::write(const std::string& name, const std::vector<std::int64_t>& data) {
  write_raw(name, H5T_STD_I64LE, H5T_NATIVE_INT64, data.data(), {hsize_t(data.size())});
}

void File::write_string(const std::string& name, const std::string& text) {
  Quiet q;
  Handle t = string_type();
  Handle space(H5Screate(H5S_SCALAR), Handle::Kind::dataspace);
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), Handle::Kind::plist);
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  Handle ds(H5Dcreate2(id(), name.c_str(), t.id(), space.id(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT),
            Handle::Kind::dataset);
  if (!ds.valid()) fail("creating dataset " + name);
  const char* p = text.c_str();
  if (H5Dwrite(ds.id(), t.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p) < 0) fail("writing dataset " + name);
}

template <class T>
std::vector<T> File::read_raw(const std::string& name, hid_t mem_type, std::vector<hsize_t>* dims) const {
  Quiet q;
  if (!exists(name)) throw std::runtime_error(path_ + ": missing dataset " + name);
  Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), Handle::Kind::dataset);
  if (!ds.valid()) fail("opening dataset " + name);
  Handle space(H5Dget_space(ds.id()), Handle::Kind::dataspace);
  const int rank = H5Sget_simple_extent_ndims(space.id());
  if (rank < 0 || rank > 2) fail("reading the shape of dataset " + name);
  std::vector<hsize_t> d(std::size_t(rank), 0);
  H5Sget_simple_extent_dims(space.id(), d.data(), nullptr);
  hsize_t total = 1;
  for (hsize_t x : d) total *= x;
  std::vector<T> out(total);
  if (total > 0 && H5Dread(ds.id(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    fail("reading dataset " + name);
  if (dims) *dims = d;
  return out;
}

std::vector<double> File::read_doubles(const std::string& name, std::vector<hsize_t>* dims) const {
  return read_raw<double>(name, H5T_NATIVE_DOUBLE, dims);
}
std::vector<std::uint32_t> File::read_u32(const std::string& name) const {
  return read_raw<std::uint32_t>(name, H5T_NATIVE_UINT32, nullptr);
}
std::vector<std::uint8_t> File::read_u8(const std::string& name) const {
  return read_raw<std::uint8_t>(name, H5T_NATIVE_UINT8, nullptr);
}
std::vector<std::int64_t> File::read_i64(const std::string& name) const {
  return read_raw<std::int64_t>(name, H5T_NATIVE_INT64, nullptr);
}

std::string File::read_string(const std::string& name) const {
  Quiet q;
  if (!exists(name)) throw std::runtime_error(path_ + ": missing dataset " + name);
  Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), Handle::Kind::dataset);
  if (!ds.valid()) fail("opening dataset " + name);
  Handle t = string_type();
  char* p = nullptr;
  if (H5Dread(ds.id(), t.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p) < 0) fail("reading string dataset " + name);
  std::string s = p ? p : "";
  H5free_memory(p);
  return s;
}

// Attributes: H5Oopen gives a generic object id (group or dataset), closed with H5Oclose. A scalar
// attribute of the same name is replaced.
void File::write_attr_raw(const std::string& object, const std::string& name, hid_t file_type, hid_t mem_type,
                          const void* data) {
  Quiet q;
  hid_t o = H5Oopen(id(), object.c_str(), H5P_DEFAULT);
  if (o < 0) fail("opening object " + object);
  bool ok = false;
  {
    if (H5Aexists(o, name.c_str()) > 0) H5Adelete(o, name.c_str());
    Handle space(H5Screate(H5S_SCALAR), Handle::Kind::dataspace);
    Handle a(H5Acreate2(o, name.c_str(), file_type, space.id(), H5P_DEFAULT, H5P_DEFAULT), Handle::Kind::attribute);
    ok = a.valid() && H5Awrite(a.id(), mem_type, data) >= 0;
  }
  H5Oclose(o);
  if (!ok) fail("writing attribute " + object + "@" + name);
}
void File::attr(const std::string& object, const std::string& name, double value) {
  write_attr_raw(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}
void File::attr(const std::string& object, const std::string& name, std::int64_t value) {
  write_attr_raw(object, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}
void File::attr(const std::string& object, const std::string& name, const std::string& value) {
  Quiet q;
  Handle t = string_type();
  const char* p = value.c_str();
  write_attr_raw(object, name, t.id(), t.id(), &p);
}

void File::attr_fixed_string(const std::string& object, const std::string& name, const std::string& value) {
  Quiet q;
  Handle t(H5Tcopy(H5T_C_S1), Handle::Kind::datatype);
  if (value.empty() || !t.valid() || H5Tset_size(t.id(), value.size()) < 0)
    fail("building the string type of attribute " + object + "@" + name);
  write_attr_raw(object, name, t.id(), t.id(), value.c_str());
}

namespace {
template <class F>
void with_attr(const File& f, hid_t file_id, const std::string& object, const std::string& name, F&& body) {
  Quiet q;
  hid_t o = H5Oopen(file_id, object.c_str(), H5P_DEFAULT);
  if (o < 0) throw std::runtime_error(f.path() + ": missing object " + object);
  if (H5Aexists(o, name.c_str()) <= 0) {
    H5Oclose(o);
    throw std::runtime_error(f.path() + ": missing attribute " + object + "@" + name);
  }
  Handle a(H5Aopen(o, name.c_str(), H5P_DEFAULT), Handle::Kind::attribute);
  H5Oclose(o);
  if (!a.valid() || !body(a.id())) throw std::runtime_error(f.path() + ": reading attribute " + object + "@" + name + " failed");
}
}  // namespace

double File::attr_double(const std::string& object, const std::string& name) const {
  double v = 0;
  with_attr(*this, id(), object, name, [&](hid_t a) { return H5Aread(a, H5T_NATIVE_DOUBLE, &v) >= 0; });
  return v;
}
std::int64_t File::attr_int(const std::string& object, const std::string& name) const {
  std::int64_t v = 0;
  with_attr(*this, id(), object, name, [&](hid_t a) { return H5Aread(a, H5T_NATIVE_INT64, &v) >= 0; });
  return v;
}
std::string File::attr_string(const std::string& object, const std::string& name) const {
  std::string s;
  with_attr(*this, id(), object, name, [&](hid_t a) {
    Handle t = string_type();
    char* p = nullptr;
    if (H5Aread(a, t.id(), &p) < 0) return false;
    s = p ? p : "";
    H5free_memory(p);
    return true;
  });
  return s;
}
bool File::has_attr(const std::string& object, const std::string& name) const {
  Quiet q;
  hid_t o = H5Oopen(id(), object.c_str(), H5P_DEFAULT);
  if (o < 0) return false;
  const bool r = H5Aexists(o, name.c_str()) > 0;
  H5Oclose(o);
  return r;
}

void write_atomically(const std::string& path, const std::function<void(File&)>& body) {
  namespace fs = std::filesystem;
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::error_code ec;
  try {
    File f = File::create(tmp);
    body(f);
    f.close();
    fs::rename(tmp, path);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

}  // namespace janssen::silo::h5
