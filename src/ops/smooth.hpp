// Feature-preserving vertex relocation (Faraj et al. 2016, section 4.5).
//   feature vertices: towards the midpoint of their two 1-junction
//     neighbours, then back onto the input curve;
//   surface vertices: half the Laplacian over the one-ring neighbours that
//     meet the similarity or inclusion condition (same 2-junction), half the
//     positions that would give each of those edges its target length, moved
//     in the tangent plane, then MLS projection on that 2-junction's model;
//   volume vertices: the optimal Delaunay triangulation point of their ball
//     (Chen and Xu 2004; Alliez et al. 2005): its tets' circumcentres weighted
//     by volume and by the sizing field's density 1/h^3 (smooth.cpp says why).
// Each move is checked: no tet may invert (exact), and the local minimum
// quality may drop only while it stays acceptable; otherwise the step is
// halved (twice) before the vertex is left where it is. In a session step, a
// boundary vertex found off its model by more than a tenth of the target (a
// split of the previous output's coarse interface left it on a chord) goes
// back under the lower bound QualityBounds::restoring.
#pragma once

#include "ops/context.hpp"

#include <optional>

namespace mavr::ops {

enum class SmoothResult { Moved, Frozen, NotEditable, NoTarget, Rejected };

/// When a move is accepted: only if it raises the ball's minimum quality (by
/// QualityBounds::flip_gain), or
/// also when it keeps it acceptable (QualityBounds::acceptable).
enum class MoveAcceptance { Improving, Acceptable };

/// Unless it returns Frozen, `scratch` holds v's star on return (built before
/// any move: still valid when v did not move).
SmoothResult smooth_vertex(OpContext& ctx, VertexId v, VertexStar& scratch,
                           MoveAcceptance acceptance = MoveAcceptance::Acceptable);

/// Where p is on the input's model of star.v's stratum: the MLS surface of a
/// surface vertex's 2-junction, the input curve of a feature vertex (its
/// tagged polyline, else its 1-junction); nullopt for corners and volume
/// vertices, without a model, or where the model has no point near p. A
/// surface vertex's MLS fit faces its interface normal (MlsModel::project):
/// `facing` when given (interface_normal(mesh, star), for callers that have
/// it), else computed here.
std::optional<Vec3> project_on_model(const OpContext& ctx, const VertexStar& star, const Vec3& p,
                                     const std::optional<Vec3>& facing = std::nullopt);
/// Projects p onto the 2-junction of a surface vertex (identity otherwise).
Vec3 project_on_interface(const OpContext& ctx, const VertexStar& star, const Vec3& p,
                          const std::optional<Vec3>& facing = std::nullopt);
/// The unit normal of the interface at a surface vertex (lo -> hi label).
Vec3 interface_normal(const TetMesh& mesh, const VertexStar& star);

/// Whether a move is held near the vertex's facets by DeviationBounds::move:
/// moves made for the mesh's shape are; the interface fit's, which moves
/// vertices towards the input's samples, are not.
enum class MoveDeviation { Bounded, Free };

/// Tries to move star.v to `target` with the checks and back-off above.
bool try_move(OpContext& ctx, const VertexStar& star, const Vec3& target, MoveAcceptance acceptance,
              MoveDeviation deviation = MoveDeviation::Bounded);

/// Moves star.v (a volume or surface vertex; `star` built for it, its ball
/// editable) uphill on the worst quality of its ball: along the gradient of
/// the worst tets' minimum dihedral sine (the active set of Freitag and
/// Ollivier-Gooch's non-smooth optimisation, 1997), tangentially and back
/// onto the interface for a surface vertex, the step searched from a fifth of
/// the ball's mean edge down. Only a strict improvement of the ball's minimum
/// is kept; where the boundary is sharp a surface vertex stays within
/// DeviationBounds::move of its facets, as under try_move. Returns whether the
/// vertex moved (the star stays valid when not).
bool optimize_vertex(OpContext& ctx, const VertexStar& star);

}  // namespace mavr::ops
