#include "ops/insert_point.hpp"

#include "ops/cavity.hpp"

#include <mavr/predicates.hpp>

#include <algorithm>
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
    // The gluing, from the old adjacency. New tet (t, s) is t with s -> p, at
    // index k * |simplex| + j (t = around[k], s = simplex[j]); its face i,
    // opposite t's vertex w:
    //   w = s            t's face without s: glued to t's outer neighbour;
    //   w = s' in simplex p and the rest of t: glued to (t, s') at s's slot;
    //   w off the simplex t's face through the whole simplex: the neighbour u
    //                    across it is in `around`, glued to (u, s) there.
    const std::size_t n = simplex.size(), m = around.size();
    auto index_of = [&](std::size_t k, TetId u) {  // an edge shell's neighbours are next to t in it
        for (const std::size_t c : {(k + 1) % m, (k + m - 1) % m})
            if (around[c] == u) return c;
        return static_cast<std::size_t>(std::find(around.begin(), around.end(), u) - around.begin());
    };
    plan.links.resize(plan.new_tets.size());
    for (std::size_t k = 0; k < m; ++k) {
        const TetId t = around[k];
        std::array<int, 4> slot{-1, -1, -1, -1};  // the simplex index of each of t's vertices, -1 off it
        for (std::size_t j = 0; j < n; ++j) slot[mesh.local_index(t, simplex[j])] = static_cast<int>(j);
        for (int i = 0; i < 4; ++i) {
            const TetId u = mesh.neighbor(t, i);
            const int face = mesh.mirror_face(t, i);
            const std::size_t ku = slot[i] < 0 ? index_of(k, u) : m;
            for (std::size_t j = 0; j < n; ++j) {
                CavityPlan::Link& link = plan.links[k * n + j][i];
                if (slot[i] == static_cast<int>(j))
                    link = {false, u.value, face};
                else if (slot[i] >= 0)
                    link = {true, static_cast<std::uint32_t>(k * n + slot[i]), mesh.local_index(t, simplex[j])};
                else
                    link = {true, static_cast<std::uint32_t>(ku * n + j), face};
            }
        }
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
