// What every local operation needs besides the mesh: the vertex kinds of the
// feature complex, the local target edge length, which tets may change, and
// the geometric models vertices are projected on.
#pragma once

#include "ops/cavity.hpp"
#include "ops/deviation.hpp"
#include "remesh/feature_complex.hpp"

#include <mavr/tet_mesh.hpp>

#include <functional>
#include <optional>
#include <vector>

namespace mavr {
class MlsModel;
class FeatureCurves;
}

namespace mavr::ops {

/// Quality thresholds of the operations, as sines of dihedral angles.
struct QualityBounds {
    /// A collapse or smoothing move that lowers the local minimum quality is
    /// still accepted while the result stays above this; the driver sets it
    /// to sin(--min-angle) (default 25 degrees).
    double acceptable = 0.342;
    /// A flip, and a move that must improve (MoveAcceptance::Improving), must
    /// raise the local minimum by at least this much.
    double flip_gain = 1e-3;
    /// Sessions: the bound of a smoothing move that puts a boundary vertex
    /// found off its model back onto it (smooth.hpp); none: the acceptable
    /// bound, as for every move. The driver sets sin(10 degrees) for a step
    /// from a previous output: its coarse interfaces' chords leave split
    /// vertices off the original's surface, and at the acceptable bound many
    /// never get back (t16, session 4, 2, 1: 18 vertices of its small inner
    /// interfaces 0.01-0.034 off, Hausdorff 1.31e-2 against the direct run's
    /// 1.10e-2; with it 1.12e-2, the minimum dihedral angle still 30.0). Not
    /// for runs from the input, whose vertices start on it: there only the
    /// PSS model of a voxel staircase is away from them, and the lower bound
    /// cost quality (cleaver_spheres_argmax at 2 voxels 25.8 -> 24.1 degrees).
    std::optional<double> restoring;
};

/// How far the position a boundary vertex leaves may end from the interface
/// facets around where it goes, in local targets (ops/deviation.hpp).
/// Benchmark at df5c28d against 3548f7b (bench/RESULTS.md), meshcheck's
/// interface Hausdorff distance: octopus-low 1x / 2x 5.4e-2 / 8.9e-2 ->
/// 1.4e-2 / 2.3e-2 (the bounds 2.0e-2 / 4.0e-2), cgal_elephant 1x /
/// 2x 1.30e-3 / 3.0e-3 -> 8.3e-4 / 2.0e-3 (1.09e-3 / 2.18e-3), the argmax
/// image at 2 voxels 2.09e-2 -> 1.95e-2 (2.06e-2); cost: cgal_elephant 2x's
/// minimum dihedral 27.0 -> 22.4 degrees, hand 2x's edges in [4/5, 4/3] l
/// 90.5 -> 89.9%. The driver turns `collapse` and `move` off in a session
/// step (--reference): its mesh is a previous output, whose shape is not the
/// detail to keep (the original's model gives that back); with them hand's
/// 4, 2, 1 session ended at 6.2e-3, without at 5.9e-3 (meshcheck's floor
/// 5.9e-3), t16's at 1.12e-2 / 1.08e-2.
struct DeviationBounds {
    /// A collapse: the vanishing vertex (both, for a midpoint) against the
    /// facets around the surviving one; none: no bound. Alone (no move
    /// bound): octopus-low 1x 2.3e-2; 0.4: 5.5e-2 (the tentacle tip still
    /// goes); 0.15: fewer edges in range (cgal_elephant 2x 70.9 -> 62.0%).
    std::optional<double> collapse = 0.25;
    /// A collapse against the input's interfaces (keeps_input_near): the
    /// MLS samples of the input within this of the interface around the
    /// collapse stay within it; none: no such test. Not on voxel staircases
    /// (their samples are the steps). Kept in session steps, unlike
    /// `collapse`: the samples are the original's, and only those the
    /// previous output's interface already passes near are held, so a
    /// coarse step's chords are free to go while a detail a finer step got
    /// back is not cut again (sessions 4, 2, 1, last step's interface
    /// distance: cleaver_spheres 2.95e-2 -> 2.19e-2, hand 6.06e-3 -> 5.93e-3,
    /// t16 1.07e-2 -> 1.14e-2, cgal_sphere unchanged; the direct runs 1.78e-2,
    /// 6.23e-3, 1.14e-2).
    /// The 31 runs of the main benchmark, each twice (targets x1, x1.003),
    /// against `collapse` alone: runs within the bound L/2/diag 22 /
    /// 23 -> 24 / 24, the interface distances' geometric mean -4.3 / -3.4%
    /// (cgal_elephant 1x 1.15e-3 -> 8.6e-4, octopus-low 2x 4.66e-2 ->
    /// 2.97e-2, hand 2x 1.34e-2 -> 1.12e-2), runs with 90% of their edges in
    /// [4/5, 4/3] l 18 / 18 -> 15 / 16 (cgal_elephant 1x 0.904 -> 0.888,
    /// selfintersecting_ring 1x 0.901 -> 0.897, octopus-low 0.5x 0.905 ->
    /// 0.894: details kept cost short edges). 0.35: 15 / 18 runs at 90%, 23
    /// / 21 within the bound; with `collapse` at 0.4 or off, the same as
    /// with it at 0.25 within the runs' noise (16 / 16 at 90%, 24 / 24).
    std::optional<double> collapse_input = 0.25;
    /// A smoothing move of a surface vertex where the boundary is sharp
    /// (ops::sharp_fan; feature vertices slide along their curve): the
    /// vertex's old position against its facets at the new one (the back-off
    /// stops a move at the bound). Everywhere, not only where sharp: t16 1x
    /// 29.4 -> 27.9 degrees, hand 2x 89.9 -> 89.1% of edges in range,
    /// octopus-low 2x 2.3e-2 -> 2.6e-2. None on a voxel staircase (its
    /// vertices are half a voxel off the PSS surface the smoothing takes them
    /// to); never for the interface fit's moves towards the input
    /// (MoveDeviation::Free). 0.15: octopus-low 1x 2.3e-2.
    std::optional<double> move = 0.1;
};

/// Test 2 of a collapse (section 4.3): no new edge longer than these, in
/// local targets, by the kinds of the edge's ends (collapse.cpp,
/// test2_limit). The paper's 4/3 is the split threshold: a collapse whose new
/// edges come out just over it is refused although the smoothing that
/// follows shortens them (or the next split pass halves them), and the short
/// edge stays.
struct CollapseLengthLimits {
    /// A volume vertex moves or stays. hand.mesh with 4/3: 15% of the edges
    /// under 4/5 l, 1% over 4/3 l; with 1.4 at 1x / 2x, edges within [4/5,
    /// 4/3] l: hand 83.4 / 81.4 -> 88.0 / 86.7%, t16 81.8 / 77.6 -> 85.9 /
    /// 84.3%. 1.45 and 1.5 gave 1-2 points more but a 24.2 degree tet on
    /// cleaver_spheres_argmax at 2 voxels.
    double volume = 1.4;
    /// Two surface vertices of one interface (a similarity collapse on it).
    /// In a near-regular interface of edges l, a short edge s collapses only
    /// if l + s/2 stays under the limit: with 4/3, edges in [2/3, 4/5) l never
    /// do, and the interfaces kept 15-19% of their edges under 4/5 l (their
    /// mean 0.94 l). 1.5 admits them, and the tangential smoothing evens the
    /// ring out afterwards (boundary edges over 4/3 l: 0.2-0.7% with either).
    /// The 31 runs of the main benchmark, each twice (targets x1 and x1.003:
    /// the runs are chaotic), against 4/3: runs with 90% of their edges in
    /// range 12 / 13 -> 18 / 18, the mean fraction 82.3 -> 83.8%, runs under
    /// 25 degrees 6 / 5 -> 5 / 3, the interface distances' geometric mean
    /// +5.4 / +0.8% (the two samples of 4/3 differ by 4.7%), runs within the
    /// issue's bound L/2/diag 24 / 24 -> 22 / 23 (runs near the bound moving
    /// both ways). 1.4: 15 / 15 runs at 90%. Not kept: admitting the long
    /// chords only where their midpoints stay within 0.05 l of the MLS
    /// surface (15 / 16 runs at 90%, the same distances). Session steps use
    /// the paper's 4/3 (the driver sets it: no deviation bound holds their
    /// interfaces).
    double surface = 1.5;
    /// Next to feature curves and corners: the paper's 4/3 (a free user curve
    /// on cgal_sphere kept a 7-degree tet between three of its chain
    /// vertices with more).
    double feature = 4.0 / 3.0;
};

struct OpContext {
    TetMesh& mesh;
    std::vector<VertexKind>& kinds;
    /// Target edge length at a point (the sizing field); read it through
    /// size_at().
    std::function<double(const Vec3&)> target;
    /// The target when it is the same everywhere (a uniform run): size_at()
    /// then skips the call through `target` (the collapses' length tests make
    /// hundreds of thousands of them).
    std::optional<double> uniform_target;
    /// Tets that may be changed (labels selected by --labels); all when empty.
    std::function<bool(Label)> editable_label;
    const MlsModel* mls = nullptr;
    const FeatureCurves* curves = nullptr;
    QualityBounds quality;
    DeviationBounds deviation;
    CollapseLengthLimits length_limits;
    /// Tagged user feature edges (issue 5, Table 2); null when there are none.
    /// Split and collapse keep it up to date.
    EdgeTags* tags = nullptr;
    /// Scratch stars reused by the operations (their buffers grow once).
    VertexStar scratch[2];
    /// The cavity plan reused by the operations.
    CavityPlan plan;
    /// Scratch of the fidelity tests (input samples near an operation).
    std::vector<Vec3> sample_scratch;
    std::vector<PatchFacet> patch_scratch;

    VertexKind kind(VertexId v) const { return kinds[v.index()]; }
    void set_kind(VertexId v, VertexKind k) {
        if (kinds.size() <= v.index()) kinds.resize(v.index() + 1, VertexKind::Corner);
        kinds[v.index()] = k;
    }
    bool editable(TetId t) const { return !editable_label || editable_label(mesh.label(t)); }
    /// Material tets (label > 0) are the ones whose shape and size matter; the
    /// imaginary (0) and dummy (< 0) tets only have to stay valid.
    bool is_material(TetId t) const { return mesh.label(t) > 0; }
    double size_at(const Vec3& p) const { return uniform_target ? *uniform_target : target(p); }
    double target_at(const Vec3& a, const Vec3& b) const { return size_at(0.5 * (a + b)); }
    /// Is ab longer than `factor` local targets?
    bool longer_than(const Vec3& a, const Vec3& b, double factor) const { return (a - b).norm() > factor * target_at(a, b); }
    /// The paper's thresholds: split above 4/3 l, collapse below 4/5 l.
    bool too_long(const Vec3& a, const Vec3& b) const { return longer_than(a, b, 4.0 / 3.0); }
    bool too_short(const Vec3& a, const Vec3& b) const { return (a - b).norm() < 4.0 / 5.0 * target_at(a, b); }
};

}  // namespace mavr::ops
