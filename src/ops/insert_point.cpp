#include "ops/insert_point.hpp"

#include "ops/cavity.hpp"

#include <mavr/predicates.hpp>

#include <vector>

namespace mavr::ops {

bool plan_subdivision(const TetMesh& mesh, const std::vector<TetId>& around, std::span<const VertexId> simplex,
                      VertexId p, CavityPlan& plan) {
    plan.clear();
    plan.old_tets = around;
    for (TetId t : around)
        for (VertexId s : simplex) {
            auto v = mesh.vertices(t);
            v[mesh.local_index(t, s)] = p;
            if (!mesh.is_dummy(t) &&
                orient3d(mesh.position(v[0]), mesh.position(v[1]), mesh.position(v[2]), mesh.position(v[3])) <= 0)
                return false;
            plan.new_tets.push_back({v, mesh.label(t)});
        }
    return true;
}

namespace {

// Subdivision of `simplex` inside `around` by a new vertex at `point`, else
// half-way to `fallback`, else at `fallback`.
InsertResult subdivide(TetMesh& mesh, const std::vector<TetId>& around, const std::vector<VertexId>& simplex,
                       const Vec3& point, const Vec3& fallback, VertexId* created) {
    CavityPlan plan;
    const VertexId p = mesh.add_vertex(point);  // removed on failure
    auto plan_at = [&](const Vec3& x) {
        mesh.set_position(p, x);
        return plan_subdivision(mesh, around, simplex, p, plan);
    };
    InsertResult result = InsertResult::AtPoint;
    if (!plan_at(point)) {  // half-way to the fallback, then the fallback itself
        result = InsertResult::AtFallback;
        if (!plan_at(0.5 * (point + fallback)) && !plan_at(fallback)) {
            mesh.remove_vertex(p);
            return InsertResult::Inverted;
        }
    }
    if (!plan_cavity(mesh, plan)) {
        mesh.remove_vertex(p);
        return InsertResult::NotManifold;
    }
    apply_cavity(mesh, plan);
    if (created) *created = p;
    return result;
}

}  // namespace

InsertResult insert_on_edge(TetMesh& mesh, VertexId a, VertexId b, TetId start, const Vec3& point,
                            const Vec3& fallback, EdgeTags* tags, VertexId* created) {
    std::vector<TetId> shell;
    mesh.edge_shell(a, b, start, shell);
    VertexId p;
    const InsertResult r = subdivide(mesh, shell, {a, b}, point, fallback, &p);
    if (r != InsertResult::AtPoint && r != InsertResult::AtFallback) return r;
    if (tags) tags->split(a, b, p);
    if (created) *created = p;
    return r;
}

InsertResult insert_on_face(TetMesh& mesh, TetId t, int face, const Vec3& point, const Vec3& fallback,
                            VertexId* created) {
    const std::vector<TetId> two{t, mesh.neighbor(t, face)};
    std::vector<VertexId> simplex;
    for (int k : kTetFace[face]) simplex.push_back(mesh.vertex(t, k));
    return subdivide(mesh, two, simplex, point, fallback, created);
}

}  // namespace mavr::ops
