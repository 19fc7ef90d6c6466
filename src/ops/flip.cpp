#include "ops/flip.hpp"

#include "geometry/tet_shape.hpp"
#include "ops/cavity.hpp"
#include "ops/ring_triangulation.hpp"

#include <mavr/predicates.hpp>

#include <algorithm>

namespace mavr::ops {

namespace {

bool edge_exists(const TetMesh& mesh, VertexId x, VertexId y) { return mesh.find_edge(x, y).valid(); }

bool face_exists(const TetMesh& mesh, VertexId x, VertexId y, VertexId z) {
    std::vector<TetId> ball;
    mesh.vertex_ball(x, ball);
    for (TetId t : ball)
        if (mesh.contains(t, y) && mesh.contains(t, z)) return true;
    return false;
}

double quality_or_inverted(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
    return min_sin_dihedral(p0, p1, p2, p3);  // negative when inverted
}

}  // namespace

FlipFailure remove_edge(OpContext& ctx, VertexId a, VertexId b, TetId start) {
    TetMesh& mesh = ctx.mesh;
    if (mesh.is_dummy(a) || mesh.is_dummy(b)) return FlipFailure::NotFlippable;
    if (ctx.tags && ctx.tags->get(a, b) != 0) return FlipFailure::NotFlippable;  // a tagged user feature edge stays
    std::vector<TetId> shell;
    std::vector<VertexId> ring;
    mesh.edge_shell(a, b, start, shell, &ring);
    const int n = static_cast<int>(ring.size());
    if (n < 3 || n > kMaxEdgeRemovalRing) return FlipFailure::NotFlippable;
    const Label label = mesh.label(shell[0]);
    double old_quality = 1.0;
    for (TetId t : shell) {
        if (mesh.label(t) != label || mesh.is_dummy(t)) return FlipFailure::NotFlippable;
        if (!ctx.editable(t)) return FlipFailure::NotEditable;
        old_quality = std::min(old_quality, min_sin_dihedral(mesh.corners(t)));
    }
    const Vec3 pa = mesh.position(a), pb = mesh.position(b);
    auto P = [&](int i) -> const Vec3& { return mesh.position(ring[i]); };
    // Quality of triangle (i, k, j), i < k < j: its two tets with a and b.
    auto triangle_quality = [&](int i, int k, int j) {
        return std::min(quality_or_inverted(P(i), P(k), P(j), pb), quality_or_inverted(P(k), P(i), P(j), pa));
    };
    const RingTriangulation best = best_ring_triangulation(n, triangle_quality);
    if (best.quality <= old_quality + ctx.quality.flip_gain) return FlipFailure::NoImprovement;
    const auto& triangles = best.triangles;

    // No chord or face of the new triangulation may already exist.
    for (const auto& tri : triangles)
        for (int e = 0; e < 3; ++e) {
            const int x = tri[e], y = tri[(e + 1) % 3];
            const int gap = std::abs(x - y);
            if (gap != 1 && gap != n - 1 && edge_exists(mesh, ring[x], ring[y])) return FlipFailure::EdgeExists;
        }
    if (n == 3 && face_exists(mesh, ring[0], ring[1], ring[2])) return FlipFailure::EdgeExists;

    CavityPlan& plan = ctx.plan;
    plan.clear();
    plan.old_tets = shell;
    for (const auto& [i, k, j] : triangles) {
        const std::array<VertexId, 4> tb{ring[i], ring[k], ring[j], b}, ta{ring[k], ring[i], ring[j], a};
        for (const auto& v : {tb, ta})
            if (orient3d(mesh.position(v[0]), mesh.position(v[1]), mesh.position(v[2]), mesh.position(v[3])) <= 0)
                return FlipFailure::InvertedTet;
        plan.new_tets.push_back({tb, label});
        plan.new_tets.push_back({ta, label});
    }
    if (!plan_cavity(mesh, plan)) return FlipFailure::NotManifold;
    apply_cavity(mesh, plan);
    return FlipFailure::None;
}

FlipFailure flip_face(OpContext& ctx, TetId t, int face) {
    TetMesh& mesh = ctx.mesh;
    const TetId u = mesh.neighbor(t, face);
    if (mesh.is_dummy(t) || mesh.is_dummy(u) || mesh.label(t) != mesh.label(u)) return FlipFailure::NotFlippable;
    if (!ctx.editable(t) || !ctx.editable(u)) return FlipFailure::NotEditable;
    const VertexId d = mesh.vertex(t, face), e = mesh.vertex(u, mesh.mirror_face(t, face));
    const double old_quality = std::min(min_sin_dihedral(mesh.corners(t)), min_sin_dihedral(mesh.corners(u)));
    CavityPlan& plan = ctx.plan;
    plan.clear();
    plan.old_tets = {t, u};
    double new_quality = 1.0;
    for (int k = 0; k < 3; ++k) {
        // face edge (x, y) as t sees it from inside: tet (x, y, d, e) or its mirror
        const VertexId x = mesh.vertex(t, kTetFace[face][k]), y = mesh.vertex(t, kTetFace[face][(k + 1) % 3]);
        std::array<VertexId, 4> v{y, x, d, e};
        auto pos = [&](int i) -> const Vec3& { return mesh.position(v[i]); };
        const int s = orient3d(pos(0), pos(1), pos(2), pos(3));
        if (s == 0) return FlipFailure::InvertedTet;
        if (s < 0) std::swap(v[0], v[1]);
        new_quality = std::min(new_quality, min_sin_dihedral(pos(0), pos(1), pos(2), pos(3)));
        plan.new_tets.push_back({v, mesh.label(t)});
    }
    if (new_quality <= old_quality + ctx.quality.flip_gain) return FlipFailure::NoImprovement;
    if (edge_exists(mesh, d, e)) return FlipFailure::EdgeExists;
    // All three new tets must have the same orientation as the old pair: a
    // non-convex pair gives one mirrored tet, which the cavity check rejects.
    if (!plan_cavity(mesh, plan)) return FlipFailure::NotManifold;
    apply_cavity(mesh, plan);
    return FlipFailure::None;
}

}  // namespace mavr::ops
