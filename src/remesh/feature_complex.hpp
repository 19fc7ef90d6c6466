// The implicit feature complex (Faraj et al. 2016, sections 3.3-3.4): vertex
// and edge types derived from the labels around them only, so the complex is
// never built explicitly.
//
// A vertex star gathers, from one ball traversal, everything the rules need:
// S(v), and for every neighbour w the labels around edge vw (S(vw), as a
// bit mask over S(v)) and the number of boundary facets around vw.
//
// Definitions (the outside, i.e. the dummy tets, is a label like any other):
//   boundary facet  two different labels on its sides
//   boundary edge   has a boundary facet
//   feature edge    |S(e)| >= 3, or a number of boundary facets other than 2
//                   (an interface touching itself along the edge: kept as a
//                   1-junction, which is stricter than the paper and safe)
//   volume vertex   |S(v)| = 1
//   surface vertex  |S(v)| = 2, no feature edge, its boundary facets form one
//                   disk (otherwise the interface is pinched there)
//   feature vertex  exactly two feature edges e with S(e) = S(v)
//   corner          every other boundary vertex: 1-junction ends and crossings
//                   (meshcheck's rule), points where a third label touches an
//                   interface or a curve, pinches. Corners never move.
#pragma once

#include "features/edge_tags.hpp"
#include "geometry/mls.hpp"

#include <mavr/tet_mesh.hpp>

#include <bit>
#include <cstdint>
#include <vector>

namespace mavr {

/// The vertex's dimension in the feature complex (3 = not in it).
enum class VertexKind : std::uint8_t { Corner = 0, Feature = 1, Surface = 2, Volume = 3 };

inline int dimension(VertexKind k) { return static_cast<int>(k); }

struct VertexStar {
    struct Neighbor {
        VertexId w;
        std::uint32_t label_mask = 0;       ///< S(vw) as bits over `labels`
        std::uint32_t boundary_facets = 0;  ///< boundary facets around vw
        std::int32_t tag = 0;               ///< polyline id of a tagged (user) feature edge, 0 if none
    };
    VertexId v;
    std::vector<TetId> ball;
    std::vector<Label> labels;                          ///< S(v), sorted
    std::vector<Neighbor> neighbors;                    ///< in ball order (deterministic)
    /// A boundary facet (v, x, y) around v: its link edge and its interface.
    struct LinkFacet {
        std::array<VertexId, 2> edge;   ///< (x, y), x < y
        std::array<Label, 2> interface; ///< the two labels, sorted
        bool has(VertexId w) const { return edge[0] == w || edge[1] == w; }
    };
    std::vector<LinkFacet> boundary_link;               ///< every boundary facet around v
    bool too_many_labels = false;                       ///< |S(v)| > 32

    std::uint32_t full_mask() const { return labels.size() >= 32 ? ~0u : (1u << labels.size()) - 1u; }
    std::uint32_t mask_of(Label l) const;
    const Neighbor* find(VertexId w) const {
        return w.index() < mark_.size() && mark_[w.index()] == stamp_ ? &neighbors[slot_[w.index()]] : nullptr;
    }
    static int count(std::uint32_t mask) { return std::popcount(mask); }
    static bool is_boundary_edge(const Neighbor& n) { return n.boundary_facets > 0; }
    static bool is_feature_edge(const Neighbor& n) {
        return n.tag != 0 || std::popcount(n.label_mask) >= 3 || (n.boundary_facets > 0 && n.boundary_facets != 2);
    }

    // Scratch of build_star: the slot of each vertex in `neighbors`, valid
    // where mark_ equals stamp_. Reuse one star for many vertices.
    std::vector<std::uint32_t> mark_, slot_;
    std::uint32_t stamp_ = 0;
};

/// Gathers the star of v (buffers of `star` are reused). With `tags`, the
/// neighbours' Neighbor::tag are filled (tagged user feature edges).
void build_star(const TetMesh& mesh, VertexId v, VertexStar& star, const EdgeTags* tags = nullptr);
/// The rest of build_star for a star whose `v` and `ball` are already set
/// (callers that walked the ball for a cheaper test first).
void complete_star(const TetMesh& mesh, VertexStar& star, const EdgeTags* tags = nullptr);

/// Face i of t (the one opposite its vertex i): its normal, twice its area
/// long, outward of t.
inline Vec3 face_normal(const TetMesh& mesh, TetId t, int i) {
    const auto& k = kTetFace[i];
    const Vec3 &p0 = mesh.position(mesh.vertex(t, k[0])), &p1 = mesh.position(mesh.vertex(t, k[1])),
               &p2 = mesh.position(mesh.vertex(t, k[2]));
    return (p1 - p0).cross(p2 - p0);
}

/// Calls f(n) for each boundary facet around star.v that is a face of a tet
/// of the lowest label of S(v), with its normal n (not normalised: twice the
/// area) oriented outward of that tet, from the lowest label to the higher
/// one: a surface vertex's interface facets, consistently oriented.
template <class F> void for_each_lower_facet_normal(const TetMesh& mesh, const VertexStar& star, F&& f) {
    const Label lo = star.labels.front();
    for (TetId t : star.ball) {
        if (mesh.label(t) != lo) continue;
        const int iv = mesh.local_index(t, star.v);
        for (int i = 0; i < 4; ++i) {
            if (i == iv || mesh.label(mesh.neighbor(t, i)) == lo) continue;
            f(face_normal(mesh, t, i));
        }
    }
}

/// The vertex type from its star. A vertex on tagged edges is a feature
/// vertex only if it has exactly two feature edges, both tagged with the same
/// polyline and S(e) = S(v); polyline ends and crossings are corners.
VertexKind classify(const TetMesh& mesh, const VertexStar& star);

/// Kinds of all vertices. Vertices whose star is not one face-connected ball
/// (non-manifold points of an input without imaginary layer) are corners.
std::vector<VertexKind> classify_all(const TetMesh& mesh, const EdgeTags* tags = nullptr);

/// Every face between two different labels (the imaginary and dummy sides
/// included), in face order, with its interface key: the 2-junctions as
/// facets (the MLS model's input; the interface fit keeps those of the
/// materials).
std::vector<BoundaryFacet> boundary_facets(const TetMesh& mesh);

}  // namespace mavr
