#include "ops/split.hpp"

#include "ops/cavity.hpp"

#include <mavr/predicates.hpp>

namespace mavr::ops {

bool touches_material(const TetMesh& mesh, VertexId v) {
    std::vector<TetId> ball;
    mesh.vertex_ball(v, ball);
    for (TetId t : ball)
        if (mesh.label(t) > 0) return true;
    return false;
}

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
    if (options.require_material && !material && !touches_material(mesh, a) && !touches_material(mesh, b))
        return SplitFailure::NotMaterial;
    if (boundary && options.protect_boundaries) return SplitFailure::ProtectedBoundary;

    const double at = material ? 0.5 : options.position;  // material edges: the midpoint, always
    const Vec3 m = (1.0 - at) * mesh.position(a) + at * mesh.position(b);
    // Each tet (.. a .. b ..) becomes (.. m .. b ..) and (.. a .. m ..): the
    // vertex order is kept, so the orientation is, up to rounding: check it.
    CavityPlan& plan = ctx.plan;
    plan.clear();
    plan.old_tets = shell;
    const VertexId mv = mesh.add_vertex(m);  // position needed by the checks; removed on failure
    for (TetId t : shell) {
        auto lower = mesh.vertices(t), upper = mesh.vertices(t);
        lower[mesh.local_index(t, b)] = mv;
        upper[mesh.local_index(t, a)] = mv;
        for (const auto& v : {lower, upper}) {
            if (!mesh.is_dummy(t) &&
                orient3d(mesh.position(v[0]), mesh.position(v[1]), mesh.position(v[2]), mesh.position(v[3])) <= 0) {
                mesh.remove_vertex(mv);
                return SplitFailure::InvertedTet;
            }
            plan.new_tets.push_back({v, mesh.label(t)});
        }
    }
    if (!plan_cavity(mesh, plan)) {
        mesh.remove_vertex(mv);
        return SplitFailure::NotManifold;
    }
    apply_cavity(mesh, plan);
    build_star(mesh, mv, ctx.scratch[0]);
    ctx.set_kind(mv, classify(mesh, ctx.scratch[0]));
    if (created) *created = mv;
    return SplitFailure::None;
}

}  // namespace mavr::ops
