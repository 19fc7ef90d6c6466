// Point insertion into an edge or a face (a stellar subdivision): the new
// vertex p replaces each vertex of the simplex in turn in every tet that
// contains the simplex, so an edge shell of k tets becomes 2k tets and the two
// tets of a face become 6. Labels are kept, so interfaces and junctions keep
// their topology; the new vertex lies on the simplex's interface. Used to
// embed user feature polylines at free points (issue 5; Faraj et al. 2016,
// section 4.8): a point on an interface facet or edge must become a vertex.
//
// The vertex goes exactly at the requested point when every non-dummy tet of
// the result is positively oriented (exact orient3d, include/mavr/predicates.hpp);
// otherwise half-way to the fallback (the point's projection onto the
// simplex), else at the fallback, each checked the same way. The edit is
// planned in full (CavityPlan) before apply_cavity, so the mesh is untouched
// when neither position works.
#pragma once

#include "features/edge_tags.hpp"
#include "ops/cavity.hpp"

#include <mavr/tet_mesh.hpp>

#include <span>
#include <vector>

namespace mavr::ops {

enum class InsertResult { AtPoint, AtFallback, Inverted };

/// The stellar subdivision of `simplex` (an edge or a face: 2 or 3 vertices)
/// by the vertex p (already at its position) in `around`, the tets containing
/// the simplex: each tet gives one tet per simplex vertex, with p in that
/// vertex's place (vertex order, hence orientation, kept). Fills `plan`'s old
/// and new tets and their gluing; false when a non-dummy new tet is not
/// positively oriented (exact). The gluing of a stellar subdivision follows
/// from the old adjacency, so it is written directly instead of found by
/// plan_cavity's face matching (a sort: 7% of a fine run's time when every
/// split went through it); the tests check that both agree. The caller then
/// runs apply_cavity. Also split_edge's.
bool plan_subdivision(const TetMesh& mesh, const std::vector<TetId>& around, std::span<const VertexId> simplex,
                      VertexId p, CavityPlan& plan);

/// Inserts a vertex into edge (a, b) (found in tet `start`). A tagged edge's
/// two halves keep its tag (`tags` may be null).
InsertResult insert_on_edge(TetMesh& mesh, VertexId a, VertexId b, TetId start, const Vec3& point,
                            const Vec3& fallback, EdgeTags* tags, VertexId* created);

/// Inserts a vertex into face `face` of tet `t` (and its neighbour across it).
InsertResult insert_on_face(TetMesh& mesh, TetId t, int face, const Vec3& point, const Vec3& fallback,
                            VertexId* created);

}  // namespace mavr::ops
