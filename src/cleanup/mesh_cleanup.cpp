// Small-component removal on a tet mesh (issue 6; Faraj et al. 2016,
// section 6): the face adjacency of TetMesh (the closed complex, whose dummy
// tets are the outside) drives the shared merge of component_merge.hpp.
#include "cleanup/component_merge.hpp"

#include <mavr/cleanup.hpp>
#include <mavr/tet_mesh.hpp>

#include <fmt/format.h>

#include <cmath>

namespace mavr {
namespace {

double tet_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    return std::abs((b - a).cross(c - a).dot(d - a)) / 6.0;
}

/// Cells = the input tets (TetMesh keeps their indices); the dummy tets that
/// cap the boundary are the outside.
class TetDomain {
public:
    explicit TetDomain(const MeshData& data) : mesh_(TetMesh::from_mesh_data(data)), volumes_(data.tets.size()) {
        for (std::size_t t = 0; t < volumes_.size(); ++t) {
            const auto c = mesh_.corners(TetId(t));
            volumes_[t] = tet_volume(c[0], c[1], c[2], c[3]);
        }
    }
    double volume(std::size_t t) const { return volumes_[t]; }
    template <class F> void for_each_face(std::size_t t, F f) const {
        const TetId id(t);
        for (int i = 0; i < 4; ++i) {
            const TetId nb = mesh_.neighbor(id, i);
            const auto& v = kTetFace[i];
            const Vec3 &a = mesh_.position(mesh_.vertex(id, v[0])), &b = mesh_.position(mesh_.vertex(id, v[1])),
                       &c = mesh_.position(mesh_.vertex(id, v[2]));
            const double area = 0.5 * (b - a).cross(c - a).norm();
            f(mesh_.is_dummy(nb) ? cleanup::kOutside : nb.index(), area);
        }
    }

private:
    TetMesh mesh_;
    std::vector<double> volumes_;
};

void check_bound(double bound) {
    if (!(bound >= 0) || !std::isfinite(bound))
        throw Error(fmt::format("clean-up: the minimum component volume must be a finite number >= 0 (got {})", bound));
}

/// Deletes the tets flagged, then the vertices no tet uses (order kept).
void delete_tets(MeshData& mesh, const std::vector<char>& gone) {
    std::vector<std::uint32_t> new_index(mesh.points.size(), 0);
    std::size_t kept = 0;
    for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
        if (gone[t]) continue;
        for (auto v : mesh.tets[t]) new_index[v] = 1;
        mesh.tets[kept] = mesh.tets[t];
        mesh.tet_labels[kept] = mesh.tet_labels[t];
        ++kept;
    }
    mesh.tets.resize(kept);
    mesh.tet_labels.resize(kept);
    std::uint32_t next = 0;
    for (std::size_t v = 0; v < mesh.points.size(); ++v) {
        if (!new_index[v]) continue;
        mesh.points[next] = mesh.points[v];
        new_index[v] = next++;
    }
    mesh.points.resize(next);
    for (auto& tet : mesh.tets)
        for (auto& v : tet) v = new_index[v];
}

void drop_sections(MeshData& mesh) {
    mesh.triangles.clear();
    mesh.triangle_labels.clear();
    mesh.edges.clear();
    mesh.edge_labels.clear();
    mesh.corners.clear();
    mesh.required_vertices.clear();
    mesh.ridges.clear();
}

}  // namespace

std::map<Label, double> material_volumes(const MeshData& mesh) {
    std::map<Label, double> volumes;
    for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
        if (mesh.tet_labels[t] <= 0) continue;
        const auto& v = mesh.tets[t];
        volumes[mesh.tet_labels[t]] +=
            tet_volume(mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]]);
    }
    return volumes;
}

void record_before_after(CleanupReport& report, const MeshData& before, const MeshData& after) {
    report.volume_before = material_volumes(before);
    report.volume_after = material_volumes(after);
    report.signature_before = topology_signature(before);
    report.signature_after = report.changed() ? topology_signature(after) : report.signature_before;
}

CleanupReport remove_small_components(MeshData& mesh, const CleanupOptions& options) {
    check_bound(options.min_component_volume);
    CleanupReport report;
    report.domain = "tets";
    report.min_component_volume = options.min_component_volume;
    const MeshData before = mesh;
    if (options.min_component_volume > 0) {
        const bool has_background =
            std::find(mesh.tet_labels.begin(), mesh.tet_labels.end(), kBackground) != mesh.tet_labels.end();
        const TetDomain domain(mesh);
        std::vector<Label> labels = mesh.tet_labels;
        const auto merged = cleanup::merge_small_components(domain, labels, {.bound = options.min_component_volume});
        report.merged = merged.changes;
        if (report.changed()) {
            std::vector<char> gone(labels.size(), 0);
            for (std::size_t t = 0; t < labels.size(); ++t)
                if (!has_background && labels[t] == kBackground && mesh.tet_labels[t] != kBackground) {
                    gone[t] = 1;
                    ++report.removed_tets;
                }
            mesh.tet_labels = std::move(labels);
            if (report.removed_tets > 0) delete_tets(mesh, gone);
            report.dropped_sections = !mesh.triangles.empty() || !mesh.edges.empty() || !mesh.corners.empty() ||
                                      !mesh.required_vertices.empty();
            drop_sections(mesh);
        }
    }
    record_before_after(report, before, mesh);
    return report;
}

}  // namespace mavr
