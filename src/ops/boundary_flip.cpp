#include "ops/boundary_flip.hpp"

#include "geometry/tet_shape.hpp"
#include "ops/cavity.hpp"

#include <mavr/predicates.hpp>

#include <algorithm>
#include <cmath>

namespace mavr::ops {

namespace {

Vec3 facet_normal(const Vec3& p, const Vec3& q, const Vec3& r) { return (q - p).cross(r - p).normalized(); }

/// One side of the interface around (a, b): ring[first..last] (cyclic), the
/// tets between them carrying `label`.
struct Side {
    std::vector<VertexId> polygon;  // c, ..., d in ring order
    Label label;
};

/// Triangulates side.polygon (closed by the chord polygon.back() -> front)
/// with the best worst quality (Klincsek), appending the tets to `plan`.
/// Material tets count their quality, imaginary ones only their orientation,
/// dummy ones nothing. Returns the worst material quality, or a negative value
/// when no valid triangulation exists.
double triangulate_side(OpContext& ctx, const Side& side, VertexId a, VertexId b, CavityPlan& plan) {
    const TetMesh& mesh = ctx.mesh;
    const auto& r = side.polygon;
    const int n = static_cast<int>(r.size());
    const bool dummy = is_dummy_label(side.label), material = side.label > 0;  // imaginary sub-labels are < -1
    auto tet_quality = [&](VertexId v0, VertexId v1, VertexId v2, VertexId v3) {
        if (dummy) return 1.0;
        const double q = min_sin_dihedral(mesh.position(v0), mesh.position(v1), mesh.position(v2), mesh.position(v3));
        return material || q <= 0 ? q : 1.0;
    };
    // triangle (i, k, j), i < k < j, gives tets (r_i, r_k, r_j, b) and (r_k, r_i, r_j, a)
    auto triangle_quality = [&](int i, int k, int j) {
        return std::min(tet_quality(r[i], r[k], r[j], b), tet_quality(r[k], r[i], r[j], a));
    };
    const RingTriangulation best = best_ring_triangulation(n, triangle_quality);
    if (!(best.quality > 0)) return -1.0;
    for (const auto& [i, k, j] : best.triangles) {
        // inner chords must be new edges (the chord 0 - (n-1) is checked by the caller)
        for (const auto& [x, y] : {std::pair{i, k}, std::pair{k, j}})
            if (y - x >= 2 && mesh.find_edge(r[x], r[y]).valid()) return -1.0;
        const std::array<VertexId, 4> tb{r[i], r[k], r[j], b}, ta{r[k], r[i], r[j], a};
        if (!dummy)
            for (const auto& v : {tb, ta})
                if (orient3d(mesh.position(v[0]), mesh.position(v[1]), mesh.position(v[2]), mesh.position(v[3])) <= 0)
                    return -1.0;
        plan.new_tets.push_back({tb, side.label});
        plan.new_tets.push_back({ta, side.label});
    }
    return material ? best.quality : 1.0;
}

}  // namespace

SurfaceValences::SurfaceValences(const TetMesh& mesh) : count_(mesh.vertex_capacity(), 0) {
    mesh.for_each_face([&](TetId t, int i) {
        if (mesh.label(t) == mesh.label(mesh.neighbor(t, i))) return;
        for (int k : kTetFace[i]) ++count_[mesh.vertex(t, k).index()];
    });
}

void SurfaceValences::flipped(VertexId a, VertexId b, VertexId c, VertexId d) {
    --count_[a.index()];
    --count_[b.index()];
    ++count_[c.index()];
    ++count_[d.index()];
}

BoundaryFlipFailure flip_boundary_edge(OpContext& ctx, VertexId a, VertexId b, TetId start,
                                       const BoundaryFlipOptions& options) {
    TetMesh& mesh = ctx.mesh;
    const bool quality_mode = options.quality_mode;
    if (!quality_mode && !options.valences) throw Error("flip_boundary_edge: the valence criterion needs the valences");
    if (quality_mode) {
        if (ctx.kind(a) == VertexKind::Volume || ctx.kind(b) == VertexKind::Volume || mesh.is_dummy(a) ||
            mesh.is_dummy(b) || (ctx.tags && ctx.tags->get(a, b) != 0))
            return BoundaryFlipFailure::NotSurfaceEdge;
    } else if (ctx.kind(a) != VertexKind::Surface || ctx.kind(b) != VertexKind::Surface) {
        return BoundaryFlipFailure::NotSurfaceEdge;
    }
    std::vector<TetId> shell;
    std::vector<VertexId> ring;
    mesh.edge_shell(a, b, start, shell, &ring);
    const int n = static_cast<int>(shell.size());
    // The two label changes around the edge: tet k is (a, b, ring[k], ring[k+1]).
    int changes[2], count = 0;
    for (int k = 0; k < n; ++k) {
        if (!ctx.editable(shell[k])) return BoundaryFlipFailure::NotEditable;
        if (mesh.label(shell[k]) != mesh.label(shell[(k + n - 1) % n])) {
            if (count == 2) return BoundaryFlipFailure::NotSurfaceEdge;
            changes[count++] = k;
        }
    }
    if (count != 2) return BoundaryFlipFailure::NotSurfaceEdge;
    const VertexId c = ring[changes[0]], d = ring[changes[1]];
    if (mesh.is_dummy(c) || mesh.is_dummy(d) ||
        (!quality_mode && (ctx.kind(c) != VertexKind::Surface || ctx.kind(d) != VertexKind::Surface)))
        return BoundaryFlipFailure::NotSurfaceEdge;

    // Geometry of the interface: (a, b, c) and (b, a, d) nearly coplanar.
    const Vec3 &pa = mesh.position(a), &pb = mesh.position(b), &pc = mesh.position(c), &pd = mesh.position(d);
    const double cos_max = std::cos(options.max_normal_angle * 3.14159265358979323846 / 180.0);
    if (facet_normal(pa, pb, pc).dot(facet_normal(pb, pa, pd)) < cos_max) {
        // |(b - a) x (d - c)| times the chords' distance is |(b - a) x (d - c) . (c - a)|
        const Vec3 ab = pb - pa, cd = pd - pc;
        const Vec3 cross = ab.cross(cd);
        const double gap = cross.norm() > 0 ? std::abs(cross.dot(pc - pa)) / cross.norm() : 0.0;
        if (!quality_mode || gap > options.max_chord_gap * std::min(ab.norm(), cd.norm())) return BoundaryFlipFailure::Crease;
    }
    // Valence: a and b lose an edge, c and d gain one.
    if (!quality_mode) {
        const SurfaceValences& valences = *options.valences;
        const int va = valences(a), vb = valences(b), vc = valences(c), vd = valences(d);
        auto deviation = [](int x, int y, int z, int w) {
            return (x - 6) * (x - 6) + (y - 6) * (y - 6) + (z - 6) * (z - 6) + (w - 6) * (w - 6);
        };
        if (va <= 3 || vb <= 3 || deviation(va - 1, vb - 1, vc + 1, vd + 1) >= deviation(va, vb, vc, vd))
            return BoundaryFlipFailure::NoValenceGain;
    }

    if (mesh.find_edge(c, d).valid()) return BoundaryFlipFailure::EdgeExists;

    // The two sides, each re-triangulated over its polygon c ... d.
    CavityPlan& plan = ctx.plan;
    plan.clear();
    plan.old_tets = shell;
    const double old_quality = worst_material_quality(mesh, shell);
    double new_quality = 1.0;
    for (int s = 0; s < 2; ++s) {
        Side side;
        side.label = mesh.label(shell[changes[s]]);
        const int first = changes[s], last = changes[1 - s];
        for (int k = first;; k = (k + 1) % n) {
            side.polygon.push_back(ring[k]);
            if (k == last) break;
        }
        const double q = triangulate_side(ctx, side, a, b, plan);
        if (q < 0) return BoundaryFlipFailure::InvertedTet;
        new_quality = std::min(new_quality, q);
    }
    if (new_quality < old_quality && new_quality < ctx.quality.acceptable) return BoundaryFlipFailure::QualityLoss;
    if (quality_mode && !(new_quality > old_quality)) return BoundaryFlipFailure::QualityLoss;
    if (!plan_cavity(mesh, plan)) return BoundaryFlipFailure::NotManifold;
    apply_cavity(mesh, plan);
    if (options.valences) options.valences->flipped(a, b, c, d);
    return BoundaryFlipFailure::None;
}

}  // namespace mavr::ops
