#include "ops/split.hpp"

#include "ops/cavity.hpp"
#include "ops/insert_point.hpp"

#include "geometry/feature_curves.hpp"
#include "geometry/mls.hpp"
#include "geometry/tet_shape.hpp"

#include <mavr/predicates.hpp>

#include <algorithm>
#include <array>
#include <optional>
#include <span>

namespace mavr::ops {

namespace {

/// sin(5 degrees): the quality a far projected split may always go down to.
/// The part of the way Split.FarProjectionMakesPartOfTheWay keeps makes a
/// tet of 6 degrees that the smoothing lifts (a curve's sharp turn, nearer,
/// 9 degrees); the flattening projections of the 2x2x2-voxel images made
/// 0.5-1 degree.
constexpr double kProjectionFloor = 0.087155742747658166;
/// How far from the midpoint, in edge lengths, a projection must stay
/// clear of kProjectionFloor (nearer, the smoothing lifts what it makes):
/// against the floor everywhere, 14 of the 31 benchmark runs changed and
/// cgal_elephant 0.5x went over its fidelity bound (5.08 -> 5.67e-4).
constexpr double kFarProjection = 0.25;

// Twice the area-weighted normal of the edge's facets between the labels lo
// and hi, oriented from lo to hi (the MLS model's orientation): the facets
// of lo's tets of the shell through a and b whose other side is hi.
Vec3 edge_interface_normal(const TetMesh& mesh, std::span<const TetId> shell, VertexId a, VertexId b, Label lo) {
    Vec3 n = Vec3::Zero();
    for (TetId t : shell) {
        if (mesh.label(t) != lo) continue;
        const int ia = mesh.local_index(t, a), ib = mesh.local_index(t, b);
        for (int i = 0; i < 4; ++i) {
            if (i == ia || i == ib || mesh.label(mesh.neighbor(t, i)) == lo) continue;
            n += face_normal(mesh, t, i);
        }
    }
    return n;
}

}  // namespace

SplitFailure split_edge(OpContext& ctx, VertexId a, VertexId b, TetId start, const SplitOptions& options,
                        VertexId* created) {
    TetMesh& mesh = ctx.mesh;
    if (mesh.is_dummy(a) || mesh.is_dummy(b)) return SplitFailure::DummyEdge;
    std::vector<TetId> shell;
    mesh.edge_shell(a, b, start, shell);
    Label first = mesh.label(shell[0]);
    bool boundary = false, material = false;
    for (TetId t : shell) {
        if (!ctx.editable(t)) return SplitFailure::NotEditable;
        boundary = boundary || mesh.label(t) != first;
        material = material || ctx.is_material(t);
    }
    if (options.require_material && !material)
        return SplitFailure::NotMaterial;
    if (boundary && options.protect_boundaries) return SplitFailure::ProtectedBoundary;

    const Vec3 m = 0.5 * (mesh.position(a) + mesh.position(b));
    // A boundary edge's new vertex goes onto the input's interface (MLS) or
    // 1-junction curve, so that refining recovers the input's detail (section
    // 3.5); the midpoint when that position would invert a tet.
    std::optional<Vec3> projected;
    const std::int32_t tag = ctx.tags ? ctx.tags->get(a, b) : 0;
    // A curve edge's new vertex goes onto a sharp turn of the input curve
    // nearer to the midpoint than to either end (FeatureCurves::find_tips says why).
    auto onto_curve = [&](const std::vector<Label>& key) {
        const std::array<Vec3, 2> ends{mesh.position(a), mesh.position(b)};
        if (const auto tip = ctx.curves->tip_between(key, m, ends[0], ends[1], 0.5 * (ends[1] - ends[0]).norm())) return tip;
        return ctx.curves->project(key, m);
    };
    if (tag != 0 && options.project && ctx.curves) {  // a user polyline: onto its curve (issue 5)
        projected = onto_curve(EdgeTags::curve_key(tag));
    } else if (boundary && options.project) {
        std::vector<Label> labels;
        for (TetId t : shell) labels.push_back(mesh.label(t));
        std::sort(labels.begin(), labels.end());
        labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
        if (labels.size() == 2 && ctx.mls)
            projected = ctx.mls->project(m, InterfaceKey{labels[0], labels[1]},
                                         edge_interface_normal(mesh, shell, a, b, labels[0]));
        else if (labels.size() >= 3 && ctx.curves) projected = onto_curve(labels);
    }
    // Each tet (.. a .. b ..) becomes (.. m .. b ..) and (.. a .. m ..): the
    // vertex order is kept, so the orientation is, up to rounding: checked.
    CavityPlan& plan = ctx.plan;
    const VertexId mv = mesh.add_vertex(projected ? *projected : m);  // removed on failure
    auto plan_at = [&](const Vec3& p) {
        mesh.set_position(mv, p);
        const std::array<VertexId, 2> lower_then_upper{b, a};  // (.. m .. b ..) first, as the shell's order
        return plan_subdivision(mesh, shell, lower_then_upper, mv, plan);
    };
    // The worst new material tet of the planned subdivision.
    auto planned_quality = [&] {
        double worst = 1.0;
        for (const NewTet& t : plan.new_tets)
            if (t.label > 0) {
                const std::array<Vec3, 4> c{mesh.position(t.v[0]), mesh.position(t.v[1]), mesh.position(t.v[2]),
                                            mesh.position(t.v[3])};
                worst = std::min(worst, min_sin_dihedral(c));
            }
        return worst;
    };
    // A far projected position must not flatten the tets around the edge:
    // moved more than kFarProjection of the edge's length from the midpoint,
    // no new tet under kProjectionFloor (5 degrees) and under half the worst
    // tet it replaces. A projection that far squashes the tets around the edge
    // (a 2x2x2-voxel image refined to an eighth of its voxels: PSS surfaces
    // rounding the image box's corners by several target lengths, the
    // projections moving split vertices by the edge's length, tets of 0.0
    // degrees after the first split pass); a nearer one (the interface a
    // little off the edge, a curve's sharp turn) is left to the smoothing,
    // which lifts its tets.
    const double far = kFarProjection * (mesh.position(a) - mesh.position(b)).norm();
    std::optional<double> floor;  // found when a far position is first tried (the shell's tets are as they were)
    auto good_enough = [&](const Vec3& p) {
        if ((p - m).norm() <= far) return true;
        if (!floor) floor = std::min(kProjectionFloor, 0.5 * worst_material_quality(mesh, shell));
        return planned_quality() >= *floor;
    };
    // The projected position, else the first of the points 1/2 and 1/4 of the
    // way there from the midpoint that keeps every tet positive and passes
    // the bound above, else the midpoint: a far projection (a coarse step of
    // a session seen from the original's interface) still makes part of the
    // way, and the smoothing goes on from there.
    auto plan_towards = [&](const Vec3& p) {
        for (double t : {1.0, 0.5, 0.25})
            if (const Vec3 x = m + t * (p - m); plan_at(x) && good_enough(x)) return true;
        return false;
    };
    if (!(projected && plan_towards(*projected)) && !plan_at(m)) {
        mesh.remove_vertex(mv);
        return SplitFailure::InvertedTet;
    }
    apply_cavity(mesh, plan);
    if (tag != 0) ctx.tags->split(a, b, mv);
    build_star(mesh, mv, ctx.scratch[0], ctx.tags);
    ctx.set_kind(mv, classify(mesh, ctx.scratch[0]));
    if (created) *created = mv;
    return SplitFailure::None;
}

}  // namespace mavr::ops
