// Edge split (Faraj et al. 2016, section 4.2): a vertex at the edge midpoint
// divides every tet around the edge in two; both halves keep the tet's label,
// and the new vertex gets S(v) = S(e) (its kind follows from its star). On a
// boundary edge the vertex is put on the MLS interface (or the 1-junction
// curve; a tagged user polyline's edge: on that polyline) when that keeps
// every tet positive.
#pragma once

#include "ops/context.hpp"

namespace mavr::ops {

enum class SplitFailure { None, DummyEdge, NotMaterial, NotEditable, ProtectedBoundary, InvertedTet, NotManifold };

struct SplitOptions {
    bool protect_boundaries = false;  ///< refuse to split boundary edges
    /// Refuse edges that neither have a material tet around them nor touch a
    /// vertex of the material: the imaginary region is refined only in the
    /// band around the material, where it must let boundary vertices move.
    bool require_material = true;
    /// Where the new vertex goes, as a fraction of the way from a to b. The
    /// midpoint (0.5) everywhere the geometry matters; an edge of the
    /// imaginary region only (no material tet around it) may be split closer
    /// to one end, which keeps every tet of its shell positive.
    double position = 0.5;
    /// Put a boundary edge's new vertex on the input's interface or curve
    /// (ctx.mls / ctx.curves) instead of the straight midpoint.
    bool project = true;
};

/// Whether a tet of label > 0 contains v.
bool touches_material(const TetMesh& mesh, VertexId v);

/// Splits edge (a, b) found in tet `start`. On success `created` is the new
/// vertex.
SplitFailure split_edge(OpContext& ctx, VertexId a, VertexId b, TetId start, const SplitOptions& options,
                        VertexId* created = nullptr);

}  // namespace mavr::ops
