#include "core/io/pcd_format.hpp"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>

#include "core/error.hpp"

namespace posetriage::core::io {

namespace {

constexpr long long kMaxPoints = 1LL << 31;

struct Field {
  std::string name;
  int size = 4;     // bytes per value
  char type = 'F';  // I, U or F
  int count = 1;    // values per point
};

// Decodes one value of `field` at `p` (host order, as PCL writes it).
double value_at(const unsigned char* p, const Field& f) {
  const auto typed = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  if (f.type == 'F') return f.size == 8 ? typed(double{}) : typed(float{});
  if (f.type == 'I') {
    switch (f.size) {
      case 1:
        return typed(std::int8_t{});
      case 2:
        return typed(std::int16_t{});
      case 4:
        return typed(std::int32_t{});
      default:
        return typed(std::int64_t{});
    }
  }
  switch (f.size) {
    case 1:
      return typed(std::uint8_t{});
    case 2:
      return typed(std::uint16_t{});
    case 4:
      return typed(std::uint32_t{});
    default:
      return typed(std::uint64_t{});
  }
}

// LZF (the format PCL's binary_compressed uses), every read and write inside its buffer.
bool lzf_decompress(const unsigned char* in, std::size_t in_size, unsigned char* out,
                    std::size_t out_size) {
  std::size_t ip = 0, op = 0;
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // a literal run of ctrl + 1 bytes
      const std::size_t n = ctrl + 1;
      if (ip + n > in_size || op + n > out_size) return false;
      std::memcpy(out + op, in + ip, n);
      ip += n, op += n;
      continue;
    }
    std::size_t n = ctrl >> 5;  // a back reference of n + 2 bytes
    if (n == 7) {
      if (ip >= in_size) return false;
      n += in[ip++];
    }
    if (ip >= in_size) return false;
    const std::size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
    n += 2;
    if (back > op || op + n > out_size) return false;
    for (std::size_t k = 0; k < n; ++k, ++op) out[op] = out[op - back];  // may overlap
  }
  return op == out_size;
}

}  // namespace

std::vector<Eigen::Vector3d> parse_pcd(const std::string& bytes, const std::string& name) {
  std::vector<Field> fields;
  long long width = -1, height = -1, points = -1;
  std::string data;
  std::size_t pos = 0;
  int line_number = 0;
  // The header: keyword lines up to DATA.
  while (data.empty()) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos || end - pos > 65536)
      throw InputError(name, "PCD header has no DATA line");
    std::string line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key.empty() || key[0] == '#') continue;
    std::vector<std::string> values;
    for (std::string w; words >> w;) values.push_back(w);
    const auto fail = [&](const std::string& what) {
      return InputError(
          name, "PCD header line " + std::to_string(line_number) + " (" + key + "): " + what);
    };
    const auto integer = [&](const std::string& w, long long lo, long long hi) {
      char* stop = nullptr;
      errno = 0;
      const long long v = std::strtoll(w.c_str(), &stop, 10);
      if (w.empty() || *stop != '\0' || errno == ERANGE || v < lo || v > hi) {
        throw fail("'" + w.substr(0, 30) + "' is not a whole number in [" + std::to_string(lo) +
                   ", " + std::to_string(hi) + "]");
      }
      return v;
    };
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      if (values.empty() || values.size() > 256) throw fail("needs 1 to 256 field names");
      fields.assign(values.size(), Field{});
      for (std::size_t k = 0; k < values.size(); ++k) fields[k].name = values[k];
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      if (values.size() != fields.size()) throw fail("needs one value per field (FIELDS first)");
      for (std::size_t k = 0; k < values.size(); ++k) {
        if (key == "SIZE") fields[k].size = static_cast<int>(integer(values[k], 1, 8));
        if (key == "COUNT") fields[k].count = static_cast<int>(integer(values[k], 1, 1 << 20));
        if (key == "TYPE") {
          if (values[k].size() != 1 || std::string("IUF").find(values[k][0]) == std::string::npos) {
            throw fail("types are I, U or F");
          }
          fields[k].type = values[k][0];
        }
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (values.size() != 1) throw fail("needs one number");
      (key == "WIDTH"    ? width
       : key == "HEIGHT" ? height
                         : points) = integer(values[0], 0, kMaxPoints);
    } else if (key == "DATA") {
      if (values.size() != 1 ||
          (values[0] != "ascii" && values[0] != "binary" && values[0] != "binary_compressed")) {
        throw fail("must be ascii, binary or binary_compressed");
      }
      data = values[0];
    } else {
      throw fail("unknown keyword");
    }
  }
  if (fields.empty()) throw InputError(name, "PCD header has no FIELDS line");
  for (const Field& f : fields) {
    const bool valid = f.type == 'F' ? (f.size == 4 || f.size == 8)
                                     : (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8);
    if (!valid)
      throw InputError(name, "PCD field '" + f.name + "' has type " + f.type + " of size " +
                                 std::to_string(f.size));
  }
  if (width < 0 || height < 0) throw InputError(name, "PCD header needs WIDTH and HEIGHT");
  if (width * height > kMaxPoints)
    throw InputError(name, "PCD header declares more points than can be read");
  if (points < 0) points = width * height;
  if (points != width * height) {
    throw InputError(name,
                     "PCD header: POINTS " + std::to_string(points) + " is not WIDTH x HEIGHT");
  }
  // x, y and z, one value each.
  int axis[3] = {-1, -1, -1};
  std::size_t point_bytes = 0, values_per_point = 0;
  std::vector<std::size_t> offset(fields.size()), first_value(fields.size());
  for (std::size_t k = 0; k < fields.size(); ++k) {
    for (int a = 0; a < 3; ++a) {
      if (fields[k].name == std::string(1, static_cast<char>('x' + a)))
        axis[a] = static_cast<int>(k);
    }
    offset[k] = point_bytes;
    first_value[k] = values_per_point;
    point_bytes += static_cast<std::size_t>(fields[k].size) * fields[k].count;
    values_per_point += static_cast<std::size_t>(fields[k].count);
  }
  for (int a = 0; a < 3; ++a) {
    if (axis[a] < 0)
      throw InputError(name, std::string("not a PCD point cloud: no '") +
                                 static_cast<char>('x' + a) + "' field");
  }
  std::vector<Eigen::Vector3d> out;
  if (points == 0) return out;
  const std::size_t remaining = bytes.size() - pos;
  const auto body = reinterpret_cast<const unsigned char*>(bytes.data()) + pos;
  const auto n = static_cast<std::size_t>(points);
  if (data == "binary") {
    if (n > remaining / point_bytes) {
      throw InputError(name, "PCD header declares " + std::to_string(points) +
                                 " points, more than the file's data holds (truncated?)");
    }
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a)
        out[i][a] = value_at(body + i * point_bytes + offset[static_cast<std::size_t>(axis[a])],
                             fields[static_cast<std::size_t>(axis[a])]);
    }
    return out;
  }
  if (data == "binary_compressed") {
    if (remaining < 8) throw InputError(name, "PCD compressed data is cut short");
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, body, 4);
    std::memcpy(&uncompressed, body + 4, 4);
    if (compressed > remaining - 8) throw InputError(name, "PCD compressed data is cut short");
    if (n > std::numeric_limits<std::size_t>::max() / point_bytes ||
        uncompressed != n * point_bytes) {
      throw InputError(name, "PCD compressed data does not hold POINTS x the point size");
    }
    // LZF expands at most about 256 / 3 times (a back reference of 264 bytes in 3): a larger
    // claim is a lie that must not be allocated.
    if (uncompressed / 88 > static_cast<std::size_t>(compressed) + 1)
      throw InputError(name, "PCD compressed size does not fit its data");
    std::vector<unsigned char> raw(uncompressed);
    if (!lzf_decompress(body + 8, compressed, raw.data(), raw.size())) {
      throw InputError(name, "PCD compressed data does not decompress to its declared size");
    }
    // Field-major: all points' values of field 0, then of field 1, ...
    out.resize(n);
    for (int a = 0; a < 3; ++a) {
      const std::size_t k = static_cast<std::size_t>(axis[a]);
      const unsigned char* block = raw.data() + n * offset[k];
      for (std::size_t i = 0; i < n; ++i)
        out[i][a] = value_at(block + i * fields[k].size * fields[k].count, fields[k]);
    }
    return out;
  }
  // ASCII: one point a line, values_per_point numbers each.
  if (n > remaining / 2 + 1)
    throw InputError(name,
                     "PCD header declares more points than the file's data holds (truncated?)");
  out.reserve(n);
  std::size_t cursor = pos;
  while (out.size() < n) {
    if (cursor >= bytes.size())
      throw InputError(name, "PCD data ends after " + std::to_string(out.size()) + " of " +
                                 std::to_string(n) + " points (truncated?)");
    std::size_t end = bytes.find('\n', cursor);
    if (end == std::string::npos) end = bytes.size();
    std::istringstream words(bytes.substr(cursor, end - cursor));
    cursor = end + 1;
    std::vector<std::string> values;
    for (std::string w; words >> w;) values.push_back(w);
    if (values.empty()) continue;
    if (values.size() != values_per_point) {
      throw InputError(name, "PCD point " + std::to_string(out.size()) + " has " +
                                 std::to_string(values.size()) + " values, the header " +
                                 std::to_string(values_per_point));
    }
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a) {
      const std::string& w = values[first_value[static_cast<std::size_t>(axis[a])]];
      char* stop = nullptr;
      p[a] = std::strtod(w.c_str(), &stop);
      if (stop == w.c_str() || *stop != '\0')
        throw InputError(name, "PCD point " + std::to_string(out.size()) + ": '" + w.substr(0, 30) +
                                   "' is not a number");
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace posetriage::core::io
