// Propagating the outer boundary segmentation into the imaginary tets
// (Faraj et al. 2016, section 4.8, Fig. 11-12).
//
// 1. Imaginary critical edges (both end points on the outer boundary, only
//    imaginary tets around them) are split at their midpoint, so that every
//    imaginary tet meets the outer boundary in at most one simplex.
// 2. Every imaginary tet that touches the outer boundary may only take a
//    region found around all of its boundary vertices and boundary edges
//    (otherwise a vertex or edge would see a spurious label: a false junction
//    or corner). A breadth-first flooding from the tets on the facets, in
//    index order, assigns these tets first under that constraint, then floods
//    the rest of the imaginary region freely.
// Region k gets imaginary_region_label(k + 1) (-2, -3, ...).
#include "features/features.hpp"

#include "ops/context.hpp"
#include "ops/split.hpp"

#include <algorithm>
#include <deque>
#include <map>

namespace mavr::features {

namespace {

using Edge = std::array<VertexId, 2>;
Edge make_edge(VertexId a, VertexId b) { return a < b ? Edge{a, b} : Edge{b, a}; }

std::size_t split_critical_edges(TetMesh& mesh, const std::vector<bool>& on_boundary) {
    std::vector<Edge> critical;
    std::vector<Label> labels;
    mesh.for_each_edge([&](TetId t, VertexId a, VertexId b) {
        if (mesh.is_dummy(a) || mesh.is_dummy(b) || !on_boundary[a.index()] || !on_boundary[b.index()]) return;
        mesh.edge_labels(a, b, t, labels);
        if (std::all_of(labels.begin(), labels.end(), [](Label l) { return is_imaginary_label(l); }))
            critical.push_back({a, b});
    });
    std::vector<VertexKind> kinds(mesh.vertex_capacity(), VertexKind::Corner);
    ops::OpContext ctx{.mesh = mesh, .kinds = kinds, .target = [](const Vec3&) { return 1.0; }, .uniform_target = 1.0, .editable_label = {},
                       .mls = nullptr, .curves = nullptr, .quality = {}, .deviation = {}, .length_limits = {}, .tags = nullptr, .scratch = {}, .plan = {}, .sample_scratch = {}, .patch_scratch = {}};
    std::size_t splits = 0;
    for (const auto& [a, b] : critical) {
        const TetId t = mesh.find_edge(a, b);
        if (t.valid() && ops::split_edge(ctx, a, b, t, {.require_material = false}) == ops::SplitFailure::None)
            ++splits;
    }
    return splits;
}

}  // namespace

LabellingStats label_imaginary_tets(TetMesh& mesh, const OuterBoundary& boundary, const std::vector<int>& region) {
    LabellingStats stats;
    std::vector<bool> on_boundary(mesh.vertex_capacity(), false);
    for (const auto& f : boundary.facets)
        for (VertexId v : f) on_boundary[v.index()] = true;
    stats.critical_edges_split = split_critical_edges(mesh, on_boundary);
    on_boundary.resize(mesh.vertex_capacity(), false);

    // Regions around each boundary vertex and edge (sorted small vectors).
    std::map<VertexId, std::vector<int>> vertex_regions;
    std::map<Edge, std::vector<int>> edge_regions;
    std::map<std::array<VertexId, 3>, int> facet_region;
    for (std::size_t f = 0; f < boundary.size(); ++f) {
        const auto& v = boundary.facets[f];
        auto key = v;
        std::sort(key.begin(), key.end());
        facet_region[key] = region[f];
        for (int k = 0; k < 3; ++k) {
            vertex_regions[v[k]].push_back(region[f]);
            edge_regions[make_edge(v[k], v[(k + 1) % 3])].push_back(region[f]);
        }
    }
    auto unique_sorted = [](auto& m) {
        for (auto& [k, r] : m) {
            std::sort(r.begin(), r.end());
            r.erase(std::unique(r.begin(), r.end()), r.end());
        }
    };
    unique_sorted(vertex_regions);
    unique_sorted(edge_regions);

    // Allowed regions of a boundary-touching imaginary tet; empty vector = any.
    auto allowed = [&](TetId t, std::vector<int>& out) {
        out.clear();
        bool constrained = false;
        const auto& tv = mesh.vertices(t);
        auto restrict_to = [&](const std::vector<int>& r) {
            if (!constrained) {
                out = r;
                constrained = true;
            } else {
                std::vector<int> x;
                std::set_intersection(out.begin(), out.end(), r.begin(), r.end(), std::back_inserter(x));
                out.swap(x);
            }
        };
        for (VertexId v : tv)
            if (auto it = vertex_regions.find(v); it != vertex_regions.end()) restrict_to(it->second);
        for (const auto& e : kTetEdge)
            if (auto it = edge_regions.find(make_edge(tv[e[0]], tv[e[1]])); it != edge_regions.end())
                restrict_to(it->second);
        return constrained;
    };

    std::vector<int> assigned(mesh.tet_capacity(), -1);
    std::deque<TetId> queue;
    // seeds: imaginary tets on an outer facet, in index order
    mesh.for_each_tet([&](TetId t) {
        if (!is_imaginary_label(mesh.label(t))) return;
        for (int i = 0; i < 4; ++i) {
            if (!is_material_label(mesh.label(mesh.neighbor(t, i)))) continue;
            std::array<VertexId, 3> key{mesh.vertex(t, kTetFace[i][0]), mesh.vertex(t, kTetFace[i][1]),
                                        mesh.vertex(t, kTetFace[i][2])};
            std::sort(key.begin(), key.end());
            if (auto it = facet_region.find(key); it != facet_region.end() && assigned[t.index()] < 0) {
                assigned[t.index()] = it->second;
                queue.push_back(t);
            }
        }
    });
    std::vector<int> ok;
    auto flood = [&](bool constrained_stage) {
        while (!queue.empty()) {
            const TetId t = queue.front();
            queue.pop_front();
            const int r = assigned[t.index()];
            for (int i = 0; i < 4; ++i) {
                const TetId u = mesh.neighbor(t, i);
                if (assigned[u.index()] >= 0 || !is_imaginary_label(mesh.label(u))) continue;
                if (constrained_stage && allowed(u, ok) && !std::binary_search(ok.begin(), ok.end(), r)) continue;
                assigned[u.index()] = r;
                queue.push_back(u);
            }
        }
    };
    flood(true);
    // second stage: from every labelled tet, unconstrained
    mesh.for_each_tet([&](TetId t) {
        if (assigned[t.index()] >= 0) queue.push_back(t);
    });
    flood(false);
    mesh.for_each_tet([&](TetId t) {
        if (!is_imaginary_label(mesh.label(t))) return;
        if (assigned[t.index()] >= 0) {
            mesh.set_label(t, imaginary_region_label(assigned[t.index()] + 1));
            ++stats.tets_labelled;
        } else {
            ++stats.tets_unreached;
        }
    });
    // Check: around every outer boundary vertex, the imaginary labels must be
    // exactly the regions of its facets (one more would be a false junction).
    std::vector<Label> labels;
    for (const auto& [v, regions] : vertex_regions) {
        mesh.vertex_labels(v, labels);
        const auto imaginary = std::count_if(labels.begin(), labels.end(), [](Label l) { return is_imaginary_label(l); });
        if (static_cast<std::size_t>(imaginary) != regions.size()) ++stats.spurious_vertices;
    }
    return stats;
}

}  // namespace mavr::features
