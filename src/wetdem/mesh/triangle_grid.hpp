// A cell grid over a mesh's triangles: the broad phase of the sphere-mesh contacts, so that
// finding the triangles near a particle costs O(triangles nearby), not O(triangles).
//
// Cubic cells of side h cover the mesh's bounding box grown by `reach`. Each triangle is binned
// into every cell that holds a point within `reach` of it: the cells its bounding box, grown by
// reach, overlaps, less those that are certainly farther. A block of cells is dropped when the
// distance from its centre to the triangle exceeds reach + half the block's diagonal (then no
// point of the block is within reach); else it is halved along its longest side, down to single
// cells, which are kept. A slanted triangle thus fills a layer of cells about it, not the whole of
// its box. Only occupied cells are stored (a hash of the cell index to a range of a list, the list
// ascending in triangle index), so memory follows the surface, not the box's volume.
//
// Queries:
//  * candidates(x): the triangles binned in x's cell, a superset of those within reach of x,
//    ascending; nothing to merge, a pointer range.
//  * triangles_within(x, d): exactly those within distance d of x (the nearest point of each
//    candidate checked, unless its bounding sphere is already farther than d), ascending. For d <=
//    reach that is a filter of x's cell; for d > reach the cells of the cube of half-side d - reach
//    about x are merged (a triangle within d of x has a point within reach of some point within d -
//    reach of x).
// The cell side: by default max(reach, the median of the triangles' longest edges), a cell then
// holds a few triangles of a uniform mesh, and a small triangle few cells; it is raised until the
// binning needs fewer than 64 entries per triangle plus 2^22.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "wetdem/core/vec3.hpp"
#include "wetdem/mesh/triangle_mesh.hpp"

namespace wetdem {

class TriangleGrid {
 public:
  TriangleGrid() = default;
  // Bins the mesh's triangles; reach >= 0 [m]; cell_size > 0 [m] sets h (0: the default above).
  // Throws InputError for a negative or non-finite reach or cell size.
  TriangleGrid(const TriangleMesh& mesh, double reach, double cell_size = 0.0);

  double reach() const { return reach_; }
  double cell_size() const { return cell_; }
  std::size_t occupied_cells() const { return cell_start_.size(); }
  std::size_t entries() const { return list_.size(); }

  // The triangles binned in the cell of x (every triangle within reach of x among them),
  // ascending; empty outside the grid.
  std::span<const std::uint32_t> candidates(const Vec3& x) const;

  // The triangles whose distance to x is <= d, ascending, into `out` (cleared first); with
  // `nearest`, also the least of their distances (d where there is none).
  void triangles_within(const TriangleMesh& mesh, const Vec3& x, double d,
                        std::vector<std::uint32_t>& out, double* nearest = nullptr) const;

  // Whether triangle t certainly lies farther than d from x, by lower bounds of the distance: to
  // its plane, h = |n . (x - c)|; to the slab of the plane's points inside the line of an edge,
  // sqrt(h^2 + e^2) where x projects a distance e outside that line (e = -(m . x - o) for the
  // edge's in-plane inward unit normal m); to its bounding sphere. (Rounding: the margins make it
  // never too soon.)
  bool beyond(std::uint32_t t, const Vec3& x, double d) const {
    const double reach = d * (1.0 + 1e-9) + 1e-15;
    const double h = std::fabs(dot(normal_[t], x - centre_[t]));
    if (h > reach) return true;
    const EdgeLines& l = edge_lines_[t];
    const double outside =
        std::max({l.offset[0] - dot(l.normal[0], x), l.offset[1] - dot(l.normal[1], x),
                  l.offset[2] - dot(l.normal[2], x), 0.0});
    if (h * h + outside * outside > reach * reach) return true;
    const double far = (d + bound_[t]) * (1.0 + 1e-9) + 1e-15;
    return norm2(x - centre_[t]) > far * far;
  }

  // The margin by which a query of radius d must be widened to hold every triangle whose
  // nearest point, snapped (mesh/triangle_geometry.hpp, a move of at most snap times the
  // triangle's longest edge), lies within d: the snap of 1e-9 of the longest edge of the mesh
  // (four times over) and a relative 1e-6 for the rounding of the distances.
  double query_pad(double d) const { return 1e-6 * d + 4e-9 * longest_edge_; }

 private:
  struct CellRange {
    std::uint32_t begin, end;
  };
  bool cell_of(const Vec3& x, std::int64_t (&c)[3]) const;  // false outside the grid
  std::uint64_t key(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return static_cast<std::uint64_t>(i) +
           static_cast<std::uint64_t>(dims_[0]) *
               (static_cast<std::uint64_t>(j) +
                static_cast<std::uint64_t>(dims_[1]) * static_cast<std::uint64_t>(k));
  }

  double reach_ = 0.0;
  double cell_ = 1.0;
  Vec3 origin_;  // the lower corner of cell (0, 0, 0)
  std::int64_t dims_[3] = {0, 0, 0};
  std::unordered_map<std::uint64_t, CellRange> cell_start_;
  std::vector<std::uint32_t> list_;
  // each triangle's bounding sphere (the centre of its corners, the farthest corner from it):
  // a candidate whose sphere lies farther than d from x is not within d, and its nearest point
  // is not computed (triangles_within)
  std::vector<Vec3> centre_;
  std::vector<double> bound_;
  std::vector<Vec3> normal_;  // the unit normal of its plane (through its centre)
  // its edges' lines in its plane: unit normals into the triangle, m . x = offset on the line
  // (all zero for a sliver, whose tests then test nothing)
  struct EdgeLines {
    Vec3 normal[3];
    double offset[3] = {0.0, 0.0, 0.0};
  };
  std::vector<EdgeLines> edge_lines_;
  double longest_edge_ = 0.0;  // of any triangle [m]
};

}  // namespace wetdem
