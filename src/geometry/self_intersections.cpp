#include "geometry/self_intersections.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <boost/iterator/function_output_iterator.hpp>

#include <cstdint>
#include <vector>

namespace mavr {

std::optional<std::size_t> self_intersecting_pairs(std::span<const Vec3> points,
                                                   std::span<const std::array<std::uint32_t, 3>> triangles) {
    using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
    using Point = Kernel::Point_3;
    namespace PMP = CGAL::Polygon_mesh_processing;

    // Only the vertices the triangles use: a soup with isolated points is
    // still a polygon mesh, but they would be vertices of it for nothing.
    std::vector<std::size_t> index(points.size(), SIZE_MAX);
    std::vector<Point> used;
    std::vector<std::array<std::size_t, 3>> faces;
    faces.reserve(triangles.size());
    for (const auto& t : triangles) {
        if (t[0] >= points.size() || t[1] >= points.size() || t[2] >= points.size()) return std::nullopt;
        std::array<std::size_t, 3> f{};
        for (int k = 0; k < 3; ++k) {
            std::size_t& i = index[t[k]];
            if (i == SIZE_MAX) {
                i = used.size();
                const Vec3& p = points[t[k]];
                used.emplace_back(p.x(), p.y(), p.z());
            }
            f[k] = i;
        }
        faces.push_back(f);
    }
    if (!PMP::is_polygon_soup_a_polygon_mesh(faces)) return std::nullopt;
    CGAL::Surface_mesh<Point> surface;
    PMP::polygon_soup_to_polygon_mesh(used, faces, surface);
    std::size_t pairs = 0;
    using Face = CGAL::Surface_mesh<Point>::Face_index;
    PMP::self_intersections(surface, boost::make_function_output_iterator([&](const std::pair<Face, Face>&) { ++pairs; }));
    return pairs;
}

}  // namespace mavr
