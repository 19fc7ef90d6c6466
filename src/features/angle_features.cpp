// Crease detection by a dihedral-angle threshold (as MMG's -ar): the edge
// between two outer boundary facets is a crease when the angle between their
// normals exceeds the threshold; regions are the components of the facet
// graph cut at the creases. Crease edges inside one region (an open crease
// fading out on a smooth surface) are returned by open_creases, so that they
// can be kept as tagged polylines.
#include "features/features.hpp"

#include <algorithm>

namespace mavr::features {

namespace {
using Edge = std::array<VertexId, 2>;
Edge make_edge(VertexId a, VertexId b) { return a < b ? Edge{a, b} : Edge{b, a}; }
}  // namespace

std::vector<int> segment_by_angle(const OuterBoundary& b, double angle_degrees) {
    std::vector<int> region(b.size(), -1);
    int next = 0;
    std::vector<std::size_t> stack;
    for (std::size_t s = 0; s < b.size(); ++s) {
        if (region[s] >= 0) continue;
        region[s] = next;
        stack.assign(1, s);
        while (!stack.empty()) {
            const std::size_t f = stack.back();
            stack.pop_back();
            for (int k = 0; k < 3; ++k) {
                const int g = b.neighbor[f][k];
                if (g < 0 || region[static_cast<std::size_t>(g)] >= 0 || b.angle(f, k) > angle_degrees) continue;
                region[static_cast<std::size_t>(g)] = next;
                stack.push_back(static_cast<std::size_t>(g));
            }
        }
        ++next;
    }
    return region;
}

std::vector<Edge> open_creases(const OuterBoundary& b, const std::vector<int>& region, double angle_degrees) {
    std::vector<Edge> out;
    for (std::size_t f = 0; f < b.size(); ++f)
        for (int k = 0; k < 3; ++k) {
            const int g = b.neighbor[f][k];
            if (g < 0 || static_cast<std::size_t>(g) < f) continue;
            if (region[f] == region[static_cast<std::size_t>(g)] && b.angle(f, k) > angle_degrees)
                out.push_back(make_edge(b.facets[f][k], b.facets[f][(k + 1) % 3]));
        }
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace mavr::features
