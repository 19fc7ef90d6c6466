#include "remesh/interface_fit.hpp"

#include "geometry/mls.hpp"
#include "geometry/triangle_tree.hpp"
#include "ops/smooth.hpp"

#include <CGAL/Intersections_3/Sphere_3_Triangle_3.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

namespace mavr {

namespace {

using K = detail::TreeKernel;
using Triangle = detail::TreeTriangle;
using Tree = detail::TriangleTree;

K::Point_3 point(const Vec3& p) { return detail::tree_point(p); }
Vec3 vec(const K::Point_3& p) { return detail::from_tree_point(p); }

/// The mesh's interface facets of one pair of labels.
struct InterfaceFacets {
    std::vector<Triangle> triangles;
    std::vector<std::array<VertexId, 3>> vertices;  ///< of each triangle
};

std::map<InterfaceKey, InterfaceFacets> interface_facets(const TetMesh& mesh) {
    std::map<InterfaceKey, InterfaceFacets> facets;
    for (const BoundaryFacet& b : boundary_facets(mesh)) {
        if (b.key.hi <= 0) continue;  // the interfaces of the materials only
        const std::array<VertexId, 3> v{VertexId(b.v[0]), VertexId(b.v[1]), VertexId(b.v[2])};
        const Triangle tri(point(mesh.position(v[0])), point(mesh.position(v[1])), point(mesh.position(v[2])));
        if (tri.is_degenerate()) continue;
        InterfaceFacets& f = facets[b.key];
        f.triangles.push_back(tri);
        f.vertices.push_back(v);
    }
    return facets;
}

/// A sample the interface misses: its distance, the sample, the vertex it
/// pulls.
struct Miss {
    double distance;
    Vec3 sample;
    VertexId vertex;
    InterfaceKey key;
};

/// The two-sided error of the interface `key` around v with v at p: the
/// largest distance from the samples to the facets of v of that interface,
/// and from the facets' centroids to the MLS surface.
class LocalError {
public:
    LocalError(const ops::OpContext& ctx, const VertexStar& star, InterfaceKey key) : ctx_(ctx), key_(key), v_(star.v) {
        const TetMesh& mesh = ctx.mesh;
        for (TetId t : star.ball) {
            if (mesh.label(t) != key.lo) continue;
            const int iv = mesh.local_index(t, star.v);
            for (int i = 0; i < 4; ++i)
                if (i != iv && mesh.label(mesh.neighbor(t, i)) == key.hi)
                    facets_.push_back({mesh.vertex(t, kTetFace[i][0]), mesh.vertex(t, kTetFace[i][1]),
                                       mesh.vertex(t, kTetFace[i][2])});
        }
    }
    double at(const Vec3& p, std::span<const Vec3> samples) const {
        double error = 0.0;
        std::vector<Triangle>& triangles = triangles_;
        triangles.clear();
        for (const auto& f : facets_) {
            std::array<Vec3, 3> c;
            for (int k = 0; k < 3; ++k) c[k] = f[k] == v_ ? p : ctx_.mesh.position(f[k]);
            triangles.emplace_back(point(c[0]), point(c[1]), point(c[2]));
            const Vec3 centroid = (c[0] + c[1] + c[2]) / 3.0;
            const Vec3 facing = (c[1] - c[0]).cross(c[2] - c[0]);  // outward of key.lo's tet: lo -> hi
            if (const std::optional<Vec3> q = ctx_.mls->project(centroid, key_, facing))
                error = std::max(error, (*q - centroid).norm());
        }
        for (const Vec3& s : samples) {
            double d2 = std::numeric_limits<double>::infinity();
            for (const Triangle& t : triangles) d2 = std::min(d2, CGAL::squared_distance(point(s), t));
            error = std::max(error, std::sqrt(d2));
        }
        return error;
    }
    bool empty() const { return facets_.empty(); }

private:
    const ops::OpContext& ctx_;
    InterfaceKey key_;
    VertexId v_;
    std::vector<std::array<VertexId, 3>> facets_;
    mutable std::vector<Triangle> triangles_;  ///< at()'s scratch: v's facets with v at p
};

}  // namespace

std::size_t fit_interfaces_to_samples(ops::OpContext& ctx, const InterfaceFitOptions& options) {
    if (!ctx.mls) return 0;
    TetMesh& mesh = ctx.mesh;
    // Every sample farther than the threshold from its interface, with the
    // vertex of the closest facet nearest to the closest point when it is
    // within `reach` times the sample's distance of it (a vertex farther away
    // would tilt the facet rather than fill the gap: refining is for that).
    std::vector<Miss> misses;
    for (auto& [key, facets] : interface_facets(mesh)) {
        const std::span<const Vec3> samples = ctx.mls->samples(key);
        if (samples.empty() || facets.triangles.empty()) continue;
        const Tree tree(facets.triangles.cbegin(), facets.triangles.cend());
        for (const Vec3& s : samples) {
            // Most samples have a facet within the threshold: a ball query
            // stops at the first one; the closest point only for the others.
            const double r = options.threshold * ctx.size_at(s);
            if (tree.do_intersect(K::Sphere_3(point(s), r * r))) continue;
            const auto [closest, primitive] = tree.closest_point_and_primitive(point(s));
            const double d = (vec(closest) - s).norm();
            if (!(d > r)) continue;
            std::optional<VertexId> best;
            double best_distance = options.reach * d;
            for (VertexId v : facets.vertices[static_cast<std::size_t>(primitive - facets.triangles.cbegin())]) {
                const VertexKind k = ctx.kind(v);
                if (k != VertexKind::Surface && k != VertexKind::Feature) continue;
                const double e = (mesh.position(v) - vec(closest)).norm();
                if (e <= best_distance) {
                    best = v;
                    best_distance = e;
                }
            }
            if (best) misses.push_back({d, s, *best, key});
        }
    }
    // by vertex and interface, farthest sample first; in a fixed order
    std::sort(misses.begin(), misses.end(), [](const Miss& a, const Miss& b) {
        if (a.vertex != b.vertex) return a.vertex < b.vertex;
        if (a.key != b.key) return a.key < b.key;
        if (a.distance != b.distance) return a.distance > b.distance;
        return std::lexicographical_compare(a.sample.data(), a.sample.data() + 3, b.sample.data(), b.sample.data() + 3);
    });
    struct Group {
        std::size_t begin, end;
    };
    std::vector<Group> groups;
    for (std::size_t i = 0; i < misses.size();) {
        std::size_t j = i + 1;
        while (j < misses.size() && misses[j].vertex == misses[i].vertex && misses[j].key == misses[i].key) ++j;
        groups.push_back({i, j});
        i = j;
    }
    // the vertices of the farthest misses first
    std::stable_sort(groups.begin(), groups.end(),
                     [&](const Group& a, const Group& b) { return misses[a.begin].distance > misses[b.begin].distance; });

    std::vector<char> moved(mesh.vertex_capacity(), 0);
    std::vector<Vec3> samples;
    VertexStar& star = ctx.scratch[0];
    std::size_t moves = 0;
    for (const Group& g : groups) {
        const Miss& farthest = misses[g.begin];
        const VertexId v = farthest.vertex;
        if (moved[v.index()]) continue;
        build_star(mesh, v, star, ctx.tags);
        if (std::any_of(star.ball.begin(), star.ball.end(), [&](TetId t) { return !ctx.editable(t); })) continue;
        const std::optional<Vec3> target = ops::project_on_model(ctx, star, farthest.sample);
        if (!target) continue;
        // Only a move that lowers the two-sided error around v: sliding a
        // vertex along the surface towards a sample (the corner of a small
        // material that a coarse step made one tet) only moves the gap.
        const LocalError error(ctx, star, farthest.key);
        if (error.empty()) continue;
        samples.clear();
        for (std::size_t i = g.begin; i < g.end; ++i) samples.push_back(misses[i].sample);
        if (!(error.at(*target, samples) < error.at(mesh.position(v), samples))) continue;
        if (ops::try_move(ctx, star, *target, ops::MoveAcceptance::Acceptable, ops::MoveDeviation::Free)) {
            moved[v.index()] = 1;
            ++moves;
        }
    }
    return moves;
}

}  // namespace mavr
