#include "gs/sim/ply_reader.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace gs::sim {
namespace {

using protocol::makeError;

enum class Format { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
enum class Type { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<Type> parseType(std::string_view s) {
  if (s == "char" || s == "int8") return Type::kInt8;
  if (s == "uchar" || s == "uint8") return Type::kUint8;
  if (s == "short" || s == "int16") return Type::kInt16;
  if (s == "ushort" || s == "uint16") return Type::kUint16;
  if (s == "int" || s == "int32") return Type::kInt32;
  if (s == "uint" || s == "uint32") return Type::kUint32;
  if (s == "float" || s == "float32") return Type::kFloat32;
  if (s == "double" || s == "float64") return Type::kFloat64;
  return std::nullopt;
}

std::size_t sizeOf(Type t) {
  switch (t) {
    case Type::kInt8:
    case Type::kUint8:
      return 1;
    case Type::kInt16:
    case Type::kUint16:
      return 2;
    case Type::kInt32:
    case Type::kUint32:
    case Type::kFloat32:
      return 4;
    case Type::kFloat64:
      return 8;
  }
  return 0;
}

bool isIntegral(Type t) { return t != Type::kFloat32 && t != Type::kFloat64; }

struct Property {
  std::string name;
  bool is_list = false;
  Type count_type = Type::kUint8;  // lists only
  Type value_type = Type::kFloat32;
};

struct Element {
  std::string name;
  std::int64_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  Format format = Format::kAscii;
  std::vector<Element> elements;
  std::size_t data_offset = 0;
};

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

protocol::Result<Header> parseHeader(std::string_view bytes, const PlyLimits& limits) {
  if (!bytes.starts_with("ply\n") && !bytes.starts_with("ply\r\n")) {
    return makeError("ply", "not a PLY file (the first line is not 'ply')");
  }
  Header h;
  bool have_format = false;
  std::size_t pos = bytes.find('\n') + 1;
  for (int line_no = 2;; ++line_no) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos || end > limits.max_header_bytes) {
      return makeError("ply.header", "no end_header line within the first " +
                                         std::to_string(limits.max_header_bytes) + " bytes");
    }
    std::string_view line = bytes.substr(pos, end - pos);
    if (line.ends_with('\r')) line.remove_suffix(1);
    pos = end + 1;  // exactly one line end: binary data may start with any byte
    const auto t = tokens(line);
    const std::string where = "ply.header line " + std::to_string(line_no);
    if (t.empty() || t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "end_header") {
      if (!have_format) return makeError("ply.header", "no format line");
      h.data_offset = pos;
      return h;
    }
    if (t[0] == "format") {
      if (t.size() != 3 || t[2] != "1.0") return makeError(where, "expected 'format <type> 1.0'");
      if (t[1] == "ascii") {
        h.format = Format::kAscii;
      } else if (t[1] == "binary_little_endian") {
        h.format = Format::kBinaryLittleEndian;
      } else if (t[1] == "binary_big_endian") {
        h.format = Format::kBinaryBigEndian;
      } else {
        return makeError(where, "unknown format '" + std::string(t[1]) + "'");
      }
      have_format = true;
    } else if (t[0] == "element") {
      std::int64_t count = -1;
      if (t.size() != 3 ||
          std::from_chars(t[2].data(), t[2].data() + t[2].size(), count).ec != std::errc() ||
          count < 0 || count > std::numeric_limits<std::int32_t>::max()) {
        return makeError(where, "expected 'element <name> <count>' with 0 <= count < 2^31");
      }
      h.elements.push_back({std::string(t[1]), count, {}});
    } else if (t[0] == "property") {
      if (h.elements.empty()) return makeError(where, "property before any element");
      Property p;
      if (t.size() == 5 && t[1] == "list") {
        const auto ct = parseType(t[2]), vt = parseType(t[3]);
        if (!ct || !vt || !isIntegral(*ct)) {
          return makeError(where, "expected 'property list <integer type> <type> <name>'");
        }
        p = {std::string(t[4]), true, *ct, *vt};
      } else if (t.size() == 3 && parseType(t[1])) {
        p = {std::string(t[2]), false, Type::kUint8, *parseType(t[1])};
      } else {
        return makeError(where, "expected 'property <type> <name>' or a list property");
      }
      h.elements.back().properties.push_back(std::move(p));
    } else {
      return makeError(where, "unknown keyword '" + std::string(t[0]) + "'");
    }
  }
}

// Reads one value of a given type at a time, from binary or ascii data, never past the end.
class ValueReader {
 public:
  ValueReader(std::string_view data, Format format) : data_(data), format_(format) {}

  std::optional<double> read(Type t) {
    return format_ == Format::kAscii ? readAscii(t) : readBinary(t);
  }
  std::size_t remaining() const { return data_.size() - pos_; }

 private:
  template <typename T>
  T loadScalar() {
    std::array<char, sizeof(T)> raw;
    std::memcpy(raw.data(), data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    const bool file_little = format_ == Format::kBinaryLittleEndian;
    if (file_little != (std::endian::native == std::endian::little)) {
      std::reverse(raw.begin(), raw.end());
    }
    return std::bit_cast<T>(raw);
  }

  std::optional<double> readBinary(Type t) {
    if (remaining() < sizeOf(t)) return std::nullopt;
    switch (t) {
      case Type::kInt8:
        return loadScalar<std::int8_t>();
      case Type::kUint8:
        return loadScalar<std::uint8_t>();
      case Type::kInt16:
        return loadScalar<std::int16_t>();
      case Type::kUint16:
        return loadScalar<std::uint16_t>();
      case Type::kInt32:
        return loadScalar<std::int32_t>();
      case Type::kUint32:
        return loadScalar<std::uint32_t>();
      case Type::kFloat32:
        return loadScalar<float>();
      case Type::kFloat64:
        return loadScalar<double>();
    }
    return std::nullopt;
  }

  std::optional<double> readAscii(Type t) {
    auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
    while (pos_ < data_.size() && space(data_[pos_])) ++pos_;
    std::size_t end = pos_;
    while (end < data_.size() && !space(data_[end])) ++end;
    if (end == pos_) return std::nullopt;
    const char* first = data_.data() + pos_;
    const char* last = data_.data() + end;
    pos_ = end;
    if (isIntegral(t)) {
      std::int64_t v = 0;
      if (std::from_chars(first, last, v).ptr != last) return std::nullopt;
      return static_cast<double>(v);
    }
    double v = 0;
    if (std::from_chars(first, last, v).ptr != last) return std::nullopt;
    return v;
  }

  std::string_view data_;
  Format format_;
  std::size_t pos_ = 0;
};

struct PositionKey {
  std::array<std::uint32_t, 3> bits;
  bool operator==(const PositionKey&) const = default;
};

struct PositionKeyHash {
  std::size_t operator()(const PositionKey& k) const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::uint32_t b : k.bits) h = (h ^ b) * 1099511628211ull;
    return static_cast<std::size_t>(h);
  }
};

PositionKey keyOf(const Eigen::Vector3f& p) {
  PositionKey k;
  for (int i = 0; i < 3; ++i) k.bits[i] = std::bit_cast<std::uint32_t>(p[i] + 0.0f);  // -0 == 0
  return k;
}

// Merges vertices with identical positions, keeping the first of each, in file order.
void joinIdenticalVertices(TriangleMesh* mesh) {
  std::unordered_map<PositionKey, int, PositionKeyHash> first;
  first.reserve(mesh->vertices.size());
  std::vector<int> remap(mesh->vertices.size());
  std::vector<Eigen::Vector3f> kept;
  kept.reserve(mesh->vertices.size());
  for (std::size_t i = 0; i < mesh->vertices.size(); ++i) {
    const auto [it, inserted] =
        first.emplace(keyOf(mesh->vertices[i]), static_cast<int>(kept.size()));
    if (inserted) kept.push_back(mesh->vertices[i]);
    remap[i] = it->second;
  }
  for (auto& f : mesh->faces) f = Eigen::Vector3i(remap[f[0]], remap[f[1]], remap[f[2]]);
  mesh->vertices = std::move(kept);
}

}  // namespace

protocol::Result<TriangleMesh> parsePly(std::string_view bytes, const PlyLimits& limits) {
  auto header = parseHeader(bytes, limits);
  if (!header) return header.error();
  const Header& h = *header;
  ValueReader in(bytes.substr(h.data_offset), h.format);

  TriangleMesh mesh;
  bool have_vertices = false;
  for (const Element& e : h.elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    const std::string field = "ply." + e.name;
    int xyz[3] = {-1, -1, -1};
    int indices = -1;
    std::size_t min_record_bytes = 0;
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      const Property& p = e.properties[i];
      min_record_bytes += p.is_list ? sizeOf(p.count_type) : sizeOf(p.value_type);
      if (is_vertex && !p.is_list && p.name.size() == 1 && p.name[0] >= 'x' && p.name[0] <= 'z') {
        xyz[p.name[0] - 'x'] = static_cast<int>(i);
      }
      if (is_face && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
        if (!isIntegral(p.value_type)) return makeError(field, p.name + " must be integers");
        indices = static_cast<int>(i);
      }
    }
    if (is_vertex && (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)) {
      return makeError(field, "needs scalar x, y and z properties");
    }
    if (is_face && indices < 0) return makeError(field, "has no vertex_indices list");
    // Every ascii value takes at least two bytes (a digit and a separator): refuse a count
    // the data cannot hold before reserving anything for it.
    const bool ascii = h.format == Format::kAscii;
    const std::size_t per_record = ascii ? 2 * e.properties.size() : min_record_bytes;
    if (per_record > 0 &&
        static_cast<std::uint64_t>(e.count) > (in.remaining() + (ascii ? 1 : 0)) / per_record) {
      return makeError(field, std::to_string(e.count) + " records cannot fit in the " +
                                  std::to_string(in.remaining()) + " bytes left");
    }
    if (e.properties.empty()) continue;  // records of no bytes: nothing to read, however many
    if (is_vertex) {
      have_vertices = true;
      mesh.vertices.reserve(static_cast<std::size_t>(e.count));
    }
    if (is_face) mesh.faces.reserve(static_cast<std::size_t>(e.count));

    std::vector<std::int64_t> polygon;
    for (std::int64_t r = 0; r < e.count; ++r) {
      Eigen::Vector3f position = Eigen::Vector3f::Zero();
      for (std::size_t i = 0; i < e.properties.size(); ++i) {
        const Property& p = e.properties[i];
        auto fail = [&](const std::string& what) {
          return makeError(field + "[" + std::to_string(r) + "]." + p.name, what);
        };
        if (!p.is_list) {
          const auto v = in.read(p.value_type);
          if (!v) return fail("missing or malformed value (file truncated?)");
          for (int a = 0; a < 3; ++a) {
            if (is_vertex && xyz[a] == static_cast<int>(i)) {
              if (!std::isfinite(*v)) return fail("not a finite number");
              // A double beyond float's range would become infinite (or, as a conversion
              // out of range, be undefined behaviour): refuse it like a non-finite one.
              if (std::fabs(*v) > static_cast<double>(std::numeric_limits<float>::max())) {
                return fail("out of the range of a float");
              }
              position[a] = static_cast<float>(*v);
            }
          }
          continue;
        }
        const auto n = in.read(p.count_type);
        if (!n) return fail("missing or malformed list length (file truncated?)");
        if (*n < 0 || *n > static_cast<double>(limits.max_polygon_vertices)) {
          return fail("list length " + std::to_string(*n) + " out of range");
        }
        const bool keep = is_face && indices == static_cast<int>(i);
        polygon.clear();
        for (std::int64_t k = 0; k < static_cast<std::int64_t>(*n); ++k) {
          const auto v = in.read(p.value_type);
          if (!v) return fail("missing or malformed list value (file truncated?)");
          if (keep) polygon.push_back(static_cast<std::int64_t>(*v));
        }
        if (!keep) continue;
        for (std::int64_t idx : polygon) {
          if (idx < 0 || idx > std::numeric_limits<std::int32_t>::max()) {
            return fail("vertex index " + std::to_string(idx) + " out of range");
          }
        }
        // Points and lines are no surface; polygons become a fan around their first vertex.
        for (std::size_t k = 2; k < polygon.size(); ++k) {
          mesh.faces.emplace_back(static_cast<int>(polygon[0]), static_cast<int>(polygon[k - 1]),
                                  static_cast<int>(polygon[k]));
        }
      }
      if (is_vertex) mesh.vertices.push_back(position);
    }
  }
  if (!have_vertices) return makeError("ply", "no vertex element");
  // Checked once all elements are read: the PLY format does not order vertex before face.
  const int nv = static_cast<int>(mesh.vertices.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    if ((mesh.faces[f].array() >= nv).any()) {
      return makeError("ply.face", "vertex index " + std::to_string(mesh.faces[f].maxCoeff()) +
                                       " out of range (" + std::to_string(nv) + " vertices)");
    }
  }
  joinIdenticalVertices(&mesh);
  return mesh;
}

protocol::Result<TriangleMesh> readPly(const std::filesystem::path& file, const PlyLimits& limits) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) return makeError(file.string(), "cannot stat: " + ec.message());
  if (size > limits.max_file_bytes) {
    return makeError(file.string(), std::to_string(size) + " bytes, more than the limit of " +
                                        std::to_string(limits.max_file_bytes));
  }
  std::ifstream in(file, std::ios::binary);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (!in || !in.read(bytes.data(), static_cast<std::streamsize>(size))) {
    return makeError(file.string(), "cannot read");
  }
  auto mesh = parsePly(bytes, limits);
  if (!mesh) return makeError(file.string(), mesh.error().message());
  return mesh;
}

}  // namespace gs::sim
