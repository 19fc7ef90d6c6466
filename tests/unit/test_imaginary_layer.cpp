// Unit tests of the layer of imaginary tets (Faraj et al. 2016, section 3.2.1,
// Fig. 3-4): hand-made configurations (one tet, disjoint and touching parts, a
// cavity, overlapping parts) and the shared meshes.
#include "geometry/self_intersections.hpp"
#include "remesh/imaginary_layer.hpp"
#include "remesh/tetgen_process.hpp"

#include <mavr/io.hpp>
#include <mavr/predicates.hpp>
#include <mavr/tet_mesh.hpp>

#include "support/configurations.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

using namespace mavr;
using namespace mavr::test;

namespace {

using Face = std::array<std::uint32_t, 3>;

Face sorted_face(const std::array<std::uint32_t, 4>& t, int i) {
    Face f{t[kTetFace[i][0]], t[kTetFace[i][1]], t[kTetFace[i][2]]};
    std::sort(f.begin(), f.end());
    return f;
}

/// For each face (sorted vertices): the tets that have it.
std::map<Face, std::vector<std::uint32_t>> faces_of(const MeshData& m) {
    std::map<Face, std::vector<std::uint32_t>> faces;
    for (std::uint32_t t = 0; t < m.tets.size(); ++t)
        for (int i = 0; i < 4; ++i) faces[sorted_face(m.tets[t], i)].push_back(t);
    return faces;
}

std::vector<Face> boundary_faces(const MeshData& m) {
    std::vector<Face> out;
    for (const auto& [f, tets] : faces_of(m))
        if (tets.size() == 1) out.push_back(f);
    return out;
}

/// The faces with one tet form one closed 2-manifold of genus 0: every edge
/// in two of them, every vertex's faces one fan, connected, V - E + F = 2.
::testing::AssertionResult is_one_sphere(const std::vector<Face>& faces) {
    if (faces.empty()) return ::testing::AssertionFailure() << "no boundary";
    std::map<std::array<std::uint32_t, 2>, std::vector<std::size_t>> edges;
    std::map<std::uint32_t, std::vector<std::size_t>> vertex_faces;
    for (std::size_t k = 0; k < faces.size(); ++k)
        for (int i = 0; i < 3; ++i) {
            auto a = faces[k][i], b = faces[k][(i + 1) % 3];
            edges[{std::min(a, b), std::max(a, b)}].push_back(k);
            vertex_faces[a].push_back(k);
        }
    for (const auto& [e, fs] : edges)
        if (fs.size() != 2)
            return ::testing::AssertionFailure() << "edge (" << e[0] << "," << e[1] << ") is in " << fs.size()
                                                 << " boundary faces";
    // every vertex's star is a single fan: walk around it through shared edges
    for (const auto& [v, fs] : vertex_faces) {
        std::set<std::size_t> seen{fs[0]};
        std::vector<std::size_t> todo{fs[0]};
        while (!todo.empty()) {
            const auto k = todo.back();
            todo.pop_back();
            for (int i = 0; i < 3; ++i) {
                const auto w = faces[k][i];
                if (w == v) continue;
                for (auto g : edges[{std::min(v, w), std::max(v, w)}])
                    if (seen.insert(g).second) todo.push_back(g);
            }
        }
        if (seen.size() != fs.size())
            return ::testing::AssertionFailure() << "vertex " << v << " is non-manifold on the boundary";
    }
    // connected
    std::set<std::size_t> seen{0};
    std::vector<std::size_t> todo{0};
    while (!todo.empty()) {
        const auto k = todo.back();
        todo.pop_back();
        for (int i = 0; i < 3; ++i) {
            auto a = faces[k][i], b = faces[k][(i + 1) % 3];
            for (auto g : edges[{std::min(a, b), std::max(a, b)}])
                if (seen.insert(g).second) todo.push_back(g);
        }
    }
    if (seen.size() != faces.size())
        return ::testing::AssertionFailure() << "the boundary has several components";
    const long long chi = static_cast<long long>(vertex_faces.size()) - static_cast<long long>(edges.size()) +
                          static_cast<long long>(faces.size());
    if (chi != 2) return ::testing::AssertionFailure() << "boundary Euler characteristic " << chi << " (not a sphere)";
    return ::testing::AssertionSuccess();
}

/// Everything add_imaginary_layer promises about a built layer.
void expect_valid_layer(const MeshData& before, const MeshData& after, const ImaginaryLayerResult& r,
                        bool input_problems_allowed = false) {
    ASSERT_TRUE(r.built) << r.message;
    EXPECT_FALSE(r.already_present);
    EXPECT_GT(r.tets_added, 0u);
    // the input keeps its points, tets and labels, at their indices
    ASSERT_EQ(after.points.size(), before.points.size() + r.points_added);
    ASSERT_EQ(after.tets.size(), before.tets.size() + r.tets_added);
    ASSERT_EQ(after.tet_labels.size(), after.tets.size());
    EXPECT_TRUE(std::equal(before.points.begin(), before.points.end(), after.points.begin()));
    EXPECT_TRUE(std::equal(before.tets.begin(), before.tets.end(), after.tets.begin()));
    EXPECT_TRUE(std::equal(before.tet_labels.begin(), before.tet_labels.end(), after.tet_labels.begin()));
    // the layer: label 0, positively oriented
    for (std::size_t t = before.tets.size(); t < after.tets.size(); ++t) {
        EXPECT_EQ(after.tet_labels[t], kBackground) << "tet " << t;
        const auto& v = after.tets[t];
        EXPECT_GT(orient3d(after.points[v[0]], after.points[v[1]], after.points[v[2]], after.points[v[3]]), 0)
            << "layer tet " << t << " is not positively oriented";
    }
    // the merged mesh is a valid conforming complex: no problem beyond those
    // of the input itself (some shared meshes have folded tets of their own)
    TetMesh mesh;
    ASSERT_NO_THROW(mesh = TetMesh::from_mesh_data(after));
    ValidateOptions vo;
    vo.allow_flat = input_problems_allowed;
    const auto report = mesh.validate(vo);
    if (input_problems_allowed) {
        const auto input_report = TetMesh::from_mesh_data(before).validate(vo);
        EXPECT_EQ(report.num_problems, input_report.num_problems) << report.summary();
        EXPECT_EQ(report.problems, input_report.problems);
    } else {
        EXPECT_TRUE(report.ok()) << report.summary();
    }
    // every input boundary facet is now shared with a label-0 tet
    const auto faces = faces_of(after);
    for (const auto& f : boundary_faces(before)) {
        const auto it = faces.find(f);
        ASSERT_NE(it, faces.end());
        ASSERT_EQ(it->second.size(), 2u) << "input boundary face (" << f[0] << "," << f[1] << "," << f[2] << ")";
        EXPECT_TRUE(after.tet_labels[it->second[0]] == kBackground || after.tet_labels[it->second[1]] == kBackground);
    }
    // the outer boundary is the inflated hull: one sphere of layer faces
    const auto outer = boundary_faces(after);
    EXPECT_TRUE(is_one_sphere(outer));
    for (const auto& f : outer) {
        EXPECT_EQ(after.tet_labels[faces.at(f)[0]], kBackground);
        for (auto v : f) EXPECT_GE(v, before.points.size()) << "an input vertex is on the outer boundary";
    }
}

MeshData two_disjoint_tets() {
    MeshData m = single_tet(1);
    for (int k = 0; k < 4; ++k) m.points.push_back(m.points[k] + Vec3(3, 0, 0));
    m.tets.push_back({4, 5, 6, 7});
    m.tet_labels.push_back(2);
    return m;
}

/// Two tets sharing vertex 0 (the second mirrored through the origin).
MeshData tets_touching_at_vertex() {
    MeshData m = single_tet(1);
    m.points.push_back(Vec3(-1, 0, 0));
    m.points.push_back(Vec3(0, -1, 0));
    m.points.push_back(Vec3(0, 0, -1));
    m.tets.push_back({0, 4, 6, 5});
    m.tet_labels.push_back(1);
    return m;
}

/// Two tets sharing edge (0,1), on opposite sides, not sharing a face.
MeshData tets_touching_at_edge() {
    MeshData m = single_tet(1);
    m.points.push_back(Vec3(0.3, -1, -0.2));
    m.points.push_back(Vec3(0.5, -0.2, -1));
    m.tets.push_back({0, 1, 4, 5});
    m.tet_labels.push_back(2);
    return m;
}

/// A 3x3x3 block of 5-tet cubes (alternating mirrored cubes, so they conform)
/// with the central cube missing: a cavity enclosed by material.
MeshData hollow_block() {
    MeshData m;
    auto id = [](int x, int y, int z) { return static_cast<std::uint32_t>(x + 4 * (y + 4 * z)); };
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) m.points.emplace_back(x, y, z);
    for (int z = 0; z < 3; ++z)
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 3; ++x) {
                if (x == 1 && y == 1 && z == 1) continue;
                auto c = [&](int k) { return id(x + (k & 1), y + ((k >> 1) & 1), z + ((k >> 2) & 1)); };
                if ((x + y + z) % 2 == 0) {
                    m.tets.push_back({c(1), c(2), c(4), c(7)});
                    m.tets.push_back({c(0), c(1), c(2), c(4)});
                    m.tets.push_back({c(3), c(1), c(2), c(7)});
                    m.tets.push_back({c(5), c(1), c(4), c(7)});
                    m.tets.push_back({c(6), c(2), c(4), c(7)});
                } else {
                    m.tets.push_back({c(0), c(3), c(5), c(6)});
                    m.tets.push_back({c(1), c(0), c(3), c(5)});
                    m.tets.push_back({c(2), c(0), c(3), c(6)});
                    m.tets.push_back({c(4), c(0), c(5), c(6)});
                    m.tets.push_back({c(7), c(3), c(5), c(6)});
                }
            }
    // orient every tet positively, labels by layer so that there are two materials
    for (std::size_t t = 0; t < m.tets.size(); ++t) {
        auto& v = m.tets[t];
        if (orient3d(m.points[v[0]], m.points[v[1]], m.points[v[2]], m.points[v[3]]) < 0) std::swap(v[2], v[3]);
        m.tet_labels.push_back(m.points[v[0]].z() < 2 ? 1 : 2);
    }
    return m;
}

std::filesystem::path shared_mesh(const std::string& name) {
    return std::filesystem::path(MAVR_SHARED_DIR) / "data" / "meshes" / name;
}

}  // namespace

TEST(ImaginaryLayer, SingleTetGetsALayer) {
    const MeshData before = single_tet();
    MeshData after = before;
    const auto r = add_imaginary_layer(after);
    expect_valid_layer(before, after, r);
    EXPECT_EQ(r.points_added, 4u);  // the inflated hull of a tet is a tet
}

TEST(ImaginaryLayer, InvertedInputTetIsCoveredOnItsOuterSide) {
    MeshData before = single_tet();
    std::swap(before.tets[0][2], before.tets[0][3]);
    MeshData after = before;
    expect_valid_layer(before, after, add_imaginary_layer(after));
}

TEST(ImaginaryLayer, TwoDisjointTets) {
    const MeshData before = two_disjoint_tets();
    MeshData after = before;
    expect_valid_layer(before, after, add_imaginary_layer(after));
}

TEST(ImaginaryLayer, TwoTetsTouchingAtAVertex) {
    const MeshData before = tets_touching_at_vertex();
    MeshData after = before;
    expect_valid_layer(before, after, add_imaginary_layer(after));
}

TEST(ImaginaryLayer, TwoTetsTouchingAtAnEdge) {
    const MeshData before = tets_touching_at_edge();
    MeshData after = before;
    expect_valid_layer(before, after, add_imaginary_layer(after));
}

TEST(ImaginaryLayer, TwoMaterialBoxAndFiveTetCube) {
    for (const MeshData& before : {two_material_box(), five_tet_cube({1, 2, 3, 4, 5})}) {
        MeshData after = before;
        expect_valid_layer(before, after, add_imaginary_layer(after));
    }
}

TEST(ImaginaryLayer, EnclosedCavityIsFilledWithImaginaryTets) {
    const MeshData before = hollow_block();
    MeshData after = before;
    const auto r = add_imaginary_layer(after);
    expect_valid_layer(before, after, r);
    // the cavity's six faces of two triangles each are now interior faces,
    // with a label-0 tet inside: some label-0 tet has all its vertices in the
    // closed central cube
    const auto in_cavity = [&](std::uint32_t v) {
        const Vec3& p = after.points[v];
        return (p.array() >= 1.0).all() && (p.array() <= 2.0).all();
    };
    std::size_t cavity_tets = 0;
    for (std::size_t t = before.tets.size(); t < after.tets.size(); ++t)
        if (std::all_of(after.tets[t].begin(), after.tets[t].end(), in_cavity)) ++cavity_tets;
    EXPECT_GT(cavity_tets, 0u);
}

TEST(ImaginaryLayer, HullIsPushedOutByTheOffset) {
    const MeshData before = single_tet();
    const double diagonal = std::sqrt(3.0);  // bounding box of the unit tet
    for (double offset : {0.04, 0.3}) {
        MeshData after = before;
        ImaginaryLayerOptions options;
        options.offset = offset;
        const auto r = add_imaginary_layer(after, options);
        expect_valid_layer(before, after, r);
        // each new point is an input vertex pushed by offset x diagonal
        for (std::size_t v = before.points.size(); v < after.points.size(); ++v) {
            double nearest = 1e300;
            for (const auto& p : before.points) nearest = std::min(nearest, (after.points[v] - p).norm());
            EXPECT_NEAR(nearest, offset * diagonal, 1e-12) << "new point " << v;
        }
    }
}

TEST(ImaginaryLayer, BadOffsetIsRefused) {
    MeshData mesh = single_tet();
    ImaginaryLayerOptions options;
    options.offset = 0.0;
    const auto r = add_imaginary_layer(mesh, options);
    EXPECT_FALSE(r.built);
    EXPECT_NE(r.message.find("offset"), std::string::npos) << r.message;
    EXPECT_EQ(mesh.tets.size(), 1u);
}

TEST(ImaginaryLayer, PartsTouchingThroughCoincidentVerticesAreRefused) {
    // two tets meeting at one point through two distinct vertices there
    MeshData before = tets_touching_at_vertex();
    before.points.push_back(before.points[0]);
    before.tets[1][0] = static_cast<std::uint32_t>(before.points.size() - 1);
    MeshData after = before;
    const auto r = add_imaginary_layer(after);
    EXPECT_FALSE(r.built);
    EXPECT_NE(r.message.find("coincident"), std::string::npos) << r.message;
    EXPECT_EQ(after.points, before.points);
    EXPECT_EQ(after.tets, before.tets);
}

TEST(ImaginaryLayer, ExtremeTetShapes) {
    // a sliver, a needle, a flat wide tet, a cap: hulls with very sharp corners
    const std::vector<std::array<Vec3, 4>> shapes{
        {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 1e-3)},
        {Vec3(0, 0, 0), Vec3(100, 0, 0), Vec3(0, 0.1, 0), Vec3(0, 0, 0.1)},
        {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(0, 10, 0), Vec3(3, 3, 0.01)},
        {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1e-3, 0), Vec3(0.5, 0.3, 1e-3)}};
    for (const auto& corners : shapes) {
        MeshData before;
        before.points.assign(corners.begin(), corners.end());
        before.tets = {{0, 1, 2, 3}};
        before.tet_labels = {1};
        MeshData after = before;
        expect_valid_layer(before, after, add_imaginary_layer(after));
    }
}

TEST(ImaginaryLayer, FarApartNeedles) {
    // two needle tets ~800 long and ~0.01 thick, side by side: the pushed hull
    // surface folds at their sharp ends (at the time of writing; the layer then
    // falls back to the convex hull of the pushed vertices)
    MeshData before;
    before.points = {{-2.1209815728097934, -2.030803912817317, 4.7323135351781618},
                     {-2.1214754125169186, -2.0309956602624659, 4.7386303195764157},
                     {-2.1209499704031165, -2.0292687397355267, 4.6791809372279447},
                     {-2.1207058253588387, -2.0294151333678938, 4.7855583819086229},
                     {3.7391007005779229, -3.5158711278936474, -318.20918855176473},
                     {3.3648282666971308, -3.5145546484539034, -252.88163202212183},
                     {3.8362818397575134, -3.5123744899396678, 503.79705428158644},
                     {3.3276284570760564, -3.5142568853455924, 545.81503346860927}};
    before.tets = {{0, 1, 3, 2}, {4, 5, 7, 6}};
    before.tet_labels = {1, 2};
    MeshData after = before;
    expect_valid_layer(before, after, add_imaginary_layer(after));
}

TEST(ImaginaryLayer, ExistingLabelZeroTetsAreLeftAlone) {
    MeshData before = two_material_box(0, 1);
    MeshData after = before;
    const auto r = add_imaginary_layer(after);
    EXPECT_FALSE(r.built);
    EXPECT_TRUE(r.already_present);
    EXPECT_EQ(r.tets_added, 0u);
    EXPECT_EQ(after.points, before.points);
    EXPECT_EQ(after.tets, before.tets);
    EXPECT_EQ(after.tet_labels, before.tet_labels);
}

// ---- the boundary's self-intersections (checked before TetGen runs) ---------------

/// The four faces of tet v (outward for a positively oriented tet).
std::vector<Face> tet_surface(const std::array<std::uint32_t, 4>& v) {
    std::vector<Face> faces;
    for (int i = 0; i < 4; ++i) faces.push_back({v[kTetFace[i][0]], v[kTetFace[i][1]], v[kTetFace[i][2]]});
    return faces;
}

std::vector<Face> joined(std::vector<Face> a, const std::vector<Face>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

TEST(BoundarySelfIntersections, ApartOrFaceToFaceNothingCrosses) {
    std::vector<Vec3> points = single_tet().points;
    for (int k = 0; k < 4; ++k) points.push_back(points[k] + Vec3(3.0, 0.0, 0.0));
    const auto apart = joined(tet_surface({0, 1, 2, 3}), tet_surface({4, 5, 6, 7}));
    EXPECT_EQ(self_intersecting_pairs(points, apart), std::optional<std::size_t>(0));
    // two tets on one face: their surface is 6 triangles; neighbours share
    // edges and vertices, which is no crossing
    const MeshData box = two_material_box();
    std::vector<Face> surface = boundary_faces(box);
    for (Face& f : surface) {  // faces_of sorts the vertices: orient them outwards again
        const auto& t = box.tets[faces_of(box)[f][0]];
        const std::uint32_t apex = *std::find_if(t.begin(), t.end(), [&](std::uint32_t v) {
            return std::find(f.begin(), f.end(), v) == f.end();
        });
        if (orient3d(box.points[f[0]], box.points[f[1]], box.points[f[2]], box.points[apex]) > 0) std::swap(f[1], f[2]);
    }
    EXPECT_EQ(self_intersecting_pairs(box.points, surface), std::optional<std::size_t>(0));
}

TEST(BoundarySelfIntersections, OverlappingSurfacesCross) {
    std::vector<Vec3> points = single_tet().points;
    for (int k = 0; k < 4; ++k) points.push_back(points[k] + Vec3(0.2, 0.2, 0.2));
    const auto overlapping = joined(tet_surface({0, 1, 2, 3}), tet_surface({4, 5, 6, 7}));
    const auto pairs = self_intersecting_pairs(points, overlapping);
    ASSERT_TRUE(pairs.has_value());
    EXPECT_GT(*pairs, 0u);
    // pushed far enough apart, they no longer do
    for (int k = 4; k < 8; ++k) points[k] += Vec3(2.0, 0.0, 0.0);
    EXPECT_EQ(self_intersecting_pairs(points, overlapping), std::optional<std::size_t>(0));
}

TEST(BoundarySelfIntersections, NonManifoldSurfacesCannotBeTold) {
    // two tets sharing an edge only: four triangles on that edge
    std::vector<Vec3> points = single_tet().points;  // 0 (0,0,0), 1 (1,0,0), 2 (0,1,0), 3 (0,0,1)
    points.push_back(Vec3(-1.0, -1.0, 0.0));
    points.push_back(Vec3(-1.0, 0.0, -1.0));
    std::array<std::uint32_t, 4> second{0, 3, 4, 5};
    if (orient3d(points[0], points[3], points[4], points[5]) < 0) std::swap(second[2], second[3]);
    const auto touching = joined(tet_surface({0, 1, 2, 3}), tet_surface(second));
    EXPECT_FALSE(self_intersecting_pairs(points, touching).has_value());
    // nor a triangle naming a point that is not there
    const std::vector<Face> dangling{{0, 1, 99}};
    EXPECT_FALSE(self_intersecting_pairs(points, dangling).has_value());
}

TEST(ImaginaryLayer, OverlappingTetsAreRefusedAndLeftUnchanged) {
    // two tets overlapping in space, no vertex shared: the boundary self-intersects
    MeshData before = single_tet(1);
    for (int k = 0; k < 4; ++k) before.points.push_back(before.points[k] + Vec3(0.2, 0.2, 0.2));
    before.tets.push_back({4, 5, 6, 7});
    before.tet_labels.push_back(2);
    MeshData after = before;
    testing::internal::CaptureStdout();
    const auto r = add_imaginary_layer(after);
    const std::string printed = testing::internal::GetCapturedStdout();
    EXPECT_FALSE(r.built);
    EXPECT_FALSE(r.already_present);
    EXPECT_NE(r.message.find("self-intersect"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("pairs of its 8 triangles cross"), std::string::npos) << r.message;
    EXPECT_EQ(printed, "") << "TetGen's chatter reached stdout";
    EXPECT_EQ(after.points, before.points);
    EXPECT_EQ(after.tets, before.tets);
    EXPECT_EQ(after.tet_labels, before.tet_labels);
}

TEST(ImaginaryLayer, NonConformingInputIsRefused) {
    MeshData before = single_tet(1);
    before.points.push_back(Vec3(0.2, 0.2, 2.0));
    before.points.push_back(Vec3(0.2, 0.2, -2.0));
    before.tets.push_back({1, 2, 3, 4});  // on the far side of face (1,2,3)
    before.tets.push_back({1, 2, 3, 5});  // overlapping the first: face (1,2,3) in three tets
    before.tet_labels = {1, 1, 1};
    MeshData after = before;
    const auto r = add_imaginary_layer(after);
    EXPECT_FALSE(r.built);
    EXPECT_NE(r.message.find("shared by 3 tets"), std::string::npos) << r.message;
    EXPECT_EQ(after.tets, before.tets);
}

// ---- the shared meshes ----------------------------------------------------------

class SharedMeshLayer : public ::testing::TestWithParam<const char*> {};

TEST_P(SharedMeshLayer, BuildsAValidLayer) {
    const auto path = shared_mesh(GetParam());
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
    const MeshData before = read_mesh(path);
    MeshData after = before;
    testing::internal::CaptureStdout();
    const auto start = std::chrono::steady_clock::now();
    const auto r = add_imaginary_layer(after);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
    std::cerr << "[layer] " << GetParam() << ": " << before.tets.size() << " tets, " << r.message << ", "
              << seconds << " s\n";
    RecordProperty("seconds", std::to_string(seconds));
    RecordProperty("tets_added", std::to_string(r.tets_added));
    expect_valid_layer(before, after, r, /*input_problems_allowed=*/true);
}

INSTANTIATE_TEST_SUITE_P(Meshes, SharedMeshLayer,
                         ::testing::Values("cgal_sphere.mesh", "ircad_tets_labled.mesh", "hand.mesh", "tinyBoxt.mesh",
                                           "cleaver_mickey.mesh", "cleaver_spheres.mesh", "t16.mesh", "mmg_cube.mesh",
                                           "bunny.mesh", "octopus-low.mesh"),
                         [](const auto& info) {
                             std::string s = info.param;
                             s = s.substr(0, s.find('.'));
                             std::replace_if(s.begin(), s.end(), [](char c) { return !std::isalnum(c); }, '_');
                             return s;
                         });

TEST(SharedMeshes, SelfIntersectingRingIsRefused) {
    const auto path = shared_mesh("selfintersecting_ring.mesh");
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
    const MeshData before = read_mesh(path);
    MeshData after = before;
    testing::internal::CaptureStdout();
    const auto start = std::chrono::steady_clock::now();
    const auto r = add_imaginary_layer(after);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
    std::cerr << "[layer] selfintersecting_ring: " << r.message << ", " << seconds << " s\n";
    EXPECT_FALSE(r.built);
    EXPECT_NE(r.message.find("self-intersect"), std::string::npos) << r.message;
    EXPECT_EQ(after.points, before.points);
    EXPECT_EQ(after.tets, before.tets);
}

TEST(SharedMeshes, MeshWithBackgroundCellsIsLeftAlone) {
    const auto path = shared_mesh("cgal_elephant.mesh");
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
    const MeshData before = read_mesh(path);
    MeshData after = before;
    const auto r = add_imaginary_layer(after);
    EXPECT_TRUE(r.already_present);
    EXPECT_FALSE(r.built);
    EXPECT_EQ(after.tets.size(), before.tets.size());
}

// ---- the TetGen worker's job (remesh/tetgen_process.hpp) ---------------------

TEST(TetgenProcess, JobRoundTripsThePlcExactly) {
    tetgenio in;
    in.firstnumber = 0;
    in.numberofpoints = 4;
    in.pointlist = new double[12]{0, 0, 0, 1, 0, 0, 0, 1, 0, 0.1, 0.2, 1.0 / 3.0};
    in.numberoffacets = 2;
    in.facetlist = new tetgenio::facet[2];
    const int triangles[2][3] = {{0, 2, 1}, {0, 1, 3}};
    for (int i = 0; i < 2; ++i) {
        tetgenio::facet& f = in.facetlist[i];
        tetgenio::init(&f);
        f.numberofpolygons = 1;
        f.polygonlist = new tetgenio::polygon[1];
        tetgenio::init(&f.polygonlist[0]);
        f.polygonlist[0].numberofvertices = 3;
        f.polygonlist[0].vertexlist = new int[3]{triangles[i][0], triangles[i][1], triangles[i][2]};
    }
    in.numberofholes = 1;
    in.holelist = new double[3]{0.25, 0.25, 0.25};

    std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::tmpfile(), &std::fclose);
    ASSERT_TRUE(file);
    const int fd = ::fileno(file.get());
    ASSERT_TRUE(tetgen_process::write_job(fd, "pq2YMJQS200", in));
    std::string switches;
    tetgenio back;
    ASSERT_TRUE(tetgen_process::read_job(fd, switches, back));
    EXPECT_EQ(switches, "pq2YMJQS200");
    ASSERT_EQ(back.numberofpoints, 4);
    for (int k = 0; k < 12; ++k) EXPECT_EQ(back.pointlist[k], in.pointlist[k]);  // bit for bit: no text round
    ASSERT_EQ(back.numberoffacets, 2);
    for (int i = 0; i < 2; ++i) {
        ASSERT_EQ(back.facetlist[i].numberofpolygons, 1);
        ASSERT_EQ(back.facetlist[i].polygonlist[0].numberofvertices, 3);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(back.facetlist[i].polygonlist[0].vertexlist[k], triangles[i][k]);
    }
    ASSERT_EQ(back.numberofholes, 1);
    EXPECT_EQ(back.holelist[2], 0.25);

    // Not a job (another file's bytes), or cut short: refused, nothing read.
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> other(std::tmpfile(), &std::fclose);
    std::fputs("MeshVersionFormatted 2\nDimension 3\n", other.get());
    std::fflush(other.get());
    tetgenio none;
    EXPECT_FALSE(tetgen_process::read_job(::fileno(other.get()), switches, none));
    ASSERT_EQ(::ftruncate(fd, 60), 0);
    tetgenio cut;
    EXPECT_FALSE(tetgen_process::read_job(fd, switches, cut));
}
