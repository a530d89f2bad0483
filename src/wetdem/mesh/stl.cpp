// The STL reader (mesh/stl.hpp): encoding detection, the binary records, the ASCII grammar, and
// the placement of every vertex.
#include "wetdem/mesh/stl.hpp"

#include <fmt/format.h>

#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>

#include "wetdem/core/error.hpp"

namespace wetdem {

namespace {

constexpr std::size_t binary_header_bytes = 80;
constexpr std::size_t binary_prefix_bytes = 84;  // header + uint32 count
constexpr std::size_t binary_record_bytes = 50;  // 12 float32 + uint16

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

char lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

bool equals_keyword(std::string_view token, std::string_view keyword) {
  if (token.size() != keyword.size()) return false;
  for (std::size_t i = 0; i < token.size(); ++i)
    if (lower(token[i]) != keyword[i]) return false;
  return true;
}

std::string trimmed(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (is_space(s[b]) || s[b] == '\0')) ++b;
  while (e > b && (is_space(s[e - 1]) || s[e - 1] == '\0')) --e;
  return std::string(s.substr(b, e - b));
}

// Whether the bytes begin (after white space) with the keyword "solid" followed by white space
// or the end.
bool begins_with_solid(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && is_space(bytes[i])) ++i;
  if (bytes.size() - i < 5 || !equals_keyword(bytes.substr(i, 5), "solid")) return false;
  return bytes.size() - i == 5 || is_space(bytes[i + 5]);
}

// Text: no control bytes but white space (bytes >= 0x80 pass: UTF-8 names). A binary file's
// records hold zero bytes (a zero coordinate, the attribute count) nearly always.
bool is_text(std::string_view bytes) {
  for (const char ch : bytes) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && !is_space(ch)) || c == 0x7f) return false;
  }
  return true;
}

std::uint32_t read_u32_le(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return static_cast<std::uint32_t>(u[0]) | (static_cast<std::uint32_t>(u[1]) << 8) |
         (static_cast<std::uint32_t>(u[2]) << 16) | (static_cast<std::uint32_t>(u[3]) << 24);
}

float read_f32_le(const char* p) {
  return std::bit_cast<float>(read_u32_le(p));
}

std::string describe_value(double x) {
  return fmt::format("{}", x);
}

StlFile parse_binary(std::string_view bytes, const std::string& origin,
                     const MeshPlacement& placement) {
  StlFile file;
  file.origin = origin;
  file.encoding = StlEncoding::Binary;
  file.name = trimmed(bytes.substr(0, binary_header_bytes));
  const std::uint32_t count = read_u32_le(bytes.data() + binary_header_bytes);
  file.triangles.reserve(count);
  for (std::uint32_t t = 0; t < count; ++t) {
    const std::size_t at = binary_prefix_bytes + std::size_t{t} * binary_record_bytes;
    const char* record = bytes.data() + at;
    float f[12];
    for (int k = 0; k < 12; ++k) f[k] = read_f32_le(record + 4 * k);
    StlTriangle tri;
    tri.stored_normal = placement.rotate({f[0], f[1], f[2]});
    for (int v = 0; v < 3; ++v) {
      const Vec3 x{f[3 + 3 * v], f[4 + 3 * v], f[5 + 3 * v]};
      if (!is_finite(x))
        throw InputError(fmt::format(
            "{}: triangle {} (bytes {} to {}) of the binary STL has a vertex that is not finite: "
            "vertex {} = ({}, {}, {})",
            origin, t, at, at + binary_record_bytes - 1, v, describe_value(x.x),
            describe_value(x.y), describe_value(x.z)));
      tri.vertices[v] = placement.place(x);
    }
    file.triangles.push_back(tri);
  }
  return file;
}

// The ASCII grammar, token by token with the line of each token.
class AsciiReader {
 public:
  AsciiReader(std::string_view text, const std::string& origin) : text_(text), origin_(origin) {}

  StlFile read(const MeshPlacement& placement) {
    StlFile file;
    file.origin = origin_;
    file.encoding = StlEncoding::Ascii;
    expect("solid", "at the start of an ASCII STL");
    file.name = rest_of_line();
    for (;;) {
      const std::string_view token = next();
      if (token.empty())
        fail(fmt::format("the file ends inside solid '{}', before its 'endsolid'", file.name));
      if (equals_keyword(token, "endsolid")) {
        rest_of_line();
        // another solid may follow; anything else after the last one is an error
        const std::string_view after = next();
        if (after.empty()) break;
        if (!equals_keyword(after, "solid"))
          fail(fmt::format("expected 'solid' or the end of the file after 'endsolid', found '{}'",
                           after));
        rest_of_line();
        continue;
      }
      if (!equals_keyword(token, "facet"))
        fail(fmt::format("expected 'facet' or 'endsolid', found '{}'", token));
      const std::size_t index = file.triangles.size();
      StlTriangle tri;
      tri.line = token_line_;
      expect("normal", "after 'facet'");
      Vec3 normal;
      normal.x = number("the normal's x", index);
      normal.y = number("the normal's y", index);
      normal.z = number("the normal's z", index);
      tri.stored_normal = placement.rotate(normal);
      expect("outer", "after the facet's normal");
      expect("loop", "after 'outer'");
      for (int v = 0; v < 3; ++v) {
        expect("vertex", fmt::format("for vertex {} of triangle {}", v, index));
        const std::size_t vertex_line = token_line_;
        Vec3 x;
        x.x = number("x", index, v);
        x.y = number("y", index, v);
        x.z = number("z", index, v);
        if (!is_finite(x))
          throw InputError(fmt::format(
              "{}:{}: triangle {} (line {}) has a vertex that is not finite: vertex {} = ({}, {}, "
              "{})",
              origin_, vertex_line, index, tri.line, v, describe_value(x.x), describe_value(x.y),
              describe_value(x.z)));
        tri.vertices[v] = placement.place(x);
      }
      expect("endloop", fmt::format("after the three vertices of triangle {}", index));
      expect("endfacet", fmt::format("after 'endloop' of triangle {}", index));
      file.triangles.push_back(tri);
    }
    return file;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("{}:{}: ASCII STL syntax error: {}", origin_, token_line_, what));
  }

  // The next white-space separated token ("" at the end); token_line_ is its line.
  std::string_view next() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    // at the end, the line of the last token (the file's last line with text)
    if (pos_ < text_.size()) token_line_ = line_;
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(begin, pos_ - begin);
  }

  // The rest of the current line, trimmed (a solid's name).
  std::string rest_of_line() {
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    return trimmed(text_.substr(begin, pos_ - begin));
  }

  void expect(std::string_view keyword, const std::string& where) {
    const std::string_view token = next();
    if (token.empty())
      fail(fmt::format("the file ends where '{}' was expected {}", keyword, where));
    if (!equals_keyword(token, keyword))
      fail(fmt::format("expected '{}' {}, found '{}'", keyword, where, token));
  }

  // A decimal number (from_chars, which also reads "nan" and "inf"; a leading '+' is allowed).
  double number(const char* what, std::size_t triangle, int vertex = -1) {
    const std::string_view token = next();
    const std::string field =
        vertex < 0
            ? fmt::format("{} of triangle {}", what, triangle)
            : fmt::format("the {} coordinate of vertex {} of triangle {}", what, vertex, triangle);
    if (token.empty()) fail(fmt::format("the file ends where {} was expected", field));
    std::string_view digits = token;
    if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-') digits.remove_prefix(1);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (ec == std::errc::result_out_of_range)
      fail(fmt::format("'{}' ({}) is out of the range of a double", token, field));
    if (ec != std::errc() || end != digits.data() + digits.size())
      fail(fmt::format("'{}' is not a number (expected {})", token, field));
    return value;
  }

  std::string_view text_;
  const std::string& origin_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  std::size_t token_line_ = 1;
};

}  // namespace

void MeshPlacement::validate(const std::string& origin) const {
  if (!(std::isfinite(scale) && scale > 0.0))
    throw InputError(fmt::format(
        "{}: the mesh's unit scale must be a finite number > 0 (metres per file unit), got {}",
        origin, scale));
  if (!is_finite(rotation_axis) || !(norm2(rotation_axis) > 0.0))
    throw InputError(fmt::format(
        "{}: the mesh's rotation axis must be a finite, non-zero vector, got ({}, {}, {})", origin,
        rotation_axis.x, rotation_axis.y, rotation_axis.z));
  if (!std::isfinite(rotation_angle))
    throw InputError(fmt::format("{}: the mesh's rotation angle must be finite, got {}", origin,
                                 rotation_angle));
  if (!is_finite(translation))
    throw InputError(fmt::format("{}: the mesh's translation must be finite, got ({}, {}, {})",
                                 origin, translation.x, translation.y, translation.z));
}

Vec3 MeshPlacement::rotate(const Vec3& v) const {
  if (rotation_angle == 0.0) return v;
  const Vec3 k = rotation_axis * (1.0 / norm(rotation_axis));
  const double c = std::cos(rotation_angle), s = std::sin(rotation_angle);
  return v * c + cross(k, v) * s + k * (dot(k, v) * (1.0 - c));
}

Vec3 MeshPlacement::place(const Vec3& x_file) const {
  return rotate(x_file * scale) + translation;
}

std::string StlFile::describe_triangle(std::size_t index) const {
  if (encoding == StlEncoding::Ascii && index < triangles.size())
    return fmt::format("triangle {} (line {})", index, triangles[index].line);
  return fmt::format("triangle {}", index);
}

StlEncoding detect_stl_encoding(std::string_view bytes, const std::string& origin) {
  const std::size_t size = bytes.size();
  if (size >= binary_prefix_bytes) {
    const std::uint64_t count = read_u32_le(bytes.data() + binary_header_bytes);
    const std::uint64_t expected = binary_prefix_bytes + binary_record_bytes * count;
    if (size == expected) return StlEncoding::Binary;
    if (begins_with_solid(bytes) && is_text(bytes)) return StlEncoding::Ascii;
    throw InputError(fmt::format(
        "{}: a binary STL whose header counts {} triangles has 84 + 50 x {} = {} bytes, but the "
        "file has {} bytes ({}); nor is it an ASCII STL (text beginning with 'solid')",
        origin, count, count, expected, size,
        size < expected ? fmt::format("truncated: {} bytes missing", expected - size)
                        : fmt::format("{} bytes too many", size - expected)));
  }
  if (begins_with_solid(bytes) && is_text(bytes)) return StlEncoding::Ascii;
  throw InputError(fmt::format(
      "{}: not a valid STL file: {} bytes, fewer than the 84 bytes of a binary STL's header and "
      "triangle count, and not an ASCII STL (text beginning with 'solid')",
      origin, size));
}

StlFile parse_stl(std::string_view bytes, const std::string& origin,
                  const MeshPlacement& placement) {
  placement.validate(origin);
  if (detect_stl_encoding(bytes, origin) == StlEncoding::Binary)
    return parse_binary(bytes, origin, placement);
  return AsciiReader(bytes, origin).read(placement);
}

StlFile read_stl(const std::string& path, const MeshPlacement& placement) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(fmt::format("{}: cannot open the STL file: {}", path, std::strerror(errno)));
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw InputError(fmt::format("{}: cannot read the STL file", path));
  return parse_stl(bytes, path, placement);
}

}  // namespace wetdem
