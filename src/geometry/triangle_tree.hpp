// CGAL's AABB tree over a vector of triangles (exact closest-point queries):
// what the distance field of the sizing (src/sizing/sizing_field.cpp) and the
// interface fit (src/remesh/interface_fit.cpp) measure with.
#pragma once

#include <mavr/types.hpp>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <vector>

namespace mavr::detail {

using TreeKernel = CGAL::Simple_cartesian<double>;
using TreeTriangle = TreeKernel::Triangle_3;
/// The tree's primitives are the triangles of one std::vector, which must
/// outlive the tree and not change.
using TrianglePrimitive = CGAL::AABB_triangle_primitive<TreeKernel, std::vector<TreeTriangle>::const_iterator>;
using TriangleTree = CGAL::AABB_tree<CGAL::AABB_traits<TreeKernel, TrianglePrimitive>>;

inline TreeKernel::Point_3 tree_point(const Vec3& p) { return {p.x(), p.y(), p.z()}; }
inline Vec3 from_tree_point(const TreeKernel::Point_3& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace mavr::detail
