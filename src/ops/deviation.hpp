// How far a boundary vertex ends from the interface an operation leaves
// behind: the fidelity check of collapses and smoothing moves.
//
// Not in Faraj et al. 2016, whose tests keep the topology and the quality but
// let a collapse or a move cut a corner of the surface: on a low-poly input
// the tip of a thin part is one vertex, and collapsing it onto its neighbour,
// or its tangential Laplacian, shortens the part by up to a target length
// (octopus-low 1x: a tentacle 0.063 shorter, interface Hausdorff 5.4e-2
// against the bound 2.0e-2). Mesh simplification bounds the same error by the
// distance from what disappears to what replaces it (Garland and Heckbert
// 1997; Cohen et al., "Simplification envelopes", 1996); here the position a
// vertex leaves must stay near the interface facets around where it goes.
#pragma once

#include "geometry/closest_point.hpp"
#include "remesh/feature_complex.hpp"

#include <mavr/tet_mesh.hpp>

namespace mavr::ops {

/// Is x within `limit` of one of the boundary facets (v, y, z) of `star`
/// once v is at p, the facets on `skip` left out (they vanish)?
inline bool near_moved_fan(const TetMesh& mesh, const VertexStar& star, const Vec3& p, VertexId skip, const Vec3& x,
                           double limit) {
    const double limit2 = limit * limit;
    for (const auto& f : star.boundary_link) {
        if (f.has(skip)) continue;
        const Vec3 c = closest_on_triangle(x, p, mesh.position(f.edge[0]), mesh.position(f.edge[1]));
        if ((c - x).squaredNorm() <= limit2) return true;
    }
    return false;
}

}  // namespace mavr::ops
