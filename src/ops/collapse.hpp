// Feature-preserving edge collapse (Faraj et al. 2016, section 4.3, Table 1).
//
// Which vertex may move onto which is one table (kMoveRule, collapse.cpp),
// keyed by the two vertex kinds, with the reason next to each entry; the label
// condition S(e) = S(moving vertex) completes it. A collapse is then checked
// fully before anything changes:
//   - the paper's test 1: every updated tet keeps a positive volume (exact),
//   - the paper's test 2: no new edge longer than 4/3 of its target next to
//     feature curves, 1.4 where a volume vertex moves or stays, 1.5 between
//     two surface vertices (CollapseLengthLimits in context.hpp says why),
//   - the paper's tests 3 and 4 and the link condition (Dey et al. 1999) in
//     the whole closed complex, in the complex of boundary facets and in the
//     graph of feature edges: together they forbid every collapse that would
//     change the topology of a material, an interface, a 1-junction or a corner
//     (a non-boundary facet with three boundary edges fails the boundary link
//     test, a boundary facet with three feature edges the feature link test),
//   - quality: the local minimum may drop only while it stays acceptable,
//   - fidelity: a vanishing boundary vertex stays near the new interface
//     (DeviationBounds::collapse; not in the paper, ops/deviation.hpp).
// Failures are named by CollapseFailure. A collapse that passes is applied in
// place: the shell goes, its outer faces are glued pairwise, the other tets of
// the moving vertex's ball get the surviving vertex.
#pragma once

#include "ops/context.hpp"

namespace mavr::ops {

enum class CollapseFailure {
    None,
    Exclusion,           ///< Table 1: neither vertex may move onto the other
    NotEditable,         ///< a tet of a material that is not remeshed
    EdgeTooLong,         ///< test 2
    LinkCondition,       ///< the closed complex would change topology
    BoundaryLink,        ///< test 3: an interface would be pinched or merged
    FeatureLink,         ///< test 4: a 1-junction would be pinched or merged
    InvertedTet,         ///< test 1
    QualityLoss,
    SurfaceDeviation,    ///< a vanishing boundary vertex would end far from the interface (ops/deviation.hpp)
    InputDeviation,      ///< the interface would leave the input's (ops/deviation.hpp, keeps_input_near)
    NotAnEdge,           ///< a and b are not joined by an edge
};

const char* to_string(CollapseFailure f);

/// Where the collapse puts the surviving vertex.
enum class CollapseKind { Impossible, Midpoint, OntoA, OntoB };

/// Table 1: the kind of collapse allowed for edge (a, b), from the vertex
/// kinds, S(a), S(b), S(e) and the edge type. Used by collapse_edge, exposed
/// for tests.
CollapseKind collapse_kind(const TetMesh& mesh, const VertexStar& sa, VertexKind ka, const VertexStar& sb,
                           VertexKind kb);

struct CollapseOptions {
    bool check_edge_length = true;  ///< test 2 (off in sliver removal, which collapses needles)
    /// Every new material tet better than the worst material tet the collapse
    /// changes, instead of the usual bound (which lets a new tet drop to the
    /// worst of the two balls): sliver removal, whose splits would otherwise
    /// be taken back by collapses at no gain, round after round.
    bool strictly_improving = false;
};

/// Collapses edge (a, b). On success `survivor` is the remaining vertex.
CollapseFailure collapse_edge(OpContext& ctx, VertexId a, VertexId b, const CollapseOptions& options = {},
                              VertexId* survivor = nullptr);

}  // namespace mavr::ops
