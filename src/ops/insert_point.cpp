#include "ops/insert_point.hpp"

#include "ops/cavity.hpp"

#include <mavr/predicates.hpp>

#include <vector>

namespace mavr::ops {

namespace {

// Stellar subdivision of the simplex `simplex` (2 or 3 vertices) inside the
// tets `around` (all the tets containing it) by a new vertex.
InsertResult subdivide(TetMesh& mesh, const std::vector<TetId>& around, const std::vector<VertexId>& simplex,
                       const Vec3& point, const Vec3& fallback, VertexId* created) {
    CavityPlan plan;
    const VertexId p = mesh.add_vertex(point);  // removed on failure
    auto plan_at = [&](const Vec3& x) {
        mesh.set_position(p, x);
        plan.clear();
        plan.old_tets = around;
        for (TetId t : around)
            for (VertexId s : simplex) {
                auto v = mesh.vertices(t);
                v[mesh.local_index(t, s)] = p;  // the vertex order, hence the orientation, is kept
                if (!mesh.is_dummy(t) &&
                    orient3d(mesh.position(v[0]), mesh.position(v[1]), mesh.position(v[2]), mesh.position(v[3])) <= 0)
                    return false;
                plan.new_tets.push_back({v, mesh.label(t)});
            }
        return true;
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
    if (tags)
        if (const std::int32_t tag = tags->get(a, b)) {
            tags->erase(a, b);
            tags->set(a, p, tag);
            tags->set(p, b, tag);
        }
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
