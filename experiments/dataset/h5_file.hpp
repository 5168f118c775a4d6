#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace posetriage::experiments::dataset {

/// An HDF5 file of whole n-dimensional datasets and scalar attributes, written and read in one
/// piece; enough for the dataset shards. hdf5.h stays inside h5_file.cpp. Every failure (a full
/// disk, a missing dataset, a wrong type) throws core::InputError naming the file and object.
/// Groups on a dataset's path are created as needed; no object records a modification time, so
/// the same content gives the same bytes.
class H5File {
 public:
  /// Creates (truncates) `path` for writing.
  static H5File create(const std::string& path);
  /// Opens `path` read-only.
  static H5File open(const std::string& path);

  H5File(H5File&& other) noexcept;
  H5File& operator=(H5File&& other) noexcept;
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
  ~H5File();

  /// Writes dataset `name` ("group/sub/name") of shape `dims` from row-major `data`
  /// (data.size() must equal the product of dims). Supported element types: float, double,
  /// std::int8_t, std::int32_t, std::uint8_t, std::uint64_t.
  template <class T>
  void write(const std::string& name, const std::vector<T>& data,
             const std::vector<std::size_t>& dims);

  /// Reads dataset `name` whole, converted to T; `dims` receives its shape.
  template <class T>
  std::vector<T> read(const std::string& name, std::vector<std::size_t>* dims = nullptr) const;

  /// True if `name` (a group or dataset) exists.
  bool exists(const std::string& name) const;
  /// Shape of dataset `name`.
  std::vector<std::size_t> shape(const std::string& name) const;
  /// Stored element type of dataset `name`: "float32", "float64", "int8", "int32", "uint8",
  /// "uint64", or a description of anything else.
  std::string type(const std::string& name) const;
  /// Names of the members of group `name` ("/" for the root), sorted.
  std::vector<std::string> members(const std::string& name) const;

  /// Attributes of object `object` ("/" for the file, a group or a dataset).
  void set_attribute(const std::string& object, const std::string& key, const std::string& value);
  void set_attribute(const std::string& object, const std::string& key, std::int64_t value);
  std::string string_attribute(const std::string& object, const std::string& key) const;
  std::int64_t int_attribute(const std::string& object, const std::string& key) const;

  /// Flushes and closes; throws if HDF5 cannot complete the file (e.g. the disk is full).
  void close();

  const std::string& path() const { return path_; }

 private:
  H5File(std::int64_t id, std::string path) : id_(id), path_(std::move(path)) {}
  void ensure_groups(const std::string& name);

  std::int64_t id_ = -1;
  std::string path_;
};

}  // namespace posetriage::experiments::dataset
