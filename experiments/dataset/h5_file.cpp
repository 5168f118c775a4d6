#include "experiments/dataset/h5_file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <functional>
#include <numeric>
#include <type_traits>

#include "core/error.hpp"

namespace posetriage::experiments::dataset {

static_assert(std::is_same_v<hid_t, std::int64_t>, "HDF5 handles are 64-bit from 1.10 on");

namespace {

// HDF5 prints its error stack to stderr unless told not to; errors become exceptions here.
void silence_hdf5() {
  static const bool silenced = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)silenced;
}

// The innermost message of HDF5's current error stack.
std::string hdf5_message() {
  std::string message;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned, const H5E_error2_t* e, void* out) -> herr_t {
        auto* text = static_cast<std::string*>(out);
        if (text->empty() && e->desc != nullptr) *text = e->desc;
        return 0;
      },
      &message);
  H5Eclear2(H5E_DEFAULT);
  if (message.empty()) return "HDF5 error";
  // The file driver's messages carry a dump of its state over several lines; the system's
  // reason ("No space left on device") is what a user can act on.
  const std::string marker = "error message = '";
  const std::size_t quoted = message.find(marker);
  if (quoted != std::string::npos) {
    const std::size_t start = quoted + marker.size(), end = message.find('\'', start);
    message = message.substr(0, message.find(':')) + ": " + message.substr(start, end - start);
  }
  message = message.substr(0, message.find('\n'));
  return message.size() > 300 ? message.substr(0, 300) + "..." : message;
}

// Closes an HDF5 handle with the matching function when it goes out of scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

template <class T>
struct H5Type;
template <>
struct H5Type<float> {
  static hid_t memory() { return H5T_NATIVE_FLOAT; }
  static hid_t file() { return H5T_IEEE_F32LE; }
};
template <>
struct H5Type<double> {
  static hid_t memory() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
};
template <>
struct H5Type<std::int8_t> {
  static hid_t memory() { return H5T_NATIVE_INT8; }
  static hid_t file() { return H5T_STD_I8LE; }
};
template <>
struct H5Type<std::int32_t> {
  static hid_t memory() { return H5T_NATIVE_INT32; }
  static hid_t file() { return H5T_STD_I32LE; }
};
template <>
struct H5Type<std::uint8_t> {
  static hid_t memory() { return H5T_NATIVE_UINT8; }
  static hid_t file() { return H5T_STD_U8LE; }
};
template <>
struct H5Type<std::uint64_t> {
  static hid_t memory() { return H5T_NATIVE_UINT64; }
  static hid_t file() { return H5T_STD_U64LE; }
};

// Property list for new objects that records no times (reproducible bytes).
Handle untimed(hid_t property_class) {
  Handle plist(H5Pcreate(property_class), &H5Pclose);
  H5Pset_obj_track_times(plist.get(), false);
  return plist;
}

}  // namespace

H5File H5File::create(const std::string& path) {
  silence_hdf5();
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) throw core::InputError(path, "cannot create HDF5 file: " + hdf5_message());
  return H5File(id, path);
}

H5File H5File::open(const std::string& path) {
  silence_hdf5();
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw core::InputError(path, "cannot open as HDF5: " + hdf5_message());
  return H5File(id, path);
}

H5File::H5File(H5File&& other) noexcept : id_(other.id_), path_(std::move(other.path_)) {
  other.id_ = -1;
}

H5File& H5File::operator=(H5File&& other) noexcept {
  if (this != &other) {
    if (id_ >= 0) H5Fclose(id_);
    id_ = other.id_;
    path_ = std::move(other.path_);
    other.id_ = -1;
  }
  return *this;
}

H5File::~H5File() {
  if (id_ >= 0) H5Fclose(id_);
}

void H5File::close() {
  if (id_ < 0) return;
  const herr_t flushed = H5Fflush(id_, H5F_SCOPE_GLOBAL);
  const herr_t closed = H5Fclose(id_);
  id_ = -1;
  if (flushed < 0 || closed < 0)
    throw core::InputError(path_, "HDF5 could not complete the file: " + hdf5_message());
}

void H5File::ensure_groups(const std::string& name) {
  for (std::size_t slash = name.find('/', 1); slash != std::string::npos;
       slash = name.find('/', slash + 1)) {
    const std::string group = name.substr(0, slash);
    if (group.empty() || exists(group)) continue;
    const Handle gcpl = untimed(H5P_GROUP_CREATE);
    const Handle g(H5Gcreate2(id_, group.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), &H5Gclose);
    if (!g.ok())
      throw core::InputError(path_, "cannot create group '" + group + "': " + hdf5_message());
  }
}

template <class T>
void H5File::write(const std::string& name, const std::vector<T>& data,
                   const std::vector<std::size_t>& dims) {
  const std::size_t count =
      std::accumulate(dims.begin(), dims.end(), std::size_t{1}, std::multiplies<>());
  if (count != data.size()) {
    throw core::InputError(path_, "dataset '" + name + "': " + std::to_string(data.size()) +
                                      " values for a shape of " + std::to_string(count));
  }
  ensure_groups(name);
  const std::vector<hsize_t> shape(dims.begin(), dims.end());
  const Handle space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr),
                     &H5Sclose);
  const Handle dcpl = untimed(H5P_DATASET_CREATE);
  const Handle set(H5Dcreate2(id_, name.c_str(), H5Type<T>::file(), space.get(), H5P_DEFAULT,
                              dcpl.get(), H5P_DEFAULT),
                   &H5Dclose);
  if (!set.ok() || (count > 0 && H5Dwrite(set.get(), H5Type<T>::memory(), H5S_ALL, H5S_ALL,
                                          H5P_DEFAULT, data.data()) < 0)) {
    throw core::InputError(path_, "cannot write dataset '" + name + "': " + hdf5_message());
  }
}

template <class T>
std::vector<T> H5File::read(const std::string& name, std::vector<std::size_t>* dims) const {
  const std::vector<std::size_t> s = shape(name);
  const std::size_t count =
      std::accumulate(s.begin(), s.end(), std::size_t{1}, std::multiplies<>());
  std::vector<T> data(count);
  const Handle set(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), &H5Dclose);
  if (!set.ok() || (count > 0 && H5Dread(set.get(), H5Type<T>::memory(), H5S_ALL, H5S_ALL,
                                         H5P_DEFAULT, data.data()) < 0)) {
    throw core::InputError(path_, "cannot read dataset '" + name + "': " + hdf5_message());
  }
  if (dims != nullptr) *dims = s;
  return data;
}

bool H5File::exists(const std::string& name) const {
  // Every prefix must exist for H5Lexists to answer without an error.
  for (std::size_t slash = name.find('/', 1);; slash = name.find('/', slash + 1)) {
    const std::string part = name.substr(0, slash);
    if (!part.empty() && part != "/" && H5Lexists(id_, part.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (slash == std::string::npos) return true;
  }
}

std::vector<std::size_t> H5File::shape(const std::string& name) const {
  if (!exists(name)) throw core::InputError(path_, "has no dataset '" + name + "'");
  const Handle set(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), &H5Dclose);
  if (!set.ok())
    throw core::InputError(path_, "'" + name + "' is not a dataset: " + hdf5_message());
  const Handle space(H5Dget_space(set.get()), &H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) throw core::InputError(path_, "cannot read the shape of '" + name + "'");
  std::vector<hsize_t> s(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), s.data(), nullptr);
  return {s.begin(), s.end()};
}

std::string H5File::type(const std::string& name) const {
  shape(name);  // exists and is a dataset
  const Handle set(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), &H5Dclose);
  const Handle t(H5Dget_type(set.get()), &H5Tclose);
  const std::size_t bits = 8 * H5Tget_size(t.get());
  switch (H5Tget_class(t.get())) {
    case H5T_FLOAT:
      return "float" + std::to_string(bits);
    case H5T_INTEGER:
      return (H5Tget_sign(t.get()) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits);
    default:
      return "a non-numeric type";
  }
}

std::vector<std::string> H5File::members(const std::string& name) const {
  std::vector<std::string> names;
  if (name != "/" && !exists(name)) return names;
  const Handle g(H5Gopen2(id_, name.c_str(), H5P_DEFAULT), &H5Gclose);
  if (!g.ok()) throw core::InputError(path_, "'" + name + "' is not a group");
  H5Literate(
      g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* member, const H5L_info_t*, void* out) -> herr_t {
        static_cast<std::vector<std::string>*>(out)->emplace_back(member);
        return 0;
      },
      &names);
  std::sort(names.begin(), names.end());
  return names;
}

namespace {

void write_attribute(hid_t file, const std::string& path, const std::string& object,
                     const std::string& key, hid_t type, const void* value) {
  const Handle space(H5Screate(H5S_SCALAR), &H5Sclose);
  if (H5Aexists_by_name(file, object.c_str(), key.c_str(), H5P_DEFAULT) > 0) {
    H5Adelete_by_name(file, object.c_str(), key.c_str(), H5P_DEFAULT);
  }
  const Handle a(H5Acreate_by_name(file, object.c_str(), key.c_str(), type, space.get(),
                                   H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                 &H5Aclose);
  if (!a.ok() || H5Awrite(a.get(), type, value) < 0) {
    throw core::InputError(
        path, "cannot write attribute '" + key + "' of '" + object + "': " + hdf5_message());
  }
}

}  // namespace

void H5File::set_attribute(const std::string& object, const std::string& key,
                           const std::string& value) {
  const Handle type(H5Tcopy(H5T_C_S1), &H5Tclose);
  H5Tset_size(type.get(), std::max<std::size_t>(1, value.size()));
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  std::string padded = value.empty() ? std::string(1, '\0') : value;
  write_attribute(id_, path_, object, key, type.get(), padded.data());
}

void H5File::set_attribute(const std::string& object, const std::string& key, std::int64_t value) {
  write_attribute(id_, path_, object, key, H5T_STD_I64LE, &value);
}

namespace {

Handle open_attribute(hid_t file, const std::string& path, const std::string& object,
                      const std::string& key) {
  if (H5Aexists_by_name(file, object.c_str(), key.c_str(), H5P_DEFAULT) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw core::InputError(path, "'" + object + "' has no attribute '" + key + "'");
  }
  return Handle(H5Aopen_by_name(file, object.c_str(), key.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                &H5Aclose);
}

}  // namespace

std::string H5File::string_attribute(const std::string& object, const std::string& key) const {
  const Handle a = open_attribute(id_, path_, object, key);
  const Handle stored(H5Aget_type(a.get()), &H5Tclose);
  if (H5Tget_class(stored.get()) != H5T_STRING || H5Tis_variable_str(stored.get()) > 0) {
    throw core::InputError(
        path_, "attribute '" + key + "' of '" + object + "' is not a fixed-length string");
  }
  std::string value(H5Tget_size(stored.get()), '\0');
  if (H5Aread(a.get(), stored.get(), value.data()) < 0) {
    throw core::InputError(path_, "cannot read attribute '" + key + "': " + hdf5_message());
  }
  value.erase(std::find(value.begin(), value.end(), '\0'), value.end());
  return value;
}

std::int64_t H5File::int_attribute(const std::string& object, const std::string& key) const {
  const Handle a = open_attribute(id_, path_, object, key);
  std::int64_t value = 0;
  if (H5Aread(a.get(), H5T_NATIVE_INT64, &value) < 0) {
    throw core::InputError(path_, "attribute '" + key + "' of '" + object + "' is not an integer");
  }
  return value;
}

#define POSETRIAGE_H5_INSTANTIATE(T)                                        \
  template void H5File::write<T>(const std::string&, const std::vector<T>&, \
                                 const std::vector<std::size_t>&);          \
  template std::vector<T> H5File::read<T>(const std::string&, std::vector<std::size_t>*) const;
POSETRIAGE_H5_INSTANTIATE(float)
POSETRIAGE_H5_INSTANTIATE(double)
POSETRIAGE_H5_INSTANTIATE(std::int8_t)
POSETRIAGE_H5_INSTANTIATE(std::int32_t)
POSETRIAGE_H5_INSTANTIATE(std::uint8_t)
POSETRIAGE_H5_INSTANTIATE(std::uint64_t)
#undef POSETRIAGE_H5_INSTANTIATE

}  // namespace posetriage::experiments::dataset
