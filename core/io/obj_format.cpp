#include "core/io/obj_format.hpp"

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <limits>

#include "core/error.hpp"
#include "core/io/ply_format.hpp"

namespace posetriage::core::io {

namespace {

// Splits a line into its whitespace-separated words.
std::vector<std::string> words_of(const char* p, const char* end) {
  std::vector<std::string> words;
  while (p < end) {
    while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
    const char* w = p;
    while (p < end && !std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (p > w) words.emplace_back(w, p);
  }
  return words;
}

}  // namespace

ObjContents parse_obj(const std::string& text, const std::string& name) {
  ObjContents out;
  int part = -1;  // no group line yet
  std::size_t pos = 0;
  long long line_number = 0;
  std::vector<int> polygon;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const char* first = text.data() + pos;
    const char* last = text.data() + end;
    pos = end + 1;
    ++line_number;
    // A comment runs to the end of the line.
    for (const char* c = first; c < last; ++c) {
      if (*c == '#') {
        last = c;
        break;
      }
    }
    const std::vector<std::string> words = words_of(first, last);
    if (words.empty()) continue;
    auto fail = [&](const std::string& what) {
      return InputError(name, "OBJ line " + std::to_string(line_number) + ": " + what);
    };
    const std::string& keyword = words[0];
    if (keyword == "v") {
      // x y z, optionally w or an r g b colour after them.
      if (words.size() != 4 && words.size() != 5 && words.size() != 7)
        throw fail("a vertex needs 3 coordinates");
      double xyz[3];
      for (int k = 0; k < 3; ++k) {
        const std::string& w = words[static_cast<std::size_t>(k) + 1];
        char* stop = nullptr;
        xyz[k] = std::strtod(w.c_str(), &stop);
        if (stop != w.c_str() + w.size() || stop == w.c_str())
          throw fail("'" + w.substr(0, 40) + "' is not a number");
      }
      if (out.mesh.vertices.size() >= static_cast<std::size_t>(std::numeric_limits<int>::max())) {
        throw fail("more vertices than a mesh can index");
      }
      // Single precision, as the files are written and as meshes were always read here.
      out.mesh.vertices.emplace_back(static_cast<float>(xyz[0]), static_cast<float>(xyz[1]),
                                     static_cast<float>(xyz[2]));
    } else if (keyword == "f") {
      if (words.size() < 4) throw fail("a face needs at least 3 vertices");
      polygon.clear();
      const long long known = static_cast<long long>(out.mesh.vertices.size());
      for (std::size_t k = 1; k < words.size(); ++k) {
        // The position index is the part before the first '/'.
        const std::string& w = words[k];
        const std::string v = w.substr(0, w.find('/'));
        char* stop = nullptr;
        errno = 0;
        const long long i = std::strtoll(v.c_str(), &stop, 10);
        if (v.empty() || stop != v.c_str() + v.size() || errno == ERANGE) {
          throw fail("'" + w.substr(0, 40) + "' is not a vertex reference");
        }
        // OBJ counts from 1; negative indices count back from the last vertex read so far.
        const long long index = i > 0 ? i - 1 : known + i;
        if (i == 0 || index < 0 || index >= known) {
          throw fail("vertex reference " + std::to_string(i) + " outside the " +
                     std::to_string(known) + " vertices read so far");
        }
        polygon.push_back(static_cast<int>(index));
      }
      if (part < 0) {
        out.part_names.emplace_back();
        part = 0;
      }
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
        out.mesh.triangles.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
        out.triangle_part.push_back(part);
      }
    } else if (keyword == "o" || keyword == "g") {
      std::string group;
      for (std::size_t k = 1; k < words.size(); ++k) group += (k > 1 ? " " : "") + words[k];
      out.part_names.push_back(group);
      part = static_cast<int>(out.part_names.size()) - 1;
    }
    // Everything else (texture and normal vectors, materials, smoothing groups, lines, points,
    // display attributes) carries no surface.
  }
  return out;
}

ObjContents read_obj(const std::string& path) { return parse_obj(read_file_bytes(path), path); }

}  // namespace posetriage::core::io
