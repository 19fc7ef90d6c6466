// Crease detection by a dihedral-angle threshold (as MMG's -ar): the edge
// between two outer boundary facets is a crease when the angle between their
// normals exceeds the threshold; regions are the components of the facet
// graph cut at the creases. Crease edges inside one region (an open crease
// fading out on a smooth surface) are returned by open_creases, so that they
// can be kept as tagged polylines.
//
// Short creases are dropped before any of that (prune_short_creases): on a
// coarse or noisy tessellation of a smooth shape (a low-poly organic mesh, a
// scanned hand) the threshold fires on scattered one- or two-edge pieces.
// Each becomes a 1-junction with two fixed corners a fraction of the target
// length apart, which the remesher can neither remove nor smooth: four such
// corners make a tet of 3 degrees (measured on hand.mesh at angle 45: 20
// pieces, 14 of them single edges, min dihedral 2.7). A piece shorter than
// the local target length is below the output's resolution anyway (at most
// one output edge could show it), so it is not a feature at that size; so is
// a whole crease network that fits in a box of that diagonal (a cluster of
// tiny regions, which has junctions but no dangling piece).
#include "features/features.hpp"

#include <algorithm>
#include <map>

namespace mavr::features {

namespace {
using Edge = std::array<VertexId, 2>;
Edge make_edge(VertexId a, VertexId b) { return a < b ? Edge{a, b} : Edge{b, a}; }

struct Chain {
    std::vector<std::size_t> edges;  // indices into the crease list
    std::vector<VertexId> vertices;  // in walk order; a loop repeats its first vertex
    bool closed = false;
};

// Maximal chains of `creases` between vertices whose degree is not 2, and
// closed loops; `incident` gets each vertex's crease edges.
std::vector<Chain> crease_chains(const std::vector<Edge>& creases, std::map<VertexId, std::vector<std::size_t>>& incident) {
    incident.clear();
    for (std::size_t e = 0; e < creases.size(); ++e)
        for (VertexId v : creases[e]) incident[v].push_back(e);
    std::vector<bool> used(creases.size(), false);
    std::vector<Chain> chains;
    auto walk = [&](VertexId start, std::size_t e) {
        Chain c;
        c.vertices.push_back(start);
        VertexId cur = start;
        while (!used[e]) {
            used[e] = true;
            c.edges.push_back(e);
            cur = creases[e][0] == cur ? creases[e][1] : creases[e][0];
            c.vertices.push_back(cur);
            const auto& inc = incident[cur];
            if (inc.size() != 2) break;
            e = inc[0] == e ? inc[1] : inc[0];
        }
        c.closed = c.vertices.front() == c.vertices.back() && incident[start].size() == 2;
        chains.push_back(std::move(c));
    };
    for (const auto& [v, inc] : incident)
        if (inc.size() != 2)
            for (std::size_t e : inc)
                if (!used[e]) walk(v, e);
    for (std::size_t e = 0; e < creases.size(); ++e)
        if (!used[e]) walk(creases[e][0], e);
    return chains;
}

}  // namespace

std::vector<Edge> crease_edges(const OuterBoundary& b, double angle_degrees) {
    std::vector<Edge> out;
    for (std::size_t f = 0; f < b.size(); ++f)
        for (int k = 0; k < 3; ++k) {
            const int g = b.neighbor[f][k];
            if (g < 0 || static_cast<std::size_t>(g) < f) continue;
            if (b.angle(f, k) > angle_degrees) out.push_back(make_edge(b.facets[f][k], b.facets[f][(k + 1) % 3]));
        }
    std::sort(out.begin(), out.end());
    return out;
}

std::size_t prune_short_creases(const TetMesh& mesh, std::vector<Edge>& creases,
                                const std::function<double(const Vec3&)>& target, double factor) {
    if (!target || !(factor > 0)) return 0;
    std::size_t removed = 0;
    std::map<VertexId, std::vector<std::size_t>> incident;
    while (true) {
        const std::vector<Chain> chains = crease_chains(creases, incident);
        std::vector<bool> drop(creases.size(), false);
        bool any = false;
        for (const Chain& c : chains) {
            const bool dangling = !c.closed && (incident[c.vertices.front()].size() == 1 ||
                                                incident[c.vertices.back()].size() == 1);
            if (!dangling && !c.closed) continue;  // a bridge between junctions: its regions need it
            double length = 0;
            for (std::size_t i = 0; i + 1 < c.vertices.size(); ++i)
                length += (mesh.position(c.vertices[i + 1]) - mesh.position(c.vertices[i])).norm();
            const std::size_t n = c.vertices.size();
            const Vec3 middle = 0.5 * (mesh.position(c.vertices[(n - 1) / 2]) + mesh.position(c.vertices[n / 2]));
            // a loop needs three output edges to stay a loop
            const double needed = (c.closed ? 3.0 : 1.0) * factor * target(middle);
            if (length >= needed) continue;
            for (std::size_t e : c.edges) drop[e] = true;
            any = true;
        }
        // Whole crease networks smaller than the target (a cluster of tiny
        // regions, with junctions: no piece of it dangles).
        std::map<VertexId, VertexId> root;
        auto find = [&](VertexId v) {
            while (root[v] != v) v = root[v] = root[root[v]];
            return v;
        };
        for (const auto& [v, inc] : incident) root[v] = v;
        for (const Edge& e : creases) root[find(e[0])] = find(e[1]);
        std::map<VertexId, std::pair<Vec3, Vec3>> box;  // component root -> bounding box
        for (const auto& [v, inc] : incident) {
            const Vec3& p = mesh.position(v);
            auto [it, fresh] = box.try_emplace(find(v), p, p);
            it->second.first = it->second.first.cwiseMin(p);
            it->second.second = it->second.second.cwiseMax(p);
        }
        for (std::size_t e = 0; e < creases.size(); ++e) {
            const auto& [lo, hi] = box[find(creases[e][0])];
            if (!drop[e] && (hi - lo).norm() < factor * target(0.5 * (lo + hi))) drop[e] = any = true;
        }
        if (!any) return removed;
        std::size_t kept = 0;
        for (std::size_t e = 0; e < creases.size(); ++e)
            if (!drop[e]) creases[kept++] = creases[e];
        removed += creases.size() - kept;
        creases.resize(kept);
    }
}

std::vector<int> segment_by_creases(const OuterBoundary& b, const std::vector<Edge>& creases) {
    auto is_crease = [&](std::size_t f, int k) {
        return std::binary_search(creases.begin(), creases.end(), make_edge(b.facets[f][k], b.facets[f][(k + 1) % 3]));
    };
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
                if (g < 0 || region[static_cast<std::size_t>(g)] >= 0 || is_crease(f, k)) continue;
                region[static_cast<std::size_t>(g)] = next;
                stack.push_back(static_cast<std::size_t>(g));
            }
        }
        ++next;
    }
    return region;
}

std::vector<int> segment_by_angle(const OuterBoundary& b, double angle_degrees) {
    return segment_by_creases(b, crease_edges(b, angle_degrees));
}

std::vector<Edge> open_creases(const OuterBoundary& b, const std::vector<int>& region, const std::vector<Edge>& creases) {
    std::vector<Edge> out;
    for (std::size_t f = 0; f < b.size(); ++f)
        for (int k = 0; k < 3; ++k) {
            const int g = b.neighbor[f][k];
            if (g < 0 || static_cast<std::size_t>(g) < f || region[f] != region[static_cast<std::size_t>(g)]) continue;
            const Edge e = make_edge(b.facets[f][k], b.facets[f][(k + 1) % 3]);
            if (std::binary_search(creases.begin(), creases.end(), e)) out.push_back(e);
        }
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace mavr::features
