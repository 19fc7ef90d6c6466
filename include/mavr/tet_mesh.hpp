// TetMesh: the compact, index-based labeled tetrahedral mesh that every
// remeshing operation works on.
//
// Layout (per tet 40 bytes in one record, so that a walk over neighbouring
// tets reads one record per tet; per vertex 28 bytes; see README):
//   vertices(t)   4 x uint32   the tet's vertices, positively oriented
//   adjacency(t)  4 x uint32   (neighbour << 2 | face in neighbour) across the
//                              face opposite vertex i ("opposite-vertex" rule)
//   label(t)      int32        material (> 0); 0 or < -1 = imaginary (see types.hpp), -1 = dummy
//   position(v)   3 x double
//   incident(v)   uint32       one tet containing v
//   (and per tet a uint32 visit stamp, the scratch of the ball searches)
//
// The complex is closed (Faraj et al. 2016, section 3.2.1): every boundary
// facet of the input is capped by a dummy tet joining it to one dummy vertex,
// so every face has exactly two tets and the outer boundary is an interface
// like any other. Dummy tets are never oriented geometrically.
//
// Deleted tets and vertices are flagged and kept on free lists; compact()
// removes them explicitly (indices change only there).
#pragma once

#include <mavr/ids.hpp>
#include <mavr/mesh_data.hpp>
#include <mavr/realloc_array.hpp>
#include <mavr/types.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>
#include <string>
#include <vector>

namespace mavr {

/// Local vertex indices of the face opposite vertex i, ordered so that the
/// face normal (right-hand rule) points out of a positively oriented tet.
inline constexpr std::array<std::array<int, 3>, 4> kTetFace{{{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};
/// Local vertex pairs of the six edges, in meshcheck's order (01,02,03,12,13,23).
inline constexpr std::array<std::array<int, 2>, 6> kTetEdge{{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}};

/// Whether two faces list the same three vertices in opposite cyclic orders,
/// as the two tets sharing a face must (consistent orientation).
inline bool opposite_cyclic(const std::array<VertexId, 3>& f, const std::array<VertexId, 3>& g) {
    for (int s = 0; s < 3; ++s)
        if (f[0] == g[s] && f[1] == g[(s + 2) % 3] && f[2] == g[(s + 1) % 3]) return true;
    return false;
}

struct TetMeshBuildOptions {
    /// Input tets with a negative volume are reoriented (two vertices swapped)
    /// instead of rejected. Flat tets are always kept (the remesher repairs them).
    bool reorient_inverted = true;
};

struct ValidationReport {
    bool ok() const { return problems.empty(); }
    std::vector<std::string> problems;  ///< the first problems found, each naming the element
    std::size_t num_problems = 0;       ///< all of them
    std::size_t flat_tets = 0, inverted_tets = 0;
    std::string summary() const;
};

struct ValidateOptions {
    /// Flat (zero-volume) material tets are reported as problems unless allowed
    /// (inputs may have them; the remesher must never create one).
    bool allow_flat = false;
};

struct ExportOptions {
    bool keep_background = false;  ///< write imaginary tets too (always as label 0)
    /// When set, receives for every mesh vertex its index in the output
    /// (UINT32_MAX where the vertex is not exported).
    std::vector<std::uint32_t>* vertex_map = nullptr;
};

class TetMesh {
public:
    TetMesh() = default;

    /// Builds adjacency from a tet soup and closes the complex with the dummy
    /// vertex. Throws Error when a face is shared by more than two tets or the
    /// input is otherwise not a conforming tet mesh.
    static TetMesh from_mesh_data(const MeshData& data, const TetMeshBuildOptions& options = {});
    /// The material tets (and background ones if asked), vertices renumbered
    /// densely in their current order; dummy tets and vertex never appear.
    MeshData to_mesh_data(const ExportOptions& options = {}) const;

    // ---- sizes -------------------------------------------------------------
    std::size_t vertex_capacity() const { return positions_.size(); }
    std::size_t tet_capacity() const { return tets_.size(); }
    std::size_t num_vertices() const { return positions_.size() - free_vertices_.size(); }
    std::size_t num_tets() const { return tets_.size() - free_tets_.size(); }
    /// Bytes held by the mesh arrays (not counting free-list slack).
    std::size_t memory_bytes() const;

    // ---- element access ----------------------------------------------------
    VertexId dummy_vertex() const { return dummy_; }
    bool is_dummy(VertexId v) const { return v == dummy_; }
    bool is_alive(VertexId v) const { return incident_[v.index()].valid(); }
    bool is_alive(TetId t) const { return tets_[t.index()].vertices[0].valid(); }
    bool is_dummy(TetId t) const { return is_dummy_label(tets_[t.index()].label); }

    const Vec3& position(VertexId v) const { return positions_[v.index()]; }
    void set_position(VertexId v, const Vec3& p) { positions_[v.index()] = p; }
    TetId incident_tet(VertexId v) const { return incident_[v.index()]; }
    void set_incident_tet(VertexId v, TetId t) { incident_[v.index()] = t; }

    const std::array<VertexId, 4>& vertices(TetId t) const { return tets_[t.index()].vertices; }
    VertexId vertex(TetId t, int i) const { return tets_[t.index()].vertices[i]; }
    /// Local index (0..3) of v in t, or -1.
    int local_index(TetId t, VertexId v) const;
    bool contains(TetId t, VertexId v) const { return local_index(t, v) >= 0; }

    Label label(TetId t) const { return tets_[t.index()].label; }
    void set_label(TetId t, Label l) { tets_[t.index()].label = l; }

    /// The tet across the face opposite vertex i of t.
    TetId neighbor(TetId t, int i) const { return TetId(tets_[t.index()].adjacency[i] >> 2); }
    /// The local index, in neighbor(t, i), of the face shared with t.
    int mirror_face(TetId t, int i) const { return static_cast<int>(tets_[t.index()].adjacency[i] & 3u); }
    /// Glues face i of t to face j of u (both directions).
    void glue(TetId t, int i, TetId u, int j);

    /// Tet corner positions (not for dummy tets).
    std::array<Vec3, 4> corners(TetId t) const;

    // ---- editing (adjacency is the caller's responsibility) ----------------
    VertexId add_vertex(const Vec3& p);
    /// Adds a tet with the given vertices and label; adjacency left unset and
    /// the vertices' incident tet pointers updated to it.
    TetId add_tet(const std::array<VertexId, 4>& v, Label label);
    void remove_tet(TetId t);
    void remove_vertex(VertexId v);
    /// Replaces vertex i of t (keeps adjacency).
    void set_vertex(TetId t, int i, VertexId v) { tets_[t.index()].vertices[i] = v; }
    /// Drops deleted elements, renumbering vertices and tets (order kept).
    void compact();
    /// Drops deleted elements and renumbers the rest in space-filling-curve
    /// order (vertices by the Morton code of their position, the dummy vertex
    /// last; tets by their lowest new vertex), so that neighbours in the mesh
    /// are near each other in memory. Returns, for every old vertex index, its
    /// new id (invalid for deleted vertices). Deterministic.
    std::vector<VertexId> renumber_spatially();

    // ---- topological queries -----------------------------------------------
    /// The tets around edge (a,b) in cyclic order, starting at `start`, which
    /// must contain both. `ring` receives, in the same order, the vertex c_k
    /// such that tet k is (a, b, c_k, c_{k+1}) positively oriented.
    void edge_shell(VertexId a, VertexId b, TetId start, std::vector<TetId>& tets,
                    std::vector<VertexId>* ring = nullptr) const;
    /// Finds a tet containing edge (a,b) by searching the ball of a; invalid if none.
    TetId find_edge(VertexId a, VertexId b) const;
    /// Tets incident to v (its ball), any order, each once.
    void vertex_ball(VertexId v, std::vector<TetId>& ball) const;
    /// vertex_ball, calling visit(t) on each tet as it is reached (in `ball`
    /// order): stops as soon as visit returns false, and then returns false
    /// with `ball` holding the tets reached so far.
    template <class F> bool walk_vertex_ball(VertexId v, std::vector<TetId>& ball, F&& visit) const {
        ball.clear();
        const TetId first = incident_tet(v);
        if (!first.valid()) return true;
        const std::uint32_t stamp = next_stamp();
        tets_[first.index()].stamp = stamp;
        ball.push_back(first);
        if (!visit(first)) return false;
        for (std::size_t k = 0; k < ball.size(); ++k) {
            const TetRecord& rt = tets_[ball[k].index()];
            // The neighbours' records are random accesses: requested together
            // before any is read, their cache misses overlap.
            for (int i = 0; i < 4; ++i) __builtin_prefetch(&tets_[rt.adjacency[i] >> 2]);
            for (int i = 0; i < 4; ++i) {
                if (rt.vertices[i] == v) continue;  // that face does not contain v
                const TetId u(rt.adjacency[i] >> 2);
                const TetRecord& r = tets_[u.index()];
                if (r.stamp == stamp) continue;
                r.stamp = stamp;
                ball.push_back(u);
                if (!visit(u)) return false;
            }
        }
        return true;
    }
    /// Vertices adjacent to v (its one-ring), each once, dummy included if adjacent.
    void vertex_neighbors(VertexId v, std::vector<VertexId>& ring) const;
    /// Faces of the link of v: triangles of the ball opposite v (one per tet).
    void link_faces(VertexId v, std::vector<std::array<VertexId, 3>>& faces) const;
    /// S(v): sorted distinct labels of the ball of v.
    void vertex_labels(VertexId v, std::vector<Label>& labels) const;
    /// S(e): sorted distinct labels around edge (a,b) (found from `start`).
    void edge_labels(VertexId a, VertexId b, TetId start, std::vector<Label>& labels) const;

    /// Calls f(TetId) for every alive tet.
    template <class F> void for_each_tet(F&& f) const {
        for (std::size_t t = 0; t < tet_capacity(); ++t)
            if (is_alive(TetId(t))) f(TetId(t));
    }
    /// Calls f(VertexId) for every alive vertex (the dummy included).
    template <class F> void for_each_vertex(F&& f) const {
        for (std::size_t v = 0; v < vertex_capacity(); ++v)
            if (is_alive(VertexId(v))) f(VertexId(v));
    }
    /// Calls f(t, i) once per face: face i of tet t, from the lower-index side.
    template <class F> void for_each_face(F&& f) const {
        for_each_tet([&](TetId t) {
            for (int i = 0; i < 4; ++i)
                if (t < neighbor(t, i)) f(t, i);
        });
    }
    /// One edge (a < b) with a tet containing it.
    struct EdgeRef {
        VertexId a, b;
        TetId tet;
    };
    /// Every edge once, in increasing (a, b) order (built from the vertex
    /// stars in linear time; no sort of all edges).
    void collect_edges(std::vector<EdgeRef>& edges) const;
    /// Calls f(t, a, b) once per edge (a < b), in increasing (a, b) order, with
    /// t a tet containing it. The mesh must not change during the iteration.
    template <class F> void for_each_edge(F&& f) const {
        std::vector<EdgeRef> edges;
        collect_edges(edges);
        for (const EdgeRef& e : edges) f(e.tet, e.a, e.b);
    }

    /// Checks adjacency symmetry, conformity of glued faces, orientation of
    /// every non-dummy tet (exact), dummy structure and vertex incidence.
    ValidationReport validate(const ValidateOptions& options = {}) const;

private:
    std::uint32_t next_stamp() const;
    /// Moves every alive element to its new index (vmap/tmap: old -> new,
    /// UINT32_MAX for the deleted ones; the new indices are 0..n-1).
    void apply_renumbering(const std::vector<std::uint32_t>& vmap, const std::vector<std::uint32_t>& tmap);

    std::vector<Vec3> positions_;
    std::vector<TetId> incident_;
    /// Everything a tet holds, together: the ball and shell walks, the
    /// stars and the label tests read a tet's vertices, neighbours, label and
    /// visit stamp at once (in separate arrays, four cache misses per tet).
    struct TetRecord {
        std::array<VertexId, 4> vertices;
        std::array<std::uint32_t, 4> adjacency;
        Label label = 0;
        mutable std::uint32_t stamp = 0;  ///< scratch of the ball searches (queries are not thread-safe)
    };
    ReallocArray<TetRecord> tets_;  ///< (grown by realloc: no copy at each growth, see realloc_array.hpp)
    std::vector<VertexId> free_vertices_;
    std::vector<TetId> free_tets_;
    VertexId dummy_;

    mutable std::uint32_t stamp_ = 0;  ///< the last visit stamp handed out
    mutable std::vector<TetId> query_scratch_;  ///< the ball/shell of the queries that do not return it
};

}  // namespace mavr
