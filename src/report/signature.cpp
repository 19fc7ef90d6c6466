// Topological signature of a labeled tetrahedral complex, with the definitions
// of meshcheck (../shared/tools/meshcheck, signature()):
//   * the complex is the tets with label > 0; everything else is the outside,
//     label 0 (and a mesh with no positive label is one material, label 1);
//   * faces: a face's two sides are the labels of its first two tets in file
//     order (0 when it has one); faces with more than two tets are counted as
//     non-manifold;
//   * per label: components by shared faces between tets of that label, and
//     the Euler characteristic V - E + F - T of its closed tets;
//   * per interface pair "lo-hi" (faces whose sides differ): components of
//     its triangles by shared edges, and V - E + F;
//   * feature edges: edges of interface triangles whose incident triangles'
//     sides name >= 3 labels; corners: feature vertices of degree != 2 or whose
//     two feature edges have different label sets; polylines: chains of
//     feature edges between corners, walked exactly as meshcheck walks them
//     (edges in lexicographic order, neighbours in insertion order), counted
//     per label-set key "a/b/c", closed loops once.
//
// Cost: O(n log k) for n tets, k the tets around a vertex. Edges and faces
// are enumerated once each, grouped at their smallest vertex through a
// vertex -> tet incidence list, so no global sort of all edges or faces is
// needed; per-label counts come from the same pass. Only the interface
// triangles (far fewer) are sorted globally.
#include "report/complex_scan.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <unordered_map>
#include <utility>

namespace mavr::report {
namespace {

using Index = std::uint32_t;
constexpr Index kNone = std::numeric_limits<Index>::max();


class UnionFind {
public:
    explicit UnionFind(std::size_t n) : parent_(n), size_(n, 1) {
        std::iota(parent_.begin(), parent_.end(), Index{0});
    }
    Index find(Index x) {
        while (parent_[x] != x) {
            parent_[x] = parent_[parent_[x]];
            x = parent_[x];
        }
        return x;
    }
    void unite(Index a, Index b) {
        a = find(a);
        b = find(b);
        if (a == b) return;
        if (size_[a] < size_[b]) std::swap(a, b);
        parent_[b] = a;
        size_[a] += size_[b];
    }

private:
    std::vector<Index> parent_;
    std::vector<Index> size_;
};

/// Material labels numbered 0..k-1 in increasing label order.
struct DenseLabels {
    std::vector<Label> values;    ///< sorted distinct labels > 0
    std::vector<Index> of_tet;    ///< index into values, kNone for the outside
};

DenseLabels dense_labels(std::span<const Label> labels) {
    DenseLabels d;
    d.of_tet.assign(labels.size(), kNone);
    std::unordered_map<Label, Index> first_seen;
    Label last = 0;
    Index last_id = kNone;
    for (std::size_t t = 0; t < labels.size(); ++t) {
        const Label l = labels[t];
        if (l <= 0) continue;
        if (l != last || last_id == kNone) {
            auto [it, inserted] = first_seen.try_emplace(l, static_cast<Index>(d.values.size()));
            if (inserted) d.values.push_back(l);
            last = l;
            last_id = it->second;
        }
        d.of_tet[t] = last_id;
    }
    // renumber in label order
    std::vector<Index> order(d.values.size());
    std::iota(order.begin(), order.end(), Index{0});
    std::sort(order.begin(), order.end(), [&](Index a, Index b) { return d.values[a] < d.values[b]; });
    std::vector<Index> rank(order.size());
    for (Index r = 0; r < order.size(); ++r) rank[order[r]] = r;
    for (auto& id : d.of_tet)
        if (id != kNone) id = rank[id];
    std::sort(d.values.begin(), d.values.end());
    return d;
}

/// Material tets around each vertex (each tet once per distinct vertex).
struct Incidence {
    std::vector<std::size_t> offset;  ///< size num_points + 1
    std::vector<Index> tets;
    std::span<const Index> of(std::size_t v) const {
        return {tets.data() + offset[v], tets.data() + offset[v + 1]};
    }
};

bool first_occurrence(const std::array<std::uint32_t, 4>& q, int k) {
    for (int j = 0; j < k; ++j)
        if (q[j] == q[k]) return false;
    return true;
}

Incidence vertex_incidence(const MeshData& mesh, const DenseLabels& dense) {
    Incidence inc;
    inc.offset.assign(mesh.num_points() + 1, 0);
    for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
        if (dense.of_tet[t] == kNone) continue;
        const auto& q = mesh.tets[t];
        for (int k = 0; k < 4; ++k) {
            if (q[k] >= mesh.num_points())
                throw Error(fmt::format("tetrahedron {} refers to vertex {} but there are {} vertices",
                                        t + 1, q[k] + 1, mesh.num_points()));
            if (first_occurrence(q, k)) ++inc.offset[q[k] + 1];
        }
    }
    std::partial_sum(inc.offset.begin(), inc.offset.end(), inc.offset.begin());
    inc.tets.resize(inc.offset.back());
    std::vector<std::size_t> cursor(inc.offset.begin(), inc.offset.end() - 1);
    for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
        if (dense.of_tet[t] == kNone) continue;
        const auto& q = mesh.tets[t];
        for (int k = 0; k < 4; ++k)
            if (first_occurrence(q, k)) inc.tets[cursor[q[k]]++] = static_cast<Index>(t);
    }
    return inc;
}

struct PerLabel {
    std::vector<long long> vertices, edges, faces, tets;
    std::vector<int> components;
    explicit PerLabel(std::size_t k) : vertices(k), edges(k), faces(k), tets(k), components(k) {}
};

/// A tet's vertices in increasing order, with their slots in the tet (the
/// face opposite slot k is meshcheck's face k).
struct SortedTet {
    std::array<Index, 4> v;
    std::array<Index, 4> slot{0, 1, 2, 3};
    explicit SortedTet(const std::array<std::uint32_t, 4>& q) : v(q) {
        auto order = [this](int a, int b) {
            if (v[b] < v[a] || (v[b] == v[a] && slot[b] < slot[a])) {
                std::swap(v[a], v[b]);
                std::swap(slot[a], slot[b]);
            }
        };
        order(0, 1), order(2, 3), order(0, 2), order(1, 3), order(1, 2);
    }
};

struct BoundaryFace {
    std::array<Index, 3> v;  ///< sorted
    Label lo, hi;
};

struct EdgeRecord {
    Index other, label;
    auto operator<=>(const EdgeRecord&) const = default;
};

struct FaceRecord {
    Index y, z, tet, k;
    auto operator<=>(const FaceRecord&) const = default;
};

/// The pass over vertices: per-label V, E, F; unique edges to the sink; face
/// adjacency (union of same-label neighbours), boundary faces, non-manifold
/// faces.
class VertexPass {
public:
    VertexPass(const MeshData& mesh, std::span<const Label> labels, const DenseLabels& dense,
               PerLabel& counts, UnionFind& tets_uf, EdgeSink* sink)
        : mesh_(mesh), labels_(labels), dense_(dense), counts_(counts), uf_(tets_uf), sink_(sink) {}

    void run(const Incidence& inc) {
        for (std::size_t u = 0; u < mesh_.num_points(); ++u) {
            const auto around = inc.of(u);
            if (around.empty()) continue;
            ++vertices_;
            collect(static_cast<Index>(u), around);
            count_vertex_labels();
            process_edges(static_cast<Index>(u));
            process_faces(static_cast<Index>(u));
        }
    }

    std::size_t vertices() const { return vertices_; }
    int nonmanifold_faces() const { return nonmanifold_; }
    std::vector<BoundaryFace>& boundary() { return boundary_; }

private:
    /// The edges and faces of the tets around u whose smallest vertex is u.
    void collect(Index u, std::span<const Index> around) {
        labs_.clear();
        edges_.clear();
        faces_.clear();
        for (const Index t : around) {
            const Index l = dense_.of_tet[t];
            labs_.push_back(l);
            const SortedTet s(mesh_.tets[t]);
            // edge (v[i], v[j]), i < j, has its smallest vertex v[i]
            for (int i = 0; i < 3; ++i)
                if (s.v[i] == u)
                    for (int j = i + 1; j < 4; ++j) edges_.push_back({s.v[j], l});
            // the face without v[i] has its smallest vertex v[0], or v[1] for i = 0
            if (s.v[1] == u) faces_.push_back({s.v[2], s.v[3], t, s.slot[0]});
            if (s.v[0] == u) {
                faces_.push_back({s.v[2], s.v[3], t, s.slot[1]});
                faces_.push_back({s.v[1], s.v[3], t, s.slot[2]});
                faces_.push_back({s.v[1], s.v[2], t, s.slot[3]});
            }
        }
    }

    void count_vertex_labels() {
        std::sort(labs_.begin(), labs_.end());
        for (std::size_t i = 0; i < labs_.size(); ++i)
            if (i == 0 || labs_[i] != labs_[i - 1]) ++counts_.vertices[labs_[i]];
    }

    void process_edges(Index u) {
        std::sort(edges_.begin(), edges_.end());
        for (std::size_t i = 0; i < edges_.size(); ++i) {
            const bool new_edge = i == 0 || edges_[i].other != edges_[i - 1].other;
            if (new_edge && sink_) sink_->edge(u, edges_[i].other);
            if (new_edge || edges_[i].label != edges_[i - 1].label) ++counts_.edges[edges_[i].label];
        }
    }

    void process_faces(Index u) {
        std::sort(faces_.begin(), faces_.end());
        for (std::size_t i = 0; i < faces_.size();) {
            std::size_t j = i + 1;
            while (j < faces_.size() && faces_[j].y == faces_[i].y && faces_[j].z == faces_[i].z) ++j;
            process_face(u, i, j);
            i = j;
        }
    }

    /// One face: records [i, j) of faces_, in file order of their tets.
    void process_face(Index u, std::size_t i, std::size_t j) {
        for (std::size_t r = i; r < j; ++r) {
            const Index l = dense_.of_tet[faces_[r].tet];
            bool repeated = false;
            for (std::size_t s = i; s < r && !repeated; ++s) repeated = dense_.of_tet[faces_[s].tet] == l;
            if (!repeated) ++counts_.faces[l];
        }
        const std::size_t n = j - i;
        if (n > 2) ++nonmanifold_;
        const Index first = faces_[i].tet;
        const Label la = labels_[first];
        const Label lb = n >= 2 ? labels_[faces_[i + 1].tet] : Label{0};
        if (n >= 2 && la == lb) {
            uf_.unite(first, faces_[i + 1].tet);
        } else if (la != lb) {
            boundary_.push_back({{u, faces_[i].y, faces_[i].z}, std::min(la, lb), std::max(la, lb)});
        }
    }

    const MeshData& mesh_;
    std::span<const Label> labels_;
    const DenseLabels& dense_;
    PerLabel& counts_;
    UnionFind& uf_;
    EdgeSink* sink_;

    std::vector<Index> labs_;
    std::vector<EdgeRecord> edges_;
    std::vector<FaceRecord> faces_;
    std::vector<BoundaryFace> boundary_;
    std::size_t vertices_ = 0;
    int nonmanifold_ = 0;
};

std::uint64_t edge_key(Index a, Index b) { return (std::uint64_t{a} << 32) | b; }

struct FeatureEdge {
    Index u, v;
    Index label_set;  ///< index into the interned label sets
};

/// Interfaces (per pair: components, Euler) and feature edges, from the
/// boundary faces.
class InterfacePass {
public:
    explicit InterfacePass(const std::vector<BoundaryFace>& faces) : faces_(faces) {
        number_pairs();
    }

    void run(TopologySignature& sig) {
        const std::size_t np = pairs_.size();
        std::vector<long long> V(np), E(np), F(np);
        std::vector<int> comps(np);
        for (const Index p : pair_of_face_) ++F[p];
        count_vertices(V);
        UnionFind uf(faces_.size());
        scan_edges(E, uf);
        for (Index f = 0; f < faces_.size(); ++f)
            if (uf.find(f) == f) ++comps[pair_of_face_[f]];
        for (std::size_t p = 0; p < np; ++p)
            sig.interfaces[fmt::format("{}-{}", pairs_[p].first, pairs_[p].second)] = {
                comps[p], V[p] - E[p] + F[p]};
    }

    const std::vector<FeatureEdge>& feature_edges() const { return features_; }
    const std::vector<std::vector<Label>>& label_sets() const { return sets_; }

private:
    void number_pairs() {
        std::map<std::pair<Label, Label>, Index> ids;
        pair_of_face_.reserve(faces_.size());
        for (const auto& f : faces_) {
            auto [it, inserted] = ids.try_emplace({f.lo, f.hi}, static_cast<Index>(ids.size()));
            if (inserted) pairs_.push_back({f.lo, f.hi});
            pair_of_face_.push_back(it->second);
        }
    }

    void count_vertices(std::vector<long long>& V) const {
        std::vector<std::uint64_t> keys;
        keys.reserve(3 * faces_.size());
        for (Index f = 0; f < faces_.size(); ++f)
            for (const Index v : faces_[f].v) keys.push_back(edge_key(pair_of_face_[f], v));
        std::sort(keys.begin(), keys.end());
        keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
        for (const auto k : keys) ++V[k >> 32];
    }

    struct Record {
        std::uint64_t edge;
        Index pair, face;
        auto operator<=>(const Record&) const = default;
    };

    void scan_edges(std::vector<long long>& E, UnionFind& uf) {
        std::vector<Record> recs;
        recs.reserve(3 * faces_.size());
        for (Index f = 0; f < faces_.size(); ++f) {
            const auto& v = faces_[f].v;  // sorted, so every pair below is (min, max)
            for (const auto& [a, b] : {std::pair{v[0], v[1]}, std::pair{v[0], v[2]}, std::pair{v[1], v[2]}})
                recs.push_back({edge_key(a, b), pair_of_face_[f], f});
        }
        std::sort(recs.begin(), recs.end());
        std::map<std::vector<Label>, Index> set_ids;
        std::vector<Label> labs;
        for (std::size_t i = 0; i < recs.size();) {
            std::size_t j = i;
            labs.clear();
            for (; j < recs.size() && recs[j].edge == recs[i].edge; ++j) {
                labs.push_back(pairs_[recs[j].pair].first);
                labs.push_back(pairs_[recs[j].pair].second);
                if (j == i || recs[j].pair != recs[j - 1].pair) {
                    ++E[recs[j].pair];
                } else {
                    uf.unite(recs[j].face, recs[j - 1].face);
                }
            }
            std::sort(labs.begin(), labs.end());
            labs.erase(std::unique(labs.begin(), labs.end()), labs.end());
            if (labs.size() >= 3) {
                auto [it, inserted] = set_ids.try_emplace(labs, static_cast<Index>(sets_.size()));
                if (inserted) sets_.push_back(labs);
                features_.push_back({static_cast<Index>(recs[i].edge >> 32),
                                     static_cast<Index>(recs[i].edge & 0xffffffffu), it->second});
            }
            i = j;
        }
    }

    const std::vector<BoundaryFace>& faces_;
    std::vector<std::pair<Label, Label>> pairs_;
    std::vector<Index> pair_of_face_;
    std::vector<FeatureEdge> features_;
    std::vector<std::vector<Label>> sets_;
};

/// Corners and polylines of the feature graph, replicating meshcheck's walk.
class FeatureGraph {
public:
    FeatureGraph(const std::vector<FeatureEdge>& edges) : edges_(edges) { build(); }

    int corners() const { return static_cast<int>(std::count(corner_.begin(), corner_.end(), true)); }

    /// Number of chains per label-set index.
    std::vector<int> polylines(std::size_t num_sets) const {
        std::vector<int> count(num_sets, 0);
        std::vector<bool> seen(edges_.size(), false);
        for (Index e = 0; e < edges_.size(); ++e) {
            if (seen[e]) continue;
            seen[e] = true;
            walk(edges_[e].u, edges_[e].v, seen);
            walk(edges_[e].v, edges_[e].u, seen);
            ++count[edges_[e].label_set];
        }
        return count;
    }

private:
    struct Adjacent {
        Index vertex, seq, other, edge;
        auto operator<=>(const Adjacent&) const = default;
    };

    void build() {
        // adjacency lists in insertion order: edge e adds u->v, then v->u
        for (Index e = 0; e < edges_.size(); ++e) {
            adj_.push_back({edges_[e].u, 2 * e, edges_[e].v, e});
            adj_.push_back({edges_[e].v, 2 * e + 1, edges_[e].u, e});
        }
        std::sort(adj_.begin(), adj_.end());
        for (std::size_t i = 0; i < adj_.size();) {
            std::size_t j = i;
            while (j < adj_.size() && adj_[j].vertex == adj_[i].vertex) ++j;
            vertices_.push_back(adj_[i].vertex);
            begin_.push_back(i);
            const bool corner = j - i != 2 ||
                                edges_[adj_[i].edge].label_set != edges_[adj_[i + 1].edge].label_set;
            corner_.push_back(corner);
            i = j;
        }
        begin_.push_back(adj_.size());
    }

    std::size_t slot(Index v) const {
        return static_cast<std::size_t>(std::lower_bound(vertices_.begin(), vertices_.end(), v) -
                                        vertices_.begin());
    }

    void walk(Index prev, Index cur, std::vector<bool>& seen) const {
        for (;;) {
            const std::size_t s = slot(cur);
            if (corner_[s]) return;
            const Adjacent* step = nullptr;
            for (std::size_t k = begin_[s]; k < begin_[s + 1] && !step; ++k)
                if (adj_[k].other != prev) step = &adj_[k];
            if (!step || seen[step->edge]) return;
            seen[step->edge] = true;
            prev = cur;
            cur = step->other;
        }
    }

    const std::vector<FeatureEdge>& edges_;
    std::vector<Adjacent> adj_;
    std::vector<Index> vertices_;
    std::vector<std::size_t> begin_;
    std::vector<bool> corner_;
};

std::string set_key(const std::vector<Label>& labels) {
    return fmt::format("{}", fmt::join(labels, "/"));
}

}  // namespace

std::vector<Label> effective_labels(const MeshData& mesh) {
    const bool any_material =
        std::any_of(mesh.tet_labels.begin(), mesh.tet_labels.end(), [](Label l) { return l > 0; });
    if (any_material) return mesh.tet_labels;
    return std::vector<Label>(mesh.tets.size(), Label{1});
}

ComplexScan scan_complex(const MeshData& mesh, std::span<const Label> labels, EdgeSink* edges) {
    if (labels.size() != mesh.tets.size())
        throw Error(fmt::format("topology signature: {} tets but {} labels", mesh.tets.size(),
                                labels.size()));
    if (mesh.tets.size() >= std::size_t{kNone})
        throw Error(fmt::format("topology signature: too many tets ({})", mesh.tets.size()));
    const DenseLabels dense = dense_labels(labels);
    PerLabel counts(dense.values.size());
    UnionFind tets_uf(mesh.tets.size());
    ComplexScan out;
    auto& sig = out.signature;
    {
        const Incidence inc = vertex_incidence(mesh, dense);
        VertexPass pass(mesh, labels, dense, counts, tets_uf, edges);
        pass.run(inc);
        out.vertices = pass.vertices();
        sig.nonmanifold_faces = pass.nonmanifold_faces();

        for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
            const Index l = dense.of_tet[t];
            if (l == kNone) continue;
            ++counts.tets[l];
            if (tets_uf.find(static_cast<Index>(t)) == t) ++counts.components[l];
        }
        for (std::size_t l = 0; l < dense.values.size(); ++l)
            sig.labels[dense.values[l]] = {
                counts.components[l],
                counts.vertices[l] - counts.edges[l] + counts.faces[l] - counts.tets[l]};

        InterfacePass interfaces(pass.boundary());
        interfaces.run(sig);
        const auto& features = interfaces.feature_edges();
        sig.feature_edges = static_cast<int>(features.size());
        const FeatureGraph graph(features);
        sig.corners = graph.corners();
        const auto chains = graph.polylines(interfaces.label_sets().size());
        for (std::size_t s = 0; s < chains.size(); ++s)
            if (chains[s] > 0) sig.polylines[set_key(interfaces.label_sets()[s])] += chains[s];
    }
    return out;
}

}  // namespace mavr::report

namespace mavr {

TopologySignature topology_signature(const MeshData& mesh) {
    const auto labels = report::effective_labels(mesh);
    return report::scan_complex(mesh, labels, nullptr).signature;
}

bool same_topology(const TopologySignature& a, const TopologySignature& b) {
    return a.labels == b.labels && a.interfaces == b.interfaces && a.polylines == b.polylines &&
           a.corners == b.corners && a.nonmanifold_faces == b.nonmanifold_faces;
}

}  // namespace mavr
