// Topological queries of TetMesh: edge shells in cyclic order, vertex balls,
// one-rings, link faces and the label sets S(v), S(e) of Faraj et al. 2016,
// section 3.3.
#include <mavr/tet_mesh.hpp>

#include <algorithm>
#include <array>
#include <limits>

namespace mavr {

namespace {

// For an ordered pair of local indices (i, j), the remaining two (k, l) such
// that the permutation (i, j, k, l) of (0, 1, 2, 3) is even: tet
// (v_i, v_j, v_k, v_l) then has the orientation of (v_0, v_1, v_2, v_3).
struct RestPair { int k, l; };
constexpr std::array<std::array<RestPair, 4>, 4> make_even_rest() {
    std::array<std::array<RestPair, 4>, 4> table{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            if (i == j) continue;
            int rest[2], n = 0;
            for (int m = 0; m < 4; ++m)
                if (m != i && m != j) rest[n++] = m;
            const int perm[4] = {i, j, rest[0], rest[1]};
            int inversions = 0;
            for (int a = 0; a < 4; ++a)
                for (int b = a + 1; b < 4; ++b)
                    if (perm[a] > perm[b]) ++inversions;
            table[i][j] = inversions % 2 == 0 ? RestPair{rest[0], rest[1]} : RestPair{rest[1], rest[0]};
        }
    return table;
}
constexpr auto kEvenRest = make_even_rest();

void sort_unique(std::vector<Label>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
}

}  // namespace

std::uint32_t TetMesh::next_stamp() const {
    if (++stamp_ == 0) {  // wrapped around: reset all marks
        for (const TetRecord& r : tets_) r.stamp = 0;
        stamp_ = 1;
    }
    return stamp_;
}

void TetMesh::edge_shell(VertexId a, VertexId b, TetId start, std::vector<TetId>& tets,
                         std::vector<VertexId>* ring) const {
    tets.clear();
    if (ring) ring->clear();
    TetId t = start;
    const auto [k, l] = kEvenRest[local_index(t, a)][local_index(t, b)];
    VertexId u = vertex(t, k), w = vertex(t, l);
    int iu = k;
    do {
        tets.push_back(t);
        if (ring) ring->push_back(u);
        // The face opposite u holds (a, b, w); across it the tet (a, b, w, x).
        const TetId next = neighbor(t, iu);
        const VertexId x = vertex(next, mirror_face(t, iu));
        t = next;
        u = w;
        w = x;
        iu = local_index(t, u);
    } while (t != start);
}

void TetMesh::vertex_ball(VertexId v, std::vector<TetId>& ball) const {
    walk_vertex_ball(v, ball, [](TetId) { return true; });
}

TetId TetMesh::find_edge(VertexId a, VertexId b) const {
    // Breadth-first search of the ball of a, stopping at the first tet with b.
    std::vector<TetId>& queue = query_scratch_;
    queue.clear();
    const TetId first = incident_tet(a);
    if (!first.valid()) return TetId{};
    const std::uint32_t stamp = next_stamp();
    tets_[first.index()].stamp = stamp;
    queue.push_back(first);
    for (std::size_t k = 0; k < queue.size(); ++k) {
        const TetId t = queue[k];
        if (contains(t, b)) return t;
        for (int i = 0; i < 4; ++i) __builtin_prefetch(&tets_[neighbor(t, i).index()]);  // (walk_vertex_ball says why)
        for (int i = 0; i < 4; ++i) {
            if (vertex(t, i) == a) continue;
            const TetId u = neighbor(t, i);
            const TetRecord& r = tets_[u.index()];
            if (r.stamp == stamp) continue;
            r.stamp = stamp;
            queue.push_back(u);
        }
    }
    return TetId{};
}

void TetMesh::vertex_neighbors(VertexId v, std::vector<VertexId>& ring) const {
    std::vector<TetId>& ball = query_scratch_;
    vertex_ball(v, ball);
    ring.clear();
    // Each neighbour is in several tets of the ball (about 4 on average):
    // a small open-addressing set drops the repeats, so only the distinct
    // neighbours are sorted (the sort of all of them was 2% of a fine run).
    constexpr std::uint32_t kSlots = 256, kEmpty = std::numeric_limits<std::uint32_t>::max();
    if (3 * ball.size() <= kSlots / 2) {
        std::array<std::uint32_t, kSlots> seen;
        seen.fill(kEmpty);
        for (TetId t : ball)
            for (VertexId w : vertices(t)) {
                if (w == v) continue;
                const auto id = static_cast<std::uint32_t>(w.index());
                std::uint32_t slot = (id * 2654435761u) >> 24;  // Fibonacci hashing: 8 bits
                while (seen[slot] != kEmpty && seen[slot] != id) slot = (slot + 1) % kSlots;
                if (seen[slot] == kEmpty) {
                    seen[slot] = id;
                    ring.push_back(w);
                }
            }
        std::sort(ring.begin(), ring.end());
        return;
    }
    for (TetId t : ball)
        for (VertexId w : vertices(t))
            if (w != v) ring.push_back(w);
    std::sort(ring.begin(), ring.end());
    ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
}

void TetMesh::link_faces(VertexId v, std::vector<std::array<VertexId, 3>>& faces) const {
    std::vector<TetId>& ball = query_scratch_;
    vertex_ball(v, ball);
    faces.clear();
    for (TetId t : ball) {
        const int i = local_index(t, v);
        faces.push_back({vertex(t, kTetFace[i][0]), vertex(t, kTetFace[i][1]), vertex(t, kTetFace[i][2])});
    }
}

void TetMesh::vertex_labels(VertexId v, std::vector<Label>& labels) const {
    std::vector<TetId>& ball = query_scratch_;
    vertex_ball(v, ball);
    labels.clear();
    for (TetId t : ball) labels.push_back(label(t));
    sort_unique(labels);
}

void TetMesh::edge_labels(VertexId a, VertexId b, TetId start, std::vector<Label>& labels) const {
    std::vector<TetId>& shell = query_scratch_;
    edge_shell(a, b, start, shell);
    labels.clear();
    for (TetId t : shell) labels.push_back(label(t));
    sort_unique(labels);
}

void TetMesh::collect_edges(std::vector<EdgeRef>& edges) const {
    // Tets per vertex (CSR by counting), then each vertex's higher neighbours.
    const std::size_t nv = vertex_capacity();
    std::vector<std::uint32_t> offset(nv + 1, 0);
    for_each_tet([&](TetId t) {
        for (VertexId v : vertices(t)) ++offset[v.index() + 1];
    });
    for (std::size_t v = 0; v < nv; ++v) offset[v + 1] += offset[v];
    std::vector<TetId> star(offset[nv]);
    {
        std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
        for_each_tet([&](TetId t) {
            for (VertexId v : vertices(t)) star[fill[v.index()]++] = t;
        });
    }
    std::vector<VertexId> seen(nv);  // seen[w] == a: edge (a, w) already listed
    edges.clear();
    edges.reserve(offset[nv] * 3 / 8 + 16);  // about 1.2 edges per tet in a tet mesh
    for (std::size_t ai = 0; ai < nv; ++ai) {
        const VertexId a(static_cast<std::uint32_t>(ai));
        const std::size_t begin = edges.size();
        for (std::uint32_t k = offset[ai]; k < offset[ai + 1]; ++k)
            for (VertexId w : vertices(star[k]))
                if (a < w && seen[w.index()] != a) {
                    seen[w.index()] = a;
                    edges.push_back({a, w, star[k]});
                }
        std::sort(edges.begin() + static_cast<std::ptrdiff_t>(begin), edges.end(),
                  [](const EdgeRef& x, const EdgeRef& y) { return x.b < y.b; });
    }
}

}  // namespace mavr
