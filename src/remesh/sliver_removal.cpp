#include "remesh/sliver_removal.hpp"

#include "geometry/tet_shape.hpp"
#include "ops/boundary_flip.hpp"
#include "ops/collapse.hpp"
#include "ops/flip.hpp"
#include "ops/smooth.hpp"
#include "ops/split.hpp"

#include <mavr/predicates.hpp>
#include <mavr/quality.hpp>

#include <algorithm>
#include <numeric>
#include <optional>

namespace mavr {

namespace {

using ops::OpContext;

double min_angle_of(const TetMesh& mesh, TetId t) {
    const auto c = mesh.corners(t);
    return min_dihedral_degrees(c[0], c[1], c[2], c[3]);
}

// Edges of t ordered by decreasing dihedral angle: the large angles of a
// sliver sit on the edges whose removal flattens it away.
std::array<int, 6> edges_by_angle(const TetMesh& mesh, TetId t) {
    const auto c = mesh.corners(t);
    const auto angles = dihedral_angles(c[0], c[1], c[2], c[3]);
    std::array<int, 6> order;
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return angles[x] > angles[y]; });
    return order;
}

bool try_flips(OpContext& ctx, TetId t, const SliverOptions& options) {
    TetMesh& mesh = ctx.mesh;
    const auto order = edges_by_angle(mesh, t);  // failed removals leave t as it is
    for (int e : order) {
        const VertexId a = mesh.vertex(t, kTetEdge[e][0]), b = mesh.vertex(t, kTetEdge[e][1]);
        if (ops::remove_edge(ctx, a, b, t) == ops::FlipFailure::None) return true;
    }
    for (int e : order) {  // an edge of the interface: flipped there, for quality
        if (!options.boundary_flips) break;
        const VertexId a = mesh.vertex(t, kTetEdge[e][0]), b = mesh.vertex(t, kTetEdge[e][1]);
        if (ctx.kind(a) == VertexKind::Volume || ctx.kind(b) == VertexKind::Volume) continue;
        if (ops::flip_boundary_edge(ctx, a, b, t, {.quality_mode = true}) == ops::BoundaryFlipFailure::None) return true;
    }
    for (int f = 0; f < 4; ++f)
        if (ops::flip_face(ctx, t, f) == ops::FlipFailure::None) return true;
    return false;
}

// Needles and wedges: collapse the shortest edge when it is much shorter than
// the longest one and short for its target (4/5 l). Without the second test,
// a graded mesh's tets where the small boundary edges meet the long interior
// ones passed for needles: their boundary edges were collapsed without test
// 2, leaving boundary edges of 2.4 l_B and facets off the interface
// (cgal_sphere graded l_V = 8 l_B: interface distance 1.04e-2 -> 8.1e-3,
// the uniform run's 8.3e-3).
bool try_collapse(OpContext& ctx, TetId t) {
    TetMesh& mesh = ctx.mesh;
    double shortest = 1e300, longest = 0;
    int best = -1;
    for (int e = 0; e < 6; ++e) {
        const double l = (mesh.position(mesh.vertex(t, kTetEdge[e][0])) - mesh.position(mesh.vertex(t, kTetEdge[e][1]))).norm();
        longest = std::max(longest, l);
        if (l < shortest) { shortest = l; best = e; }
    }
    if (shortest * 3.0 > longest) return false;
    const VertexId a = mesh.vertex(t, kTetEdge[best][0]), b = mesh.vertex(t, kTetEdge[best][1]);
    if (!ctx.too_short(mesh.position(a), mesh.position(b))) return false;
    return ops::collapse_edge(ctx, a, b, {.check_edge_length = false, .strictly_improving = true}) ==
           ops::CollapseFailure::None;
}

// The worst quality of the shell of (a, b) split by a vertex at p (the
// stellar subdivision split_edge makes); -1 when a tet would not be positive.
double split_quality(const TetMesh& mesh, const std::vector<TetId>& shell, VertexId a, VertexId b, const Vec3& p) {
    double worst = 1.0;
    for (TetId u : shell) {
        const auto c = mesh.corners(u);
        auto lower = c, upper = c;
        lower[mesh.local_index(u, b)] = p;
        upper[mesh.local_index(u, a)] = p;
        if (orient3d(lower[0], lower[1], lower[2], lower[3]) <= 0 || orient3d(upper[0], upper[1], upper[2], upper[3]) <= 0)
            return -1.0;
        worst = std::min({worst, min_sin_dihedral(lower), min_sin_dihedral(upper)});
    }
    return worst;
}

// Caps and wedges on a long interior edge (smoothing can stretch an edge
// after the last split pass, and an interior chord between two interface
// vertices can neither collapse nor flip away): split it at its midpoint when
// that alone raises the worst tet around it, then smooth the new vertex.
bool try_split(OpContext& ctx, TetId t, VertexStar& star, std::vector<TetId>& shell) {
    TetMesh& mesh = ctx.mesh;
    int longest = -1;
    double length = 0;
    for (int e = 0; e < 6; ++e) {
        const Vec3 &p = mesh.position(mesh.vertex(t, kTetEdge[e][0])), &q = mesh.position(mesh.vertex(t, kTetEdge[e][1]));
        if (ctx.too_long(p, q) && (p - q).norm() > length) {
            length = (p - q).norm();
            longest = e;
        }
    }
    if (longest < 0) return false;
    const VertexId a = mesh.vertex(t, kTetEdge[longest][0]), b = mesh.vertex(t, kTetEdge[longest][1]);
    mesh.edge_shell(a, b, t, shell);
    double before = 1.0;
    for (TetId u : shell) {
        if (mesh.label(u) != mesh.label(t)) return false;  // interior edges only (no projection to foresee)
        before = std::min(before, min_sin_dihedral(mesh.corners(u)));
    }
    const Vec3 m = 0.5 * (mesh.position(a) + mesh.position(b));
    if (!(split_quality(mesh, shell, a, b, m) > before + ctx.quality.flip_gain)) return false;
    VertexId created;
    if (ops::split_edge(ctx, a, b, t, {}, &created) != ops::SplitFailure::None) return false;
    ops::smooth_vertex(ctx, created, star, ops::MoveAcceptance::Improving);
    return true;
}

// A feature vertex slides along its 1-junction towards either of its two
// feature neighbours, a fraction of the tet's mean edge, back on the input's
// curve, keeping only strict improvements. A tet whose four vertices lie on
// 1-junctions (where three materials meet the box of an image) has no other
// vertex to move (cleaver_spheres_argmax at 4 voxels: 24.4 -> 25.0 degrees).
// No slide leaves the edge it slides along under 4/5 l: the needle that
// made was then collapsed at the acceptable bound (the ring at 0.5x: 30.0 ->
// 28.1 degrees). The 31 runs of the main benchmark, twice (targets x1 and
// x1.003), against no slides: the lowest minimum of the smooth inputs 24.4 /
// 25.1 -> 25.0 / 25.1 degrees, cleaver_spheres 1x 28.1 / 27.6 -> 29.5 / 28.7,
// ircad_tets_labled 0.5x tets under 20 degrees 48 / 42 -> 38 / 43, the
// interface distances' geometric mean +0.9 / -0.2%, edges in range the same.
bool slide_along_curve(OpContext& ctx, const VertexStar& star, double mean_edge) {
    const TetMesh& mesh = ctx.mesh;
    const Vec3 x = mesh.position(star.v);
    for (const auto& n : star.neighbors) {
        if (!VertexStar::is_feature_edge(n) || mesh.is_dummy(n.w)) continue;
        const Vec3 d = mesh.position(n.w) - x;
        const double len = d.norm();
        if (!(len > 0)) continue;
        for (double step : {0.2, 0.1, 0.05}) {
            const Vec3 p = x + std::min(step * mean_edge, 0.5 * len) / len * d;
            const Vec3 target = ops::project_on_model(ctx, star, p).value_or(p);
            if (ctx.too_short(target, mesh.position(n.w))) continue;  // (a needle the collapses would take)
            if (ops::try_move(ctx, star, target, ops::MoveAcceptance::Improving)) return true;
        }
    }
    return false;
}

// Moves a vertex of t away from its opposite face (tangentially and back on
// the interface for surface vertices; feature vertices along their curve),
// keeping only strict improvements.
bool try_moves(OpContext& ctx, TetId t, VertexStar& star) {
    TetMesh& mesh = ctx.mesh;
    const auto c = mesh.corners(t);
    double mean_edge = 0;
    for (const auto& e : kTetEdge) mean_edge += (c[e[0]] - c[e[1]]).norm() / 6.0;
    for (int i = 0; i < 4; ++i) {
        const VertexId v = mesh.vertex(t, i);
        const VertexKind kind = ctx.kind(v);
        if (kind == VertexKind::Corner) continue;
        // (smooth_vertex leaves v's star in `star`; corners are skipped above)
        const ops::SmoothResult smoothed = ops::smooth_vertex(ctx, v, star, ops::MoveAcceptance::Improving);
        if (smoothed == ops::SmoothResult::Moved) return true;
        if (smoothed == ops::SmoothResult::NotEditable) continue;
        if (kind == VertexKind::Feature) {
            if (slide_along_curve(ctx, star, mean_edge)) return true;
            continue;
        }
        if (ops::optimize_vertex(ctx, star)) return true;
        const auto& f = kTetFace[i];
        Vec3 n = (c[f[2]] - c[f[0]]).cross(c[f[1]] - c[f[0]]).normalized();  // towards v
        std::optional<Vec3> normal;
        if (kind == VertexKind::Surface) {
            normal = ops::interface_normal(mesh, star);
            n = (n - n.dot(*normal) * *normal);
            if (n.norm() < 1e-12) continue;
            n.normalize();
        }
        for (double step : {0.2, 0.1, 0.05}) {
            Vec3 target = c[i] + step * mean_edge * n;
            if (kind == VertexKind::Surface) target = ops::project_on_interface(ctx, star, target, normal);
            if (ops::try_move(ctx, star, target, ops::MoveAcceptance::Improving)) return true;
        }
    }
    return false;
}

}  // namespace

bool split_relocated(OpContext& ctx, TetId t, VertexStar& star, std::vector<TetId>& shell) {
    TetMesh& mesh = ctx.mesh;
    for (const auto& edge : kTetEdge) {
        const VertexId a = mesh.vertex(t, edge[0]), b = mesh.vertex(t, edge[1]);
        mesh.edge_shell(a, b, t, shell);
        const bool interior = std::all_of(shell.begin(), shell.end(), [&](TetId u) {
            return mesh.label(u) == mesh.label(t) && ctx.editable(u);
        });
        if (!interior) continue;
        double before = 1.0, shortest = 1e300;
        Vec3 ring = Vec3::Zero();
        for (TetId u : shell) {
            const auto c = mesh.corners(u);
            before = std::min(before, min_sin_dihedral(c));
            for (const auto& e : kTetEdge) shortest = std::min(shortest, (c[e[0]] - c[e[1]]).norm());
            for (VertexId w : mesh.vertices(u))
                if (w != a && w != b) ring += mesh.position(w) / (2.0 * double(shell.size()));
        }
        // No needle the collapses would take back (a squashed grid at the
        // target of its short edges: split, collapsed, split again): no new
        // edge short for its target, unless the shell already has one (input
        // features smaller than the target), then none under half its shortest.
        auto no_needle = [&](const Vec3& p) {
            for (TetId u : shell)
                for (VertexId w : mesh.vertices(u)) {
                    const Vec3& q = mesh.position(w);
                    const double short_edge = 0.8 * ctx.target_at(p, q);
                    if ((p - q).norm() < (shortest < short_edge ? 0.5 * shortest : short_edge)) return false;
                }
            return true;
        };
        const Vec3 m = 0.5 * (mesh.position(a) + mesh.position(b));
        double best = before + ctx.quality.flip_gain;
        std::optional<Vec3> best_point;
        for (double w : {0.0, 0.25, 0.5}) {
            const Vec3 p = m + w * (ring - m);
            if (!no_needle(p)) continue;
            if (const double q = split_quality(mesh, shell, a, b, p); q > best) {
                best = q;
                best_point = p;
            }
        }
        if (!best_point) continue;
        VertexId created;
        if (ops::split_edge(ctx, a, b, t, {}, &created) != ops::SplitFailure::None) continue;
        build_star(mesh, created, star, ctx.tags);  // the new vertex's ball: the planned tets
        ops::try_move(ctx, star, *best_point, ops::MoveAcceptance::Improving);
        ops::smooth_vertex(ctx, created, star, ops::MoveAcceptance::Improving);
        return true;
    }
    return false;
}

SliverStats remove_slivers(OpContext& ctx, const SliverOptions& options) {
    TetMesh& mesh = ctx.mesh;
    SliverStats stats;
    VertexStar star;
    std::vector<TetId> shell;
    std::vector<VertexId> ring;
    // Rounds until none improves anything. After the first, only the tets
    // with a vertex near a change are looked at again: every operation here
    // changes tets that contain a vertex of the tet it fixed or a neighbour
    // of one (edge removal: tets on a or b; face flips: two of its vertices;
    // interface flips: the new edge's ends, neighbours of a; collapses: the
    // survivor's ball; splits: tets on a or b; moves: the moved vertex's
    // ball), so the others are as they were and fail as they did.
    constexpr int kMaxRounds = 100;
    std::vector<std::uint32_t> dirty;  // round in which a vertex was last near a change
    auto near_change = [&](TetId t, int round) {
        if (round == 1) return true;
        for (VertexId v : mesh.vertices(t))
            if (v.index() < dirty.size() && dirty[v.index()] == std::uint32_t(round - 1)) return true;
        return false;
    };
    for (int round = 1; round <= kMaxRounds; ++round) {
        std::vector<std::pair<double, TetId>> bad;  // worst first: a fix around one tet can spoil its neighbours
        mesh.for_each_tet([&](TetId t) {
            if (!ctx.is_material(t) || !near_change(t, round)) return;
            if (const double angle = min_angle_of(mesh, t); angle < options.min_angle_degrees) bad.push_back({angle, t});
        });
        if (bad.empty()) break;
        std::sort(bad.begin(), bad.end());
        stats.rounds = round;
        std::size_t improved = 0;
        for (const auto& [angle, t] : bad) {
            if (!mesh.is_alive(t) || mesh.is_dummy(t) || min_angle_of(mesh, t) >= options.min_angle_degrees) continue;
            const std::array<VertexId, 4> corners = mesh.vertices(t);
            bool done = true;
            if (try_flips(ctx, t, options)) ++stats.flips;
            else if (try_collapse(ctx, t)) ++stats.collapses;
            else if (try_split(ctx, t, star, shell)) ++stats.splits;
            else if (try_moves(ctx, t, star)) ++stats.moves;
            else if (split_relocated(ctx, t, star, shell)) ++stats.splits;
            else done = false;
            if (!done) continue;
            ++improved;
            if (dirty.size() < mesh.vertex_capacity()) dirty.resize(mesh.vertex_capacity(), 0);
            for (VertexId v : corners) {
                if (!mesh.is_alive(v)) continue;
                dirty[v.index()] = std::uint32_t(round);
                mesh.vertex_neighbors(v, ring);
                for (VertexId w : ring) dirty[w.index()] = std::uint32_t(round);
            }
        }
        if (improved == 0) break;
    }
    stats.remaining = 0;
    mesh.for_each_tet([&](TetId t) {
        if (mesh.label(t) > 0 && min_angle_of(mesh, t) < options.min_angle_degrees) ++stats.remaining;
    });
    return stats;
}

}  // namespace mavr
