// The sizing grid: node labels by rasterising the reference's material tets,
// the distance field with CGAL's AABB tree, the user fields, the minimum, the
// gradation bound. See include/mavr/sizing.hpp.
#include "geometry/triangle_tree.hpp"

#include <mavr/sizing.hpp>
#include <mavr/tet_mesh.hpp>

#include <Eigen/Dense>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <set>

namespace mavr {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Width of the boundary band held at l_B: half a cell diagonal, at most a
/// quarter of l_B (a wider band only adds a layer of l_B tets: hand.mesh,
/// whose cells are ~l_B, went from 0.14 to 0.44 of the uniform tets).
constexpr double kBandCells = 0.5;
constexpr double kBandBoundary = 0.25;

bool positive_size(double h) { return std::isfinite(h) && h > 0; }

void check_size(double h, const std::string& what) {
    if (!positive_size(h)) throw Error(fmt::format("{}: the size must be a positive number (got {})", what, h));
}

std::string point_text(const Vec3& p) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", p.x(), p.y(), p.z()); }

/// Calls f(node index, barycentric coordinates) for every grid node inside tet
/// (a, b, c, d) (closed, with a small tolerance).
template <class Grid, class F>
void rasterize_tet(const Grid& g, const std::array<Vec3, 4>& c, F&& f) {
    Eigen::Matrix3d m;
    m.col(0) = c[1] - c[0];
    m.col(1) = c[2] - c[0];
    m.col(2) = c[3] - c[0];
    const double det = m.determinant();
    if (!(std::abs(det) > 0)) return;
    const Eigen::Matrix3d inv = m.inverse();
    Vec3 lo = c[0], hi = c[0];
    for (int k = 1; k < 4; ++k) {
        lo = lo.cwiseMin(c[k]);
        hi = hi.cwiseMax(c[k]);
    }
    std::array<int, 3> i0, i1;
    for (int a = 0; a < 3; ++a) {
        i0[a] = std::max(0, static_cast<int>(std::ceil((lo[a] - g.origin[a]) / g.cell - 1e-9)));
        i1[a] = std::min(g.dims[a] - 1, static_cast<int>(std::floor((hi[a] - g.origin[a]) / g.cell + 1e-9)));
    }
    constexpr double eps = 1e-9;
    for (int k = i0[2]; k <= i1[2]; ++k)
        for (int j = i0[1]; j <= i1[1]; ++j)
            for (int i = i0[0]; i <= i1[0]; ++i) {
                const Vec3 p = g.origin + g.cell * Vec3(i, j, k);
                const Vec3 l = inv * (p - c[0]);
                const double l0 = 1.0 - l.sum();
                if (l.minCoeff() >= -eps && l0 >= -eps) f(g.index(i, j, k), Eigen::Vector4d(l0, l[0], l[1], l[2]));
            }
}

struct GridGeometry {
    std::array<int, 3> dims{0, 0, 0};
    Vec3 origin = Vec3::Zero();
    double cell = 1.0;
    std::size_t index(int i, int j, int k) const {
        return static_cast<std::size_t>(i) +
               static_cast<std::size_t>(dims[0]) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(dims[1]) * k);
    }
    std::size_t size() const { return static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]; }
    Vec3 position(std::size_t n) const {
        const auto i = static_cast<int>(n % dims[0]);
        const auto j = static_cast<int>((n / dims[0]) % dims[1]);
        const auto k = static_cast<int>(n / (static_cast<std::size_t>(dims[0]) * dims[1]));
        return origin + cell * Vec3(i, j, k);
    }
};

GridGeometry make_grid(const Vec3& lo_in, const Vec3& hi_in, int cells) {
    if (cells < 1) throw Error(fmt::format("--distance-grid: must be at least 1 (got {})", cells));
    const Vec3 diag = hi_in - lo_in;
    const double margin = 0.05 * diag.norm() + 1e-12;  // "slightly enlarged" (covers the imaginary layer)
    const Vec3 lo = lo_in - Vec3::Constant(margin), hi = hi_in + Vec3::Constant(margin);
    GridGeometry g;
    g.origin = lo;
    g.cell = (hi - lo).maxCoeff() / cells;
    for (int a = 0; a < 3; ++a) g.dims[a] = std::max(2, static_cast<int>(std::ceil((hi[a] - lo[a]) / g.cell - 1e-9)) + 1);
    return g;
}

double trilinear(const std::vector<double>& v, const GridGeometry& g, const Vec3& x) {
    double t[3];
    int i[3];
    for (int a = 0; a < 3; ++a) {
        const double u = std::clamp((x[a] - g.origin[a]) / g.cell, 0.0, static_cast<double>(g.dims[a] - 1));
        i[a] = std::min(static_cast<int>(u), g.dims[a] - 2);
        t[a] = u - i[a];
    }
    const std::size_t sx = 1, sy = static_cast<std::size_t>(g.dims[0]), sz = sy * g.dims[1];
    const std::size_t n = g.index(i[0], i[1], i[2]);
    auto lerp = [](double a, double b, double s) { return a + (b - a) * s; };
    const double c00 = lerp(v[n], v[n + sx], t[0]), c10 = lerp(v[n + sy], v[n + sy + sx], t[0]);
    const double c01 = lerp(v[n + sz], v[n + sz + sx], t[0]), c11 = lerp(v[n + sz + sy], v[n + sz + sy + sx], t[0]);
    return lerp(lerp(c00, c10, t[1]), lerp(c01, c11, t[1]), t[2]);
}

/// Interface facets of the reference: two different labels, a material on one
/// side (the outer boundary, against the dummy or the background, included).
std::vector<std::array<Vec3, 3>> interface_facets(const TetMesh& mesh) {
    std::vector<std::array<Vec3, 3>> facets;
    mesh.for_each_face([&](TetId t, int i) {
        const Label l1 = mesh.label(t), l2 = mesh.label(mesh.neighbor(t, i));
        if (l1 == l2 || std::max(l1, l2) <= 0) return;
        std::array<Vec3, 3> f;
        for (int k = 0; k < 3; ++k) f[k] = mesh.position(mesh.vertex(t, kTetFace[i][k]));
        facets.push_back(f);
    });
    return facets;
}

/// Unsigned distance from every node to the facets.
///
/// Nodes of the cells the facets' boxes touch (the band around the surface)
/// get their exact closest facet from CGAL's AABB tree (each query hinted
/// with the previous band node's answer). Every other node takes, among the
/// closest facets of its 26 neighbours, the nearest one (exact point-triangle
/// distance), propagated by forward and backward raster sweeps (twice): a
/// closest-feature distance transform. It is exact wherever a node's closest
/// facet is also a neighbour's, which holds except near the medial axis,
/// where it can only overestimate by a fraction of a cell.
std::vector<double> distances(const GridGeometry& g, const std::vector<std::array<Vec3, 3>>& facets) {
    using K = detail::TreeKernel;
    using Triangle = detail::TreeTriangle;
    using Tree = detail::TriangleTree;
    std::vector<Triangle> triangles;
    triangles.reserve(facets.size());
    for (const auto& f : facets) {
        Triangle t(K::Point_3(f[0].x(), f[0].y(), f[0].z()), K::Point_3(f[1].x(), f[1].y(), f[1].z()),
                   K::Point_3(f[2].x(), f[2].y(), f[2].z()));
        if (!t.is_degenerate()) triangles.push_back(t);
    }
    if (triangles.empty()) throw Error("sizing: the mesh has no interface facet to measure distances from");
    const std::size_t n_nodes = g.size();
    constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> closest(n_nodes, kNone);
    std::vector<double> d2(n_nodes, kInf);

    // the band: nodes of the cells each facet's box touches
    std::vector<char> band(n_nodes, 0);
    for (const Triangle& t : triangles) {
        const auto box = t.bbox();
        int i0[3], i1[3];
        for (int a = 0; a < 3; ++a) {
            i0[a] = std::clamp(static_cast<int>(std::floor((box.min(a) - g.origin[a]) / g.cell)), 0, g.dims[a] - 1);
            i1[a] = std::clamp(static_cast<int>(std::ceil((box.max(a) - g.origin[a]) / g.cell)), 0, g.dims[a] - 1);
        }
        for (int k = i0[2]; k <= i1[2]; ++k)
            for (int j = i0[1]; j <= i1[1]; ++j)
                for (int i = i0[0]; i <= i1[0]; ++i) band[g.index(i, j, k)] = 1;
    }
    Tree tree(triangles.begin(), triangles.end());
    tree.build();
    std::optional<Tree::Point_and_primitive_id> hint;
    for (std::size_t n = 0; n < n_nodes; ++n) {
        if (!band[n]) continue;
        const Vec3 p = g.position(n);
        const K::Point_3 q(p.x(), p.y(), p.z());
        hint = hint ? tree.closest_point_and_primitive(q, *hint) : tree.closest_point_and_primitive(q);
        closest[n] = static_cast<std::uint32_t>(hint->second - triangles.cbegin());
        d2[n] = CGAL::squared_distance(q, hint->first);
    }

    // closest-facet propagation: forward sweeps look at the 13 neighbours
    // before the node in raster order, backward sweeps at the 13 after it
    std::vector<std::array<int, 3>> before;
    for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di)
                if (dk < 0 || (dk == 0 && (dj < 0 || (dj == 0 && di < 0)))) before.push_back({di, dj, dk});
    std::vector<std::ptrdiff_t> step;  // linear offsets of `before`
    for (const auto& o : before)
        step.push_back(o[0] + static_cast<std::ptrdiff_t>(g.dims[0]) * (o[1] + static_cast<std::ptrdiff_t>(g.dims[1]) * o[2]));
    auto relax = [&](int i, int j, int k, int sign) {
        const std::size_t n = g.index(i, j, k);
        if (band[n]) return;
        const bool border = i == 0 || j == 0 || k == 0 || i == g.dims[0] - 1 || j == g.dims[1] - 1 || k == g.dims[2] - 1;
        std::uint32_t tried[4] = {closest[n], kNone, kNone, kNone};
        int ntried = 1;
        std::optional<K::Point_3> q;
        for (std::size_t m = 0; m < before.size(); ++m) {
            if (border) {
                const auto& o = before[m];
                const int a = i + sign * o[0], b = j + sign * o[1], c = k + sign * o[2];
                if (a < 0 || b < 0 || c < 0 || a >= g.dims[0] || b >= g.dims[1] || c >= g.dims[2]) continue;
            }
            const std::uint32_t f = closest[static_cast<std::size_t>(static_cast<std::ptrdiff_t>(n) + sign * step[m])];
            if (f == kNone || std::find(tried, tried + ntried, f) != tried + ntried) continue;
            if (ntried < 4) tried[ntried++] = f;
            if (!q) {
                const Vec3 p = g.origin + g.cell * Vec3(i, j, k);
                q.emplace(p.x(), p.y(), p.z());
            }
            const double e = CGAL::squared_distance(*q, triangles[f]);
            if (e < d2[n]) {
                d2[n] = e;
                closest[n] = f;
            }
        }
    };
    for (int round = 0; round < 2; ++round) {
        for (int k = 0; k < g.dims[2]; ++k)
            for (int j = 0; j < g.dims[1]; ++j)
                for (int i = 0; i < g.dims[0]; ++i) relax(i, j, k, +1);
        for (int k = g.dims[2] - 1; k >= 0; --k)
            for (int j = g.dims[1] - 1; j >= 0; --j)
                for (int i = g.dims[0] - 1; i >= 0; --i) relax(i, j, k, -1);
    }
    std::vector<double> d(n_nodes);
    for (std::size_t n = 0; n < n_nodes; ++n) {
        if (closest[n] == kNone) {  // not reached by the sweeps (cannot happen with a band; kept exact anyway)
            const Vec3 p = g.position(n);
            const K::Point_3 q(p.x(), p.y(), p.z());
            d2[n] = CGAL::squared_distance(q, tree.closest_point(q));
        }
        d[n] = std::sqrt(d2[n]);
    }
    return d;
}

}  // namespace

double mean_interface_edge_length(const TetMesh& mesh) {
    std::vector<std::array<std::uint32_t, 2>> edges;
    mesh.for_each_face([&](TetId t, int i) {
        const Label l1 = mesh.label(t), l2 = mesh.label(mesh.neighbor(t, i));
        if (l1 == l2 || std::max(l1, l2) <= 0) return;
        for (int k = 0; k < 3; ++k) {
            std::uint32_t x = mesh.vertex(t, kTetFace[i][k]).value, y = mesh.vertex(t, kTetFace[i][(k + 1) % 3]).value;
            edges.push_back(x < y ? std::array{x, y} : std::array{y, x});
        }
    });
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    if (edges.empty()) return 0.0;
    double total = 0;
    for (const auto& e : edges) total += (mesh.position(VertexId(e[0])) - mesh.position(VertexId(e[1]))).norm();
    return total / static_cast<double>(edges.size());
}

// ---- SizingRegion / SizingSpec ---------------------------------------------

bool SizingRegion::contains(const Vec3& x) const {
    if (shape == Shape::Sphere) return (x - centre).squaredNorm() <= radius * radius;
    return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
}

void SizingSpec::validate() const {
    auto opt = [](double v, const char* name) {
        if (v != 0.0) check_size(v, name);
    };
    opt(uniform, "--size");
    opt(uniform_rel, "--size-rel");
    opt(boundary, "--size-boundary");
    opt(volume, "--size-volume");
    opt(boundary_rel, "--size-boundary-rel");
    opt(volume_rel, "--size-volume-rel");
    if (boundary > 0 && boundary_rel > 0) throw Error("--size-boundary and --size-boundary-rel exclude each other");
    if (volume > 0 && volume_rel > 0) throw Error("--size-volume and --size-volume-rel exclude each other");
    if (has_distance() && !(boundary > 0 || boundary_rel > 0))
        throw Error("the distance field needs the boundary size: give --size-boundary L or --size-boundary-rel S");
    if (has_distance() && !(volume > 0 || volume_rel > 0))
        throw Error("the distance field needs the volume size: give --size-volume L or --size-volume-rel S");
    if (distance_grid < 1 || distance_grid > 4096)
        throw Error(fmt::format("--distance-grid: must be between 1 and 4096 cells (got {})", distance_grid));
    for (const auto& [label, h] : label_sizes) check_size(h, fmt::format("--label-size {}", label));
    for (const auto& r : regions) check_size(r.size, fmt::format("--size-region {}", r.text));
    if (gradation && *gradation != 0.0 && !(std::isfinite(*gradation) && *gradation >= 1.0))
        throw Error(fmt::format("--gradation: must be a number >= 1, or 0 for none (got {})", *gradation));
    if (background && background->values.size() != background->mesh.points.size())
        throw Error(fmt::format("{}: {} sizes for {} vertices", background->name, background->values.size(),
                                background->mesh.points.size()));
}

// ---- gradation -------------------------------------------------------------

void apply_gradation(std::vector<double>& h, const std::array<int, 3>& dims, double cell, double gradation) {
    if (!(gradation >= 1.0)) return;
    const double slope = (gradation - 1.0) * cell;
    GridGeometry g;
    g.dims = dims;
    struct Offset { int di, dj, dk; double w; };
    std::vector<Offset> offsets;
    for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di)
                if (di || dj || dk) offsets.push_back({di, dj, dk, slope * std::sqrt(double(di * di + dj * dj + dk * dk))});
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    for (std::size_t n = 0; n < h.size(); ++n) heap.push({h[n], n});
    while (!heap.empty()) {
        const auto [v, n] = heap.top();
        heap.pop();
        if (v > h[n]) continue;  // stale
        const int i = static_cast<int>(n % dims[0]), j = static_cast<int>((n / dims[0]) % dims[1]),
                  k = static_cast<int>(n / (static_cast<std::size_t>(dims[0]) * dims[1]));
        for (const Offset& o : offsets) {
            const int a = i + o.di, b = j + o.dj, c = k + o.dk;
            if (a < 0 || b < 0 || c < 0 || a >= dims[0] || b >= dims[1] || c >= dims[2]) continue;
            const std::size_t m = g.index(a, b, c);
            if (v + o.w < h[m]) {
                h[m] = v + o.w;
                heap.push({h[m], m});
            }
        }
    }
}

// ---- SizingField -------------------------------------------------------------

struct SizingBuilder {
    static SizingField make(const GridGeometry& g, std::vector<double> values) {
        SizingField f;
        f.dims_ = g.dims;
        f.origin_ = g.origin;
        f.cell_ = g.cell;
        f.values_ = std::make_shared<std::vector<double>>(std::move(values));
        return f;
    }
    static GridGeometry geometry(const SizingField& f) {
        GridGeometry g;
        g.dims = f.dims_;
        g.origin = f.origin_;
        g.cell = f.cell_;
        return g;
    }
    static void set_extra(SizingField& f, std::vector<float> distance, std::vector<Label> labels, const SizingStats& s) {
        f.distance_ = std::move(distance);
        f.labels_ = std::move(labels);
        f.stats_ = s;
    }
};

SizingField SizingField::constant(const Vec3& lo, const Vec3& hi, int cells, double size) {
    check_size(size, "sizing");
    const GridGeometry g = make_grid(lo, hi, cells);
    SizingField f = SizingBuilder::make(g, std::vector<double>(g.size(), size));
    SizingStats s;
    s.min_size = s.max_size = size;
    s.nodes = g.dims;
    f.stats_ = s;
    return f;
}

double SizingField::operator()(const Vec3& x) const { return trilinear(*values_, SizingBuilder::geometry(*this), x); }

SizingFunction SizingField::function() const {
    return [values = values_, g = SizingBuilder::geometry(*this)](const Vec3& x) { return trilinear(*values, g, x); };
}

SizingField SizingField::build(const MeshData& reference, const SizingSpec& spec) {
    return build(TetMesh::from_mesh_data(reference), spec);
}

SizingField SizingField::build(const TetMesh& mesh, const SizingSpec& spec) {
    const auto t0 = Clock::now();
    spec.validate();
    SizingStats stats;

    // Box of the real vertices, materials and labels present.
    Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
    Vec3 mlo = lo, mhi = hi;  // materials only
    std::set<Label> materials;
    mesh.for_each_tet([&](TetId t) {
        if (mesh.is_dummy(t)) return;
        const bool material = mesh.label(t) > 0;
        if (material) materials.insert(mesh.label(t));
        for (VertexId v : mesh.vertices(t)) {
            lo = lo.cwiseMin(mesh.position(v));
            hi = hi.cwiseMax(mesh.position(v));
            if (material) {
                mlo = mlo.cwiseMin(mesh.position(v));
                mhi = mhi.cwiseMax(mesh.position(v));
            }
        }
    });
    if (materials.empty()) throw Error("sizing: the mesh has no material tet");
    const GridGeometry g = make_grid(lo, hi, spec.distance_grid);
    stats.nodes = g.dims;
    const std::size_t n_nodes = g.size();
    if (n_nodes > 200'000'000) throw Error(fmt::format("--distance-grid {}: {} nodes is too many", spec.distance_grid, n_nodes));

    // Node labels: the material tet holding each node (0: none).
    std::vector<Label> labels(n_nodes, 0);
    mesh.for_each_tet([&](TetId t) {
        const Label l = mesh.label(t);
        if (l <= 0) return;
        rasterize_tet(g, mesh.corners(t), [&](std::size_t n, const Eigen::Vector4d&) { labels[n] = l; });
    });

    stats.l0 = mean_interface_edge_length(mesh);
    auto need_l0 = [&](const char* what) {
        if (!(stats.l0 > 0)) throw Error(fmt::format("{}: the mesh has no interface edge to compute l_0 from", what));
        return stats.l0;
    };

    std::vector<double> h(n_nodes, kInf);
    if (spec.uniform > 0) std::fill(h.begin(), h.end(), spec.uniform);
    else if (spec.uniform_rel > 0) std::fill(h.begin(), h.end(), spec.uniform_rel * need_l0("--size-rel"));

    // Distance field (section 4.7).
    std::vector<float> dnorm;
    if (spec.has_distance()) {
        const double lb = spec.boundary > 0 ? spec.boundary : spec.boundary_rel * need_l0("--size-boundary-rel");
        const double lv = spec.volume > 0 ? spec.volume : spec.volume_rel * lb;
        stats.boundary = lb;
        stats.volume = lv;
        const auto td = Clock::now();
        const auto facets = interface_facets(mesh);
        stats.interface_facets = facets.size();
        const std::vector<double> d = distances(g, facets);
        stats.distance_seconds = seconds_since(td);
        double dmax = 0;
        for (std::size_t n = 0; n < n_nodes; ++n)
            if (labels[n] > 0) dmax = std::max(dmax, d[n]);
        if (!(dmax > 0)) dmax = *std::max_element(d.begin(), d.end());
        stats.distance_max = dmax;
        // The boundary band: D = 0 up to half a cell diagonal from the facets.
        // Every corner of a cell holding an interface point lies within a
        // cell diagonal of it, so on the interfaces the interpolated field is
        // off l_B by at most the slope times (cell diagonal - band), instead
        // of the slope times a whole diagonal (the trilinear interpolation of
        // an unsigned distance does not vanish on the surface).
        const double band = std::min({kBandCells * std::sqrt(3.0) * g.cell, kBandBoundary * lb, 0.5 * dmax});
        stats.band = band;
        dnorm.resize(n_nodes);
        for (std::size_t n = 0; n < n_nodes; ++n) {
            const double D = dmax > band ? std::clamp((d[n] - band) / (dmax - band), 0.0, 1.0) : 0.0;
            dnorm[n] = static_cast<float>(D);
            h[n] = std::min(h[n], (lv - lb) * D + lb);
        }
    }

    // Per-material sizes.
    for (const auto& [label, size] : spec.label_sizes) {
        if (!materials.count(label)) {
            std::string list;
            for (Label l : materials) list += (list.empty() ? "" : ", ") + std::to_string(l);
            throw Error(fmt::format("--label-size: label {} is not a material of the mesh (materials: {})", label, list));
        }
    }
    if (!spec.label_sizes.empty()) {
        bool found_any = false;
        for (std::size_t n = 0; n < n_nodes; ++n) {
            const auto it = spec.label_sizes.find(labels[n]);
            if (it != spec.label_sizes.end()) {
                h[n] = std::min(h[n], it->second);
                found_any = true;
            }
        }
        if (!found_any)
            throw Error(fmt::format("--label-size: no node of the sizing grid (cell {:.4g}) lies in the listed "
                                    "materials; raise --distance-grid", g.cell));
    }

    // Sizing image (trilinear in voxel space, physical coordinates).
    if (spec.image) {
        const ScalarImage& im = *spec.image;
        const std::string& name = spec.image_name.empty() ? std::string("sizing image") : spec.image_name;
        for (std::size_t n = 0; n < im.values.size(); ++n)
            if (!positive_size(im.values[n])) {
                const auto i = static_cast<std::int64_t>(n) % im.dims[0], j = (static_cast<std::int64_t>(n) / im.dims[0]) % im.dims[1],
                           k = static_cast<std::int64_t>(n) / (im.dims[0] * im.dims[1]);
                throw Error(fmt::format("{}: voxel ({}, {}, {}) holds size {}: sizes must be positive", name, i, j, k,
                                        im.values[n]));
            }
        Eigen::Matrix3d m = im.direction * im.spacing.asDiagonal();
        if (!(std::abs(m.determinant()) > 0)) throw Error(fmt::format("{}: degenerate voxel axes", name));
        const Eigen::Matrix3d inv = m.inverse();
        auto to_voxel = [&](const Vec3& x) { return Vec3(inv * (x - im.origin)); };
        // coverage: every material vertex inside the voxel box (half a voxel around the centres)
        mesh.for_each_tet([&](TetId t) {
            if (mesh.label(t) <= 0) return;
            for (VertexId v : mesh.vertices(t)) {
                const Vec3 u = to_voxel(mesh.position(v));
                for (int a = 0; a < 3; ++a)
                    if (!(u[a] >= -0.5 - 1e-6 && u[a] <= static_cast<double>(im.dims[a]) - 0.5 + 1e-6))
                        throw Error(fmt::format("{} does not cover the mesh: vertex {} is outside the image", name,
                                                point_text(mesh.position(v))));
            }
        });
        for (std::size_t n = 0; n < n_nodes; ++n) {
            const Vec3 u = to_voxel(g.position(n));
            double t[3];
            std::int64_t i[3];
            for (int a = 0; a < 3; ++a) {
                const double c = std::clamp(u[a], 0.0, static_cast<double>(im.dims[a] - 1));
                i[a] = std::min<std::int64_t>(static_cast<std::int64_t>(c), std::max<std::int64_t>(0, im.dims[a] - 2));
                t[a] = im.dims[a] > 1 ? c - static_cast<double>(i[a]) : 0.0;
            }
            double v = 0;
            for (int c = 0; c < 8; ++c) {
                double w = 1;
                std::int64_t idx[3];
                for (int a = 0; a < 3; ++a) {
                    const int bit = (c >> a) & 1;
                    idx[a] = std::min(i[a] + bit, im.dims[a] - 1);
                    w *= bit ? t[a] : 1.0 - t[a];
                }
                if (w > 0) v += w * im.at(idx[0], idx[1], idx[2]);
            }
            h[n] = std::min(h[n], v);
        }
    }

    // Background mesh with per-vertex sizes (barycentric in its tets).
    if (spec.background) {
        const BackgroundSizing& bg = *spec.background;
        for (std::size_t v = 0; v < bg.values.size(); ++v)
            if (!positive_size(bg.values[v]))
                throw Error(fmt::format("{}: vertex {} has size {}: sizes must be positive", bg.name, v + 1, bg.values[v]));
        if (bg.mesh.tets.empty()) throw Error(fmt::format("{}: the background mesh has no tetrahedron", bg.name));
        std::vector<double> hb(n_nodes, kInf);
        std::vector<char> covered(n_nodes, 0);
        Vec3 blo = Vec3::Constant(kInf), bhi = Vec3::Constant(-kInf);
        for (const auto& tet : bg.mesh.tets) {
            std::array<Vec3, 4> c;
            for (int k = 0; k < 4; ++k) {
                if (tet[k] >= bg.mesh.points.size()) throw Error(fmt::format("{}: vertex index out of range", bg.name));
                c[k] = bg.mesh.points[tet[k]];
                blo = blo.cwiseMin(c[k]);
                bhi = bhi.cwiseMax(c[k]);
            }
            rasterize_tet(g, c, [&](std::size_t n, const Eigen::Vector4d& w) {
                double v = 0;
                for (int k = 0; k < 4; ++k) v += std::max(0.0, w[k]) * bg.values[tet[k]];
                v /= std::max(1e-300, w.cwiseMax(0.0).sum());
                if (!covered[n] || v < hb[n]) hb[n] = v;
                covered[n] = 1;
            });
        }
        const double tol = 1e-6 * (mhi - mlo).norm();
        for (int a = 0; a < 3; ++a)
            if (mlo[a] < blo[a] - tol || mhi[a] > bhi[a] + tol)
                throw Error(fmt::format("{} does not cover the mesh: the mesh spans {} - {}, the background mesh {} - {}",
                                        bg.name, point_text(mlo), point_text(mhi), point_text(blo), point_text(bhi)));
        for (std::size_t n = 0; n < n_nodes; ++n) {
            if (labels[n] > 0 && !covered[n])
                throw Error(fmt::format("{} does not cover the mesh: point {} of material {} is outside every tet",
                                        bg.name, point_text(g.position(n)), labels[n]));
            if (covered[n]) h[n] = std::min(h[n], hb[n]);
        }
    }

    // Regions of interest.
    for (const SizingRegion& r : spec.regions) {
        bool any = false;
        for (std::size_t n = 0; n < n_nodes; ++n)
            if (r.contains(g.position(n))) {
                h[n] = std::min(h[n], r.size);
                any = true;
            }
        if (!any)
            throw Error(fmt::format("--size-region {}: holds no node of the sizing grid (cell {:.4g}); enlarge it or "
                                    "raise --distance-grid",
                                    r.text, g.cell));
    }

    // Nodes no field covers take the largest size of the grid.
    double hmax = 0;
    for (double v : h)
        if (std::isfinite(v)) hmax = std::max(hmax, v);
    if (!(hmax > 0)) throw Error("sizing: no size given (use --size, --size-boundary/--size-volume or a user field)");
    for (double& v : h)
        if (!std::isfinite(v)) v = hmax;

    stats.gradation = spec.effective_gradation();
    if (stats.gradation > 0) apply_gradation(h, g.dims, g.cell, stats.gradation);

    stats.min_size = *std::min_element(h.begin(), h.end());
    stats.max_size = *std::max_element(h.begin(), h.end());
    SizingField f = SizingBuilder::make(g, std::move(h));
    stats.seconds = seconds_since(t0);
    SizingBuilder::set_extra(f, std::move(dnorm), std::move(labels), stats);
    return f;
}

}  // namespace mavr
