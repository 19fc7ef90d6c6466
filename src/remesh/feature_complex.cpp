#include "remesh/feature_complex.hpp"

#include <algorithm>

namespace mavr {

std::uint32_t VertexStar::mask_of(Label l) const {
    const auto it = std::lower_bound(labels.begin(), labels.end(), l);
    if (it == labels.end() || *it != l) return 0;
    const auto k = static_cast<std::size_t>(it - labels.begin());
    return k < 32 ? 1u << k : 0u;
}


void build_star(const TetMesh& mesh, VertexId v, VertexStar& star, const EdgeTags* tags) {
    star.v = v;
    mesh.vertex_ball(v, star.ball);
    complete_star(mesh, star, tags);
}

void complete_star(const TetMesh& mesh, VertexStar& star, const EdgeTags* tags) {
    const VertexId v = star.v;
    star.labels.clear();  // S(v): the few distinct labels of the ball, sorted
    for (TetId t : star.ball)
        if (const Label l = mesh.label(t); std::find(star.labels.begin(), star.labels.end(), l) == star.labels.end())
            star.labels.push_back(l);
    std::sort(star.labels.begin(), star.labels.end());
    star.too_many_labels = star.labels.size() > 32;

    star.neighbors.clear();
    star.boundary_link.clear();
    if (star.mark_.size() < mesh.vertex_capacity()) {
        star.mark_.resize(mesh.vertex_capacity(), 0);
        star.slot_.resize(mesh.vertex_capacity(), 0);
    }
    if (++star.stamp_ == 0) {
        std::fill(star.mark_.begin(), star.mark_.end(), 0);
        star.stamp_ = 1;
    }
    const bool one_label = star.labels.size() == 1;  // a volume vertex: every S(vw) is S(v)
    for (TetId t : star.ball) {
        const std::uint32_t bit = one_label ? 1u : star.mask_of(mesh.label(t));
        for (VertexId w : mesh.vertices(t)) {
            if (w == v) continue;
            if (star.mark_[w.index()] == star.stamp_) {
                star.neighbors[star.slot_[w.index()]].label_mask |= bit;
            } else {
                star.mark_[w.index()] = star.stamp_;
                star.slot_[w.index()] = static_cast<std::uint32_t>(star.neighbors.size());
                star.neighbors.push_back({w, bit, 0});
            }
        }
    }

    // Boundary facets through v: faces of the ball containing v whose two
    // tets differ in label, each counted from its lower-index tet. Both tets
    // of such a face contain v, so with one label in S(v) there is none.
    if (!one_label)
        for (TetId t : star.ball) {
            const int iv = mesh.local_index(t, v);
            for (int i = 0; i < 4; ++i) {
                if (i == iv) continue;
                const TetId u = mesh.neighbor(t, i);
                if (mesh.label(u) == mesh.label(t) || u < t) continue;
                VertexId x, y;
                for (int k : kTetFace[i]) {
                    const VertexId w = mesh.vertex(t, k);
                    if (w == v) continue;
                    (x.valid() ? y : x) = w;
                }
                if (y < x) std::swap(x, y);
                const Label lt = mesh.label(t), lu = mesh.label(u);
                star.boundary_link.push_back({{x, y}, {std::min(lt, lu), std::max(lt, lu)}});
                for (VertexId w : {x, y}) ++star.neighbors[star.slot_[w.index()]].boundary_facets;
            }
        }
    if (tags && !tags->empty())
        for (auto& n : star.neighbors) n.tag = tags->get(v, n.w);
}

namespace {

// The boundary facets around v form one disk iff their link edges form one
// cycle: every link vertex has degree 2 and the edges are connected.
bool boundary_link_is_one_cycle(const VertexStar& star) {
    const auto& edges = star.boundary_link;
    if (edges.size() < 3) return false;
    for (const auto& n : star.neighbors)
        if (n.boundary_facets != 0 && n.boundary_facets != 2) return false;
    // walk the cycle from the first edge
    VertexId start = edges[0].edge[0], prev = start, cur = edges[0].edge[1];
    std::size_t steps = 1;
    while (cur != start) {
        VertexId next;
        for (const auto& f : edges) {
            const auto& e = f.edge;
            if (e[0] == cur && e[1] != prev) { next = e[1]; break; }
            if (e[1] == cur && e[0] != prev) { next = e[0]; break; }
        }
        if (!next.valid() || ++steps > edges.size()) return false;
        prev = cur;
        cur = next;
    }
    return steps == edges.size();
}

}  // namespace

VertexKind classify(const TetMesh& mesh, const VertexStar& star) {
    if (mesh.is_dummy(star.v) || star.too_many_labels) return VertexKind::Corner;
    const VertexStar::Neighbor* features[2] = {nullptr, nullptr};
    int num_features = 0, num_tagged = 0;
    for (const auto& n : star.neighbors)
        if (VertexStar::is_feature_edge(n)) {
            if (num_features < 2) features[num_features] = &n;
            ++num_features;
            num_tagged += n.tag != 0 ? 1 : 0;
        }
    if (num_tagged > 0)  // on a user polyline (Table 2): feature vertex of one polyline, else corner
        return num_features == 2 && num_tagged == 2 && features[0]->tag == features[1]->tag &&
                       features[0]->label_mask == star.full_mask() && features[1]->label_mask == star.full_mask()
                   ? VertexKind::Feature
                   : VertexKind::Corner;
    if (star.labels.size() == 1) return VertexKind::Volume;
    if (num_features == 0)
        return star.labels.size() == 2 && boundary_link_is_one_cycle(star) ? VertexKind::Surface : VertexKind::Corner;
    if (num_features == 2 && features[0]->label_mask == star.full_mask() &&
        features[1]->label_mask == star.full_mask() && !mesh.is_dummy(features[0]->w) && !mesh.is_dummy(features[1]->w))
        return VertexKind::Feature;
    return VertexKind::Corner;
}

std::vector<VertexKind> classify_all(const TetMesh& mesh, const EdgeTags* tags) {
    std::vector<VertexKind> kinds(mesh.vertex_capacity(), VertexKind::Corner);
    std::vector<std::uint32_t> incidences(mesh.vertex_capacity(), 0);
    mesh.for_each_tet([&](TetId t) {
        for (VertexId v : mesh.vertices(t)) ++incidences[v.index()];
    });
    VertexStar star;
    mesh.for_each_vertex([&](VertexId v) {
        build_star(mesh, v, star, tags);
        kinds[v.index()] = star.ball.size() == incidences[v.index()] ? classify(mesh, star) : VertexKind::Corner;
    });
    return kinds;
}

std::vector<BoundaryFacet> boundary_facets(const TetMesh& mesh) {
    std::vector<BoundaryFacet> facets;
    mesh.for_each_face([&](TetId t, int i) {
        const TetId u = mesh.neighbor(t, i);
        const Label lt = mesh.label(t), lu = mesh.label(u);
        if (lt == lu) return;
        BoundaryFacet f;
        for (int k = 0; k < 3; ++k) f.v[k] = mesh.vertex(t, kTetFace[i][k]).value;
        f.key = {std::min(lt, lu), std::max(lt, lu)};
        f.lo_to_hi = lt < lu;  // the face is outward of t
        facets.push_back(f);
    });
    return facets;
}

}  // namespace mavr
