#include "wetdem/io/vtu.hpp"

#include <fmt/format.h>
#include <zlib.h>

#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "wetdem/core/error.hpp"

namespace wetdem {

namespace {
constexpr std::size_t zlib_block_bytes = 1 << 16;

struct Appended {
  std::string bytes;
  bool zlib = false;
  std::size_t add(const void* data, std::size_t size) {
    const std::size_t offset = bytes.size();
    if (zlib) {
      bytes += vtk_zlib_block(data, size);
      return offset;
    }
    const std::uint64_t header = size;
    bytes.append(reinterpret_cast<const char*>(&header), sizeof header);
    bytes.append(static_cast<const char*>(data), size);
    return offset;
  }
};

void write_all(const std::string& path, const std::string& a, const std::string& b = {},
               const std::string& c = {}) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw RunError(fmt::format("cannot write '{}': {}", tmp, std::strerror(errno)));
    out.write(a.data(), static_cast<std::streamsize>(a.size()));
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
    out.write(c.data(), static_cast<std::streamsize>(c.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw RunError(fmt::format("writing '{}' failed (disk full?)", path));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw RunError(fmt::format("cannot rename '{}' to '{}': {}", tmp, path, ec.message()));
}
}  // namespace

std::string vtk_zlib_block(const void* data, std::size_t size) {
  const std::uint64_t full = size / zlib_block_bytes, last = size % zlib_block_bytes;
  const std::uint64_t blocks = full + (last ? 1 : 0);
  std::vector<std::uint64_t> header = {blocks, zlib_block_bytes, last};
  std::string body;
  const auto* in = static_cast<const Bytef*>(data);
  std::string block(compressBound(zlib_block_bytes), '\0');
  for (std::uint64_t k = 0; k < blocks; ++k) {
    const std::size_t n = (k + 1 == blocks && last) ? last : zlib_block_bytes;
    uLongf out = static_cast<uLongf>(block.size());
    // level 1: most of level 6's gain on these doubles at a fraction of its time
    if (compress2(reinterpret_cast<Bytef*>(block.data()), &out, in + k * zlib_block_bytes,
                  static_cast<uLong>(n), 1) != Z_OK)
      throw RunError("zlib failed to compress a VTU array");
    header.push_back(out);
    body.append(block.data(), out);
  }
  std::string result(reinterpret_cast<const char*>(header.data()),
                     header.size() * sizeof(std::uint64_t));
  return result + body;
}

std::string vtk_zlib_unblock(const char* data, std::size_t available, std::size_t* used) {
  auto u64 = [&](std::size_t i) {
    std::uint64_t v;
    if ((i + 1) * 8 > available) throw RunError("VTU zlib header cut off");
    std::memcpy(&v, data + i * 8, 8);
    return v;
  };
  const std::uint64_t blocks = u64(0), block = u64(1), last = u64(2);
  if (blocks > available / 8 || block == 0 || block > (1u << 30) || last > block)
    throw RunError("VTU zlib header damaged");
  std::size_t pos = (3 + blocks) * 8;
  std::string out;
  for (std::uint64_t k = 0; k < blocks; ++k) {
    const std::uint64_t csize = u64(3 + k);
    const std::uint64_t n = (k + 1 == blocks && last) ? last : block;
    if (pos > available || csize > available - pos) throw RunError("VTU zlib block cut off");
    if (n > csize * 1032 + 64) throw RunError("VTU zlib block damaged (impossible ratio)");
    std::string b(n, '\0');
    uLongf got = static_cast<uLongf>(n);
    if (uncompress(reinterpret_cast<Bytef*>(b.data()), &got,
                   reinterpret_cast<const Bytef*>(data + pos), static_cast<uLong>(csize)) != Z_OK ||
        got != n)
      throw RunError("VTU zlib block damaged");
    out += b;
    pos += csize;
  }
  if (used) *used = pos;
  return out;
}

void write_file_atomic(const std::string& path, const std::string& text) {
  write_all(path, text);
}

void write_vtu(const std::string& path, const VtuMesh& mesh, bool zlib) {
  Appended app;
  app.zlib = zlib;
  std::ostringstream xml;
  const std::size_t np = mesh.points.size();
  const std::size_t nc = mesh.types.size();
  xml << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\""
      << (zlib ? " compressor=\"vtkZLibDataCompressor\"" : "") << ">\n<UnstructuredGrid>\n"
      << "<Piece NumberOfPoints=\"" << np << "\" NumberOfCells=\"" << nc << "\">\n";
  auto array = [&](const std::string& type, const std::string& name, int comps, const void* data,
                   std::size_t bytes) {
    const std::size_t off = app.add(data, bytes);
    xml << "<DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfComponents=\""
        << comps << "\" format=\"appended\" offset=\"" << off << "\"/>\n";
  };
  auto fields = [&](const std::vector<VtuField>& fs, std::size_t count) {
    for (const auto& f : fs) {
      if (f.data.size() != count * static_cast<std::size_t>(f.components))
        throw std::logic_error("vtu field " + f.name + " has the wrong size");
      array("Float64", f.name, f.components, f.data.data(), f.data.size() * sizeof(double));
    }
  };
  xml << "<PointData>\n";
  fields(mesh.point_fields, np);
  xml << "</PointData>\n<CellData>\n";
  fields(mesh.cell_fields, nc);
  xml << "</CellData>\n<Points>\n";
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  array("Float64", "Points", 3, mesh.points.data(), np * sizeof(Vec3));
  xml << "</Points>\n<Cells>\n";
  array("Int64", "connectivity", 1, mesh.connectivity.data(),
        mesh.connectivity.size() * sizeof(std::int64_t));
  array("Int64", "offsets", 1, mesh.offsets.data(), mesh.offsets.size() * sizeof(std::int64_t));
  array("UInt8", "types", 1, mesh.types.data(), mesh.types.size());
  xml << "</Cells>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_";
  write_all(path, xml.str(), app.bytes, "\n</AppendedData>\n</VTKFile>\n");
}

VtuFile read_vtu(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot read the VTU file '{}'", path));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string file = ss.str();
  const std::string tag = "<AppendedData encoding=\"raw\">\n_";
  const auto start = file.find(tag);
  if (file.rfind("<?xml", 0) != 0 || start == std::string::npos ||
      file.find("type=\"UnstructuredGrid\"") == std::string::npos ||
      file.find("header_type=\"UInt64\"") == std::string::npos)
    throw InputError(fmt::format(
        "'{}' is not a VTU file as wetdem writes it (UnstructuredGrid, UInt64 headers, appended "
        "raw data)",
        path));
  const bool zlib = file.find("compressor=\"vtkZLibDataCompressor\"") < start;
  const std::size_t base = start + tag.size();
  auto attribute = [](const std::string& element, const std::string& name) {
    const auto p = element.find(" " + name + "=\"");
    if (p == std::string::npos) return std::string();
    const auto b = p + name.size() + 3;
    return element.substr(b, element.find('"', b) - b);
  };
  VtuFile out;
  const std::string head = file.substr(0, start);
  if (const auto piece = head.find("<Piece "); piece != std::string::npos) {
    const std::string el = head.substr(piece, head.find('>', piece) - piece);
    for (auto [key, target] :
         {std::pair{"NumberOfPoints", &out.points}, std::pair{"NumberOfCells", &out.cells}}) {
      const std::string t = attribute(el, key);
      std::from_chars(t.data(), t.data() + t.size(), *target);
    }
  }
  std::string section;
  for (std::size_t pos = 0; (pos = head.find('<', pos)) != std::string::npos; ++pos) {
    const std::string el = head.substr(pos, head.find('>', pos) - pos);
    for (const char* sec : {"PointData", "CellData", "Points", "Cells"})
      if (el == std::string("<") + sec) section = sec;
    if (el.rfind("<DataArray ", 0) != 0) continue;
    VtuArray a;
    a.name = attribute(el, "Name");
    a.type = attribute(el, "type");
    a.section = section;
    a.components = std::max(1, std::atoi(attribute(el, "NumberOfComponents").c_str()));
    const std::string offset_text = attribute(el, "offset");
    std::uint64_t offset = 0;
    const auto parsed =
        std::from_chars(offset_text.data(), offset_text.data() + offset_text.size(), offset);
    if (parsed.ec != std::errc() || file.size() < base + 8 || offset > file.size() - base - 8)
      throw InputError(
          fmt::format("'{}': array '{}' has a bad offset '{}'", path, a.name, offset_text));
    const std::size_t off = base + offset;
    try {
      if (zlib) {
        a.bytes = vtk_zlib_unblock(file.data() + off, file.size() - off);
      } else {
        std::uint64_t n = 0;
        std::memcpy(&n, file.data() + off, 8);
        if (n > file.size() - off - 8) throw RunError("array cut off");
        a.bytes = file.substr(off + 8, n);
      }
    } catch (const RunError& e) {
      throw InputError(fmt::format("'{}': array '{}' is damaged: {}", path, a.name, e.what()));
    }
    out.arrays.push_back(std::move(a));
  }
  return out;
}

void PvdSeries::add(double time, const std::string& file) {
  add(time, file, 0);
}

void PvdSeries::add(double time, const std::string& file, int part) {
  entries_.push_back({time, file, part});
  write();
}

void PvdSeries::truncate_after(double t) {
  std::erase_if(entries_, [&](const auto& e) { return e.time > t; });
}

void PvdSeries::write() const {
  std::string s =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
      "byte_order=\"LittleEndian\">\n<Collection>\n";
  for (const auto& [t, f, part] : entries_)
    s += fmt::format("<DataSet timestep=\"{}\" group=\"\" part=\"{}\" file=\"{}\"/>\n", t, part, f);
  s += "</Collection>\n</VTKFile>\n";
  write_all(path_, s);
}

void PvdSeries::load() {
  entries_.clear();
  std::ifstream in(path_);
  std::string line;
  while (std::getline(in, line)) {
    const auto ts = line.find("timestep=\"");
    const auto fs = line.find("file=\"");
    if (ts == std::string::npos || fs == std::string::npos) continue;
    const double t = std::stod(line.substr(ts + 10));
    const auto fe = line.find('"', fs + 6);
    const auto ps = line.find("part=\"");
    const int part = ps == std::string::npos ? 0 : std::stoi(line.substr(ps + 6));
    entries_.push_back({t, line.substr(fs + 6, fe - fs - 6), part});
  }
}

}  // namespace wetdem
