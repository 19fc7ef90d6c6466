// Self-intersections of a triangle surface (the outer boundary of the input,
// before its imaginary layer is built): CGAL's Polygon Mesh Processing
// self_intersections (box intersection of the triangles' bounding boxes, then
// exact triangle-triangle tests of the Epick kernel; triangles sharing an edge
// or a vertex intersect only where they overlap beyond it).
#pragma once

#include <mavr/types.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <span>

namespace mavr {

/// The number of pairs of triangles that intersect other than along their
/// shared edge or vertex; nullopt when the triangles are not a polygon mesh
/// (an edge with more than two triangles, a vertex whose triangles do not
/// form one fan, inconsistent orientations): there the count cannot be told
/// from touching sheets; also when a triangle indexes past `points`.
std::optional<std::size_t> self_intersecting_pairs(std::span<const Vec3> points,
                                                   std::span<const std::array<std::uint32_t, 3>> triangles);

}  // namespace mavr
