// Flips (Faraj et al. 2016, section 4.4; Shewchuk 2002, "Two discrete
// optimization algorithms for the topological improvement of tetrahedral
// meshes"; Klingner & Shewchuk 2007).
//   - edge removal: the n tets around an edge are replaced by the 2n-4 tets of
//     the triangulation of its ring that maximises the worst tet quality
//     (Klincsek's dynamic programme over the ring polygon); n = 3 is the 3-2
//     flip, n = 4 the 4-4 flip. Only edges whose tets all carry one label are
//     removed, so no interface, curve or corner can change.
//   - face flip 2-3: the two tets on a face (one label) become three tets
//     around the edge joining their apexes.
// A flip is kept only when it raises the local minimum quality, creates no
// edge or face that already exists, and every new tet is positive (exact).
#pragma once

#include "ops/context.hpp"
#include "ops/ring_triangulation.hpp"

namespace mavr::ops {

enum class FlipFailure { None, NotFlippable, NotEditable, NoImprovement, EdgeExists, InvertedTet, NotManifold };

/// Removes edge (a, b) (found in `start`) when that improves the minimum
/// quality of its tets.
FlipFailure remove_edge(OpContext& ctx, VertexId a, VertexId b, TetId start);

/// Flips face `face` of tet `t` (2-3) when that improves the minimum quality.
FlipFailure flip_face(OpContext& ctx, TetId t, int face);

}  // namespace mavr::ops
