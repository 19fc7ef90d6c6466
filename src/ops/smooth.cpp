#include "ops/smooth.hpp"

#include "geometry/feature_curves.hpp"
#include "geometry/mls.hpp"
#include "geometry/tet_shape.hpp"
#include "ops/deviation.hpp"

#include <mavr/predicates.hpp>

#include <algorithm>
#include <array>
#include <optional>

namespace mavr::ops {

namespace {

// Worst quality of the ball of v with v at p; -1 if a tet inverts (exact).
double ball_quality(const TetMesh& mesh, const VertexStar& star, const Vec3& p) {
    double q = 1.0;
    for (TetId t : star.ball) {
        if (mesh.is_dummy(t)) continue;
        std::array<Vec3, 4> c = mesh.corners(t);
        c[mesh.local_index(t, star.v)] = p;
        if (orient3d(c[0], c[1], c[2], c[3]) <= 0) return -1.0;
        if (mesh.label(t) > 0) q = std::min(q, min_sin_dihedral(c));
    }
    return q;
}

// The FeatureCurves key of a feature vertex's curve: a tagged polyline's
// vertices go onto that input polyline, the others onto their junction's.
std::vector<Label> curve_key(const VertexStar& star) {
    for (const auto& n : star.neighbors)
        if (VertexStar::is_feature_edge(n) && n.tag != 0) return EdgeTags::curve_key(n.tag);
    return star.labels;
}

}  // namespace

// Area-weighted normal of the boundary facets of v, oriented from the lower
// label of S(v) to the higher one.
Vec3 interface_normal(const TetMesh& mesh, const VertexStar& star) {
    Vec3 n = Vec3::Zero();
    for_each_lower_facet_normal(mesh, star, [&](const Vec3& m) { n += m; });
    const double len = n.norm();
    return len > 0 ? Vec3(n / len) : Vec3::Zero();
}

std::optional<Vec3> project_on_model(const OpContext& ctx, const VertexStar& star, const Vec3& p,
                                     const std::optional<Vec3>& facing) {
    switch (ctx.kind(star.v)) {
        case VertexKind::Surface:
            if (!ctx.mls || star.labels.size() != 2) return std::nullopt;
            return ctx.mls->project(p, InterfaceKey{star.labels[0], star.labels[1]},
                                    facing ? *facing : interface_normal(ctx.mesh, star));
        case VertexKind::Feature:
            if (!ctx.curves) return std::nullopt;
            return ctx.curves->project(curve_key(star), p);
        case VertexKind::Corner:
        case VertexKind::Volume: break;
    }
    return std::nullopt;
}

Vec3 project_on_interface(const OpContext& ctx, const VertexStar& star, const Vec3& p,
                          const std::optional<Vec3>& facing) {
    if (ctx.kind(star.v) != VertexKind::Surface) return p;
    return project_on_model(ctx, star, p, facing).value_or(p);
}

namespace {

// Feature vertices: the midpoint of their two curve neighbours, on the
// input curve; or the input curve's sharp turn nearer to them than to either
// neighbour (FeatureCurves::find_tips says why), the move checked as any
// other. A vertex already on its tip with its ball under the quality bound
// takes the midpoint instead, as before: held on the tip, no move could lift
// its tets (ircad_tets_labled 1x: 11.5 -> 7.7 degrees).
std::optional<Vec3> feature_target(const OpContext& ctx, const VertexStar& star) {
    std::array<Vec3, 2> ends;
    int count = 0;
    for (const auto& n : star.neighbors)
        if (VertexStar::is_feature_edge(n) && !ctx.mesh.is_dummy(n.w)) {
            if (count == 2) return std::nullopt;
            ends[count++] = ctx.mesh.position(n.w);
        }
    if (count != 2) return std::nullopt;
    const Vec3& x = ctx.mesh.position(star.v);
    if (ctx.curves) {
        const double reach = std::max((ends[0] - x).norm(), (ends[1] - x).norm());
        if (const auto tip = ctx.curves->tip_between(curve_key(star), x, ends[0], ends[1], reach))
            if ((*tip - x).norm() > 1e-6 * reach || ball_quality(ctx.mesh, star, *tip) >= ctx.quality.acceptable) return *tip;
    }
    const Vec3 mid = 0.5 * (ends[0] + ends[1]);
    return project_on_model(ctx, star, mid).value_or(mid);
}

// Where the neighbours `keep` selects would put v: half their centroid
// (Laplacian), half the mean of the points each neighbour q would put v at to
// make their edge as long as the field asks, relative to the others:
// q + s l(v, q) (v - q) / |v - q|, s scaling the targets to the mean length
// of these edges. The Laplacian alone pulls a vertex towards its farther
// (coarser) neighbours, so with a varying size the fine side's edges come out
// long; the second half follows the field's variation (and evens out the
// lengths around v), not its level, which the splits and collapses set (with
// the absolute target lengths, coarsening quadDomainCube to 8 voxels kept
// 5360 tets instead of 932, and a session 4, 2, 1 on hand.mesh ended 4.5
// times farther from the input). Measured on volume vertices (before they
// moved to the ODT point below), within [4/5, 4/3] of the local target with
// half and half against the Laplacian alone: hand graded
// (l_V = 8 l_B, gradation 1.5) 82.5 -> 84.6%, uniform hand 1x 88.2 -> 89.0%,
// cgal_sphere 89.1 -> 90.4%, tinyBoxt 89.8 -> 90.9%, the minimum dihedral
// angle unchanged; all the way to the length points, a point more, but
// hand's minimum fell from 30.0 to 25.9. nullopt with fewer than
// `min_neighbors` of them.
template <class Keep>
std::optional<Vec3> balanced_neighbour_point(const OpContext& ctx, const VertexStar& star, Keep keep, int min_neighbors) {
    constexpr double kLengthWeight = 0.5;
    const Vec3& x = ctx.mesh.position(star.v);
    Vec3 centroid = Vec3::Zero();
    double length_sum = 0, target_sum = 0;
    int count = 0;
    for (const auto& n : star.neighbors) {
        if (ctx.mesh.is_dummy(n.w) || !keep(n)) continue;
        const Vec3& q = ctx.mesh.position(n.w);
        centroid += q;
        length_sum += (x - q).norm();
        target_sum += ctx.target_at(x, q);
        ++count;
    }
    if (count == 0 || count < min_neighbors) return std::nullopt;
    centroid /= count;
    if (!(target_sum > 0) || !(length_sum > 0)) return centroid;
    const double scale = length_sum / target_sum;
    Vec3 length_points = Vec3::Zero();
    for (const auto& n : star.neighbors) {
        if (ctx.mesh.is_dummy(n.w) || !keep(n)) continue;
        const Vec3& q = ctx.mesh.position(n.w);
        const Vec3 d = x - q;
        const double len = d.norm();
        length_points += len > 0 ? Vec3(q + scale * ctx.target_at(x, q) / len * d) : x;
    }
    return (1 - kLengthWeight) * centroid + kLengthWeight * length_points / count;
}

// Surface vertices: the balanced point of their interface neighbours, moved
// in the tangent plane only, then projected on the MLS surface.
std::optional<Vec3> surface_target(const OpContext& ctx, const VertexStar& star) {
    auto on_interface = [&](const VertexStar::Neighbor& n) {
        return VertexStar::is_boundary_edge(n) && n.label_mask == star.full_mask();
    };
    const std::optional<Vec3> balanced = balanced_neighbour_point(ctx, star, on_interface, 3);
    if (!balanced) return std::nullopt;
    const Vec3& x = ctx.mesh.position(star.v);
    const Vec3 d = *balanced - x;
    const Vec3 n = interface_normal(ctx.mesh, star);
    return project_on_interface(ctx, star, x + d - d.dot(n) * n, n);
}

// Volume vertices: the optimal Delaunay triangulation point (Chen and Xu,
// "Optimal Delaunay triangulations", 2004; Alliez, Cohen-Steiner, Yvinec and
// Desbrun, "Variational tetrahedral meshing", 2005, section 4): the mean of
// the circumcentres of the ball's tets weighted by their volume and by the
// density 1 / h^3 of the target at their centroid, the point that minimises
// the interpolation error of the ball for that density. It evens out the tets'
// sizes, not only the vertex's edges (the balanced point of its neighbours,
// kept for a ball with a flat tet). Against the balanced point, on the 31
// runs of the main benchmark: edges within [4/5, 4/3] l 80.6 -> 82.2% on
// average, 90% or more on 13 runs instead of 7 (t16 1x 87.4 -> 90.1%,
// cgal_sphere 2x 86.7 -> 91.0%), minimum dihedral angles up where they were
// lowest (cgal_elephant 2x 22.4 -> 29.7 degrees, the ring 0.5x 23.6 -> 28.7),
// the same time; interface distances vary both ways (geometric mean +5%,
// octopus-low 1.4 times farther but within the bound at 1x and 2x).
// Interior vertices alone (ODT only where no neighbour is on an interface):
// 8 runs at 90%.
std::optional<Vec3> odt_point(const OpContext& ctx, const VertexStar& star) {
    const TetMesh& mesh = ctx.mesh;
    Vec3 sum = Vec3::Zero();
    double weights = 0;
    for (TetId t : star.ball) {
        if (mesh.is_dummy(t)) return std::nullopt;
        const auto c = mesh.corners(t);
        const std::optional<Vec3> center = circumcenter(c[0], c[1], c[2], c[3]);
        if (!center) return std::nullopt;
        const double h = ctx.size_at((c[0] + c[1] + c[2] + c[3]) / 4.0);
        const double w = std::abs((c[1] - c[0]).dot((c[2] - c[0]).cross(c[3] - c[0]))) / (h * h * h);
        sum += w * *center;
        weights += w;
    }
    if (!(weights > 0)) return std::nullopt;
    return Vec3(sum / weights);
}

std::optional<Vec3> volume_target(const OpContext& ctx, const VertexStar& star) {
    if (std::optional<Vec3> odt = odt_point(ctx, star)) return odt;
    return balanced_neighbour_point(ctx, star, [](const VertexStar::Neighbor&) { return true; }, 1);
}

// The move bound (in local targets) that holds star.v near its facets, when
// one does: `deviation` set, a surface vertex, a sharp boundary around it
// (feature vertices slide along their input curve, whose sharp turns are
// corners that never move: the bound held their moves and cost quality next
// to creases, t16 graded l_V = 8 l_B 29.6 -> 20.9 degrees).
std::optional<double> sharp_hold(const OpContext& ctx, const VertexStar& star, std::optional<double> deviation) {
    if (!deviation || ctx.kind(star.v) != VertexKind::Surface || !sharp_fan(ctx.mesh, star)) return std::nullopt;
    return deviation;
}

// Whether star.v, moved from x to p, may go there under `hold` (sharp_hold):
// x stays that near its facets at p.
bool within_hold(const OpContext& ctx, const VertexStar& star, const Vec3& x, const Vec3& p, std::optional<double> hold) {
    return !hold || near_moved_fan(ctx.mesh, star, p, VertexId{}, x, *hold * ctx.size_at(p));
}

// The checked move with its back-off: accepted when the ball's minimum
// quality ends at least at `bound` (none: never) or above where it was, and
// with a `deviation` (in local targets), where the boundary around the vertex
// is sharp, when the old position stays that near the vertex's boundary
// facets (ops/deviation.hpp).
bool move_within(OpContext& ctx, const VertexStar& star, const Vec3& target, std::optional<double> bound,
                 std::optional<double> deviation = std::nullopt) {
    const Vec3 x = ctx.mesh.position(star.v);
    const std::optional<double> hold = sharp_hold(ctx, star, deviation);
    // Without a bound (MoveAcceptance::Improving: sliver removal) a move must
    // raise the ball's minimum by the flips' gain: with any rise accepted, a
    // tet that no operation fixes was moved by a hair in every round, each
    // move making its neighbours dirty again (ircad_tets_labled at 2x: 53
    // rounds, 4979 moves, 2.1 of its 2.7 s).
    const double gain = bound ? 0.0 : ctx.quality.flip_gain;
    std::optional<double> old_quality;  // computed only when the bound does not decide
    double lambda = 1.0;
    for (int attempt = 0; attempt < 3; ++attempt, lambda *= 0.5) {
        const Vec3 p = x + lambda * (target - x);
        if (!within_hold(ctx, star, x, p, hold)) continue;
        const double q = ball_quality(ctx.mesh, star, p);
        if (q < 0) continue;
        const bool acceptable = bound && q >= *bound;
        if (!acceptable && !old_quality) old_quality = ball_quality(ctx.mesh, star, x);
        if (acceptable || q > *old_quality + gain) {
            ctx.mesh.set_position(star.v, p);
            return true;
        }
    }
    return false;
}

/// Off its model by more than this times the local target, a boundary vertex
/// moves under QualityBounds::restoring (when set).
constexpr double kOffModel = 0.1;

bool off_model(const OpContext& ctx, const VertexStar& star) {
    const Vec3& x = ctx.mesh.position(star.v);
    const std::optional<Vec3> on = project_on_model(ctx, star, x);
    return on && (*on - x).norm() > kOffModel * ctx.size_at(x);
}

}  // namespace

bool try_move(OpContext& ctx, const VertexStar& star, const Vec3& target, MoveAcceptance acceptance,
              MoveDeviation deviation) {
    return move_within(ctx, star, target,
                       acceptance == MoveAcceptance::Acceptable ? std::optional(ctx.quality.acceptable) : std::nullopt,
                       deviation == MoveDeviation::Bounded ? ctx.deviation.move : std::nullopt);
}

SmoothResult smooth_vertex(OpContext& ctx, VertexId v, VertexStar& star, MoveAcceptance acceptance) {
    const VertexKind kind = ctx.kind(v);
    if (kind == VertexKind::Corner || ctx.mesh.is_dummy(v)) return SmoothResult::Frozen;
    build_star(ctx.mesh, v, star, ctx.tags);
    for (TetId t : star.ball)
        if (!ctx.editable(t)) return SmoothResult::NotEditable;
    std::optional<Vec3> target;
    switch (kind) {
        case VertexKind::Feature: target = feature_target(ctx, star); break;
        case VertexKind::Surface: target = surface_target(ctx, star); break;
        case VertexKind::Volume: target = volume_target(ctx, star); break;
        case VertexKind::Corner: break;
    }
    if (!target) return SmoothResult::NoTarget;
    std::optional<double> bound;
    if (acceptance == MoveAcceptance::Acceptable)
        bound = ctx.quality.restoring && kind != VertexKind::Volume && off_model(ctx, star) ? *ctx.quality.restoring
                                                                                            : ctx.quality.acceptable;
    return move_within(ctx, star, *target, bound, ctx.deviation.move) ? SmoothResult::Moved : SmoothResult::Rejected;
}

bool optimize_vertex(OpContext& ctx, const VertexStar& star) {
    TetMesh& mesh = ctx.mesh;
    const VertexId v = star.v;
    const VertexKind kind = ctx.kind(v);
    if ((kind != VertexKind::Volume && kind != VertexKind::Surface) || mesh.is_dummy(v)) return false;
    if (kind == VertexKind::Surface && star.labels.size() != 2) return false;
    const Vec3 x = mesh.position(v);
    // The material tets of the ball with v's local index, their qualities and
    // the mean edge length of the ball.
    struct Entry { std::array<Vec3, 4> c; int i; double q; };
    std::vector<Entry> tets;
    double worst = 1.0, edge_sum = 0;
    int edges = 0;
    for (TetId t : star.ball) {
        if (mesh.label(t) <= 0) continue;
        Entry e{mesh.corners(t), mesh.local_index(t, v), 0.0};
        e.q = min_sin_dihedral(e.c);
        worst = std::min(worst, e.q);
        for (int k = 0; k < 4; ++k)
            if (k != e.i) {
                edge_sum += (e.c[k] - x).norm();
                ++edges;
            }
        tets.push_back(e);
    }
    if (tets.empty() || edges == 0) return false;
    const double mean_edge = edge_sum / edges;
    // Direction: the sum of the unit gradients of the active tets (within
    // 0.01 of the worst), by central differences.
    const double h = 1e-4 * mean_edge;
    Vec3 direction = Vec3::Zero();
    for (auto& e : tets) {
        if (e.q > worst + 0.01) continue;
        Vec3 g;
        for (int a = 0; a < 3; ++a) {
            auto c = e.c;
            c[e.i][a] = x[a] + h;
            const double up = min_sin_dihedral(c);
            c[e.i][a] = x[a] - h;
            g[a] = (up - min_sin_dihedral(c)) / (2 * h);
        }
        if (const double n = g.norm(); n > 0) direction += g / n;
    }
    std::optional<Vec3> normal;
    if (kind == VertexKind::Surface) {
        normal = interface_normal(mesh, star);
        direction -= direction.dot(*normal) * *normal;
    }
    if (!(direction.norm() > 1e-12)) return false;
    direction.normalize();
    // Held near its facets where the boundary is sharp, as the smoothing's
    // moves are (DeviationBounds::move): without, sliver removal's gradient
    // moves took the tip of one of octopus-low's tentacles 0.8 targets in.
    const std::optional<double> hold = sharp_hold(ctx, star, ctx.deviation.move);
    for (double step : {0.2, 0.1, 0.05, 0.02}) {
        Vec3 target = x + step * mean_edge * direction;
        if (kind == VertexKind::Surface) target = project_on_interface(ctx, star, target, normal);
        if (!within_hold(ctx, star, x, target, hold)) continue;
        const double q = ball_quality(mesh, star, target);
        if (q > worst + ctx.quality.flip_gain) {
            mesh.set_position(v, target);
            return true;
        }
    }
    return false;
}

}  // namespace mavr::ops
