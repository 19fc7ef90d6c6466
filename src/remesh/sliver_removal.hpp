// Sliver removal (Faraj et al. 2016, section 4.6): every tet whose minimum
// dihedral angle is below the bound is classified by its shape and treated
// with the operation that fits it, under the same feature rules as the loop:
//   needles and wedges (a short edge)  collapse of that edge,
//   caps (one large angle at a vertex) flip of the face opposite the vertex,
//   slivers (two large dihedral angles) removal of one of the two edges
//     carrying them,
//   a flat tet on an interface (e.g. on an almost flat boundary facet of
//     three chain vertices) a quality-mode flip of one of its interface
//     edges (ops/boundary_flip.hpp), unless the boundaries are protected,
// and, when no topological operation helps, a quality-improving move of its
// vertices: the smoothing target, then the gradient of the worst tets of the
// vertex's ball (ops::optimize_vertex), then away from the opposite face;
// last, the split of one of its interior edges with the new vertex off the
// edge (split_relocated).
// Rounds repeat until a round improves nothing (after the first, only near
// the previous round's changes). With the gradient moves and rounds until
// convergence (instead of 10) the minimum went from 25-28 to 30.0 degrees on
// hand, t16 and cleaver_spheres at 1x; `--sliver-angle 35` gives 34.4-34.7
// on hand and t16 for about 1.2 points fewer edges within [4/5, 4/3] l.
#pragma once

#include "ops/context.hpp"
#include "remesh/feature_complex.hpp"

#include <vector>

namespace mavr {

struct SliverStats {
    int rounds = 0;
    std::size_t flips = 0, collapses = 0, splits = 0, moves = 0;
    std::size_t remaining = 0;  ///< tets still under the bound
};

/// The last resort for a tet that no flip, collapse, split of a long edge or
/// move improves, typically one whose four vertices lie on interfaces and
/// junctions (all held to the input's feature complex): one of its interior
/// edges (every tet around it of t's label, editable), whatever its length,
/// is split with the new vertex at the best of the midpoint and the points a
/// quarter and half of the way from it to the centroid of the edge's ring,
/// when that raises the worst tet of the shell and makes no needle (no new
/// edge short for its target, unless the shell has one: then none under half
/// the shell's shortest); the new vertex is then smoothed. A midpoint alone
/// leaves a sliver's halves as flat as it was.
/// The 31 runs of the main benchmark: unchanged where no tet stayed under 30
/// degrees; cleaver_spheres graded with gradation 1.5 25.7 -> 30.0 degrees,
/// the argmax image at 4 voxels 25.1 -> 26.0, ircad_tets_labled tets under
/// 25 degrees 16 -> 7 at 1x and 184 -> 55 at 2x. Returns whether it split.
bool split_relocated(ops::OpContext& ctx, TetId t, VertexStar& star, std::vector<TetId>& shell);

struct SliverOptions {
    double min_angle_degrees = 30.0;  ///< the tets under it are treated
    bool boundary_flips = true;       ///< interface edges may be flipped (off with --protect-boundaries)
};

SliverStats remove_slivers(ops::OpContext& ctx, const SliverOptions& options);

}  // namespace mavr
