// Edge split (Faraj et al. 2016, section 4.2): a vertex at the edge midpoint
// divides every tet around the edge in two; both halves keep the tet's label,
// and the new vertex gets S(v) = S(e) (its kind follows from its star). On a
// boundary edge the vertex is put on the MLS interface (or the 1-junction
// curve; a tagged user polyline's edge: on that polyline) when that keeps
// every tet positive.
#pragma once

#include "ops/context.hpp"

namespace mavr::ops {

enum class SplitFailure { None, DummyEdge, NotMaterial, NotEditable, ProtectedBoundary, InvertedTet };

struct SplitOptions {
    bool protect_boundaries = false;  ///< refuse to split boundary edges
    /// Refuse edges without a material tet around them. The imaginary region
    /// is not refined (section 3.2.1: its tets only have to stay valid): the
    /// tall tets from the interface to the hull keep their apex when a boundary
    /// edge is split and stay positive as boundary vertices slide along the
    /// surface, so refining them would only cost time (on hand.mesh it was
    /// two thirds of the first iteration's splits and collapses).
    bool require_material = true;
    /// Put a boundary edge's new vertex on the input's interface or curve
    /// (ctx.mls / ctx.curves) instead of the straight midpoint.
    bool project = true;
};

/// Splits edge (a, b) found in tet `start`. On success `created` is the new
/// vertex.
SplitFailure split_edge(OpContext& ctx, VertexId a, VertexId b, TetId start, const SplitOptions& options,
                        VertexId* created = nullptr);

}  // namespace mavr::ops
