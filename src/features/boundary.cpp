// The outer boundary (facets between a material tet and an imaginary tet, or
// a dummy one in a mesh without imaginary layer),
// its facet graph, feature chains and tagged polylines.
#include "features/features.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>

namespace mavr::features {

namespace {
constexpr double kPi = 3.14159265358979323846;
using Edge = std::array<VertexId, 2>;
Edge make_edge(VertexId a, VertexId b) { return a < b ? Edge{a, b} : Edge{b, a}; }
}  // namespace

double OuterBoundary::angle(std::size_t f, int k) const {
    const int g = neighbor[f][k];
    if (g < 0) return 180.0;
    const double c = std::clamp(normal[f].dot(normal[static_cast<std::size_t>(g)]), -1.0, 1.0);
    return std::acos(c) * 180.0 / kPi;
}

OuterBoundary outer_boundary(const TetMesh& mesh, OuterSide side) {
    OuterBoundary b;
    auto outside = [side](Label l) { return side == OuterSide::Imaginary ? is_imaginary_label(l) : is_dummy_label(l); };
    mesh.for_each_tet([&](TetId t) {
        if (!is_material_label(mesh.label(t))) return;
        for (int i = 0; i < 4; ++i) {
            if (!outside(mesh.label(mesh.neighbor(t, i)))) continue;
            const auto& f = kTetFace[i];
            const std::array<VertexId, 3> v{mesh.vertex(t, f[0]), mesh.vertex(t, f[1]), mesh.vertex(t, f[2])};
            const Vec3 &p0 = mesh.position(v[0]), &p1 = mesh.position(v[1]), &p2 = mesh.position(v[2]);
            const Vec3 n = (p1 - p0).cross(p2 - p0);
            b.facets.push_back(v);
            b.material_tet.push_back(t);
            b.area.push_back(0.5 * n.norm());
            b.normal.push_back(n.norm() > 0 ? Vec3(n.normalized()) : Vec3::Zero());
        }
    });
    // facet graph: an edge with exactly two outer facets joins them
    std::vector<std::pair<Edge, std::uint32_t>> edges;  // (edge, facet << 2 | k)
    edges.reserve(3 * b.size());
    for (std::size_t f = 0; f < b.size(); ++f)
        for (int k = 0; k < 3; ++k)
            edges.push_back({make_edge(b.facets[f][k], b.facets[f][(k + 1) % 3]), static_cast<std::uint32_t>(f << 2 | k)});
    std::sort(edges.begin(), edges.end());
    b.neighbor.assign(b.size(), {-1, -1, -1});
    for (std::size_t i = 0; i < edges.size();) {
        std::size_t j = i;
        while (j < edges.size() && edges[j].first == edges[i].first) ++j;
        if (j - i == 2) {
            const auto x = edges[i].second, y = edges[i + 1].second;
            b.neighbor[x >> 2][x & 3] = static_cast<int>(y >> 2);
            b.neighbor[y >> 2][y & 3] = static_cast<int>(x >> 2);
        }
        i = j;
    }
    return b;
}

int region_count(const std::vector<int>& region) {
    int n = 0;
    for (int r : region) n = std::max(n, r + 1);
    return n;
}

std::vector<std::vector<VertexId>> region_border_chains(const OuterBoundary& b, const std::vector<int>& region,
                                                        const std::vector<Edge>& extra) {
    std::vector<Edge> edges = extra;
    for (std::size_t f = 0; f < b.size(); ++f)
        for (int k = 0; k < 3; ++k) {
            const int g = b.neighbor[f][k];
            const bool border = g < 0 ? true : region[f] != region[static_cast<std::size_t>(g)];
            if (border && (g < 0 || f < static_cast<std::size_t>(g)))
                edges.push_back(make_edge(b.facets[f][k], b.facets[f][(k + 1) % 3]));
        }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    std::map<VertexId, std::vector<std::size_t>> incident;
    for (std::size_t e = 0; e < edges.size(); ++e)
        for (VertexId v : edges[e]) incident[v].push_back(e);
    std::vector<bool> used(edges.size(), false);
    std::vector<std::vector<VertexId>> chains;
    auto walk = [&](VertexId start, std::size_t first) {
        std::vector<VertexId> chain{start};
        VertexId cur = start;
        std::size_t e = first;
        while (true) {
            used[e] = true;
            cur = edges[e][0] == cur ? edges[e][1] : edges[e][0];
            chain.push_back(cur);
            const auto& inc = incident[cur];
            if (inc.size() != 2 || cur == start) break;
            const std::size_t next = inc[0] == e ? inc[1] : inc[0];
            if (used[next]) break;
            e = next;
        }
        chains.push_back(std::move(chain));
    };
    for (const auto& [v, inc] : incident)  // open chains start at junctions and ends
        if (inc.size() != 2)
            for (std::size_t e : inc)
                if (!used[e]) walk(v, e);
    for (std::size_t e = 0; e < edges.size(); ++e)  // closed loops
        if (!used[e]) walk(edges[e][0], e);
    return chains;
}

void tag_polylines(const std::vector<Edge>& in_edges, const std::vector<Label>& refs,
                   const std::vector<VertexId>& corners, EdgeTags& tags) {
    std::vector<std::pair<Edge, Label>> edges;
    for (std::size_t i = 0; i < in_edges.size(); ++i)
        if (in_edges[i][0] != in_edges[i][1])
            edges.push_back({make_edge(in_edges[i][0], in_edges[i][1]), i < refs.size() ? refs[i] : 0});
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end(),
                            [](const auto& x, const auto& y) { return x.first == y.first; }),
                edges.end());
    std::map<VertexId, std::vector<std::size_t>> incident;
    for (std::size_t e = 0; e < edges.size(); ++e)
        for (VertexId v : edges[e].first) incident[v].push_back(e);
    std::vector<VertexId> sorted_corners = corners;
    std::sort(sorted_corners.begin(), sorted_corners.end());
    auto is_break = [&](VertexId v) {
        const auto& inc = incident[v];
        return inc.size() != 2 || edges[inc[0]].second != edges[inc[1]].second ||
               std::binary_search(sorted_corners.begin(), sorted_corners.end(), v);
    };
    std::int32_t id = 0;
    std::int32_t existing = 0;
    tags.for_each([&](VertexId, VertexId, std::int32_t t) { existing = std::max(existing, t); });
    id = existing;
    std::vector<bool> used(edges.size(), false);
    auto walk = [&](VertexId start, std::size_t e) {
        ++id;
        VertexId cur = start;
        while (!used[e]) {
            used[e] = true;
            tags.set(edges[e].first[0], edges[e].first[1], id);
            cur = edges[e].first[0] == cur ? edges[e].first[1] : edges[e].first[0];
            if (is_break(cur)) break;
            const auto& inc = incident[cur];
            e = inc[0] == e ? inc[1] : inc[0];
        }
    };
    for (const auto& [v, inc] : incident)
        if (is_break(v))
            for (std::size_t e : inc)
                if (!used[e]) walk(v, e);
    for (std::size_t e = 0; e < edges.size(); ++e)
        if (!used[e]) walk(edges[e].first[0], e);
}

}  // namespace mavr::features
