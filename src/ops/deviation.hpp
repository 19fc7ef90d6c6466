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
#include "geometry/mls.hpp"
#include "remesh/feature_complex.hpp"

#include <mavr/tet_mesh.hpp>

#include <algorithm>
#include <vector>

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

/// One facet of the patch keeps_input_near measures against.
struct PatchFacet {
    bool after;             ///< a facet of the patch after the collapse (else before)
    Vec3 q, e0, e1;         ///< its corners: the star's centre (or p) and its link edge
    Vec3 lo, hi;            ///< its box, grown by the limit
};

/// The collapse of `moving` into `staying`, which ends at p, against the
/// input's interfaces (the MLS model's samples, built from the input and kept
/// for the whole run). near_moved_fan compares the vanishing vertex with the
/// current interface only, so collapse after collapse a detail narrower than
/// the target eroded, each step within the bound of the mesh it started from
/// (meshcheck's interface distance with this test: cgal_elephant 1x 1.13e-3
/// -> 8.4e-4, octopus-low 2x 4.66e-2 -> 2.97e-2). Here every sample of an
/// interface of moving's facets, inside the patch's box grown by `limit`,
/// that was within `limit` of that interface's patch (the facets of both
/// stars) must still be after the collapse. The samples farther before are
/// not this patch's to keep (they lie on another part of the interface; a
/// first form that held them to their distance before refused most
/// collapses: cgal_elephant 2x, 0.771 -> 0.209 of the edges in range). The
/// patch's outer border does not change, so the samples whose nearest patch
/// point is on it pass. Voxel staircases are not tested (their samples are
/// the steps, up to a voxel off the surface they stand for: tested, the
/// argmax image at 4 voxels lost 9 points of edges in range and fell to 22.8
/// degrees). Neither are the flat faces of a box, axis-aligned too: tested,
/// they changed nothing on the inputs with boxes (cleaver_spheres, t16,
/// tinyBoxt) and cost the argmax image at 2 voxels a degree (25.2 -> 24.1),
/// whose box faces meet the spheres' steps. `samples` and `patch` are scratch.
inline bool keeps_input_near(const TetMesh& mesh, const MlsModel& mls, const VertexStar& moving,
                             const VertexStar& staying, const Vec3& p, double limit, std::vector<Vec3>& samples,
                             std::vector<PatchFacet>& patch) {
    using Interface = std::array<Label, 2>;
    const double limit2 = limit * limit;
    const VertexId a = moving.v, b = staying.v;
    const auto& link = moving.boundary_link;
    for (auto it = link.begin(); it != link.end(); ++it) {
        const Interface I = it->interface;  // each interface once, at its first facet
        if (std::any_of(link.begin(), it, [&](const auto& f) { return f.interface == I; })) continue;
        if (mls.is_staircase({I[0], I[1]})) continue;  // the samples are the steps
        // The patch's facets before (each star's centre where it is) and after
        // (both at p, the shell's facets gone), each with its box grown by the
        // limit: a sample outside every before-box is not near the patch, so
        // it cannot be refused, and the samples are those of the boxes'
        // union; a sample outside a facet's box needs no closest point. The
        // shell's facets are on both stars and counted from moving's.
        patch.clear();
        const double pad = limit * (1.0 + 1e-9);  // (the closest point's rounding)
        Vec3 lo = p, hi = p;
        for (const VertexStar* s : {&moving, &staying})
            for (const auto& f : s->boundary_link) {
                if (f.interface != I || (s == &staying && f.has(a))) continue;
                const bool vanishes = f.has(s == &moving ? b : a);  // with the shell
                const Vec3 &e0 = mesh.position(f.edge[0]), &e1 = mesh.position(f.edge[1]);
                for (const bool after : {false, true}) {
                    if (after && vanishes) continue;
                    const Vec3& q = after ? p : mesh.position(s->v);
                    const PatchFacet& added = patch.emplace_back(PatchFacet{after, q, e0, e1,
                        q.cwiseMin(e0).cwiseMin(e1) - Vec3::Constant(pad), q.cwiseMax(e0).cwiseMax(e1) + Vec3::Constant(pad)});
                    lo = lo.cwiseMin(added.lo);
                    hi = hi.cwiseMax(added.hi);
                }
            }
        samples.clear();
        mls.samples_in_box({I[0], I[1]}, lo, hi, samples);
        for (const Vec3& x : samples) {
            // Is x within the limit of the patch before, or after?
            auto near = [&](bool after) {
                for (const PatchFacet& f : patch) {
                    if (f.after != after || (x.array() < f.lo.array()).any() || (x.array() > f.hi.array()).any()) continue;
                    if ((closest_on_triangle(x, f.q, f.e0, f.e1) - x).squaredNorm() <= limit2) return true;
                }
                return false;
            };
            if (!near(true) && near(false)) return false;
        }
    }
    return true;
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
