#include "ops/cavity.hpp"

#include <algorithm>

namespace mavr::ops {

namespace {

using FaceEntry = CavityPlan::FaceEntry;

std::array<VertexId, 3> sorted(std::array<VertexId, 3> f) {
    std::sort(f.begin(), f.end());
    return f;
}


}  // namespace

bool plan_cavity(const TetMesh& mesh, CavityPlan& plan) {
    std::vector<TetId>& old = plan.sorted_old_;
    old.assign(plan.old_tets.begin(), plan.old_tets.end());
    std::sort(old.begin(), old.end());
    auto is_old = [&](TetId t) { return std::binary_search(old.begin(), old.end(), t); };

    std::vector<FaceEntry>& faces = plan.faces_;
    faces.clear();
    for (TetId t : plan.old_tets)
        for (int i = 0; i < 4; ++i) {
            const TetId u = mesh.neighbor(t, i);
            if (is_old(u)) continue;
            const int j = mesh.mirror_face(t, i);
            std::array<VertexId, 3> f{mesh.vertex(u, kTetFace[j][0]), mesh.vertex(u, kTetFace[j][1]),
                                      mesh.vertex(u, kTetFace[j][2])};
            faces.push_back({sorted(f), f, false, u.value, j});
        }
    for (std::size_t k = 0; k < plan.new_tets.size(); ++k) {
        const auto& v = plan.new_tets[k].v;
        for (int i = 0; i < 4; ++i) {
            std::array<VertexId, 3> f{v[kTetFace[i][0]], v[kTetFace[i][1]], v[kTetFace[i][2]]};
            if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) return false;  // degenerate tet
            faces.push_back({sorted(f), f, true, static_cast<std::uint32_t>(k), i});
        }
    }
    std::sort(faces.begin(), faces.end(), [](const FaceEntry& x, const FaceEntry& y) { return x.key < y.key; });

    plan.links.assign(plan.new_tets.size(), {});
    for (std::size_t k = 0; k < faces.size();) {
        if (k + 1 >= faces.size() || faces[k + 1].key != faces[k].key) return false;  // unmatched face
        if (k + 2 < faces.size() && faces[k + 2].key == faces[k].key) return false;    // face used 3 times
        const FaceEntry& x = faces[k];
        const FaceEntry& y = faces[k + 1];
        if (!x.is_new && !y.is_new) return false;  // two outer faces would coincide
        if (!opposite_cyclic(x.ordered, y.ordered)) return false;
        auto link = [](const FaceEntry& e) { return CavityPlan::Link{e.is_new, e.tet, e.face}; };
        if (x.is_new) plan.links[x.tet][x.face] = link(y);
        if (y.is_new) plan.links[y.tet][y.face] = link(x);
        k += 2;
    }
    return true;
}

std::vector<TetId> apply_cavity(TetMesh& mesh, const CavityPlan& plan) {
    for (TetId t : plan.old_tets) mesh.remove_tet(t);
    std::vector<TetId> ids;
    ids.reserve(plan.new_tets.size());
    for (const auto& nt : plan.new_tets) ids.push_back(mesh.add_tet(nt.v, nt.label));
    for (std::size_t k = 0; k < ids.size(); ++k)
        for (int i = 0; i < 4; ++i) {
            const auto& l = plan.links[k][i];
            if (l.to_new)
                mesh.glue(ids[k], i, ids[l.tet], l.face);
            else
                mesh.glue(ids[k], i, TetId(l.tet), l.face);
        }
    return ids;
}

}  // namespace mavr::ops
