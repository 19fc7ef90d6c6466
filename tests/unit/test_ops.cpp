// Unit tests of the local operations on small hand-made configurations: after
// every operation the whole mesh is validated (adjacency, conformity, exact
// orientation) and its topological signature compared with the one before.
#include "geometry/closest_point.hpp"
#include "geometry/feature_curves.hpp"
#include "geometry/mls.hpp"
#include "geometry/tet_shape.hpp"
#include "ops/boundary_flip.hpp"
#include "ops/collapse.hpp"
#include "ops/deviation.hpp"
#include "ops/flip.hpp"
#include "ops/insert_point.hpp"
#include "ops/smooth.hpp"
#include "ops/split.hpp"
#include "remesh/feature_complex.hpp"
#include "remesh/interface_fit.hpp"
#include "remesh/low_quality.hpp"
#include "remesh/sliver_removal.hpp"

#include <mavr/quality.hpp>
#include <mavr/tet_mesh.hpp>

#include "support/configurations.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <random>

using namespace mavr;
using namespace mavr::test;

namespace {

/// A mesh, its kinds and an operation context with a uniform target.
struct Fixture {
    TetMesh mesh;
    std::vector<VertexKind> kinds;
    ops::OpContext ctx;
    TopologySignature signature;

    explicit Fixture(const MeshData& data, double target = 1.0)
        : mesh(TetMesh::from_mesh_data(data)),
          kinds(classify_all(mesh)),
          ctx{.mesh = mesh, .kinds = kinds, .target = [target](const Vec3&) { return target; }},
          signature(topology_signature(mesh.to_mesh_data())) {}

    void expect_valid_and_same_topology() const {
        const auto report = mesh.validate();
        EXPECT_TRUE(report.ok()) << report.summary();
        EXPECT_EQ(to_json(topology_signature(mesh.to_mesh_data())).dump(), to_json(signature).dump());
    }
    std::size_t material_tets() const {
        std::size_t n = 0;
        mesh.for_each_tet([&](TetId t) { n += mesh.label(t) > 0; });
        return n;
    }
};

/// A labeled grid of n^3 cubes, 5 tets each (alternating so they conform),
/// labels from `label(i, j, k)`.
template <class F> MeshData cube_grid(int n, F label) {
    MeshData m;
    auto id = [n](int i, int j, int k) { return static_cast<std::uint32_t>(i + (n + 1) * (j + (n + 1) * k)); };
    for (int k = 0; k <= n; ++k)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) m.points.emplace_back(i, j, k);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                auto c = [&](int b) { return id(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1)); };
                const Label l = label(i, j, k);
                const bool even = (i + j + k) % 2 == 0;
                const std::array<std::array<int, 4>, 5> pattern =
                    even ? std::array<std::array<int, 4>, 5>{{{1, 2, 4, 7}, {0, 1, 2, 4}, {3, 1, 2, 7}, {5, 1, 4, 7}, {6, 2, 4, 7}}}
                         : std::array<std::array<int, 4>, 5>{{{0, 3, 5, 6}, {1, 0, 3, 5}, {2, 0, 3, 6}, {4, 0, 5, 6}, {7, 3, 5, 6}}};
                for (const auto& p : pattern) {
                    m.tets.push_back({c(p[0]), c(p[1]), c(p[2]), c(p[3])});
                    m.tet_labels.push_back(l);
                }
            }
    return m;
}

}  // namespace

// ---- classification --------------------------------------------------------

TEST(FeatureComplex, KindsOfATwoMaterialGrid) {
    // 2x2x2 cubes, left half label 1, right half label 2: the interface is the
    // plane x = 1; its rim on the outer boundary is a 1-junction {dummy, 1, 2}.
    Fixture f(cube_grid(2, [](int i, int, int) { return i == 0 ? 1 : 2; }));
    EXPECT_EQ(f.ctx.kind(vertex_at(f.mesh, Vec3(1, 1, 1))), VertexKind::Surface);  // interface centre
    EXPECT_EQ(f.ctx.kind(vertex_at(f.mesh, Vec3(1, 0, 1))), VertexKind::Feature);  // rim, middle of a side
    // (1,0,0): the rim turns around the box's edge, but it is one 1-junction
    // (same label set on both sides): a feature vertex, not a corner
    EXPECT_EQ(f.ctx.kind(vertex_at(f.mesh, Vec3(1, 0, 0))), VertexKind::Feature);
    EXPECT_EQ(f.ctx.kind(vertex_at(f.mesh, Vec3(0, 1, 1))), VertexKind::Surface);  // outer boundary face centre
}

TEST(FeatureComplex, PinchedInterfaceVertexIsACorner) {
    // Two cubes of label 1 touching only at the grid's centre vertex.
    Fixture f(cube_grid(2, [](int i, int j, int k) { return (i == j && j == k) ? 1 : 2; }));
    EXPECT_EQ(f.ctx.kind(vertex_at(f.mesh, Vec3(1, 1, 1))), VertexKind::Corner);
}

// ---- split -----------------------------------------------------------------

TEST(Split, VolumeAndBoundaryEdgesKeepTopology) {
    Fixture f(two_material_box(1, 2));
    // the interface edge (1,0,0)-(1,1,1) and a boundary edge of the box
    for (auto [p, q] : {std::pair{Vec3(1, 0, 0), Vec3(1, 1, 0)}, std::pair{Vec3(0, 0, 0), Vec3(1, 0, 0)}}) {
        const VertexId a = vertex_at(f.mesh, p), b = vertex_at(f.mesh, q);
        const TetId t = f.mesh.find_edge(a, b);
        ASSERT_TRUE(t.valid());
        std::vector<TetId> shell;
        f.mesh.edge_shell(a, b, t, shell);
        std::size_t material = 0;
        for (TetId u : shell) material += f.mesh.label(u) > 0;
        const std::size_t before = f.material_tets();
        VertexId m;
        ASSERT_EQ(ops::split_edge(f.ctx, a, b, t, {}, &m), ops::SplitFailure::None);
        f.expect_valid_and_same_topology();
        EXPECT_FALSE(f.mesh.find_edge(a, b).valid());
        EXPECT_TRUE(f.mesh.find_edge(a, m).valid());
        EXPECT_LT((f.mesh.position(m) - 0.5 * (p + q)).norm(), 1e-15);
        EXPECT_EQ(f.material_tets(), before + material);  // each material tet of the shell is halved
    }
}

TEST(Split, SubdivisionGluingIsTheOneFaceMatchingFinds) {
    // plan_subdivision writes the gluing of a stellar subdivision from the old
    // adjacency; plan_cavity finds it by matching the faces. Every edge and
    // every face of a random three-material grid (dummy tets included).
    std::mt19937 rng(7);
    std::vector<Label> labels(27);
    for (auto& l : labels) l = static_cast<Label>(rng() % 3 + 1);
    Fixture f(cube_grid(3, [&](int i, int j, int k) { return labels[i + 3 * (j + 3 * k)]; }));
    auto same_as_matching = [&](const std::vector<TetId>& around, const std::vector<VertexId>& simplex, const Vec3& at) {
        const VertexId p = f.mesh.add_vertex(at);
        ops::CavityPlan direct, matched;
        bool ok = ops::plan_subdivision(f.mesh, around, simplex, p, direct);
        if (ok) {
            matched = direct;
            ok = ops::plan_cavity(f.mesh, matched) && direct.links.size() == matched.links.size();
            for (std::size_t k = 0; ok && k < direct.links.size(); ++k)
                for (int i = 0; i < 4; ++i) {
                    const auto &x = direct.links[k][i], &y = matched.links[k][i];
                    ok = ok && x.to_new == y.to_new && x.tet == y.tet && x.face == y.face;
                }
        }
        f.mesh.remove_vertex(p);
        return ok;
    };
    std::size_t edges = 0, faces = 0;
    f.mesh.for_each_edge([&](TetId t, VertexId a, VertexId b) {
        if (f.mesh.is_dummy(a) || f.mesh.is_dummy(b)) return;
        std::vector<TetId> shell;
        f.mesh.edge_shell(a, b, t, shell);
        EXPECT_TRUE(same_as_matching(shell, {a, b}, 0.5 * (f.mesh.position(a) + f.mesh.position(b))));
        ++edges;
    });
    f.mesh.for_each_face([&](TetId t, int i) {
        std::vector<VertexId> simplex;
        Vec3 centroid = Vec3::Zero();
        for (int k : kTetFace[i]) {
            simplex.push_back(f.mesh.vertex(t, k));
            centroid += f.mesh.position(simplex.back()) / 3.0;
        }
        if (std::any_of(simplex.begin(), simplex.end(), [&](VertexId v) { return f.mesh.is_dummy(v); })) return;
        EXPECT_TRUE(same_as_matching({t, f.mesh.neighbor(t, i)}, simplex, centroid));
        ++faces;
    });
    EXPECT_GT(edges, 100u);
    EXPECT_GT(faces, 200u);
}

TEST(Split, NewVertexTakesTheKindOfTheEdge) {
    Fixture f(two_material_box(1, 2));
    const VertexId a = vertex_at(f.mesh, Vec3(1, 0, 0)), b = vertex_at(f.mesh, Vec3(1, 1, 0));
    VertexId m;
    ASSERT_EQ(ops::split_edge(f.ctx, a, b, f.mesh.find_edge(a, b), {}, &m), ops::SplitFailure::None);
    EXPECT_EQ(f.ctx.kind(m), VertexKind::Feature);  // on the rim {dummy, 1, 2}
}

TEST(Split, ProtectedBoundaryEdgeIsRefused) {
    Fixture f(two_material_box(1, 2));
    const VertexId a = vertex_at(f.mesh, Vec3(1, 0, 0)), b = vertex_at(f.mesh, Vec3(1, 1, 0));
    EXPECT_EQ(ops::split_edge(f.ctx, a, b, f.mesh.find_edge(a, b), {.protect_boundaries = true}),
              ops::SplitFailure::ProtectedBoundary);
}

TEST(Split, ImaginaryEdgeIsNotRefinedUnlessAsked) {
    // Material for x < 2, imaginary (label 0) beyond: an edge deep in the
    // imaginary region is refused by the loop's split, and split when asked.
    Fixture f(cube_grid(4, [](int i, int, int) { return i < 2 ? 1 : 0; }));
    const VertexId a = vertex_at(f.mesh, Vec3(3, 2, 2)), b = vertex_at(f.mesh, Vec3(3, 2, 1));
    ASSERT_TRUE(f.mesh.find_edge(a, b).valid());
    EXPECT_EQ(ops::split_edge(f.ctx, a, b, f.mesh.find_edge(a, b), {}), ops::SplitFailure::NotMaterial);
    EXPECT_EQ(ops::split_edge(f.ctx, a, b, f.mesh.find_edge(a, b), {.require_material = false}),
              ops::SplitFailure::None);
    f.expect_valid_and_same_topology();
}

namespace {
/// The MLS model of the interface {1, 2} as the plane x = 2 + offset (an
/// original interface away from a coarse step's x = 2), normals along +x.
MlsModel offset_plane(double offset) {
    std::vector<Vec3> points;
    std::vector<BoundaryFacet> facets;
    constexpr int n = 12;
    for (int j = 0; j <= n; ++j)
        for (int k = 0; k <= n; ++k) points.emplace_back(2.0 + offset, -1.0 + 6.0 * j / n, -1.0 + 6.0 * k / n);
    auto id = [](int j, int k) { return static_cast<std::uint32_t>(k + (n + 1) * j); };
    for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {  // normals along +x: from label 1 to label 2
            facets.push_back({{id(j, k), id(j + 1, k), id(j + 1, k + 1)}, {1, 2}, true});
            facets.push_back({{id(j, k), id(j + 1, k + 1), id(j, k + 1)}, {1, 2}, true});
        }
    return MlsModel::build(points, facets, {.projection = Projection::Hpss});
}
}  // namespace

TEST(Split, FarProjectionMakesPartOfTheWay) {
    // Interface x = 2 between labels 1 and 2; the MLS model is the plane
    // x = 2 + offset: the projected position inverts a tet of label 2 (they
    // end at x = 3), so the new vertex goes part of the way, not back to the
    // midpoint.
    Fixture f(cube_grid(4, [](int i, int, int) { return i < 2 ? 1 : 2; }));
    constexpr double offset = 1.5;
    const MlsModel mls = offset_plane(offset);
    f.ctx.mls = &mls;
    const Vec3 p(2, 1, 2), q(2, 2, 2);
    const VertexId a = vertex_at(f.mesh, p), b = vertex_at(f.mesh, q);
    ASSERT_TRUE(f.mesh.find_edge(a, b).valid());
    const std::optional<Vec3> projected = mls.project(0.5 * (p + q), {1, 2});
    ASSERT_TRUE(projected);
    ASSERT_NEAR(projected->x(), 2.0 + offset, 1e-6);
    VertexId m;
    ASSERT_EQ(ops::split_edge(f.ctx, a, b, f.mesh.find_edge(a, b), {}, &m), ops::SplitFailure::None);
    f.expect_valid_and_same_topology();
    const Vec3 x = f.mesh.position(m);
    EXPECT_GT(x.x(), 2.0 + 1e-9);
    EXPECT_LT(x.x(), 2.0 + offset - 1e-9);
    EXPECT_NEAR(x.y(), 1.5, 1e-6);  // on the way from the midpoint to the projection
    EXPECT_NEAR(x.z(), 2.0, 1e-6);
}

/// The worst minimum dihedral sine of the material tets around v.
static double ball_worst(const TetMesh& mesh, VertexId v) {
    std::vector<TetId> ball;
    mesh.vertex_ball(v, ball);
    return worst_material_quality(mesh, ball);
}

TEST(Split, ProjectionThatFlattensATetStopsWhereTheQualityHolds) {
    // The MLS plane x = 2 + 0.97: the projected vertex would keep every tet
    // positive, but squash label 2's tets against x = 3. The vertex stops
    // part of the way, where no new tet is under sin(5 degrees) (the grid's
    // tets are well above twice that).
    const MeshData grid = cube_grid(4, [](int i, int, int) { return i < 2 ? 1 : 2; });
    const Vec3 p(2, 1, 2), q(2, 2, 2);
    Fixture plain(grid);
    VertexId m;
    const VertexId pa = vertex_at(plain.mesh, p), pb = vertex_at(plain.mesh, q);
    ASSERT_EQ(ops::split_edge(plain.ctx, pa, pb, plain.mesh.find_edge(pa, pb), {.project = false}, &m),
              ops::SplitFailure::None);
    const double midpoint = ball_worst(plain.mesh, m);

    Fixture f(grid);
    constexpr double offset = 0.97;
    const MlsModel mls = offset_plane(offset);
    f.ctx.mls = &mls;
    const VertexId a = vertex_at(f.mesh, p), b = vertex_at(f.mesh, q);
    ASSERT_EQ(ops::split_edge(f.ctx, a, b, f.mesh.find_edge(a, b), {}, &m), ops::SplitFailure::None);
    f.expect_valid_and_same_topology();
    const Vec3 x = f.mesh.position(m);
    EXPECT_LT(x.x(), 2.0 + offset - 1e-9);  // not all the way
    EXPECT_GT(x.x(), 2.0 + 1e-9);           // but part of it
    EXPECT_GE(ball_worst(f.mesh, m), std::sin(5.0 * 3.14159265358979323846 / 180.0) - 1e-12);
    EXPECT_LT(ball_worst(f.mesh, m), midpoint);  // (it does go off the midpoint)
}

namespace {
/// Three materials meet along the line x = y = 2 (i < 2: 1, else j < 2: 2,
/// else 3) of a 4^3 grid.
MeshData three_material_grid() {
    return cube_grid(4, [](int i, int j, int) { return i < 2 ? 1 : j < 2 ? 2 : 3; });
}
/// That 1-junction as a curve model: the line, leaving it in a V from
/// (2, 2, z0) to (2, 2, z1) through `tip`.
FeatureCurves line_with_a_v(const Vec3& tip, double z0, double z1) {
    const std::vector<Label> labels{1, 2, 3};
    FeatureCurves curves;
    curves.add_segment(labels, Vec3(2, 2, 0), Vec3(2, 2, z0));
    curves.add_segment(labels, Vec3(2, 2, z0), tip);
    curves.add_segment(labels, tip, Vec3(2, 2, z1));
    curves.add_segment(labels, Vec3(2, 2, z1), Vec3(2, 2, 4));
    curves.finalize();
    return curves;
}
}  // namespace

TEST(Split, CurveEdgeIsSplitOnTheSharpTurnOfItsCurve) {
    // The curve leaves the line x = y = 2 between z = 2.3 and 2.7 in a V
    // whose tip (2.15, 2.15, 2.5), turning by 93 degrees, is nearer to the
    // edge's midpoint than to its ends: the new vertex goes there, where the
    // closest point of the curve to the midpoint is on the V's arm.
    Fixture f(three_material_grid());
    const Vec3 tip(2.15, 2.15, 2.5);
    const FeatureCurves curves = line_with_a_v(tip, 2.3, 2.7);
    f.ctx.curves = &curves;
    const VertexId a = vertex_at(f.mesh, Vec3(2, 2, 2)), b = vertex_at(f.mesh, Vec3(2, 2, 3));
    const std::optional<Vec3> closest = curves.project({1, 2, 3}, Vec3(2, 2, 2.5));
    ASSERT_TRUE(closest);
    ASSERT_GT((*closest - tip).norm(), 0.01);
    VertexId m;
    ASSERT_EQ(ops::split_edge(f.ctx, a, b, f.mesh.find_edge(a, b), {}, &m), ops::SplitFailure::None);
    f.expect_valid_and_same_topology();
    EXPECT_LT((f.mesh.position(m) - tip).norm(), 1e-12);
    EXPECT_EQ(f.ctx.kind(m), VertexKind::Feature);
}

// ---- interface fit -----------------------------------------------------------

namespace {
/// The plane x = 2 over [0, 4]^2 (where the mesh's interface is) with a bump
/// of height `height` around (y, z) = (2, 2), triangulated, as the interface
/// {1, 2} (normals along +x).
MlsModel bumped_plane(double height) {
    std::vector<Vec3> points;
    std::vector<BoundaryFacet> facets;
    constexpr int n = 48;
    for (int j = 0; j <= n; ++j)
        for (int k = 0; k <= n; ++k) {
            const double y = 4.0 * j / n, z = 4.0 * k / n;
            const double r2 = (y - 2.0) * (y - 2.0) + (z - 2.0) * (z - 2.0);
            points.emplace_back(2.0 + height * std::exp(-r2 / 0.18), y, z);
        }
    auto id = [](int j, int k) { return static_cast<std::uint32_t>(k + (n + 1) * j); };
    for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
            facets.push_back({{id(j, k), id(j + 1, k), id(j + 1, k + 1)}, {1, 2}, true});
            facets.push_back({{id(j, k), id(j + 1, k + 1), id(j, k + 1)}, {1, 2}, true});
        }
    return MlsModel::build(points, facets, {.projection = Projection::Hpss});
}

/// The largest distance from the model's samples of {1, 2} to the mesh's
/// interface between labels 1 and 2 (brute force).
double largest_miss(const TetMesh& mesh, const MlsModel& mls) {
    std::vector<std::array<Vec3, 3>> facets;
    mesh.for_each_face([&](TetId t, int i) {
        const Label a = mesh.label(t), b = mesh.label(mesh.neighbor(t, i));
        if (std::min(a, b) != 1 || std::max(a, b) != 2) return;
        facets.push_back({mesh.position(mesh.vertex(t, kTetFace[i][0])), mesh.position(mesh.vertex(t, kTetFace[i][1])),
                          mesh.position(mesh.vertex(t, kTetFace[i][2]))});
    });
    double worst = 0.0;
    for (const Vec3& s : mls.samples({1, 2})) {
        double d = std::numeric_limits<double>::infinity();
        for (const auto& f : facets) d = std::min(d, (closest_on_triangle(s, f[0], f[1], f[2]) - s).norm());
        worst = std::max(worst, d);
    }
    return worst;
}
}  // namespace

TEST(InterfaceFit, VertexIsPulledOntoAPartOfTheModelTheInterfaceMisses) {
    // Interface x = 2; the model has a narrow bump of height 0.5 on it at
    // (2, 2, 2), a vertex of the mesh: the samples on the bump are farther
    // than a quarter of the target (1) from the interface and pull the vertex
    // towards the bump's top.
    Fixture f(cube_grid(4, [](int i, int, int) { return i < 2 ? 1 : 2; }));
    const MlsModel mls = bumped_plane(0.5);
    f.ctx.mls = &mls;
    const double before = largest_miss(f.mesh, mls);
    ASSERT_GT(before, 0.45);
    const VertexId v = vertex_at(f.mesh, Vec3(2, 2, 2));
    ASSERT_EQ(f.ctx.kind(v), VertexKind::Surface);
    EXPECT_GE(fit_interfaces_to_samples(f.ctx), 1u);
    f.expect_valid_and_same_topology();
    EXPECT_GT(f.mesh.position(v).x(), 2.1);  // towards the bump's top
    EXPECT_LT(largest_miss(f.mesh, mls), before - 0.1);
}

TEST(InterfaceFit, InterfaceOnTheModelDoesNotMove) {
    Fixture f(cube_grid(4, [](int i, int, int) { return i < 2 ? 1 : 2; }));
    const MlsModel mls = bumped_plane(0.0);
    f.ctx.mls = &mls;
    const TetMesh before = f.mesh;
    EXPECT_EQ(fit_interfaces_to_samples(f.ctx), 0u);
    for (std::size_t v = 0; v < f.mesh.vertex_capacity(); ++v)
        if (f.mesh.is_alive(VertexId(v)) && !f.mesh.is_dummy(VertexId(v)))
            EXPECT_EQ(f.mesh.position(VertexId(v)), before.position(VertexId(v)));
}

// ---- collapse: Table 1 -----------------------------------------------------

namespace {
// A 4x4x4 grid with an inner 2x2x2 block of label 2 in label 1, refined so
// that volume, surface, feature and corner vertices all exist.
MeshData block_in_box() {
    return cube_grid(4, [](int i, int j, int k) { return (i >= 1 && i <= 2 && j >= 1 && j <= 2 && k >= 1 && k <= 2) ? 2 : 1; });
}
}  // namespace

TEST(Collapse, SimilarityVolumeEdgeCollapsesToMidpoint) {
    Fixture f(cube_grid(4, [](int, int, int) { return 1; }), 10.0);
    const VertexId a = vertex_at(f.mesh, Vec3(2, 2, 2)), b = vertex_at(f.mesh, Vec3(2, 2, 1));
    ASSERT_EQ(f.ctx.kind(a), VertexKind::Volume);
    ASSERT_EQ(f.ctx.kind(b), VertexKind::Volume);
    ASSERT_TRUE(f.mesh.find_edge(a, b).valid());
    VertexStar sa, sb;
    build_star(f.mesh, a, sa);
    build_star(f.mesh, b, sb);
    EXPECT_EQ(ops::collapse_kind(f.mesh, sa, f.ctx.kind(a), sb, f.ctx.kind(b)), ops::CollapseKind::Midpoint);
    VertexId s;
    ASSERT_EQ(ops::collapse_edge(f.ctx, a, b, {}, &s), ops::CollapseFailure::None);
    f.expect_valid_and_same_topology();
    EXPECT_LT((f.mesh.position(s) - Vec3(2, 2, 1.5)).norm(), 1e-12);
}

TEST(Collapse, InclusionMovesTheVolumeVertexOntoTheBoundary) {
    Fixture f(block_in_box(), 10.0);
    // (1,1,2)... choose a volume vertex of label 1 next to the block's surface
    const VertexId a = vertex_at(f.mesh, Vec3(0, 2, 2)), b = vertex_at(f.mesh, Vec3(1, 2, 2));
    ASSERT_TRUE(f.mesh.find_edge(a, b).valid());
    ASSERT_EQ(f.ctx.kind(b), VertexKind::Surface);
    // a is on the outer boundary (surface of {dummy,1}): a surface vertex of
    // another interface: exclusion
    VertexStar sa, sb;
    build_star(f.mesh, a, sa);
    build_star(f.mesh, b, sb);
    EXPECT_EQ(ops::collapse_kind(f.mesh, sa, f.ctx.kind(a), sb, f.ctx.kind(b)), ops::CollapseKind::Impossible);
    EXPECT_EQ(ops::collapse_edge(f.ctx, a, b), ops::CollapseFailure::Exclusion);
    f.expect_valid_and_same_topology();
}

TEST(Collapse, MixedEdgeMovesOnlyTheVolumeVertex) {
    // 6x6x6 grid, a 2x2x2 block of label 2 at the centre: vertex (1,3,3) is a
    // volume vertex of label 1 and (2,3,3) a surface vertex of the block.
    Fixture f(cube_grid(6, [](int i, int j, int k) { return (i >= 2 && i <= 3 && j >= 2 && j <= 3 && k >= 2 && k <= 3) ? 2 : 1; }), 10.0);
    const VertexId a = vertex_at(f.mesh, Vec3(1, 3, 3)), b = vertex_at(f.mesh, Vec3(2, 3, 3));
    ASSERT_EQ(f.ctx.kind(a), VertexKind::Volume);
    ASSERT_EQ(f.ctx.kind(b), VertexKind::Surface);
    ASSERT_TRUE(f.mesh.find_edge(a, b).valid());
    VertexStar sa, sb;
    build_star(f.mesh, a, sa);
    build_star(f.mesh, b, sb);
    EXPECT_EQ(ops::collapse_kind(f.mesh, sa, f.ctx.kind(a), sb, f.ctx.kind(b)), ops::CollapseKind::OntoB);
    VertexId s;
    ASSERT_EQ(ops::collapse_edge(f.ctx, a, b, {}, &s), ops::CollapseFailure::None);
    EXPECT_EQ(s, b);
    EXPECT_EQ(f.mesh.position(b), Vec3(2, 3, 3));  // the boundary vertex does not move
    f.expect_valid_and_same_topology();
}

TEST(Collapse, CornersNeverMove) {
    // eight octants of eight labels: their common vertex is a 0-junction
    Fixture f(cube_grid(2, [](int i, int j, int k) { return 1 + i + 2 * j + 4 * k; }), 10.0);
    const VertexId corner = vertex_at(f.mesh, Vec3(1, 1, 1));
    ASSERT_EQ(f.ctx.kind(corner), VertexKind::Corner);
    std::vector<VertexId> ring;
    f.mesh.vertex_neighbors(corner, ring);
    for (VertexId w : ring) {
        if (f.mesh.is_dummy(w)) continue;
        VertexId s;
        if (ops::collapse_edge(f.ctx, corner, w, {}, &s) == ops::CollapseFailure::None) {
            EXPECT_EQ(s, corner);
            EXPECT_EQ(f.mesh.position(corner), Vec3(1, 1, 1));
            break;
        }
    }
    f.expect_valid_and_same_topology();
}

TEST(Collapse, TubularRegionIsNotPinched) {
    // Figure 8's case: a thin tube of label 2 whose cross-section is a single
    // facet. Every collapse that would pinch it must be refused, whatever the
    // target; the signature stays.
    Fixture f(cube_grid(3, [](int i, int j, int) { return i == 1 && j == 1 ? 2 : 1; }), 100.0);
    std::size_t done = 0;
    for (int round = 0; round < 20; ++round) {
        std::vector<std::pair<VertexId, VertexId>> edges;  // the mesh must not change while iterating
        f.mesh.for_each_edge([&](TetId, VertexId a, VertexId b) { edges.emplace_back(a, b); });
        for (auto [a, b] : edges) {
            if (f.mesh.is_dummy(a) || f.mesh.is_dummy(b)) continue;
            if (!f.mesh.is_alive(a) || !f.mesh.is_alive(b) || !f.mesh.find_edge(a, b).valid()) continue;
            if (ops::collapse_edge(f.ctx, a, b) == ops::CollapseFailure::None) ++done;
        }
    }
    EXPECT_GT(done, 0u);
    f.expect_valid_and_same_topology();
}

TEST(Collapse, InterfaceTouchingItselfAlongAnEdgeKeepsItsTopology) {
    // Two columns of label 2 that share only a line of edges (and two cubes
    // sharing only a vertex): interface 1-2 touches itself there, four facets
    // around each edge, two labels only, the line's inner vertex a feature
    // vertex (as the kissing sheets of ircad_tets_labled). Every collapse the
    // rules allow, whatever the target, keeps the signature.
    auto label = [](int i, int j, int k) -> Label {
        const bool kiss_edge = ((i == 1 && j == 1) || (i == 2 && j == 2)) && k >= 1 && k <= 2;  // line x = y = 2, z in [1, 3]
        const bool kiss_vertex = (i == 1 && j == 1 && k == 3) || (i == 2 && j == 2 && k == 4);  // vertex (2, 2, 4)
        return kiss_edge || kiss_vertex ? 2 : 1;
    };
    for (double target : {0.9, 3.0, 100.0}) {
        Fixture f(cube_grid(5, label), target);
        for (int round = 0; round < 10; ++round) {
            std::vector<std::pair<VertexId, VertexId>> edges;
            f.mesh.for_each_edge([&](TetId, VertexId a, VertexId b) { edges.emplace_back(a, b); });
            for (auto [a, b] : edges) {
                if (f.mesh.is_dummy(a) || f.mesh.is_dummy(b)) continue;
                if (!f.mesh.is_alive(a) || !f.mesh.is_alive(b) || !f.mesh.find_edge(a, b).valid()) continue;
                if (ops::collapse_edge(f.ctx, a, b) != ops::CollapseFailure::None) continue;
                ASSERT_EQ(to_json(topology_signature(f.mesh.to_mesh_data())).dump(), to_json(f.signature).dump())
                    << "target " << target << ": collapse " << a.value << "-" << b.value;
            }
        }
        f.expect_valid_and_same_topology();
    }
}

TEST(Collapse, EdgeTooLongIsRefused) {
    Fixture f(cube_grid(4, [](int, int, int) { return 1; }), 0.3);  // every new edge would exceed 4/3 * 0.3
    const VertexId a = vertex_at(f.mesh, Vec3(2, 2, 2)), b = vertex_at(f.mesh, Vec3(2, 2, 1));
    EXPECT_EQ(ops::collapse_edge(f.ctx, a, b), ops::CollapseFailure::EdgeTooLong);
}

TEST(Collapse, EdgeLengthTestCountsMaterialEdgesOnly) {
    // The same short target, but the edge and its ring lie in the imaginary
    // region (label 0): test 2 does not apply there (imaginary tets only have
    // to stay valid), so the collapse is not refused for its new edges.
    Fixture f(cube_grid(4, [](int i, int, int) { return i < 2 ? 1 : 0; }), 0.3);
    const VertexId a = vertex_at(f.mesh, Vec3(3, 2, 2)), b = vertex_at(f.mesh, Vec3(3, 2, 1));
    const std::size_t material = f.material_tets();
    const ops::CollapseFailure result = ops::collapse_edge(f.ctx, a, b);
    EXPECT_NE(result, ops::CollapseFailure::EdgeTooLong);
    EXPECT_EQ(result, ops::CollapseFailure::None);
    f.expect_valid_and_same_topology();
    EXPECT_EQ(f.material_tets(), material);
    // a material edge with the same geometry is refused
    const VertexId c = vertex_at(f.mesh, Vec3(1, 2, 2)), d = vertex_at(f.mesh, Vec3(1, 2, 1));
    EXPECT_EQ(ops::collapse_edge(f.ctx, c, d), ops::CollapseFailure::EdgeTooLong);
}

TEST(Collapse, SurfaceCollapsesMayMakeEdgesUpToTheirOwnLimit) {
    // Two surface vertices of the interface x = 2 at a target where the
    // midpoint's farthest ring vertex lies 1.42 targets away: over 4/3, under
    // CollapseLengthLimits::surface (1.5). Refused with the paper's 4/3,
    // not for its length with the default.
    const auto two = [](int i, int, int) { return i < 2 ? 1 : 2; };
    double farthest = 0;
    {
        Fixture f(cube_grid(4, two));
        const VertexId a = vertex_at(f.mesh, Vec3(2, 2, 2)), b = vertex_at(f.mesh, Vec3(2, 2, 1));
        const Vec3 mid = 0.5 * (f.mesh.position(a) + f.mesh.position(b));
        std::vector<VertexId> ring;
        for (VertexId v : {a, b}) {
            f.mesh.vertex_neighbors(v, ring);
            for (VertexId w : ring)
                if (!f.mesh.is_dummy(w) && w != a && w != b) farthest = std::max(farthest, (f.mesh.position(w) - mid).norm());
        }
    }
    const double target = farthest / 1.42;
    ASSERT_LT(1.0, 0.8 * target);  // the edge (length 1) is short
    for (const double limit : {4.0 / 3.0, ops::CollapseLengthLimits{}.surface}) {
        Fixture f(cube_grid(4, two), target);
        f.ctx.length_limits.surface = limit;
        const VertexId a = vertex_at(f.mesh, Vec3(2, 2, 2)), b = vertex_at(f.mesh, Vec3(2, 2, 1));
        ASSERT_EQ(f.ctx.kind(a), VertexKind::Surface);
        ASSERT_EQ(f.ctx.kind(b), VertexKind::Surface);
        const ops::CollapseFailure result = ops::collapse_edge(f.ctx, a, b);
        if (limit < 1.42) EXPECT_EQ(result, ops::CollapseFailure::EdgeTooLong);
        else EXPECT_NE(result, ops::CollapseFailure::EdgeTooLong) << ops::to_string(result);
        f.expect_valid_and_same_topology();
    }
}

/// Interface x = 2 between labels 1 and 2, its vertex (2, 2, 2) pushed `bump`
/// into label 2 (the tip of a thin part, one vertex wide).
MeshData bumped_interface(double bump) {
    MeshData d = cube_grid(4, [](int i, int, int) { return i < 2 ? 1 : 2; });
    d.points[2 + 5 * (2 + 5 * 2)].x() += bump;
    return d;
}

TEST(Collapse, TipOfTheInterfaceIsNotCutOff) {
    // Target 1.7: the tip's edges (1.28) are short and test 2 passes, but the
    // tip, 0.8 off the plane, may not vanish: it is farther than
    // DeviationBounds::collapse (0.25 targets = 0.425) from the facets a
    // midpoint collapse (0.53) or a collapse onto the plane would leave. What
    // may go is the other end, onto the tip.
    for (const double bound : {0.25, 10.0}) {
        Fixture f(bumped_interface(0.8), 1.7);
        f.ctx.deviation.collapse = bound;
        const VertexId tip = vertex_at(f.mesh, Vec3(2.8, 2, 2)), b = vertex_at(f.mesh, Vec3(2, 2, 1));
        ASSERT_EQ(f.ctx.kind(tip), VertexKind::Surface);
        ASSERT_EQ(f.ctx.kind(b), VertexKind::Surface);
        VertexId survivor;
        const ops::CollapseFailure result = ops::collapse_edge(f.ctx, tip, b, {}, &survivor);
        f.expect_valid_and_same_topology();
        if (bound < 1) {
            EXPECT_TRUE(result == ops::CollapseFailure::None || result == ops::CollapseFailure::SurfaceDeviation);
            EXPECT_TRUE(vertex_at(f.mesh, Vec3(2.8, 2, 2)).valid()) << "the tip was cut off";
        } else {  // unbounded: the midpoint, Table 1's first choice
            ASSERT_EQ(result, ops::CollapseFailure::None);
            EXPECT_LT((f.mesh.position(survivor) - Vec3(2.4, 2, 1.5)).norm(), 1e-12);
        }
    }
}

TEST(Collapse, DetailOfTheInputIsNotErodedStepByStep) {
    // The input's interface x = 2 has a narrow bump 0.6 high at (2, 2, 2);
    // the mesh's vertex there is only 0.3 out (an earlier step rounded it).
    // Target 1.7: the current-mesh bound (0.425) lets the vertex vanish into
    // a flat fan, but the input's samples on the bump's top, 0.3 from the
    // interface before, would end 0.6 from it: keeps_input_near refuses
    // every placement that flattens the bump. Without it the midpoint goes.
    const MlsModel mls = bumped_plane(0.6);
    for (const bool against_input : {true, false}) {
        Fixture f(bumped_interface(0.3), 1.7);
        f.ctx.mls = &mls;
        if (!against_input) f.ctx.deviation.collapse_input = std::nullopt;
        const VertexId tip = vertex_at(f.mesh, Vec3(2.3, 2, 2)), b = vertex_at(f.mesh, Vec3(2, 2, 1));
        ASSERT_EQ(f.ctx.kind(tip), VertexKind::Surface);
        ASSERT_EQ(f.ctx.kind(b), VertexKind::Surface);
        const double before = largest_miss(f.mesh, mls);
        VertexId survivor;
        const ops::CollapseFailure result = ops::collapse_edge(f.ctx, tip, b, {}, &survivor);
        f.expect_valid_and_same_topology();
        if (against_input) {
            EXPECT_TRUE(result == ops::CollapseFailure::None || result == ops::CollapseFailure::InputDeviation)
                << ops::to_string(result);
            EXPECT_TRUE(vertex_at(f.mesh, Vec3(2.3, 2, 2)).valid()) << "the bump was flattened";
            EXPECT_LE(largest_miss(f.mesh, mls), std::max(before, 0.25 * 1.7) + 1e-9);
        } else {
            ASSERT_EQ(result, ops::CollapseFailure::None);
            EXPECT_FALSE(vertex_at(f.mesh, Vec3(2.3, 2, 2)).valid());
            EXPECT_GT(largest_miss(f.mesh, mls), 0.25 * 1.7);
        }
    }
}

TEST(Collapse, VerticesWithoutAnEdgeAreRefusedAndNothingChanges) {
    // With the target 0.5 every placement makes edges too long, so test 2's
    // precheck stops the ball walk early: still "not an edge".
    for (const double target : {10.0, 0.5}) {
        Fixture f(cube_grid(4, [](int, int, int) { return 1; }), target);
        const VertexId a = vertex_at(f.mesh, Vec3(1, 1, 1)), b = vertex_at(f.mesh, Vec3(3, 3, 3));
        ASSERT_FALSE(f.mesh.find_edge(a, b).valid());
        const std::size_t tets = f.mesh.num_tets();
        EXPECT_EQ(ops::collapse_edge(f.ctx, a, b), ops::CollapseFailure::NotAnEdge) << "target " << target;
        EXPECT_EQ(f.mesh.num_tets(), tets);
        f.expect_valid_and_same_topology();
    }
}

TEST(Collapse, InclusionIsDecidedTheSameFromEitherEnd) {
    // A volume vertex next to the interface x = 2 may only move onto the
    // surface vertex (inclusion). collapse_edge walks the mover's ball first
    // and the other only once test 2's precheck passes: the answer must not
    // depend on which end the caller names first, and a pair without an edge
    // is still told apart from a refusal.
    const auto two = [](int i, int, int) { return i < 2 ? 1 : 2; };
    for (const bool volume_first : {true, false}) {
        Fixture f(cube_grid(4, two), 0.3);  // every new edge too long
        const VertexId v = vertex_at(f.mesh, Vec3(1, 2, 2)), s = vertex_at(f.mesh, Vec3(2, 2, 2));
        ASSERT_EQ(f.ctx.kind(v), VertexKind::Volume);
        ASSERT_EQ(f.ctx.kind(s), VertexKind::Surface);
        EXPECT_EQ(volume_first ? ops::collapse_edge(f.ctx, v, s) : ops::collapse_edge(f.ctx, s, v),
                  ops::CollapseFailure::EdgeTooLong);
        const VertexId far = vertex_at(f.mesh, Vec3(2, 4, 4));
        ASSERT_FALSE(f.mesh.find_edge(v, far).valid());
        EXPECT_EQ(volume_first ? ops::collapse_edge(f.ctx, v, far) : ops::collapse_edge(f.ctx, far, v),
                  ops::CollapseFailure::NotAnEdge);
        f.expect_valid_and_same_topology();
    }
    for (const bool volume_first : {true, false}) {
        Fixture f(cube_grid(4, two), 10.0);
        const VertexId v = vertex_at(f.mesh, Vec3(1, 2, 2)), s = vertex_at(f.mesh, Vec3(2, 2, 2));
        VertexId survivor;
        ASSERT_EQ(volume_first ? ops::collapse_edge(f.ctx, v, s, {}, &survivor)
                               : ops::collapse_edge(f.ctx, s, v, {}, &survivor),
                  ops::CollapseFailure::None);
        EXPECT_EQ(survivor, s);
        EXPECT_EQ(f.mesh.position(s), Vec3(2, 2, 2));  // the surface vertex stays where it is
        EXPECT_FALSE(f.mesh.is_alive(v));
        f.expect_valid_and_same_topology();
    }
}

TEST(Collapse, SpatialRenumberingAfterCollapsesKeepsEveryTet) {
    // Collapses leave holes in the tet array (their shells' slots); the
    // renumbering then permutes the tet records in place along the cycles of
    // its map, through those free slots. The same tets (as corner positions
    // and label) must come out, valid, with the same topology.
    Fixture f(cube_grid(4, [](int i, int j, int) { return i + j < 4 ? 1 : 2; }), 10.0);
    std::size_t accepted = 0;
    for (int round = 0; round < 3 && accepted < 12; ++round) {
        std::vector<std::pair<VertexId, VertexId>> edges;
        f.mesh.for_each_edge([&](TetId, VertexId a, VertexId b) { edges.emplace_back(a, b); });
        for (auto [a, b] : edges)
            if (accepted < 12 && f.mesh.is_alive(a) && f.mesh.is_alive(b) && !f.mesh.is_dummy(a) && !f.mesh.is_dummy(b) &&
                ops::collapse_edge(f.ctx, a, b) == ops::CollapseFailure::None)
                ++accepted;
    }
    ASSERT_GT(accepted, 0u);
    ASSERT_LT(f.mesh.num_tets(), f.mesh.tet_capacity());  // holes in the tet array
    using Corners = std::array<std::array<double, 3>, 4>;
    auto tets = [](const TetMesh& m) {
        std::multiset<std::pair<Corners, Label>> out;
        m.for_each_tet([&](TetId t) {
            if (m.is_dummy(t)) return;
            Corners c;
            for (int i = 0; i < 4; ++i) {
                const Vec3& p = m.position(m.vertex(t, i));
                c[i] = {p.x(), p.y(), p.z()};
            }
            std::sort(c.begin(), c.end());
            out.insert({c, m.label(t)});
        });
        return out;
    };
    const auto before = tets(f.mesh);
    const std::size_t count = f.mesh.num_tets();
    f.mesh.renumber_spatially();
    EXPECT_EQ(f.mesh.num_tets(), count);
    EXPECT_EQ(f.mesh.tet_capacity(), count);
    EXPECT_EQ(tets(f.mesh), before);
    const auto report = f.mesh.validate();  // adjacency, incidence and orientation
    EXPECT_TRUE(report.ok()) << report.summary();
}

TEST(Collapse, EveryAcceptedCollapseLeavesAValidMeshWithTheSameTopology) {
    // Collapses applied in place, one after the other, on a two-material grid
    // inside its dummy hull (shells on the outer boundary end at the dummy
    // vertex): adjacency, incidence, orientation and signature after each.
    Fixture f(cube_grid(4, [](int i, int j, int) { return i + j < 4 ? 1 : 2; }), 10.0);
    std::size_t accepted = 0;
    for (int round = 0; round < 3; ++round) {
        std::vector<TetMesh::EdgeRef> edges;
        f.mesh.collect_edges(edges);
        for (const auto& e : edges) {
            if (!f.mesh.is_alive(e.a) || !f.mesh.is_alive(e.b)) continue;
            if (ops::collapse_edge(f.ctx, e.a, e.b) != ops::CollapseFailure::None) continue;
            ++accepted;
            const auto report = f.mesh.validate();
            ASSERT_TRUE(report.ok()) << "after collapse " << accepted << ": " << report.summary();
            for (std::size_t v = 0; v < f.mesh.vertex_capacity(); ++v) {  // every live vertex's incident tet holds it
                const VertexId w(v);
                if (f.mesh.is_alive(w)) ASSERT_TRUE(f.mesh.contains(f.mesh.incident_tet(w), w));
            }
        }
    }
    EXPECT_GT(accepted, 10u);
    f.expect_valid_and_same_topology();
}

TEST(Collapse, StrictlyImprovingCollapsesRaiseTheSortedQualitiesOfTheMesh) {
    // Sliver removal's collapses (strictly_improving): each accepted one makes
    // the ascending list of the material tets' qualities larger (leximin), so
    // rounds of such operations cannot come back to a mesh they left. The
    // usual bound accepts collapses that do not (a new tet may drop to the
    // worst of the two balls): on the same jittered grid, at least one.
    MeshData data = cube_grid(4, [](int i, int, int) { return i < 2 ? 1 : 2; });
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(-0.2, 0.2);
    for (Vec3& p : data.points)
        for (int c = 0; c < 3; ++c)
            if (p[c] > 0 && p[c] < 4) p[c] += jitter(rng);
    auto sorted_qualities = [](const TetMesh& mesh) {
        std::vector<double> q;
        mesh.for_each_tet([&](TetId t) {
            if (mesh.label(t) > 0) q.push_back(min_sin_dihedral(mesh.corners(t)));
        });
        std::sort(q.begin(), q.end());
        return q;
    };
    std::size_t strict_accepted = 0, usual_not_improving = 0;
    std::vector<TetMesh::EdgeRef> edges;
    TetMesh::from_mesh_data(data).collect_edges(edges);
    for (const bool strict : {true, false}) {
        for (const auto& e : edges) {
            Fixture f(data, 10.0);  // every edge short: only the quality bound decides
            const std::vector<double> before = sorted_qualities(f.mesh);
            if (ops::collapse_edge(f.ctx, e.a, e.b, {.strictly_improving = strict}) != ops::CollapseFailure::None) continue;
            const std::vector<double> after = sorted_qualities(f.mesh);
            const bool improved = std::lexicographical_compare(before.begin(), before.end(), after.begin(), after.end());
            if (strict) {
                ++strict_accepted;
                EXPECT_TRUE(improved) << "edge " << e.a.index() << "-" << e.b.index();
                f.expect_valid_and_same_topology();
            } else if (!improved) {
                ++usual_not_improving;
            }
        }
    }
    EXPECT_GT(strict_accepted, 0u);
    EXPECT_GT(usual_not_improving, 0u);
}

// ---- flips -----------------------------------------------------------------

TEST(Flip, EdgeRemovalImprovesAndKeepsTopology) {
    // Three tets around a long vertical edge: the 3-2 flip makes two better tets
    // (worst sine of dihedral 0.57 -> 0.94).
    MeshData d;
    d.points = {Vec3(0, 0, -1.5), Vec3(0, 0, 1.5), Vec3(1, 0, 0), Vec3(-0.5, 0.866, 0), Vec3(-0.5, -0.866, 0)};
    d.tets = {{0, 1, 2, 3}, {0, 1, 3, 4}, {0, 1, 4, 2}};
    d.tet_labels = {1, 1, 1};
    Fixture f(d);
    ASSERT_TRUE(f.mesh.validate().ok()) << f.mesh.validate().summary();
    const TetId t = f.mesh.find_edge(VertexId(0u), VertexId(1u));
    ASSERT_EQ(ops::remove_edge(f.ctx, VertexId(0u), VertexId(1u), t), ops::FlipFailure::None);
    f.expect_valid_and_same_topology();
    EXPECT_EQ(f.material_tets(), 2u);
    EXPECT_FALSE(f.mesh.find_edge(VertexId(0u), VertexId(1u)).valid());
}

TEST(Flip, BoundaryEdgeIsNotRemoved) {
    Fixture f(two_material_box(1, 2));
    const VertexId a = vertex_at(f.mesh, Vec3(1, 0, 0)), b = vertex_at(f.mesh, Vec3(1, 1, 0));
    EXPECT_EQ(ops::remove_edge(f.ctx, a, b, f.mesh.find_edge(a, b)), ops::FlipFailure::NotFlippable);
}

TEST(Flip, FaceFlipTwoToThree) {
    // Two flat-ish tets on a big face; the 2-3 flip around the apex edge is better.
    MeshData d;
    d.points = {Vec3(1, 0, 0), Vec3(-0.5, 0.866, 0), Vec3(-0.5, -0.866, 0), Vec3(0, 0, 0.3), Vec3(0, 0, -0.3)};
    d.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}};
    d.tet_labels = {1, 1};
    Fixture f(d);
    ASSERT_TRUE(f.mesh.validate().ok()) << f.mesh.validate().summary();
    const TetId t(0u);
    const int face = f.mesh.local_index(t, VertexId(3u));
    ASSERT_EQ(ops::flip_face(f.ctx, t, face), ops::FlipFailure::None);
    f.expect_valid_and_same_topology();
    EXPECT_EQ(f.material_tets(), 3u);
    EXPECT_TRUE(f.mesh.find_edge(VertexId(3u), VertexId(4u)).valid());
}

// ---- boundary edge flips ----------------------------------------------------

namespace {

/// Sum over the interior vertices of the plane z = 2 of (valence - 6)^2,
/// counting interface edges (both ends on the plane, strictly inside).
int interface_valence_deviation(const TetMesh& mesh) {
    std::map<VertexId, int> valence;
    auto on_plane = [&](VertexId v) {
        const Vec3& p = mesh.position(v);
        return !mesh.is_dummy(v) && std::abs(p.z() - 2) < 1e-9 && p.x() > 0 && p.x() < 4 && p.y() > 0 && p.y() < 4;
    };
    mesh.for_each_edge([&](TetId, VertexId a, VertexId b) {
        const Vec3 &p = mesh.position(a), &q = mesh.position(b);
        if (mesh.is_dummy(a) || mesh.is_dummy(b) || std::abs(p.z() - 2) > 1e-9 || std::abs(q.z() - 2) > 1e-9) return;
        if (on_plane(a)) ++valence[a];
        if (on_plane(b)) ++valence[b];
    });
    int deviation = 0;
    for (const auto& [v, k] : valence) deviation += (k - 6) * (k - 6);
    return deviation;
}

}  // namespace

TEST(BoundaryFlip, FlatInterfaceGetsCloserToValenceSix) {
    // Interface z = 2 between labels 1 and 2: the alternating 5-tet pattern
    // gives its vertices valences 4 and 8; flips must bring them towards 6.
    Fixture f(cube_grid(4, [](int, int, int k) { return k < 2 ? 1 : 2; }));
    const int before = interface_valence_deviation(f.mesh);
    std::vector<TetMesh::EdgeRef> edges;
    f.mesh.collect_edges(edges);
    ops::SurfaceValences valences(f.mesh);
    int flips = 0;
    for (const auto& e : edges) {
        const TetId t = f.mesh.find_edge(e.a, e.b);
        if (!t.valid()) continue;
        if (ops::flip_boundary_edge(f.ctx, e.a, e.b, t, {.valences = &valences}) != ops::BoundaryFlipFailure::None) continue;
        ++flips;
        f.expect_valid_and_same_topology();
        // the kept valences are those of the flipped mesh
        const ops::SurfaceValences fresh(f.mesh);
        f.mesh.for_each_vertex([&](VertexId v) { EXPECT_EQ(valences(v), fresh(v)); });
        // the interface stays the plane z = 2: no flip leaves it
        f.mesh.for_each_face([&](TetId u, int i) {
            const TetId w = f.mesh.neighbor(u, i);
            if (f.mesh.is_dummy(u) || f.mesh.is_dummy(w) || f.mesh.label(u) == f.mesh.label(w)) return;
            for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(f.mesh.position(f.mesh.vertex(u, kTetFace[i][k])).z(), 2.0, 1e-12);
        });
    }
    EXPECT_GT(flips, 0);
    EXPECT_LT(interface_valence_deviation(f.mesh), before);
}

TEST(BoundaryFlip, RefusedAcrossCreasesFeaturesAndVolumeEdges) {
    // One material in a box (the outside is the other side): the box's edges
    // are creases; with a second material, its rim is a 1-junction.
    Fixture f(cube_grid(4, [](int i, int, int) { return i < 2 ? 1 : 2; }));
    std::vector<std::pair<Vec3, Vec3>> crease_edges;
    auto on_box_edge = [](const Vec3& p) {
        int extreme = 0;
        for (int k = 0; k < 3; ++k) extreme += p[k] == 0 || p[k] == 4;
        return extreme >= 2;
    };
    f.mesh.for_each_edge([&](TetId, VertexId a, VertexId b) {
        if (f.mesh.is_dummy(a) || f.mesh.is_dummy(b)) return;
        const Vec3 &p = f.mesh.position(a), &q = f.mesh.position(b);
        const int same = (p.x() == q.x()) + (p.y() == q.y()) + (p.z() == q.z());
        if (on_box_edge(p) && on_box_edge(q) && same == 2) crease_edges.push_back({p, q});
    });
    ASSERT_FALSE(crease_edges.empty());
    // a volume edge and a 1-junction edge are never flipped
    ops::SurfaceValences valences(f.mesh);
    const VertexId inner_a = vertex_at(f.mesh, Vec3(1, 1, 1)), inner_b = vertex_at(f.mesh, Vec3(1, 1, 2));
    ASSERT_TRUE(f.mesh.find_edge(inner_a, inner_b).valid());
    EXPECT_EQ(ops::flip_boundary_edge(f.ctx, inner_a, inner_b, f.mesh.find_edge(inner_a, inner_b), {.valences = &valences}),
              ops::BoundaryFlipFailure::NotSurfaceEdge);
    const VertexId rim_a = vertex_at(f.mesh, Vec3(2, 0, 1)), rim_b = vertex_at(f.mesh, Vec3(2, 0, 2));
    ASSERT_TRUE(f.mesh.find_edge(rim_a, rim_b).valid());
    EXPECT_EQ(ops::flip_boundary_edge(f.ctx, rim_a, rim_b, f.mesh.find_edge(rim_a, rim_b), {.valences = &valences}),
              ops::BoundaryFlipFailure::NotSurfaceEdge);
    // a crease edge of the box (both ends surface vertices of label 1)
    const VertexId crease_a = vertex_at(f.mesh, Vec3(0, 0, 1)), crease_b = vertex_at(f.mesh, Vec3(0, 0, 2));
    ASSERT_EQ(f.ctx.kind(crease_a), VertexKind::Surface);
    ASSERT_EQ(f.ctx.kind(crease_b), VertexKind::Surface);
    EXPECT_EQ(ops::flip_boundary_edge(f.ctx, crease_a, crease_b, f.mesh.find_edge(crease_a, crease_b), {.valences = &valences}),
              ops::BoundaryFlipFailure::Crease);
    // every other edge may be tried: the box's crease edges all survive
    std::vector<TetMesh::EdgeRef> edges;
    f.mesh.collect_edges(edges);
    for (const auto& e : edges) {
        const TetId t = f.mesh.find_edge(e.a, e.b);
        if (t.valid() && ops::flip_boundary_edge(f.ctx, e.a, e.b, t, {.valences = &valences}) == ops::BoundaryFlipFailure::None)
            f.expect_valid_and_same_topology();
    }
    for (const auto& [p, q] : crease_edges)
        EXPECT_TRUE(f.mesh.find_edge(vertex_at(f.mesh, p), vertex_at(f.mesh, q)).valid())
            << p.transpose() << " - " << q.transpose();
}

// ---- smoothing -------------------------------------------------------------

TEST(Smooth, FeatureVertexGoesOntoTheSharpTurnOfItsCurveItIsNearestTo) {
    // The curve turns by 70 degrees at (2.2, 2.2, 2): the feature vertex at
    // (2, 2, 2) is nearer to it than its curve neighbours (2, 2, 1) and
    // (2, 2, 3) are, and goes onto it exactly (the projection of the
    // neighbours' midpoint lands on the V's arm, short of the tip).
    {
        Fixture f(three_material_grid());
        const Vec3 tip(2.2, 2.2, 2.0);
        const FeatureCurves curves = line_with_a_v(tip, 1.6, 2.4);
        ASSERT_EQ(curves.num_tips(), 1u);
        f.ctx.curves = &curves;
        const VertexId v = vertex_at(f.mesh, Vec3(2, 2, 2));
        ASSERT_EQ(f.ctx.kind(v), VertexKind::Feature);
        VertexStar star;
        ASSERT_EQ(ops::smooth_vertex(f.ctx, v, star), ops::SmoothResult::Moved);
        EXPECT_LT((f.mesh.position(v) - tip).norm(), 1e-12);
        f.expect_valid_and_same_topology();
        // On the tip with its ball above the bound, it stays there.
        ops::smooth_vertex(f.ctx, v, star);
        EXPECT_LT((f.mesh.position(v) - tip).norm(), 1e-12);
    }
    // A turn nearer to the neighbour (2, 2, 3) is that vertex's: (2, 2, 2)
    // stays on the straight part of the curve.
    {
        Fixture f(three_material_grid());
        const FeatureCurves curves = line_with_a_v(Vec3(2.2, 2.2, 2.8), 2.6, 3.0);
        f.ctx.curves = &curves;
        const VertexId v = vertex_at(f.mesh, Vec3(2, 2, 2)), w = vertex_at(f.mesh, Vec3(2, 2, 3));
        VertexStar star;
        ops::smooth_vertex(f.ctx, v, star);
        EXPECT_NEAR(f.mesh.position(v).x(), 2.0, 1e-12);
        EXPECT_NEAR(f.mesh.position(v).y(), 2.0, 1e-12);
        ASSERT_EQ(ops::smooth_vertex(f.ctx, w, star), ops::SmoothResult::Moved);
        EXPECT_GT(f.mesh.position(w).x(), 2.0 + 1e-3) << "the vertex nearest to the turn goes towards it";
        f.expect_valid_and_same_topology();
    }
}

TEST(Smooth, VolumeVertexMovesToImproveAndSurfaceStaysOnItsPlane) {
    MeshData d = cube_grid(4, [](int i, int, int) { return i < 2 ? 1 : 2; });
    d.points[2 + 5 * (2 + 5 * 2)] += Vec3(0.0, 0.3, 0.2);  // interface vertex (2,2,2), moved in its plane x = 2
    d.points[1 + 5 * (2 + 5 * 2)] += Vec3(0.3, 0.2, 0.1);  // volume vertex (1,2,2)
    Fixture f(d);
    VertexStar star;
    const VertexId s(static_cast<std::uint32_t>(2 + 5 * (2 + 5 * 2))), v(static_cast<std::uint32_t>(1 + 5 * (2 + 5 * 2)));
    ASSERT_EQ(f.ctx.kind(s), VertexKind::Surface);
    ASSERT_EQ(f.ctx.kind(v), VertexKind::Volume);
    EXPECT_EQ(ops::smooth_vertex(f.ctx, v, star), ops::SmoothResult::Moved);
    EXPECT_EQ(ops::smooth_vertex(f.ctx, s, star), ops::SmoothResult::Moved);
    EXPECT_NEAR(f.mesh.position(s).x(), 2.0, 1e-12);  // tangential: stays on the plane
    f.expect_valid_and_same_topology();
}

TEST(Smooth, SurfaceVertexOffItsModelGoesBackUnderTheLowerBound) {
    // Interface x = 2, model x = 2.3 (0.3 target lengths off). The acceptable
    // bound is set above what any tet of the grid reaches, so only the lower
    // restoring bound (a session step's) lets the vertex lower its ball's
    // quality to get back onto the model; without it the vertex stays.
    const MlsModel mls = offset_plane(0.3);
    for (const bool lower_bound : {true, false}) {
        Fixture f(cube_grid(4, [](int i, int, int) { return i < 2 ? 1 : 2; }));
        f.ctx.mls = &mls;
        f.ctx.quality.acceptable = 0.95;
        if (lower_bound) f.ctx.quality.restoring = std::sin(10.0 * 3.14159265358979323846 / 180.0);
        const VertexId v = vertex_at(f.mesh, Vec3(2, 2, 2));
        ASSERT_EQ(f.ctx.kind(v), VertexKind::Surface);
        VertexStar star;
        if (lower_bound) {
            EXPECT_EQ(ops::smooth_vertex(f.ctx, v, star), ops::SmoothResult::Moved);
            EXPECT_NEAR(f.mesh.position(v).x(), 2.3, 1e-6);
        } else {
            EXPECT_EQ(ops::smooth_vertex(f.ctx, v, star), ops::SmoothResult::Rejected);
            EXPECT_EQ(f.mesh.position(v), Vec3(2, 2, 2));
        }
        f.expect_valid_and_same_topology();
    }
}

TEST(Smooth, MoveThatFlattensATipStopsNearWhereItWas) {
    // Flattening the bump would take the vertex 0.5 from where it was; the
    // back-off stops it within DeviationBounds::move (0.1 targets = 0.16) of
    // its facets. Without the bound (a voxel staircase) it goes all the way.
    for (const bool bounded : {true, false}) {
        Fixture f(bumped_interface(0.5), 1.6);
        if (!bounded) f.ctx.deviation.move = std::nullopt;
        const VertexId tip = vertex_at(f.mesh, Vec3(2.5, 2, 2));
        VertexStar star;
        build_star(f.mesh, tip, star);
        EXPECT_TRUE(ops::try_move(f.ctx, star, Vec3(2, 2, 2), ops::MoveAcceptance::Improving));
        if (bounded)
            EXPECT_GE(f.mesh.position(tip).x(), 2.5 - 0.16);
        else
            EXPECT_EQ(f.mesh.position(tip), Vec3(2, 2, 2));
        f.expect_valid_and_same_topology();
    }
}

TEST(Smooth, MoveBoundHoldsOnlyWhereTheBoundaryIsSharp) {
    // A flat interface vertex is not sharp (a move in its plane cuts nothing
    // off); the bumped one is (its facets 53 degrees apart).
    for (const double bump : {0.0, 0.5}) {
        Fixture f(bumped_interface(bump), 1.6);
        VertexStar star;
        build_star(f.mesh, vertex_at(f.mesh, Vec3(2 + bump, 2, 2)), star);
        EXPECT_EQ(ops::sharp_fan(f.mesh, star), bump > 0) << "bump " << bump;
    }
}

TEST(TetShape, CircumcenterIsEquidistantFromTheCornersAndUndefinedForFlatTets) {
    const Vec3 a(0.1, -0.2, 0.3), b(1.7, 0.1, -0.4), c(0.3, 1.9, 0.2), d(-0.2, 0.4, 1.3);
    const std::optional<Vec3> o = circumcenter(a, b, c, d);
    ASSERT_TRUE(o.has_value());
    const double r = (*o - a).norm();
    for (const Vec3& p : {b, c, d}) EXPECT_NEAR((*o - p).norm(), r, 1e-12 * r);
    EXPECT_FALSE(circumcenter(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.5, 0.5, 0)).has_value());  // coplanar
}

TEST(Smooth, VolumeVertexGoesBackTowardsTheCentreOfASymmetricBall) {
    // The centre vertex of a regular grid, pushed off: the optimal Delaunay
    // point of its ball (uniform field) lies nearer the centre, and every
    // tet of the ball stays valid.
    MeshData d = cube_grid(2, [](int, int, int) { return 1; });
    const std::uint32_t centre = 1 + 3 * (1 + 3 * 1);
    d.points[centre] += Vec3(0.25, -0.1, 0.15);
    Fixture f(d);
    const VertexId v(centre);
    const double before = (f.mesh.position(v) - Vec3(1, 1, 1)).norm();
    VertexStar star;
    ASSERT_EQ(ops::smooth_vertex(f.ctx, v, star), ops::SmoothResult::Moved);
    EXPECT_LT((f.mesh.position(v) - Vec3(1, 1, 1)).norm(), 0.5 * before);
    f.expect_valid_and_same_topology();
}

TEST(Smooth, ImprovingMoveMustRaiseTheBallsMinimumByTheFlipGain) {
    // The same direction of improvement: a hair of it is refused (sliver
    // removal would otherwise move a stuck vertex a little in every round),
    // the whole of it is taken.
    MeshData d = cube_grid(2, [](int, int, int) { return 1; });
    const std::uint32_t centre = 1 + 3 * (1 + 3 * 1);
    d.points[centre] += Vec3(0.3, 0.2, -0.2);
    Fixture f(d);
    const VertexId v(centre);
    const Vec3 start = f.mesh.position(v);
    VertexStar star;
    build_star(f.mesh, v, star);
    EXPECT_FALSE(ops::try_move(f.ctx, star, start + 1e-7 * (Vec3(1, 1, 1) - start), ops::MoveAcceptance::Improving));
    EXPECT_EQ(f.mesh.position(v), start);
    EXPECT_TRUE(ops::try_move(f.ctx, star, Vec3(1, 1, 1), ops::MoveAcceptance::Improving));
    EXPECT_EQ(f.mesh.position(v), Vec3(1, 1, 1));
    f.expect_valid_and_same_topology();
}

TEST(Smooth, VolumeVertexFollowsTheSizingField) {
    // On a regular grid the Laplacian keeps the centre vertex where it is;
    // with a target growing along x the vertex moves towards the fine side.
    Fixture f(cube_grid(2, [](int, int, int) { return 1; }));
    f.ctx.target = [](const Vec3& p) { return 0.6 + 0.3 * p.x(); };
    VertexStar star;
    const VertexId v = vertex_at(f.mesh, Vec3(1, 1, 1));
    ASSERT_EQ(f.ctx.kind(v), VertexKind::Volume);
    EXPECT_EQ(ops::smooth_vertex(f.ctx, v, star), ops::SmoothResult::Moved);
    EXPECT_LT(f.mesh.position(v).x(), 1.0 - 1e-3);
    f.expect_valid_and_same_topology();
}

TEST(Smooth, VolumeMoveDependsOnTheFieldsVariationNotItsLevel) {
    // The same perturbed vertex smoothed under a uniform target of 1 and of
    // 10 ends at the same place (the level is the splits' and collapses').
    MeshData d = cube_grid(2, [](int, int, int) { return 1; });
    d.points[1 + 3 * (1 + 3 * 1)] += Vec3(0.2, -0.15, 0.1);
    Vec3 moved[2];
    for (int k = 0; k < 2; ++k) {
        Fixture f(d, k == 0 ? 1.0 : 10.0);
        VertexStar star;
        const VertexId v(1u + 3u * (1u + 3u * 1u));
        ASSERT_EQ(ops::smooth_vertex(f.ctx, v, star), ops::SmoothResult::Moved);
        moved[k] = f.mesh.position(v);
        f.expect_valid_and_same_topology();
    }
    EXPECT_LT((moved[0] - moved[1]).norm(), 1e-12);
}

TEST(Smooth, OptimizeRaisesTheWorstTetOfTheBallAndKeepsSurfacesOnTheirPlane) {
    MeshData d = cube_grid(4, [](int i, int, int) { return i < 2 ? 1 : 2; });
    const std::uint32_t si = 2 + 5 * (2 + 5 * 2), vi = 1 + 5 * (1 + 5 * 2);
    d.points[si] += Vec3(0.0, 0.45, 0.4);   // interface vertex (2,2,2), pushed along its plane x = 2
    d.points[vi] += Vec3(0.42, 0.38, 0.1);  // volume vertex (1,1,2), near a face of its ball
    Fixture f(d);
    VertexStar star;
    auto optimize = [&](VertexId x) {
        build_star(f.mesh, x, star);
        return ops::optimize_vertex(f.ctx, star);
    };
    const VertexId s(si), v(vi);
    ASSERT_EQ(f.ctx.kind(s), VertexKind::Surface);
    ASSERT_EQ(f.ctx.kind(v), VertexKind::Volume);
    for (VertexId x : {v, s}) {
        const double before = ball_worst(f.mesh, x);
        ASSERT_TRUE(optimize(x));
        EXPECT_GT(ball_worst(f.mesh, x), before);
        f.expect_valid_and_same_topology();
    }
    EXPECT_NEAR(f.mesh.position(s).x(), 2.0, 1e-12);
    // Repeated, it converges: a move is kept only while it improves strictly.
    int moves = 0;
    while (moves < 200 && optimize(v)) ++moves;
    EXPECT_LT(moves, 200);
    f.expect_valid_and_same_topology();
}

TEST(Smooth, OptimizeHoldsASharpTipNearItsFacets) {
    // The tip of a bump, 0.5 off an interface model that is the plane (its
    // moves are projected there): with DeviationBounds::move (0.1 targets =
    // 0.16) its old position stays that near its new facets; without, the
    // gradient step lands on the plane.
    const MlsModel plane = offset_plane(0.0);
    MeshData d = bumped_interface(0.5);
    const Vec3 x(2.5, 2.17, 2.09);  // off-centre: the tangential gradient is not zero
    d.points[2 + 5 * (2 + 5 * 2)] = x;
    for (const bool bounded : {true, false}) {
        Fixture f(d, 1.6);
        f.ctx.mls = &plane;
        if (!bounded) f.ctx.deviation.move = std::nullopt;
        const VertexId tip = vertex_at(f.mesh, x);
        VertexStar star;
        build_star(f.mesh, tip, star);
        const bool moved = ops::optimize_vertex(f.ctx, star);
        if (bounded) {
            build_star(f.mesh, tip, star);
            EXPECT_TRUE(ops::near_moved_fan(f.mesh, star, f.mesh.position(tip), VertexId{}, x, 0.16 + 1e-9));
        } else {
            EXPECT_TRUE(moved);
            EXPECT_GT((f.mesh.position(tip) - x).norm(), 0.16);
        }
        f.expect_valid_and_same_topology();
    }
}

TEST(Smooth, OptimizeLeavesCornersAlone) {
    // eight materials meeting at the centre of a 2x2x2 grid: a 0-junction
    Fixture f(cube_grid(2, [](int i, int j, int k) { return 1 + i + 2 * j + 4 * k; }));
    VertexStar star;
    const VertexId corner = vertex_at(f.mesh, Vec3(1, 1, 1));
    ASSERT_EQ(f.ctx.kind(corner), VertexKind::Corner);
    const Vec3 before = f.mesh.position(corner);
    build_star(f.mesh, corner, star);
    EXPECT_FALSE(ops::optimize_vertex(f.ctx, star));
    EXPECT_EQ(f.mesh.position(corner), before);
}

// ---- property test ---------------------------------------------------------

TEST(Property, RandomOperationsOnRandomMultiMaterialMeshesKeepValidityAndTopology) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
        std::mt19937 rng(seed);
        std::uniform_int_distribution<int> pick_label(0, 3);
        std::vector<Label> labels(64);
        for (auto& l : labels) l = pick_label(rng);
        Fixture f(cube_grid(4, [&](int i, int j, int k) { return labels[i + 4 * (j + 4 * k)]; }), 0.9);
        std::size_t applied = 0;
        for (int step = 0; step < 300; ++step) {
            // a random alive material tet and one of its edges
            std::uniform_int_distribution<std::size_t> pick(0, f.mesh.tet_capacity() - 1);
            const TetId t(pick(rng));
            if (!f.mesh.is_alive(t) || f.mesh.is_dummy(t)) continue;
            const auto& e = kTetEdge[static_cast<std::size_t>(rng() % 6)];
            const VertexId a = f.mesh.vertex(t, e[0]), b = f.mesh.vertex(t, e[1]);
            VertexStar star;
            bool ok = false;
            switch (rng() % 5) {
                case 0: ok = ops::split_edge(f.ctx, a, b, t, {}) == ops::SplitFailure::None; break;
                case 1: ok = ops::collapse_edge(f.ctx, a, b, {.check_edge_length = false}) == ops::CollapseFailure::None; break;
                case 2: ok = ops::remove_edge(f.ctx, a, b, t) == ops::FlipFailure::None; break;
                case 3: ok = ops::flip_face(f.ctx, t, static_cast<int>(rng() % 4)) == ops::FlipFailure::None; break;
                case 4: ok = ops::smooth_vertex(f.ctx, a, star) == ops::SmoothResult::Moved; break;
            }
            if (!ok) continue;
            ++applied;
            const auto report = f.mesh.validate();
            ASSERT_TRUE(report.ok()) << "seed " << seed << " step " << step << ": " << report.summary();
            ASSERT_EQ(to_json(topology_signature(f.mesh.to_mesh_data())).dump(), to_json(f.signature).dump()) << "seed " << seed << " step " << step;
        }
        EXPECT_GT(applied, 20u) << "seed " << seed;
    }
}

// ---- sliver removal (remesh/sliver_removal.cpp) ------------------------------

/// The quality of the material tets, as meshcheck measures it.
QualityReport material_quality(const TetMesh& mesh) { return quality_report(mesh.to_mesh_data()); }
double worst_material_dihedral(const TetMesh& mesh) { return material_quality(mesh).dihedral_min; }

TEST(SliverRemoval, RaisesTheWorstTetAndCountsWhatRemains) {
    // An interior vertex pushed most of the way to a cube corner flattens the
    // tets around it; every operation keeps the mesh valid and its topology,
    // the worst angle goes up and `remaining` counts the tets still under it.
    Fixture f(cube_grid(4, [](int, int, int) { return 1; }), 1.0);
    const VertexId v = vertex_at(f.mesh, Vec3(2, 2, 2));
    f.mesh.set_position(v, Vec3(2.7, 2.7, 2.7));
    const double before = worst_material_dihedral(f.mesh);
    const SliverStats stats = remove_slivers(f.ctx, {.min_angle_degrees = 30.0});
    f.expect_valid_and_same_topology();
    const QualityReport after = material_quality(f.mesh);
    EXPECT_GT(after.dihedral_min, before + 5.0);
    EXPECT_EQ(stats.remaining, after.tets_min_dihedral_below.at(30));
    EXPECT_GT(stats.rounds, 0);
}

TEST(SliverRemoval, NeedlesAreTetsWithAnEdgeShortForTheTarget) {
    // The grid squashed to 0.3 in z: tets whose shortest edge (0.3) is under a
    // third of their longest (1.4) and flat. With the target 1, that edge is
    // short: a needle, collapsed; with the target 0.3 it is not (a graded
    // mesh's boundary edges next to its long interior ones look the same):
    // no grid vertex is collapsed away, whatever else sliver removal does
    // (its splits' new vertices may go again).
    for (const double target : {1.0, 0.3}) {
        MeshData grid = cube_grid(4, [](int, int, int) { return 1; });
        for (auto& p : grid.points) p.z() *= 0.3;
        Fixture f(grid, target);
        const std::size_t grid_vertices = grid.points.size();
        const SliverStats stats = remove_slivers(f.ctx, {.min_angle_degrees = 30.0});
        f.expect_valid_and_same_topology();
        std::size_t alive = 0;
        for (std::size_t v = 0; v < grid_vertices; ++v) alive += f.mesh.is_alive(VertexId(v)) ? 1 : 0;
        if (target == 1.0) {
            EXPECT_GT(stats.collapses, 0u);
            EXPECT_LT(alive, grid_vertices);
        } else {
            EXPECT_EQ(alive, grid_vertices);
        }
    }
}

TEST(SliverRemoval, FeatureVerticesSlideAlongTheirCurve) {
    // Three materials meet along the line x = y = 2 (a 1-junction); its
    // vertex at z = 2 pushed along the line to z = 2.35 squeezes the tets
    // between it and its neighbour at z = 3. Sliver removal may move it along
    // the line only (the segment is the curve: no curve model here; pushed
    // farther, the short edge is a needle that sliver removal collapses), and the
    // worst tet goes up.
    Fixture f(cube_grid(4, [](int i, int j, int) { return i < 2 ? 1 : j < 2 ? 2 : 3; }), 1.0);
    const VertexId v = vertex_at(f.mesh, Vec3(2, 2, 2));
    ASSERT_EQ(f.ctx.kind(v), VertexKind::Feature);
    f.mesh.set_position(v, Vec3(2, 2, 2.35));
    const double before = worst_material_dihedral(f.mesh);
    ASSERT_LT(before, 40.0);  // (the grid's own tets: 45 degrees and more)
    remove_slivers(f.ctx, {.min_angle_degrees = 40.0});
    f.expect_valid_and_same_topology();
    ASSERT_TRUE(f.mesh.is_alive(v));
    const Vec3 p = f.mesh.position(v);
    EXPECT_NEAR(p.x(), 2.0, 1e-12);
    EXPECT_NEAR(p.y(), 2.0, 1e-12);
    EXPECT_LT(p.z(), 2.3) << "the feature vertex did not slide back";
    EXPECT_GT(worst_material_dihedral(f.mesh), before);
}

// ---- low-quality report (remesh/low_quality.cpp) ----------------------------

// The tets under the angle are counted, with those whose every vertex is on
// the feature complex, and grouped into places (here one: they share
// vertices) reported worst first.
TEST(LowQuality, CountsTheTetsUnderTheAngleAndWhatHoldsThem) {
    Fixture f(cube_grid(2, [](int, int, int) { return 1; }));
    EXPECT_EQ(find_low_quality(f.ctx, 25.0).tets, 0u);
    // the corner tets of the 5-tet cubes have 54.7-degree dihedral angles
    const LowQualitySummary s = find_low_quality(f.ctx, 60.0);
    std::size_t bad = 0, on_features = 0;
    f.mesh.for_each_tet([&](TetId t) {
        if (f.mesh.label(t) <= 0) return;
        const auto c = f.mesh.corners(t);
        if (min_dihedral_degrees(c[0], c[1], c[2], c[3]) >= 60.0) return;
        ++bad;
        bool all = true;
        for (int k = 0; k < 4; ++k) all = all && f.ctx.kind(f.mesh.vertex(t, k)) != VertexKind::Volume;
        on_features += all ? 1 : 0;
    });
    ASSERT_GT(bad, 0u);
    EXPECT_EQ(s.tets, bad);
    EXPECT_EQ(s.on_features, on_features);
    EXPECT_LT(on_features, bad) << "the grid's centre vertex (a volume vertex) is on some of them";
    EXPECT_EQ(s.not_remeshed, 0u);
    ASSERT_EQ(s.places, 1u);
    ASSERT_EQ(s.worst.size(), 1u);
    EXPECT_EQ(s.worst[0].tets, bad);
    EXPECT_FALSE(s.worst[0].on_features);
    EXPECT_NEAR(s.worst[0].min_dihedral, 54.7356, 1e-3);
    EXPECT_NE(describe(s).find(std::to_string(bad) + " tets under 60 degrees"), std::string::npos) << describe(s);
}

// A sliver inside a bipyramid, every vertex on the boundary: its interior
// diagonal split at the midpoint leaves two halves as flat as it was; with the
// new vertex moved towards the ring the shell's worst tet improves.
TEST(SliverRemoval, SplitWithTheNewVertexOffTheEdgeLiftsASliver) {
    MeshData data;
    data.points = {Vec3(1, 0, 0.05), Vec3(0, 1, 0), Vec3(-1, 0, 0.05), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
    const std::uint32_t a = 0, b = 1, c = 2, d = 3, e = 4, f = 5;
    for (std::array<std::uint32_t, 4> t : {std::array{a, c, b, d}, std::array{a, c, b, e}, std::array{a, c, d, e},
                                           std::array{b, d, a, f}, std::array{b, d, c, f}}) {
        const auto& p = data.points;
        if ((p[t[1]] - p[t[0]]).dot((p[t[2]] - p[t[0]]).cross(p[t[3]] - p[t[0]])) < 0) std::swap(t[2], t[3]);
        data.tets.push_back(t);
        data.tet_labels.push_back(1);
    }
    Fixture fx(data);
    const double before = worst_material_dihedral(fx.mesh);
    ASSERT_LT(before, 10.0);
    TetId sliver;
    fx.mesh.for_each_tet([&](TetId t) {
        if (fx.mesh.label(t) <= 0) return;
        const auto v = fx.mesh.vertices(t);
        const bool has_e = std::find(v.begin(), v.end(), VertexId(e)) != v.end();
        const bool has_f = std::find(v.begin(), v.end(), VertexId(f)) != v.end();
        if (!has_e && !has_f) sliver = t;
    });
    ASSERT_TRUE(sliver.valid());
    VertexStar star;
    std::vector<TetId> shell;
    const std::size_t vertices = fx.mesh.num_vertices();
    ASSERT_TRUE(split_relocated(fx.ctx, sliver, star, shell));
    fx.expect_valid_and_same_topology();
    EXPECT_EQ(fx.mesh.num_vertices(), vertices + 1);
    EXPECT_GT(worst_material_dihedral(fx.mesh), before + 5.0);
}
