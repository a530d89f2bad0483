// ParaView files: VTK XML UnstructuredGrid (.vtu) with appended binary data, every field Float64
// (thesis Appendix A: float32 loses small volumes), by default compressed with zlib as VTK's
// vtkZLibDataCompressor writes it (UInt64 header: blocks, block size, size of a partial last
// block, then each block's compressed size; blocks of 64 KiB), and the .pvd collection that lists
// a time series of them. Files are written to a temporary name and renamed, so a reader never sees
// half a file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

struct VtuField {
  std::string name;
  int components = 1;        // 1 or 3
  std::vector<double> data;  // size = count * components
};

struct VtuMesh {
  std::vector<Vec3> points;
  std::vector<std::int64_t> connectivity;
  std::vector<std::int64_t> offsets;
  std::vector<std::uint8_t> types;  // 1 = vertex, 3 = line, 5 = triangle
  std::vector<VtuField> point_fields;
  std::vector<VtuField> cell_fields;
};

// Throws RunError when the file cannot be written. `zlib`: the appended arrays compressed
// (lossless; ParaView and VTK read them natively).
void write_vtu(const std::string& path, const VtuMesh& mesh, bool zlib = false);

// VTK's zlib-compressed block layout of one array (header and blocks), and its inverse; the
// inverse throws RunError on damaged data. For the writer above and its tests.
std::string vtk_zlib_block(const void* data, std::size_t size);
std::string vtk_zlib_unblock(const char* data, std::size_t available, std::size_t* used = nullptr);

// A VTU file as write_vtu writes it, read back: its arrays (point data, cell data, the points and
// the cells) with their raw little-endian bytes, unpacked when zlib-compressed. For the Python
// module and the tests; throws InputError naming the file for anything else.
struct VtuArray {
  std::string name, type;  // "Float64", "Int64", "UInt8"
  std::string section;     // "PointData", "CellData", "Points", "Cells"
  int components = 1;
  std::string bytes;
};
struct VtuFile {
  std::size_t points = 0, cells = 0;
  std::vector<VtuArray> arrays;
};
VtuFile read_vtu(const std::string& path);

// A .pvd collection; `add` appends one file and rewrites the collection atomically.
class PvdSeries {
 public:
  PvdSeries() = default;
  explicit PvdSeries(std::string path) : path_(std::move(path)) {}
  void add(double time, const std::string& relative_file);
  // One of several datasets of the same time, each its own `part` (ParaView shows them as the
  // blocks of one multiblock dataset).
  void add(double time, const std::string& relative_file, int part);
  // Keeps only the entries with time <= t (used when a run resumes).
  void truncate_after(double t);
  void write() const;
  // Reads an existing collection (entries written by PvdSeries).
  void load();
  std::size_t size() const { return entries_.size(); }

 private:
  std::string path_;
  struct Entry {
    double time;
    std::string file;
    int part;
  };
  std::vector<Entry> entries_;
};

// Writes `text` to `path` through a temporary file and a rename.
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace wetdem
