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

/// Is the boundary around star.v sharp: two of its facets whose outward
/// normals are more than 45 degrees apart (the tip of a thin part, a crease,
/// a fold)? A vertex of other than two labels (no single interface) is.
/// Where it is not, a smoothing move within the tangent plane cannot cut
/// anything off, and the move bound only costs quality.
inline bool sharp_fan(const TetMesh& mesh, const VertexStar& star) {
    constexpr double kCos45 = 0.70710678118654752;
    constexpr int kMaxFacets = 64;  // (a vertex with more is no smooth patch)
    if (star.labels.size() != 2) return true;
    Vec3 normals[kMaxFacets];
    int n = 0;
    bool crowded = false;
    for_each_lower_facet_normal(mesh, star, [&](const Vec3& m) {
        const double len = m.norm();
        if (!(len > 0)) return;
        if (n == kMaxFacets) crowded = true;
        else normals[n++] = m / len;
    });
    if (crowded) return true;
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j)
            if (normals[i].dot(normals[j]) < kCos45) return true;
    return false;
}

}  // namespace mavr::ops
