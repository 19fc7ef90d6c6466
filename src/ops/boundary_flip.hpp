// Boundary edge flip (Faraj et al. 2016, section 4.4): an edge (a, b) of a
// 2-junction, with boundary facets (a, b, c) and (a, b, d), is replaced by
// (c, d) when that brings the surface valences of a, b, c, d closer to the
// regular 6 (as in surface remeshing, Botsch & Kobbelt 2004), never across a
// feature edge and never across a crease of the interface.
//
// In the tet mesh the flip is two constrained edge removals: the tets of each
// side of the interface around (a, b) form a polygon c ... d closed by the new
// edge (c, d); each side is re-triangulated over its own polygon by the same
// Klincsek programme as the volume edge removal (ops/flip.hpp), so the new
// interface facets (a, c, d) and (b, d, c) are shared by the two sides. The
// interface stays a disk around every vertex and keeps its labels, so the
// topology of every material and interface is unchanged; the flip is checked
// fully (new edges unused, every new tet positive, the cavity closed, the
// material quality kept acceptable) before anything changes. A quality mode
// (BoundaryFlipOptions::quality_mode) flips for the worst tet instead of the
// valences, also next to feature chains (never across a tagged edge).
#pragma once

#include "ops/flip.hpp"

namespace mavr::ops {

enum class BoundaryFlipFailure {
    None,
    NotSurfaceEdge,  ///< not an edge of one 2-junction between surface vertices
    NotEditable,
    NoValenceGain,   ///< the valences would not get closer to 6
    Crease,          ///< the two boundary facets are not nearly coplanar
    EdgeExists,      ///< (c, d) or an inner chord already exists
    InvertedTet,
    QualityLoss,
    NotManifold,
};

/// Surface valence of every vertex: its boundary facets (for a surface
/// vertex, one disk of one interface: also its number of boundary edges).
/// A pass of flips reads them in O(1) instead of walking four vertex balls per
/// candidate; flip_boundary_edge keeps them up to date.
class SurfaceValences {
public:
    explicit SurfaceValences(const TetMesh& mesh);
    int operator()(VertexId v) const { return v.index() < count_.size() ? count_[v.index()] : 0; }
    /// (a, b) was replaced by (c, d).
    void flipped(VertexId a, VertexId b, VertexId c, VertexId d);

private:
    std::vector<int> count_;
};

struct BoundaryFlipOptions {
    /// Largest angle between the normals of the two boundary facets (degrees):
    /// the flip must not cut across a crease of the interface.
    double max_normal_angle = 10.0;
    /// Quality mode (sliver removal, flips around bad tets): the flip is made
    /// when it strictly raises the worst material quality of the shell, the
    /// valences aside; a, b, c, d may be of any kind as long as (a, b) is an
    /// untagged edge of one 2-junction, so an almost flat boundary facet of
    /// three chain vertices (frozen curve points closer than the target) can
    /// go. A facet that flat has no normal to compare: the crease test is then
    /// also passed when the chords (a, b) and (c, d) nearly meet (their
    /// distance at most max_chord_gap of the shorter one).
    bool quality_mode = false;
    double max_chord_gap = 0.05;
    /// The valences the valence criterion reads (kept up to date when the
    /// flip is done). Required unless quality_mode.
    SurfaceValences* valences = nullptr;
};

/// Flips boundary edge (a, b) (found in `start`) when that improves the
/// valences of the interface (or, in quality mode, its worst tet).
BoundaryFlipFailure flip_boundary_edge(OpContext& ctx, VertexId a, VertexId b, TetId start,
                                       const BoundaryFlipOptions& options);

}  // namespace mavr::ops
