// The models a run projects onto and checks against (models.hpp).
#include "remesh/models.hpp"

#include "remesh/imaginary_layer.hpp"

#include <mavr/tet_mesh.hpp>

#include <algorithm>

namespace mavr {

namespace {

/// Calls f(S(e), p, q) for every 1-junction edge e = (p, q) of the mesh; a
/// tagged user polyline edge (issue 5) is passed with its curve's own key.
template <class F>
void for_each_feature_segment(const TetMesh& mesh, const EdgeTags* tags, F&& f) {
    VertexStar star;
    std::vector<Label> labels;
    mesh.for_each_vertex([&](VertexId v) {
        if (mesh.is_dummy(v)) return;
        build_star(mesh, v, star, tags);
        for (const auto& n : star.neighbors) {
            if (n.w < v || mesh.is_dummy(n.w) || !VertexStar::is_feature_edge(n)) continue;
            if (n.tag != 0) {  // a tagged user polyline (issue 5): its own curve
                f(EdgeTags::curve_key(n.tag), mesh.position(v), mesh.position(n.w));
                continue;
            }
            labels.clear();
            for (std::size_t k = 0; k < star.labels.size(); ++k)
                if (n.label_mask & (1u << k)) labels.push_back(star.labels[k]);
            f(labels, mesh.position(v), mesh.position(n.w));
        }
    });
}

/// Whether a segment of `for_each_feature_segment` belongs to a user polyline
/// whose model is its own points (a --feature-curves polyline, issue 5).
bool has_geometry(const std::vector<Label>& labels, const CurveGeometry& geometry) {
    return labels.size() == 2 && labels.front() == EdgeTags::curve_key(0).front() && geometry.count(labels.back());
}
/// The user's points of those polylines, as their curves.
void add_geometry(const CurveGeometry& geometry, FeatureCurves& curves) {
    for (const auto& [id, points] : geometry)
        for (std::size_t k = 0; k + 1 < points.size(); ++k) curves.add_segment(EdgeTags::curve_key(id), points[k], points[k + 1]);
}

/// A label set with the outside's two names (the dummy, -1, and the
/// imaginary layer, 0) merged into 0.
std::vector<Label> outside_merged(std::vector<Label> labels) {
    for (Label& l : labels) l = std::max(l, Label{0});
    std::sort(labels.begin(), labels.end());
    labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
    return labels;
}

}  // namespace

FeatureCurves feature_curves(const TetMesh& mesh, const EdgeTags* tags, const CurveGeometry& geometry) {
    FeatureCurves curves;
    for_each_feature_segment(mesh, tags, [&](const std::vector<Label>& labels, const Vec3& p, const Vec3& q) {
        if (!has_geometry(labels, geometry)) curves.add_segment(labels, p, q);
    });
    add_geometry(geometry, curves);
    curves.finalize();
    return curves;
}

/// A junction between voxel staircases turns by 90 degrees at every voxel
/// step: no tip of it (FeatureCurves::tip_between) is the shape's
/// (cleaver_spheres_argmax at 2 voxels, 2.07e-2 -> 2.37e-2 of the diagonal
/// with them). Such is a junction whose interfaces (those in the model) are
/// all staircases; one smooth interface is enough for its turns to be the
/// shape's (t16's material curves on its box).
void forget_staircase_tips(FeatureCurves& curves, const MlsModel& mls) {
    curves.clear_tips_if([&](const std::vector<Label>& labels) {
        bool any = false;
        for (std::size_t i = 0; i < labels.size(); ++i)
            for (std::size_t j = i + 1; j < labels.size(); ++j) {
                const InterfaceKey key{labels[i], labels[j]};
                if (!mls.has(key)) continue;
                if (!mls.is_staircase(key)) return false;
                any = true;
            }
        return any;
    });
}

// ---- sessions: the models of the reference (the original input) -------------
// The reference and the mesh being remeshed may name the outside differently
// (the dummy, -1, or the imaginary layer, 0): the reference's junctions and
// interfaces with the outside are filed under every name the current mesh
// uses. Junctions and interfaces of the outside alone (the imaginary hull)
// are the current mesh's own.

FeatureCurves reference_feature_curves(const TetMesh& reference, const TetMesh& mesh, const EdgeTags* tags,
                                       const CurveGeometry& geometry) {
    FeatureCurves curves;
    add_geometry(geometry, curves);
    std::map<std::vector<Label>, std::vector<std::vector<Label>>> current;  // merged -> the mesh's sets
    for_each_feature_segment(mesh, tags, [&](const std::vector<Label>& labels, const Vec3& p, const Vec3& q) {
        const bool user_curve = labels.front() == EdgeTags::curve_key(0).front();  // the mesh's own
        if (labels.back() <= 0 || user_curve) {
            if (!has_geometry(labels, geometry)) curves.add_segment(labels, p, q);
            return;
        }
        auto& sets = current[outside_merged(labels)];
        if (std::find(sets.begin(), sets.end(), labels) == sets.end()) sets.push_back(labels);
    });
    for_each_feature_segment(reference, nullptr, [&](const std::vector<Label>& labels, const Vec3& p, const Vec3& q) {
        if (labels.back() <= 0) return;
        const auto it = current.find(outside_merged(labels));
        if (it == current.end()) {
            curves.add_segment(labels, p, q);
            return;
        }
        for (const auto& l : it->second) curves.add_segment(l, p, q);
    });
    curves.finalize();
    return curves;
}

MlsModel reference_mls(const TetMesh& reference, const TetMesh& mesh, const MlsOptions& options) {
    const std::size_t offset = reference.vertex_capacity();
    std::vector<Vec3> points(offset + mesh.vertex_capacity());
    for (std::size_t v = 0; v < offset; ++v) points[v] = reference.position(VertexId(v));
    for (std::size_t v = 0; v < mesh.vertex_capacity(); ++v) points[offset + v] = mesh.position(VertexId(v));
    std::vector<BoundaryFacet> facets;
    std::vector<InterfaceKey> current;
    for (BoundaryFacet f : boundary_facets(mesh)) {
        current.push_back(f.key);
        if (f.key.hi > 0) continue;
        for (auto& v : f.v) v += static_cast<std::uint32_t>(offset);
        facets.push_back(f);
    }
    std::sort(current.begin(), current.end());
    current.erase(std::unique(current.begin(), current.end()), current.end());
    for (const BoundaryFacet& f : boundary_facets(reference)) {
        if (f.key.hi <= 0) continue;
        bool filed = false;
        if (f.key.lo <= 0)
            for (Label outside : {kDummyLabel, kBackground}) {
                const InterfaceKey k{outside, f.key.hi};
                if (std::binary_search(current.begin(), current.end(), k)) {
                    BoundaryFacet g = f;
                    g.key = k;
                    facets.push_back(g);
                    filed = true;
                }
            }
        if (!filed) facets.push_back(f);
    }
    // Auto: voxel staircase or smooth, judged on the reference's interfaces
    // between two materials when it has any (a box-shaped outer boundary is
    // axis-aligned for smooth inputs too, e.g. t16), else on all of them.
    MlsOptions o = options;
    if (o.projection == Projection::Auto) {
        std::vector<BoundaryFacet> judged, inner;
        for (const BoundaryFacet& f : facets)
            if (f.key.hi > 0) (f.key.lo > 0 ? inner : judged).push_back(f);
        if (!inner.empty()) judged = std::move(inner);
        o.projection = is_voxel_staircase(points, judged) ? Projection::Pss : Projection::Hpss;
    }
    return MlsModel::build(points, facets, o);
}

// The creases of the reference, found by the requested detection on the
// reference itself (with its imaginary layer, where they are looked for), as
// polylines at the reference's own positions: the mesh being remeshed, a
// previous output, has no imaginary region to find them in, and its
// boundary's creases are the coarse output's, not the original's.
features::Prepared reference_creases(const MeshData& reference, const FeatureOptions& options,
                                     const SizingFunction& target) {
    MeshData data = reference;
    add_imaginary_layer(data);  // whether or not the mesh being remeshed gets one
    TetMesh mesh = TetMesh::from_mesh_data(data);
    FeatureOptions detection = options;
    detection.curves = {};
    detection.use_input_features = false;
    return features::prepare_features(mesh, data, detection, target);
}

}  // namespace mavr
