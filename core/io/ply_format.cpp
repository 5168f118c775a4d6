#include "core/io/ply_format.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.hpp"

namespace posetriage::core::io {

namespace {

// Vertex and face indices are ints (Eigen::Vector3i); a larger count cannot be indexed.
constexpr long long kMaxCount = std::numeric_limits<int>::max();
// A header longer than this is not a header.
constexpr std::size_t kMaxHeaderBytes = 1 << 20;

enum class Encoding { ascii, binary_le, binary_be };

enum class Scalar { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

struct Property {
  std::string name;
  Scalar type = Scalar::float32;
  bool is_list = false;
  Scalar count_type = Scalar::uint8;  ///< the type of a list's length
};

struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> properties;
};

struct Header {
  Encoding encoding = Encoding::ascii;
  std::vector<Element> elements;
  std::size_t body = 0;  ///< offset of the first byte after "end_header\n"
};

bool scalar_named(const std::string& word, Scalar* out) {
  static const std::pair<const char*, Scalar> names[] = {
      {"char", Scalar::int8},      {"int8", Scalar::int8},       {"uchar", Scalar::uint8},
      {"uint8", Scalar::uint8},    {"short", Scalar::int16},     {"int16", Scalar::int16},
      {"ushort", Scalar::uint16},  {"uint16", Scalar::uint16},   {"int", Scalar::int32},
      {"int32", Scalar::int32},    {"uint", Scalar::uint32},     {"uint32", Scalar::uint32},
      {"float", Scalar::float32},  {"float32", Scalar::float32}, {"double", Scalar::float64},
      {"float64", Scalar::float64}};
  for (const auto& [n, s] : names) {
    if (word == n) {
      *out = s;
      return true;
    }
  }
  return false;
}

std::size_t size_of(Scalar s) {
  switch (s) {
    case Scalar::int8:
    case Scalar::uint8:
      return 1;
    case Scalar::int16:
    case Scalar::uint16:
      return 2;
    case Scalar::int32:
    case Scalar::uint32:
    case Scalar::float32:
      return 4;
    case Scalar::float64:
      return 8;
  }
  return 0;
}

bool is_integral(Scalar s) { return s != Scalar::float32 && s != Scalar::float64; }

// A decimal count of at most kMaxCount, the whole word.
bool parse_count(const std::string& word, long long* out) {
  if (word.empty() || word.size() > 12 || !std::all_of(word.begin(), word.end(), ::isdigit))
    return false;
  *out = std::stoll(word);
  return *out <= kMaxCount;
}

Header parse_header(const std::string& bytes, const std::string& name) {
  Header header;
  std::size_t pos = 0;
  int line_number = 0;
  bool format_seen = false;
  auto next_line = [&](std::string* line) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos || end > kMaxHeaderBytes) return false;
    *line = bytes.substr(pos, end - pos);
    if (!line->empty() && line->back() == '\r') line->pop_back();
    pos = end + 1;
    ++line_number;
    return true;
  };
  auto fail = [&](const std::string& what) -> InputError {
    return InputError(name, "PLY header line " + std::to_string(line_number) + ": " + what);
  };
  std::string line;
  if (!next_line(&line) || line != "ply")
    throw InputError(name, "not a PLY file (no 'ply' magic line)");
  while (true) {
    if (!next_line(&line)) throw InputError(name, "PLY header has no end_header line");
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "end_header") break;
    if (keyword.empty() || keyword == "comment" || keyword == "obj_info") continue;
    std::vector<std::string> rest;
    for (std::string w; words >> w;) rest.push_back(w);
    if (keyword == "format") {
      if (rest.size() != 2 || rest[1] != "1.0") throw fail("expected 'format <encoding> 1.0'");
      if (rest[0] == "ascii") {
        header.encoding = Encoding::ascii;
      } else if (rest[0] == "binary_little_endian") {
        header.encoding = Encoding::binary_le;
      } else if (rest[0] == "binary_big_endian") {
        header.encoding = Encoding::binary_be;
      } else {
        throw fail("unknown encoding '" + rest[0] + "'");
      }
      format_seen = true;
    } else if (keyword == "element") {
      Element e;
      if (rest.size() != 2 || !parse_count(rest[1], &e.count)) {
        throw fail("expected 'element <name> <count>' with a count in [0, " +
                   std::to_string(kMaxCount) + "]");
      }
      e.name = rest[0];
      if (!header.elements.empty() && header.elements.back().count > 0 &&
          header.elements.back().properties.empty()) {
        throw fail("element '" + header.elements.back().name + "' has records but no properties");
      }
      header.elements.push_back(e);
    } else if (keyword == "property") {
      if (header.elements.empty()) throw fail("a property before any element");
      Property p;
      if (rest.size() == 4 && rest[0] == "list") {
        p.is_list = true;
        if (!scalar_named(rest[1], &p.count_type) || !is_integral(p.count_type)) {
          throw fail("a list's length type must be an integer type, got '" + rest[1] + "'");
        }
        if (!scalar_named(rest[2], &p.type)) throw fail("unknown type '" + rest[2] + "'");
        p.name = rest[3];
      } else if (rest.size() == 2) {
        if (!scalar_named(rest[0], &p.type)) throw fail("unknown type '" + rest[0] + "'");
        p.name = rest[1];
      } else {
        throw fail("expected 'property <type> <name>' or 'property list <type> <type> <name>'");
      }
      header.elements.back().properties.push_back(p);
    } else {
      throw fail("unknown keyword '" + keyword + "'");
    }
  }
  if (!format_seen) throw InputError(name, "PLY header has no format line");
  if (!header.elements.empty() && header.elements.back().count > 0 &&
      header.elements.back().properties.empty()) {
    throw InputError(
        name, "PLY element '" + header.elements.back().name + "' has records but no properties");
  }
  header.body = pos;
  return header;
}

// Reads the values of one element record, binary or ASCII, in declaration order.
class RecordReader {
 public:
  RecordReader(const std::string& bytes, std::size_t start, Encoding encoding,
               const std::string& name)
      : bytes_(bytes), pos_(start), encoding_(encoding), name_(name) {}

  std::size_t remaining() const { return bytes_.size() - pos_; }

  // Starts an ASCII record: the next non-empty line, split into words.
  void begin_record(const std::string& element, long long index) {
    where_ = element + " " + std::to_string(index);
    if (encoding_ != Encoding::ascii) return;
    words_.clear();
    word_ = 0;
    while (pos_ < bytes_.size()) {
      std::size_t end = bytes_.find('\n', pos_);
      if (end == std::string::npos) end = bytes_.size();
      const char* p = bytes_.data() + pos_;
      const char* e = bytes_.data() + end;
      pos_ = std::min(end + 1, bytes_.size());
      while (p < e) {
        while (p < e && std::isspace(static_cast<unsigned char>(*p))) ++p;
        const char* w = p;
        while (p < e && !std::isspace(static_cast<unsigned char>(*p))) ++p;
        if (p > w) words_.emplace_back(w, p);
      }
      if (!words_.empty()) return;
    }
    throw error("the file ends before this record");
  }

  // Ends an ASCII record: nothing may be left on its line.
  void end_record() {
    if (encoding_ == Encoding::ascii && word_ != words_.size()) {
      throw error("more values on the line than the header declares");
    }
  }

  double read(Scalar type) {
    if (encoding_ == Encoding::ascii) return read_word(type);
    const std::size_t n = size_of(type);
    if (remaining() < n) throw error("the file ends inside this record (truncated)");
    unsigned char raw[8];
    std::memcpy(raw, bytes_.data() + pos_, n);
    pos_ += n;
    const bool little = [] {
      const std::uint16_t one = 1;
      unsigned char first;
      std::memcpy(&first, &one, 1);
      return first == 1;
    }();
    if ((encoding_ == Encoding::binary_le) != little) std::reverse(raw, raw + n);
    switch (type) {
      case Scalar::int8:
        return static_cast<double>(static_cast<std::int8_t>(raw[0]));
      case Scalar::uint8:
        return static_cast<double>(raw[0]);
      case Scalar::int16:
        return typed<std::int16_t>(raw);
      case Scalar::uint16:
        return typed<std::uint16_t>(raw);
      case Scalar::int32:
        return typed<std::int32_t>(raw);
      case Scalar::uint32:
        return typed<std::uint32_t>(raw);
      case Scalar::float32:
        return typed<float>(raw);
      case Scalar::float64:
        return typed<double>(raw);
    }
    return 0.0;
  }

  // Values still to come in this record (ASCII), an upper bound on a list's length.
  std::size_t words_left() const { return words_.size() - word_; }

  InputError error(const std::string& what) const {
    return InputError(name_, "PLY " + where_ + ": " + what);
  }

 private:
  template <typename T>
  static double typed(const unsigned char* raw) {
    T v;
    std::memcpy(&v, raw, sizeof v);
    return static_cast<double>(v);
  }

  double read_word(Scalar type) {
    if (word_ >= words_.size()) throw error("fewer values on the line than the header declares");
    const std::string& w = words_[word_++];
    char* end = nullptr;
    errno = 0;
    if (is_integral(type)) {
      const long long v = std::strtoll(w.c_str(), &end, 10);
      const bool fits = [&] {
        switch (type) {
          case Scalar::int8:
            return v >= INT8_MIN && v <= INT8_MAX;
          case Scalar::uint8:
            return v >= 0 && v <= UINT8_MAX;
          case Scalar::int16:
            return v >= INT16_MIN && v <= INT16_MAX;
          case Scalar::uint16:
            return v >= 0 && v <= UINT16_MAX;
          case Scalar::int32:
            return v >= INT32_MIN && v <= INT32_MAX;
          default:
            return v >= 0 && v <= static_cast<long long>(UINT32_MAX);
        }
      }();
      if (end != w.c_str() + w.size() || errno == ERANGE || !fits) {
        throw error("'" + w.substr(0, 40) + "' is not a value of the declared integer type");
      }
      return static_cast<double>(v);
    }
    const double v = std::strtod(w.c_str(), &end);
    if (end != w.c_str() + w.size() || end == w.c_str())
      throw error("'" + w.substr(0, 40) + "' is not a number");
    return v;
  }

  const std::string& bytes_;
  std::size_t pos_;
  Encoding encoding_;
  const std::string& name_;
  std::string where_;
  std::vector<std::string> words_;
  std::size_t word_ = 0;
};

// The least number of bytes one record of `e` takes, to bound its count by the file's size.
std::size_t min_record_bytes(const Element& e, Encoding encoding) {
  if (encoding == Encoding::ascii) return e.properties.empty() ? 1 : 2;  // a value and a separator
  std::size_t n = 0;
  for (const Property& p : e.properties) n += p.is_list ? size_of(p.count_type) : size_of(p.type);
  return n;
}

int index_of(const Element& e, const std::string& property) {
  for (std::size_t k = 0; k < e.properties.size(); ++k) {
    if (e.properties[k].name == property && !e.properties[k].is_list) return static_cast<int>(k);
  }
  return -1;
}

}  // namespace

PlyContents parse_ply(const std::string& bytes, const std::string& name) {
  const Header header = parse_header(bytes, name);
  PlyContents out;
  RecordReader reader(bytes, header.body, header.encoding, name);
  // Face indices are checked once every vertex is known (the elements may come in any order).
  std::vector<long long> indices;
  long long vertex_count = -1;
  for (const Element& e : header.elements) {
    const std::size_t min_bytes = min_record_bytes(e, header.encoding);
    if (min_bytes > 0 &&
        static_cast<unsigned long long>(e.count) > reader.remaining() / min_bytes + 1) {
      throw InputError(name, "PLY header declares " + std::to_string(e.count) + " " + e.name +
                                 " records, more than the file's " +
                                 std::to_string(reader.remaining()) + " remaining bytes can hold");
    }
    const bool vertex = e.name == "vertex";
    const bool face = e.name == "face";
    const int x = index_of(e, "x"), y = index_of(e, "y"), z = index_of(e, "z");
    int list = -1;
    if (vertex) {
      if (vertex_count >= 0) throw InputError(name, "PLY header declares two vertex elements");
      if (e.count > 0 && (x < 0 || y < 0 || z < 0))
        throw InputError(name, "PLY vertices have no x, y, z properties");
      vertex_count = e.count;
      out.vertices.reserve(static_cast<std::size_t>(e.count));
    }
    if (face) {
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index"))
          list = static_cast<int>(k);
      }
      if (e.count > 0 && list < 0) throw InputError(name, "PLY faces have no vertex_indices list");
      if (list >= 0 && !is_integral(e.properties[list].type)) {
        throw InputError(name, "PLY face vertex_indices must be of an integer type");
      }
      out.declared_faces += e.count;
    }
    double values[3] = {0.0, 0.0, 0.0};
    std::vector<long long> polygon;
    for (long long r = 0; r < e.count; ++r) {
      reader.begin_record(e.name, r);
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        if (!p.is_list) {
          const double v = reader.read(p.type);
          const int axis = static_cast<int>(k) == x   ? 0
                           : static_cast<int>(k) == y ? 1
                           : static_cast<int>(k) == z ? 2
                                                      : -1;
          if (vertex && axis >= 0) values[axis] = v;
          continue;
        }
        const double length = reader.read(p.count_type);
        // A list cannot be longer than what is left of its line or of the file.
        const double bound = header.encoding == Encoding::ascii
                                 ? static_cast<double>(reader.words_left())
                                 : static_cast<double>(reader.remaining() / size_of(p.type));
        if (length < 0.0 || length > bound) {
          throw reader.error("list '" + p.name + "' declares " +
                             std::to_string(static_cast<long long>(length)) +
                             " values, more than the record holds");
        }
        const bool indices_list = face && static_cast<int>(k) == list;
        polygon.clear();
        for (long long i = 0; i < static_cast<long long>(length); ++i) {
          const double v = reader.read(p.type);
          if (indices_list) polygon.push_back(static_cast<long long>(v));
        }
        if (indices_list) {
          if (polygon.size() < 3) {
            throw reader.error("a face needs at least 3 vertex indices, got " +
                               std::to_string(polygon.size()));
          }
          for (std::size_t i = 1; i + 1 < polygon.size(); ++i) {
            indices.insert(indices.end(), {polygon[0], polygon[i], polygon[i + 1]});
          }
        }
      }
      reader.end_record();
      // Single precision, as clouds and meshes were always read here (PCL, assimp).
      if (vertex) {
        out.vertices.emplace_back(static_cast<float>(values[0]), static_cast<float>(values[1]),
                                  static_cast<float>(values[2]));
      }
    }
  }
  // Every index names a vertex of the file.
  const long long vertices = std::max<long long>(vertex_count, 0);
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] < 0 || indices[i] >= vertices) {
      throw InputError(
          name, "PLY face " + std::to_string(i / 3) + " (after triangulation) has vertex index " +
                    std::to_string(indices[i]) + ", outside [0, " + std::to_string(vertices) + ")");
    }
  }
  out.triangles.reserve(indices.size() / 3);
  for (std::size_t i = 0; i < indices.size(); i += 3) {
    out.triangles.emplace_back(static_cast<int>(indices[i]), static_cast<int>(indices[i + 1]),
                               static_cast<int>(indices[i + 2]));
  }
  return out;
}

std::string read_file_bytes(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw InputError(path, "cannot read");
  return bytes.str();
}

PlyContents read_ply(const std::string& path) { return parse_ply(read_file_bytes(path), path); }

long long ply_declared_faces(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "no such file");
  // The header alone: at most kMaxHeaderBytes.
  std::string head(kMaxHeaderBytes + 1, '\0');
  in.read(&head[0], static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  const std::size_t end = head.find("end_header");
  if (end != std::string::npos) {
    const std::size_t eol = head.find('\n', end);
    if (eol != std::string::npos) head.resize(eol + 1);
  }
  long long faces = 0;
  for (const Element& e : parse_header(head, path).elements) {
    if (e.name == "face") faces += e.count;
  }
  return faces;
}

}  // namespace posetriage::core::io
