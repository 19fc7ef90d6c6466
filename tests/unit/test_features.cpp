// Features (issue 5): crease detection by angle and by VSA on a cube and a
// cylinder, the imaginary-tet labelling, user polylines from every source,
// free polylines (points anywhere on a surface) embedded into the mesh,
// the Table 2 rules on tagged edges, malformed feature files, and remeshing
// runs that must keep creases and user curves.
#include "features/features.hpp"
#include "geometry/closest_point.hpp"
#include "geometry/feature_curves.hpp"
#include "geometry/tet_shape.hpp"
#include "ops/collapse.hpp"
#include "ops/smooth.hpp"
#include "ops/split.hpp"
#include "remesh/feature_complex.hpp"
#include "remesh/imaginary_layer.hpp"

#include <mavr/features.hpp>
#include <mavr/io.hpp>
#include <mavr/predicates.hpp>
#include <mavr/remesh.hpp>
#include <mavr/tet_mesh.hpp>

#include "support/configurations.hpp"

#define TETLIBRARY
#include <tetgen.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <fstream>
#include <numbers>
#include <cstdlib>
#include <iterator>
#include <random>
#include <set>
#include <sys/wait.h>
#include <unistd.h>

using namespace mavr;
using mavr::test::vertex_at;

namespace {

/// n^3 unit cubes, 5 tets each (alternating so they conform), one material;
/// every grid line is a mesh edge.
MeshData cube_grid(int n, double size = 1.0, bool (*keep)(int, int, int, int) = nullptr) {
    MeshData m;
    auto id = [n](int i, int j, int k) { return static_cast<std::uint32_t>(i + (n + 1) * (j + (n + 1) * k)); };
    for (int k = 0; k <= n; ++k)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) m.points.emplace_back(size * i / n, size * j / n, size * k / n);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                if (keep && !keep(n, i, j, k)) continue;
                auto c = [&](int b) { return id(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1)); };
                const bool even = (i + j + k) % 2 == 0;
                const std::array<std::array<int, 4>, 5> pattern =
                    even ? std::array<std::array<int, 4>, 5>{{{1, 2, 4, 7}, {0, 1, 2, 4}, {3, 1, 2, 7}, {5, 1, 4, 7}, {6, 2, 4, 7}}}
                         : std::array<std::array<int, 4>, 5>{{{0, 3, 5, 6}, {1, 0, 3, 5}, {2, 0, 3, 6}, {4, 0, 5, 6}, {7, 3, 5, 6}}};
                for (const auto& p : pattern) {
                    m.tets.push_back({c(p[0]), c(p[1]), c(p[2]), c(p[3])});
                    m.tet_labels.push_back(1);
                }
            }
    if (keep) {  // drop the unused grid points
        std::vector<std::uint32_t> renumber(m.points.size(), ~0u);
        std::vector<Vec3> points;
        for (auto& t : m.tets)
            for (auto& v : t) {
                if (renumber[v] == ~0u) {
                    renumber[v] = static_cast<std::uint32_t>(points.size());
                    points.push_back(m.points[v]);
                }
                v = renumber[v];
            }
        m.points = std::move(points);
    }
    return m;
}

/// An L-shaped prism: the cube without the quarter x, y > 1/2 (a concave crease).
MeshData l_shape(int n = 4) {
    return cube_grid(n, 1.0, [](int n, int i, int j, int) { return !(2 * i >= n && 2 * j >= n); });
}

/// A closed cylinder (radius 1, height 2, `segments` around, `rings` + 1
/// rings of side vertices) tetrahedralized by TetGen.
MeshData cylinder(int segments = 24, int rings = 4) {
    std::vector<Vec3> pts;
    std::vector<std::array<int, 3>> tris;
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const double a = 2 * std::numbers::pi * s / segments;
            pts.emplace_back(std::cos(a), std::sin(a), -1.0 + 2.0 * r / rings);
        }
    const int bottom = static_cast<int>(pts.size()), top = bottom + 1;
    pts.emplace_back(0, 0, -1);
    pts.emplace_back(0, 0, 1);
    auto at = [&](int r, int s) { return r * segments + (s % segments); };
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            tris.push_back({at(r, s), at(r, s + 1), at(r + 1, s + 1)});
            tris.push_back({at(r, s), at(r + 1, s + 1), at(r + 1, s)});
        }
    for (int s = 0; s < segments; ++s) {
        tris.push_back({bottom, at(0, s + 1), at(0, s)});
        tris.push_back({top, at(rings, s), at(rings, s + 1)});
    }
    tetgenio in, out;
    in.numberofpoints = static_cast<int>(pts.size());
    in.pointlist = new REAL[3 * pts.size()];
    for (std::size_t i = 0; i < pts.size(); ++i)
        for (int k = 0; k < 3; ++k) in.pointlist[3 * i + k] = pts[i][k];
    in.numberoffacets = static_cast<int>(tris.size());
    in.facetlist = new tetgenio::facet[tris.size()];
    in.facetmarkerlist = nullptr;
    for (std::size_t f = 0; f < tris.size(); ++f) {
        tetgenio::facet& fc = in.facetlist[f];
        fc.numberofpolygons = 1;
        fc.polygonlist = new tetgenio::polygon[1];
        fc.numberofholes = 0;
        fc.holelist = nullptr;
        fc.polygonlist[0].numberofvertices = 3;
        fc.polygonlist[0].vertexlist = new int[3];
        for (int k = 0; k < 3; ++k) fc.polygonlist[0].vertexlist[k] = tris[f][k];
    }
    char switches[] = "pYQ";
    tetrahedralize(switches, &in, &out);
    MeshData m;
    for (int i = 0; i < out.numberofpoints; ++i)
        m.points.emplace_back(out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]);
    for (int t = 0; t < out.numberoftetrahedra; ++t) {
        m.tets.push_back({static_cast<std::uint32_t>(out.tetrahedronlist[4 * t]), static_cast<std::uint32_t>(out.tetrahedronlist[4 * t + 1]),
                          static_cast<std::uint32_t>(out.tetrahedronlist[4 * t + 2]), static_cast<std::uint32_t>(out.tetrahedronlist[4 * t + 3])});
        m.tet_labels.push_back(1);
    }
    return m;
}

/// The mesh with its imaginary layer, as the remesher builds it.
TetMesh with_layer(MeshData data) {
    const auto layer = add_imaginary_layer(data);
    EXPECT_TRUE(layer.built) << layer.message;
    return TetMesh::from_mesh_data(data);
}

bool is_closed(const std::vector<VertexId>& c) { return c.size() > 2 && c.front() == c.back(); }

}  // namespace

// ---- detection ---------------------------------------------------------------

TEST(AngleFeatures, CubeHasSixRegionsAndTwelveCreaseChains) {
    const TetMesh mesh = with_layer(cube_grid(3));
    const auto boundary = features::outer_boundary(mesh);
    EXPECT_EQ(boundary.size(), 6u * 9 * 2);
    const auto region = features::segment_by_angle(boundary, 40);
    EXPECT_EQ(features::region_count(region), 6);
    const auto chains = features::region_border_chains(boundary, region);
    ASSERT_EQ(chains.size(), 12u);
    for (const auto& c : chains) {
        EXPECT_FALSE(is_closed(c));
        EXPECT_EQ(c.size(), 4u);  // 3 edges per cube edge
    }
    EXPECT_TRUE(features::open_creases(boundary, region, features::crease_edges(boundary, 40)).empty());
}

TEST(AngleFeatures, CylinderHasThreeRegionsAndTwoLoops) {
    const TetMesh mesh = with_layer(cylinder());
    const auto boundary = features::outer_boundary(mesh);
    const auto region = features::segment_by_angle(boundary, 40);
    EXPECT_EQ(features::region_count(region), 3);
    const auto chains = features::region_border_chains(boundary, region);
    ASSERT_EQ(chains.size(), 2u);
    for (const auto& c : chains) {
        EXPECT_TRUE(is_closed(c));
        EXPECT_EQ(c.size(), 25u);
    }
    // a threshold above the 90 degree rims finds nothing
    EXPECT_EQ(features::region_count(features::segment_by_angle(boundary, 95)), 1);
}

TEST(AngleFeatures, ShortCreasesArePrunedLongOnesKept) {
    const TetMesh mesh = with_layer(cube_grid(3));
    const auto boundary = features::outer_boundary(mesh);
    const auto all = features::crease_edges(boundary, 40);
    ASSERT_EQ(all.size(), 12u * 3);
    auto uniform = [](double l) { return [l](const Vec3&) { return l; }; };

    // The cube's edges (length 1, between corner junctions) at a target of 0.4: kept.
    auto creases = all;
    EXPECT_EQ(features::prune_short_creases(mesh, creases, uniform(0.4), 1.0), 0u);
    EXPECT_EQ(creases, all);
    // No target, or factor 0: nothing is dropped whatever the size.
    EXPECT_EQ(features::prune_short_creases(mesh, creases, {}, 1.0), 0u);
    EXPECT_EQ(features::prune_short_creases(mesh, creases, uniform(10.0), 0.0), 0u);

    // A dangling piece: a face diagonal of one grid cell on the top face,
    // hanging from a cube corner (length 0.47), goes at a target of 0.5 and
    // stays at 0.4; the cube's own creases stay in both cases.
    const VertexId corner = vertex_at(mesh, {0, 0, 1}), inner = vertex_at(mesh, {1.0 / 3, 1.0 / 3, 1});
    ASSERT_TRUE(corner.valid() && inner.valid());
    ASSERT_TRUE(mesh.find_edge(corner, inner).valid());
    auto with_spur = all;
    with_spur.push_back(corner < inner ? std::array{corner, inner} : std::array{inner, corner});
    std::sort(with_spur.begin(), with_spur.end());
    creases = with_spur;
    EXPECT_EQ(features::prune_short_creases(mesh, creases, uniform(0.4), 1.0), 0u);
    EXPECT_EQ(creases, with_spur);
    EXPECT_EQ(features::prune_short_creases(mesh, creases, uniform(0.5), 1.0), 1u);
    EXPECT_EQ(creases, all);

    // The whole network within a box of diagonal sqrt(3) < target: dropped,
    // and then segmentation finds a single region.
    creases = all;
    EXPECT_EQ(features::prune_short_creases(mesh, creases, uniform(2.0), 1.0), all.size());
    EXPECT_TRUE(creases.empty());
    EXPECT_EQ(features::region_count(features::segment_by_creases(boundary, creases)), 1);
}

TEST(AngleFeatures, ShortClosedLoopIsPruned) {
    // The cylinder's rims are loops of length 2 pi r: dropped only when
    // shorter than three targets.
    const TetMesh mesh = with_layer(cylinder());
    const auto boundary = features::outer_boundary(mesh);
    const auto all = features::crease_edges(boundary, 40);
    double rim = 0;  // both rims together
    for (const auto& e : all) rim += (mesh.position(e[0]) - mesh.position(e[1])).norm();
    rim /= 2;
    auto creases = all;
    EXPECT_EQ(features::prune_short_creases(mesh, creases, [&](const Vec3&) { return rim / 3.5; }, 1.0), 0u);
    EXPECT_EQ(features::prune_short_creases(mesh, creases, [&](const Vec3&) { return rim / 2.5; }, 1.0), all.size());
}

TEST(Vsa, CubeHasSixRegions) {
    const TetMesh mesh = with_layer(cube_grid(3));
    const auto boundary = features::outer_boundary(mesh);
    const auto r = features::segment_vsa(boundary, {});
    EXPECT_EQ(r.regions, 6);
    EXPECT_GE(r.proxies, 6);  // Lloyd may end with a face shared by two proxies: merged back
    EXPECT_NEAR(r.error, 0.0, 1e-12);
    const auto by_count = features::segment_vsa(boundary, {.proxies = 6, .merge_angle = 0});
    EXPECT_EQ(by_count.regions, 6);
    // the regions are the faces: every facet's normal is its region's
    for (std::size_t f = 0; f < boundary.size(); ++f)
        for (std::size_t g = 0; g < boundary.size(); ++g)
            if (r.region[f] == r.region[g]) ASSERT_NEAR(boundary.normal[f].dot(boundary.normal[g]), 1.0, 1e-9);
}

TEST(Vsa, CylinderHasThreeRegions) {
    const TetMesh mesh = with_layer(cylinder());
    const auto boundary = features::outer_boundary(mesh);
    const auto r = features::segment_vsa(boundary, {});
    EXPECT_GT(r.proxies, 3);  // planar proxies split the side...
    EXPECT_EQ(r.regions, 3);  // ...and the smooth borders between them are merged
    EXPECT_EQ(features::region_border_chains(boundary, r.region).size(), 2u);
    // deterministic
    EXPECT_EQ(features::segment_vsa(boundary, {}).region, r.region);
}

TEST(ImaginaryLabels, CubeCreasesBecomeOneJunctions) {
    TetMesh mesh = with_layer(cube_grid(3));
    const auto boundary = features::outer_boundary(mesh);
    const auto region = features::segment_by_angle(boundary, 40);
    const auto stats = features::label_imaginary_tets(mesh, boundary, region);
    EXPECT_EQ(stats.tets_unreached, 0u);
    EXPECT_EQ(stats.spurious_vertices, 0u);
    EXPECT_TRUE(mesh.validate().ok());
    std::set<Label> imaginary;
    mesh.for_each_tet([&](TetId t) {
        if (is_imaginary_label(mesh.label(t))) imaginary.insert(mesh.label(t));
    });
    EXPECT_EQ(imaginary.size(), 6u);
    for (Label l : imaginary) EXPECT_LE(l, -2);
    // every cube corner is a corner, every other crease vertex a feature vertex,
    // the face vertices surface vertices: no spurious junction (Fig. 12)
    const auto kinds = classify_all(mesh);
    int corners = 0, features_ = 0, surface = 0;
    std::vector<bool> on_boundary(mesh.vertex_capacity(), false);
    for (const auto& f : boundary.facets)
        for (VertexId v : f) on_boundary[v.index()] = true;
    for (std::size_t v = 0; v < on_boundary.size(); ++v) {
        if (!on_boundary[v]) continue;
        const Vec3 p = mesh.position(VertexId(v));
        int on_faces = 0;
        for (int k = 0; k < 3; ++k) on_faces += (p[k] == 0.0 || p[k] == 1.0) ? 1 : 0;
        const VertexKind expected = on_faces == 3 ? VertexKind::Corner : on_faces == 2 ? VertexKind::Feature : VertexKind::Surface;
        EXPECT_EQ(kinds[v], expected) << "vertex at " << p.transpose();
        corners += kinds[v] == VertexKind::Corner;
        features_ += kinds[v] == VertexKind::Feature;
        surface += kinds[v] == VertexKind::Surface;
    }
    EXPECT_EQ(corners, 8);
    EXPECT_EQ(features_, 12 * 2);
    EXPECT_EQ(surface, 6 * 4);
    // the output never shows the sub-labels
    const MeshData out = mesh.to_mesh_data({.keep_background = true});
    for (Label l : out.tet_labels) EXPECT_GE(l, 0);
}

TEST(ImaginaryLabels, ConcaveCreaseNeedsCriticalSplitsAndGetsNoSpuriousJunction) {
    TetMesh mesh = with_layer(l_shape());
    const auto boundary = features::outer_boundary(mesh);
    const auto region = features::segment_by_angle(boundary, 40);
    EXPECT_EQ(features::region_count(region), 8);
    const auto stats = features::label_imaginary_tets(mesh, boundary, region);
    EXPECT_GT(stats.critical_edges_split, 0u);  // Fig. 12: the concave crease has imaginary critical edges
    EXPECT_EQ(stats.spurious_vertices, 0u);
    EXPECT_TRUE(mesh.validate().ok());
    // expected kind from the distinct facet normals around each boundary vertex
    std::map<VertexId, std::vector<Vec3>> normals;
    for (std::size_t f = 0; f < boundary.size(); ++f)
        for (VertexId v : boundary.facets[f]) {
            auto& ns = normals[v];
            if (std::none_of(ns.begin(), ns.end(), [&](const Vec3& n) { return n.dot(boundary.normal[f]) > 0.999; }))
                ns.push_back(boundary.normal[f]);
        }
    const auto kinds = classify_all(mesh);
    for (const auto& [v, ns] : normals) {
        // 1 plane: surface vertex, 2: on a crease (convex or concave), 3: a corner
        const VertexKind expected = ns.size() == 1 ? VertexKind::Surface : ns.size() == 2 ? VertexKind::Feature : VertexKind::Corner;
        EXPECT_EQ(kinds[v.index()], expected) << "vertex at " << mesh.position(v).transpose();
    }
}

// ---- user polylines ----------------------------------------------------------

namespace {
// the grid line y = z = 1/2 of cube_grid(4) as vertex indices
std::vector<std::uint32_t> middle_line(int n = 4) {
    std::vector<std::uint32_t> ids;
    for (int i = 0; i <= n; ++i) ids.push_back(static_cast<std::uint32_t>(i + (n + 1) * (n / 2 + (n + 1) * (n / 2))));
    return ids;
}
FeatureSet middle_line_set(const MeshData& m) {
    FeatureSet f;
    FeaturePolyline pl;
    for (auto v : middle_line()) pl.points.push_back(m.points[v]);
    f.polylines.push_back(pl);
    return f;
}
std::size_t tagged_edges(const features::Prepared& p) { return p.tags.size(); }
}  // namespace

TEST(UserFeatures, MeditEdgesOfTheInput) {
    MeshData data = cube_grid(4);
    const auto line = middle_line();
    for (std::size_t k = 0; k + 1 < line.size(); ++k) {
        data.edges.push_back({line[k], line[k + 1]});
        data.edge_labels.push_back(7);
    }
    data.corners.push_back(0);
    TetMesh mesh = TetMesh::from_mesh_data(data);
    // (no detection: the cube's creases, found next to the dummy tets of a
    // mesh without imaginary layer, would be tagged too)
    const auto p = features::prepare_features(mesh, data, {.detection = FeatureDetection::None, .use_input_features = true});
    EXPECT_EQ(tagged_edges(p), 4u);
    ASSERT_EQ(p.input_features.polylines.size(), 1u);
    EXPECT_EQ(p.input_features.polylines[0].points.size(), 5u);
    EXPECT_EQ(p.corners.size(), 1u);
    auto kinds = classify_all(mesh, &p.tags);
    features::apply_corners(p, kinds);
    // interior polyline vertices are feature vertices, the ends (on the
    // boundary, another stratum) corners
    EXPECT_EQ(kinds[line[0]], VertexKind::Corner);
    EXPECT_EQ(kinds[line[4]], VertexKind::Corner);
    for (int k = 1; k < 4; ++k) EXPECT_EQ(kinds[line[k]], VertexKind::Feature);
    EXPECT_EQ(kinds[0], VertexKind::Corner);
    // an edge that is no mesh edge is refused with its number
    data.edges.push_back({0, line[2]});
    data.edge_labels.push_back(1);
    TetMesh mesh2 = TetMesh::from_mesh_data(data);
    try {
        features::prepare_features(mesh2, data, {.use_input_features = true});
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("edge 5"), std::string::npos) << e.what();
    }
}

// --features auto on a nearly clean box: cleaver_spheres' cube has three
// dents (face vertices pulled in by Cleaver: 2 open crease edges, 3 sharp
// turns). Their creases are dropped and the cube's 12 edges kept; --features
// angle keeps the dents' creases too.
TEST(AutoFeatures, DentedBoxKeepsTheBoxEdgesOnly) {
    const std::filesystem::path path = std::filesystem::path(MAVR_SHARED_DIR) / "data/meshes/cleaver_spheres.mesh";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
    const MeshData data = read_mesh(path);
    auto detect = [&](FeatureDetection detection) {
        MeshData copy = data;
        EXPECT_TRUE(add_imaginary_layer(copy).built);
        TetMesh mesh = TetMesh::from_mesh_data(copy);
        FeatureOptions options;
        options.detection = detection;
        return features::prepare_features(mesh, copy, options);
    };
    const auto angle = detect(FeatureDetection::Angle);
    EXPECT_GT(angle.input_features.polylines.size(), 12u) << angle.summary;
    const auto automatic = detect(FeatureDetection::Auto);
    EXPECT_TRUE(automatic.creases_kept) << automatic.summary;
    EXPECT_EQ(automatic.input_features.polylines.size(), 12u) << automatic.summary;
    EXPECT_NE(automatic.summary.find("kept of"), std::string::npos) << automatic.summary;
    for (const auto& p : automatic.input_features.polylines)  // on the cube [0, 28]^3's edges, up to Cleaver's warp
        for (const Vec3& x : p.points) {
            int on = 0;
            for (int a = 0; a < 3; ++a) on += std::abs(x[a]) < 0.3 || std::abs(x[a] - 28) < 0.3;
            EXPECT_GE(on, 2) << x.transpose();
        }
}

// --features auto on a box of one cube (5 tets): its 12 creases are one mesh
// edge each, like a voxel staircase's steps, but long for a fine target: kept
// (the box stays a box); at a target as long as the box's edges, refused.
TEST(AutoFeatures, CoarseBoxKeepsItsEdgesWhenTheyAreLongForTheTarget) {
    auto detect = [](double target) {
        MeshData data = cube_grid(1);
        EXPECT_TRUE(add_imaginary_layer(data).built);
        TetMesh mesh = TetMesh::from_mesh_data(data);
        FeatureOptions options;
        options.detection = FeatureDetection::Auto;
        return features::prepare_features(mesh, data, options, [target](const Vec3&) { return target; });
    };
    const auto fine = detect(0.1);
    EXPECT_TRUE(fine.creases_kept) << fine.summary;
    EXPECT_EQ(fine.input_features.polylines.size(), 12u) << fine.summary;
    const auto coarse = detect(1.0);
    EXPECT_FALSE(coarse.creases_kept) << coarse.summary;
    EXPECT_TRUE(coarse.input_features.polylines.empty()) << coarse.summary;
}

TEST(UserFeatures, PolylineTextAndMeditFeatureFiles) {
    const MeshData data = cube_grid(4);
    const auto dir = std::filesystem::temp_directory_path() / "mavr_test_features";
    std::filesystem::create_directories(dir);
    const FeatureSet set = middle_line_set(data);
    for (const char* name : {"line.txt", "line.mesh"}) {
        write_feature_file(dir / name, set);
        FeatureOptions options;
        options.detection = FeatureDetection::None;  // (the user's line alone)
        options.curves = read_feature_file(dir / name);
        ASSERT_EQ(options.curves.polylines.size(), 1u) << name;
        TetMesh mesh = TetMesh::from_mesh_data(data);
        const auto p = features::prepare_features(mesh, data, options);
        EXPECT_EQ(tagged_edges(p), 4u) << name;
    }
    // a point off the mesh, named by file and line
    std::ofstream(dir / "off.txt") << "# a comment\npolyline 2\n0 0 0\n0.5 0.4 0.6\n";  // in the volume
    FeatureOptions options;
    options.curves = read_feature_file(dir / "off.txt");
    TetMesh mesh = TetMesh::from_mesh_data(data);
    try {
        features::prepare_features(mesh, data, options);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("off.txt:4"), std::string::npos) << e.what();
    }
    std::filesystem::remove_all(dir);
}

TEST(UserFeatures, GmshAndVtkLinesAndVertices) {
    MeshData data = cube_grid(4);
    const auto line = middle_line();
    for (std::size_t k = 0; k + 1 < line.size(); ++k) {
        data.edges.push_back({line[k], line[k + 1]});
        data.edge_labels.push_back(3);
    }
    data.corners.push_back(line[2]);
    const auto dir = std::filesystem::temp_directory_path() / "mavr_test_features_io";
    std::filesystem::create_directories(dir);
    for (const char* name : {"m.msh", "m.vtu", "m.mesh"}) {
        write_mesh(dir / name, data);
        const MeshData back = read_mesh(dir / name);
        EXPECT_EQ(back.edges.size(), 4u) << name;
        TetMesh mesh = TetMesh::from_mesh_data(back);
        const auto p = features::prepare_features(mesh, back, {.detection = FeatureDetection::None, .use_input_features = true});
        EXPECT_EQ(tagged_edges(p), 4u) << name;
        // the corner in the middle cuts the polyline in two
        EXPECT_EQ(p.input_features.polylines.size(), 2u) << name;
    }
    std::filesystem::remove_all(dir);
}

TEST(UserFeatures, MalformedFilesNameFileAndLine) {
    auto message = [](const std::string& text) {
        try {
            parse_feature_polylines(text, "f.txt");
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message("polyline 2\n0 0 0\n1 x 0\n").find("f.txt:3"), std::string::npos);
    EXPECT_NE(message("polyline 3\n0 0 0\n1 0 0\n").find("end of file"), std::string::npos);
    EXPECT_NE(message("\n\nline 2\n").find("f.txt:3"), std::string::npos);
    EXPECT_NE(message("polyline 1\n0 0 0\n").find("f.txt:1"), std::string::npos);
    EXPECT_NE(message("corner 1 2\n").find("f.txt:1: expected 3 coordinates"), std::string::npos);
    EXPECT_EQ(message("polyline 2 5 # ref 5\n0 0 0\n\n1 0 0 # end\ncorner 0 0 0\n"), "no error");
    try {
        read_feature_file("/nonexistent/features.txt");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/features.txt"), std::string::npos);
    }
}

// ---- free polylines (points anywhere on an interface) -------------------------

namespace {
/// Euler characteristics of the material tets (V - E + F - T, every label > 0
/// together) and of their boundary surface (V - E + F).
std::array<long, 2> euler(const TetMesh& mesh) {
    std::set<std::array<std::uint32_t, 3>> faces, surface;
    std::set<std::array<std::uint32_t, 2>> edges, surface_edges;
    std::set<std::uint32_t> vertices, surface_vertices;
    long tets = 0;
    mesh.for_each_tet([&](TetId t) {
        if (mesh.label(t) <= 0) return;
        ++tets;
        for (int i = 0; i < 4; ++i) {
            std::array<std::uint32_t, 3> f;
            for (int k = 0; k < 3; ++k) f[k] = mesh.vertex(t, kTetFace[i][k]).value;
            std::sort(f.begin(), f.end());
            faces.insert(f);
            if (mesh.label(mesh.neighbor(t, i)) <= 0) surface.insert(f);
        }
    });
    for (const auto& f : faces)
        for (int k = 0; k < 3; ++k) {
            vertices.insert(f[k]);
            edges.insert({std::min(f[k], f[(k + 1) % 3]), std::max(f[k], f[(k + 1) % 3])});
        }
    for (const auto& f : surface)
        for (int k = 0; k < 3; ++k) {
            surface_vertices.insert(f[k]);
            surface_edges.insert({std::min(f[k], f[(k + 1) % 3]), std::max(f[k], f[(k + 1) % 3])});
        }
    return {static_cast<long>(vertices.size() - edges.size() + faces.size()) - tets,
            static_cast<long>(surface_vertices.size() - surface_edges.size() + surface.size())};
}

double material_volume(const TetMesh& mesh) {
    double v = 0;
    mesh.for_each_tet([&](TetId t) {
        if (mesh.label(t) > 0) {
            const auto c = mesh.corners(t);
            v += signed_volume(c[0], c[1], c[2], c[3]);
        }
    });
    return v;
}

bool all_positive(const TetMesh& mesh) {
    bool ok = true;
    mesh.for_each_tet([&](TetId t) {
        if (mesh.is_dummy(t)) return;
        const auto c = mesh.corners(t);
        ok = ok && orient3d(c[0], c[1], c[2], c[3]) > 0;
    });
    return ok;
}

/// The tagged edges as a graph: checks they form one simple open chain and
/// returns its vertices from `start` (empty if not one chain).
std::vector<VertexId> tagged_chain(const EdgeTags& tags, VertexId start) {
    std::map<VertexId, std::vector<VertexId>> adj;
    tags.for_each([&](VertexId a, VertexId b, std::int32_t) {
        adj[a].push_back(b);
        adj[b].push_back(a);
    });
    std::vector<VertexId> chain{start};
    std::set<VertexId> seen{start};
    if (!adj.count(start) || adj[start].size() != 1) return {};
    for (VertexId prev{}, cur = start;;) {
        VertexId next{};
        for (VertexId w : adj[cur])
            if (w != prev && !seen.count(w)) next = w;
        if (!next.valid()) break;
        if (adj[next].size() > 2) return {};
        chain.push_back(next);
        seen.insert(next);
        prev = cur;
        cur = next;
    }
    return chain.size() == adj.size() ? chain : std::vector<VertexId>{};
}

/// A polyline over cube_grid(4)'s bottom face (z = 0) and its side x = 1:
/// points inside facets, at the midpoint of a face edge and at the midpoint
/// of a cube edge (a crease), none at a vertex, consecutive points far apart.
const char* kFreeCurve =
    "# free curve\n"
    "polyline 6 3\n"
    "0.08 0.15 0\n"      // inside a facet of the bottom
    "0.375 0.25 0\n"     // midpoint of the grid edge (0.25,0.25,0)-(0.5,0.25,0)
    "0.62 0.41 0\n"      // inside a facet
    "1 0.625 0\n"        // midpoint of the cube edge (1,0.5,0)-(1,0.75,0)
    "1 0.6 0.3\n"        // inside a facet of the side x = 1
    "1 0.81 0.7\n";
}  // namespace

TEST(FreePolylines, PointsInFacetsAndOnEdgesAreEmbeddedAsOneTaggedChain) {
    for (bool layer : {true, false}) {
        const MeshData data = cube_grid(4);
        TetMesh mesh = layer ? with_layer(data) : TetMesh::from_mesh_data(data);
        const auto before = euler(mesh);
        const double volume = material_volume(mesh);
        const std::size_t vertices = mesh.num_vertices();
        std::vector<Vec3> original(mesh.vertex_capacity(), Vec3::Zero());
        mesh.for_each_vertex([&](VertexId v) { original[v.index()] = mesh.position(v); });
        FeatureOptions options;
        options.detection = FeatureDetection::None;  // (the free curve alone)
        options.curves = parse_feature_polylines(kFreeCurve, "free.txt");
        const auto p = features::prepare_features(mesh, data, options);
        EXPECT_TRUE(mesh.validate().ok()) << mesh.validate().summary();
        EXPECT_TRUE(all_positive(mesh));
        // the topology is the input's: same Euler characteristics, same volume
        EXPECT_EQ(euler(mesh), before);
        EXPECT_NEAR(material_volume(mesh), volume, 1e-12);
        // every point is a vertex at its exact coordinates (the faces are planar)
        std::vector<VertexId> at;
        for (const Vec3& x : options.curves.polylines[0].points) {
            at.push_back(vertex_at(mesh, x));
            ASSERT_TRUE(at.back().valid()) << x.transpose();
        }
        // the tagged edges are one simple chain through the points, in order,
        // on the cube's surface
        const auto chain = tagged_chain(p.tags, at.front());
        ASSERT_FALSE(chain.empty());
        EXPECT_EQ(chain.back(), at.back());
        std::size_t next = 0;
        for (VertexId v : chain) {
            if (next < at.size() && v == at[next]) ++next;
            const Vec3& x = mesh.position(v);
            int on = 0;
            for (int k = 0; k < 3; ++k) on += (std::abs(x[k]) < 1e-12 || std::abs(x[k] - 1) < 1e-12) ? 1 : 0;
            EXPECT_GE(on, 1) << x.transpose();
        }
        EXPECT_EQ(next, at.size());  // visited in the polyline's order
        // the new vertices (one per point and one where the curve crosses an
        // edge) and the input vertices moved onto the curve instead (a point
        // or a crossing next to them) are all on the chain: no other vertex
        // moved
        auto moved_or_new = [&](VertexId v) {
            return v.index() >= original.size() || !(original[v.index()] == mesh.position(v));
        };
        std::size_t on_chain = 0, anywhere = 0;
        for (VertexId v : chain) on_chain += moved_or_new(v);
        mesh.for_each_vertex([&](VertexId v) { anywhere += !mesh.is_dummy(v) && moved_or_new(v); });
        EXPECT_GT(on_chain, 6u);
        EXPECT_EQ(anywhere, on_chain);
        EXPECT_LE(mesh.num_vertices() - vertices, on_chain);
        // its ends are corners, and so is the point on the cube edge where
        // the user's polyline turns by 92 degrees; the other vertices are
        // feature vertices; the curve model is the user's polyline
        auto kinds = classify_all(mesh, &p.tags);
        features::apply_corners(p, kinds);
        EXPECT_EQ(kinds[at.front().index()], VertexKind::Corner);
        EXPECT_EQ(kinds[at.back().index()], VertexKind::Corner);
        EXPECT_EQ(kinds[at[3].index()], VertexKind::Corner);
        for (std::size_t k = 1; k + 1 < chain.size(); ++k)
            if (chain[k] != at[3])
                EXPECT_EQ(kinds[chain[k].index()], VertexKind::Feature) << mesh.position(chain[k]).transpose();
        ASSERT_FALSE(p.curve_geometry.empty());  // one entry per piece between corners
        for (const auto& [id, points] : p.curve_geometry) EXPECT_EQ(points, options.curves.polylines[0].points);
        EXPECT_NE(p.summary.find("inserted"), std::string::npos) << p.summary;
        // the same file again on the embedded mesh: every point is now a vertex
        TetMesh again = std::move(mesh);
        const std::size_t n = again.num_vertices();
        const auto q = features::prepare_features(again, data, options);
        EXPECT_EQ(again.num_vertices(), n);
        EXPECT_EQ(q.tags.size(), p.tags.size());
    }
}

TEST(FreePolylines, ClosedCurveCrossingAnotherAndFreezing) {
    const MeshData data = cube_grid(4);
    TetMesh mesh = with_layer(data);
    const auto before = euler(mesh);
    // a closed loop around the bottom face and a line crossing it
    FeatureOptions options;
    options.curves = parse_feature_polylines("polyline 5\n0.2 0.2 0\n0.8 0.21 0\n0.79 0.8 0\n0.18 0.77 0\n"
                                             "0.2 0.2 0\npolyline 2\n0.5 0.05 0\n0.52 0.95 0\n",
                                             "loops.txt");
    options.freeze_vertices = true;
    const auto p = features::prepare_features(mesh, data, options);
    EXPECT_TRUE(mesh.validate().ok());
    EXPECT_TRUE(all_positive(mesh));
    EXPECT_EQ(euler(mesh), before);
    // degree of every tagged vertex: 2 on the loop, 1 at the line's ends, 4 at the two crossings
    std::map<VertexId, int> degree;
    p.tags.for_each([&](VertexId a, VertexId b, std::int32_t) { ++degree[a], ++degree[b]; });
    int ends = 0, crossings = 0;
    for (const auto& [v, d] : degree) {
        EXPECT_TRUE(d == 1 || d == 2 || d == 4) << d;
        ends += d == 1;
        crossings += d == 4;
    }
    EXPECT_EQ(ends, 2);
    EXPECT_EQ(crossings, 2);
    auto kinds = classify_all(mesh, &p.tags);
    features::apply_corners(p, kinds);
    for (const auto& [v, d] : degree)
        if (d != 2) EXPECT_EQ(kinds[v.index()], VertexKind::Corner);
    // frozen: every user point is a corner at its coordinates
    for (const auto& pl : options.curves.polylines)
        for (const Vec3& x : pl.points) {
            const VertexId v = vertex_at(mesh, x);
            ASSERT_TRUE(v.valid());
            EXPECT_EQ(kinds[v.index()], VertexKind::Corner);
        }
}

TEST(FreePolylines, PointsOffTheSurfaceNameFileLineAndDistance) {
    const MeshData data = cube_grid(4);
    auto message = [&](const std::string& text) {
        TetMesh mesh = with_layer(data);
        FeatureOptions options;
        options.curves = parse_feature_polylines(text, "free.txt");
        try {
            features::prepare_features(mesh, data, options);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    // in the volume (0.4 from the bottom face, not a vertex)
    const std::string inside = message("polyline 2\n0.1 0.1 0\n0.5 0.45 0.4\n");
    EXPECT_NE(inside.find("free.txt:3"), std::string::npos) << inside;
    EXPECT_NE(inside.find("not on an interface"), std::string::npos) << inside;
    EXPECT_NE(inside.find(" 0.4 from"), std::string::npos) << inside;
    // far outside
    const std::string far = message("# x\npolyline 2\n3 3 3\n0.1 0.1 0\n");
    EXPECT_NE(far.find("free.txt:3"), std::string::npos) << far;
    // a corner off the surface
    const std::string corner = message("corner 0.5 0.5 0.7\n");
    EXPECT_NE(corner.find("free.txt:1: corner"), std::string::npos) << corner;
    // slightly off the facet (a curve drawn on the smooth surface): accepted
    EXPECT_EQ(message("polyline 2\n0.1 0.1 -0.002\n0.6 0.3 0.001\n"), "no error");
}

// ---- Table 2 -----------------------------------------------------------------

namespace {
/// cube_grid(4) with two tagged polylines: the middle line y = z = 1/2 and the
/// parallel line y = 3/4, z = 1/2.
struct TaggedFixture {
    MeshData data = cube_grid(4);
    TetMesh mesh;
    EdgeTags tags;
    std::vector<VertexKind> kinds;
    ops::OpContext ctx;
    VertexId a(int i, int j = 2, int k = 2) const { return VertexId(static_cast<std::uint32_t>(i + 5 * (j + 5 * k))); }
    TaggedFixture()
        : mesh(TetMesh::from_mesh_data(data)),
          ctx{.mesh = mesh, .kinds = kinds, .target = [](const Vec3&) { return 1.0; }} {
        std::vector<std::array<VertexId, 2>> edges;
        std::vector<Label> refs;
        for (int i = 0; i < 4; ++i) {
            edges.push_back({a(i), a(i + 1)});
            refs.push_back(1);
            edges.push_back({a(i, 3), a(i + 1, 3)});
            refs.push_back(2);
        }
        features::tag_polylines(edges, refs, {}, tags);
        kinds = classify_all(mesh, &tags);
        ctx.tags = &tags;
    }
    ops::CollapseKind kind_of(VertexId x, VertexId y) {
        VertexStar sx, sy;
        build_star(mesh, x, sx, &tags);
        build_star(mesh, y, sy, &tags);
        return ops::collapse_kind(mesh, sx, kinds[x.index()], sy, kinds[y.index()]);
    }
};
}  // namespace

TEST(Table2, SimilarityAlongATaggedEdgeIsAllowed) {
    TaggedFixture f;
    ASSERT_EQ(f.kinds[f.a(1).index()], VertexKind::Feature);
    ASSERT_EQ(f.kinds[f.a(2).index()], VertexKind::Feature);
    EXPECT_EQ(f.kind_of(f.a(1), f.a(2)), ops::CollapseKind::Midpoint);  // #f 2, 2, feature edge: both move
    // inclusion: feature onto the polyline's end corner
    ASSERT_EQ(f.kinds[f.a(0).index()], VertexKind::Corner);
    EXPECT_EQ(f.kind_of(f.a(1), f.a(0)), ops::CollapseKind::OntoB);
    // inclusion: a vertex off the features onto a feature vertex (#f 0, >= 1, not a feature edge)
    ASSERT_EQ(f.kinds[f.a(2, 2, 1).index()], VertexKind::Volume);
    EXPECT_EQ(f.kind_of(f.a(2, 2, 1), f.a(2)), ops::CollapseKind::OntoB);
    // the collapse itself keeps the polyline tagged and connected
    VertexId survivor;
    f.ctx.target = [](const Vec3&) { return 2.0; };
    ASSERT_EQ(ops::collapse_edge(f.ctx, f.a(1), f.a(2), {}, &survivor), ops::CollapseFailure::None);
    EXPECT_NE(f.tags.get(survivor, f.a(0)), 0);
    EXPECT_NE(f.tags.get(survivor, f.a(3)), 0);
    EXPECT_EQ(f.tags.size(), 7u);
    EXPECT_TRUE(f.mesh.validate().ok());
}

TEST(Table2, FeatureVerticesOfDifferentPolylinesAreNotMerged) {
    TaggedFixture f;
    ASSERT_EQ(f.kinds[f.a(2, 3).index()], VertexKind::Feature);
    ASSERT_TRUE(f.mesh.find_edge(f.a(2), f.a(2, 3)).valid());
    EXPECT_EQ(f.kind_of(f.a(2), f.a(2, 3)), ops::CollapseKind::Impossible);  // #f > 0, > 0, not a feature edge
    EXPECT_EQ(ops::collapse_edge(f.ctx, f.a(2), f.a(2, 3)), ops::CollapseFailure::Exclusion);
    // two corners never merge (#f 1, 1)
    EXPECT_EQ(f.kind_of(f.a(0), f.a(0, 3)), ops::CollapseKind::Impossible);
}

TEST(Table2, SplitKeepsTagsAndSmoothingStaysOnThePolyline) {
    TaggedFixture f;
    VertexId m;
    ASSERT_EQ(ops::split_edge(f.ctx, f.a(1), f.a(2), f.mesh.find_edge(f.a(1), f.a(2)), {}, &m), ops::SplitFailure::None);
    EXPECT_EQ(f.kinds[m.index()], VertexKind::Feature);
    EXPECT_EQ(f.tags.get(f.a(1), f.a(2)), 0);
    EXPECT_NE(f.tags.get(f.a(1), m), 0);
    EXPECT_EQ(f.tags.get(f.a(1), m), f.tags.get(m, f.a(2)));
    // moved off-centre along the line, smoothing brings it back along the line only
    f.mesh.set_position(m, f.mesh.position(m) + Vec3(0.05, 0, 0));
    VertexStar scratch;
    ops::smooth_vertex(f.ctx, m, scratch);
    EXPECT_DOUBLE_EQ(f.mesh.position(m).y(), 0.5);
    EXPECT_DOUBLE_EQ(f.mesh.position(m).z(), 0.5);
    // without the tags the same vertex is an ordinary volume vertex
    EXPECT_EQ(classify_all(f.mesh)[f.a(2).index()], VertexKind::Volume);
}

// ---- remeshing ---------------------------------------------------------------

namespace {

/// Every feature edge of `m` lies on an edge of the unit cube (and there is one).
void expect_features_on_unit_cube_edges(const MeshData& m, const std::string& what) {
    ASSERT_FALSE(m.edges.empty()) << what;
    for (const auto& e : m.edges)
        for (auto v : e) {
            const Vec3& p = m.points[v];
            int on = 0;
            for (int k = 0; k < 3; ++k) on += (std::abs(p[k]) < 1e-9 || std::abs(p[k] - 1) < 1e-9) ? 1 : 0;
            EXPECT_GE(on, 2) << what << ": " << p.transpose();
        }
}

std::size_t distinct_corners(const MeshData& m) {
    std::set<std::array<double, 3>> corners;
    for (auto v : m.corners) corners.insert({m.points[v].x(), m.points[v].y(), m.points[v].z()});
    return corners.size();
}

}  // namespace

TEST(AngleFeatures, WithoutImaginaryLayerCreasesBecomeTaggedPolylines) {
    // No imaginary layer (as for an input whose boundary self-intersects):
    // the creases are found on the facets next to the dummy tets and tagged;
    // the cube's corners, crease and face vertices get their kinds from the
    // tags. (4 edges a side: auto asks for 4 crease edges a polyline.)
    TetMesh mesh = TetMesh::from_mesh_data(cube_grid(4));
    ASSERT_EQ(features::outer_boundary(mesh).size(), 0u);
    ASSERT_GT(features::outer_boundary(mesh, features::OuterSide::Dummy).size(), 0u);
    FeatureOptions options;
    options.detection = FeatureDetection::Auto;
    const auto prepared = features::prepare_features(mesh, cube_grid(4), options);
    EXPECT_TRUE(prepared.creases_kept) << prepared.summary;
    EXPECT_EQ(prepared.input_features.polylines.size(), 12u) << prepared.summary;
    EXPECT_NE(prepared.summary.find("tagged polylines"), std::string::npos) << prepared.summary;
    EXPECT_TRUE(mesh.validate().ok());
    std::vector<VertexKind> kinds = classify_all(mesh, &prepared.tags);
    features::apply_corners(prepared, kinds);
    int corners = 0, features_ = 0, surface = 0;
    mesh.for_each_vertex([&](VertexId v) {
        if (mesh.is_dummy(v)) return;
        const Vec3 p = mesh.position(v);
        int on_faces = 0;
        for (int k = 0; k < 3; ++k) on_faces += (p[k] == 0.0 || p[k] == 1.0) ? 1 : 0;
        if (on_faces == 0) return;
        const VertexKind expected = on_faces == 3 ? VertexKind::Corner : on_faces == 2 ? VertexKind::Feature : VertexKind::Surface;
        EXPECT_EQ(kinds[v.index()], expected) << "vertex at " << p.transpose();
        corners += kinds[v.index()] == VertexKind::Corner;
        features_ += kinds[v.index()] == VertexKind::Feature;
        surface += kinds[v.index()] == VertexKind::Surface;
    });
    EXPECT_EQ(corners, 8);
    EXPECT_EQ(features_, 12 * 3);
    EXPECT_EQ(surface, 6 * 9);
}

TEST(RemeshFeatures, CubeCreasesAndCornersSurvive) {
    for (auto detection : {FeatureDetection::Angle, FeatureDetection::Vsa, FeatureDetection::Auto}) {
        RemeshOptions options;
        options.target_edge_length = 0.3;
        options.iterations = 3;
        options.cycles = 1;
        options.features.detection = detection;
        const RemeshResult r = remesh(cube_grid(6), options);
        EXPECT_EQ(r.input_features.polylines.size(), 12u);
        // output: feature edges all on cube edges, the 8 corners kept exactly
        expect_features_on_unit_cube_edges(r.mesh, "remesh");
        EXPECT_EQ(distinct_corners(r.mesh), 8u);
        for (Label l : r.mesh.tet_labels) EXPECT_EQ(l, 1);
    }
}

TEST(RemeshFeatures, UserPolylineSurvivesRefinementAndFreezeKeepsItsVertices) {
    const MeshData data = cube_grid(4);
    for (bool freeze : {false, true}) {
        RemeshOptions options;
        options.target_edge_length = 0.12;  // refinement
        options.iterations = 2;
        options.cycles = 1;
        options.features.curves = middle_line_set(data);
        options.features.freeze_vertices = freeze;
        const RemeshResult r = remesh(data, options);
        ASSERT_FALSE(r.mesh.edges.empty());
        double length = 0;
        std::set<Label> refs;
        for (std::size_t k = 0; k < r.mesh.edges.size(); ++k) {
            const Vec3 &p = r.mesh.points[r.mesh.edges[k][0]], &q = r.mesh.points[r.mesh.edges[k][1]];
            if (std::abs(p.y() - 0.5) > 1e-12 || std::abs(p.z() - 0.5) > 1e-12) continue;
            if (std::abs(q.y() - 0.5) > 1e-12 || std::abs(q.z() - 0.5) > 1e-12) continue;
            length += (p - q).norm();
            refs.insert(r.mesh.edge_labels[k]);
        }
        EXPECT_NEAR(length, 1.0, 1e-9) << "freeze " << freeze;  // one unbroken polyline along the line
        EXPECT_EQ(refs.size(), 1u);
        if (freeze)
            for (auto v : middle_line()) {
                bool found = false;
                for (const Vec3& p : r.mesh.points) found = found || p == data.points[v];
                EXPECT_TRUE(found) << data.points[v].transpose();
            }
    }
}

// --size-rel is relative to the input's mean boundary edge length: the
// vertices the free curve inserts into the surface do not shorten it (they
// did: a finer mesh with curves than without).
TEST(RemeshFeatures, RelativeSizeIsTheInputsWithFreeCurves) {
    const MeshData data = cube_grid(4);
    RemeshOptions options;
    options.relative_size = 1.5;
    options.iterations = 1;
    options.cycles = 0;
    const double plain = remesh(data, options).summary.target_edge_length;
    options.features.curves = parse_feature_polylines(kFreeCurve, "free.txt");
    const RemeshResult r = remesh(data, options);
    EXPECT_NE(r.summary.features.find("inserted"), std::string::npos) << r.summary.features;
    EXPECT_GT(plain, 0);
    EXPECT_DOUBLE_EQ(r.summary.target_edge_length, plain);
}

// Frozen points closer than the target: the target is graded down to their
// spacing around them (a tet on an edge between two of them is no sliver),
// and is the uniform one far from them.
TEST(RemeshFeatures, TargetIsGradedTowardsCornersCloserThanIt) {
    const MeshData data = cube_grid(4);
    FeatureSet set;
    FeaturePolyline pl;
    for (int k = 0; k <= 4; ++k) pl.points.emplace_back(0.4 + 0.05 * k, 0.5, 0.0);  // on the bottom face, 0.05 apart
    set.polylines.push_back(pl);
    RemeshOptions options;
    options.target_edge_length = 0.3;
    options.iterations = 1;
    options.cycles = 0;
    options.features.detection = FeatureDetection::None;  // the cube's own creases would be frozen too
    options.features.curves = set;
    options.features.freeze_vertices = true;
    const RemeshResult r = remesh(data, options);
    const SizingFunction& target = r.summary.sizing;
    ASSERT_TRUE(target);
    for (const Vec3& p : pl.points) EXPECT_NEAR(target(p), 0.05, 1e-12) << p.transpose();
    EXPECT_NEAR(target(Vec3(0.5, 0.5, 0.1)), 0.05 + 0.5 * 0.1, 1e-12);  // graded: half the distance
    EXPECT_DOUBLE_EQ(target(Vec3(1, 1, 1)), 0.3);
    for (const Vec3& p : r.mesh.points) EXPECT_LE(target(p), 0.3);
    // the frozen points are kept
    for (const Vec3& p : pl.points)
        EXPECT_TRUE(std::any_of(r.mesh.points.begin(), r.mesh.points.end(), [&](const Vec3& q) { return q == p; }));
}

// ---- command line --------------------------------------------------------------

namespace {
// Runs the CLI, its stdout and stderr to a log of this test process's own
// (ctest runs the tests of this file side by side).
int run_cli(const std::string& args, std::string* output) {
    const auto log = std::filesystem::temp_directory_path() /
                     ("mavr_test_features_cli." + std::to_string(::getpid()) + ".log");
    const int status = std::system((std::string(MAVR_BINARY) + " " + args + " > " + log.string() + " 2>&1").c_str());
    std::ifstream in(log);
    output->assign(std::istreambuf_iterator<char>(in), {});
    std::filesystem::remove(log);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// A temporary folder holding cube.mesh (cube_grid(n)), removed at the end.
struct CubeFolder {
    std::filesystem::path dir;
    std::string cube;
    CubeFolder(const std::string& name, int n)
        : dir(std::filesystem::temp_directory_path() / name), cube((dir / "cube.mesh").string()) {
        std::filesystem::create_directories(dir);
        write_mesh(cube, cube_grid(n));
    }
    ~CubeFolder() { std::filesystem::remove_all(dir); }
};
}  // namespace

TEST(FeaturesCli, MalformedFeatureFileAndRoundTrip) {
    const CubeFolder folder("mavr_test_features_cli", 4);
    const auto& dir = folder.dir;
    const std::string& cube = folder.cube;
    std::ofstream(dir / "bad.txt") << "polyline 2\n0 0 0\n1 0 zero\n";
    std::string out;
    EXPECT_EQ(run_cli("remesh " + cube + " -o " + (dir / "o.mesh").string() + " --size 0.3 --feature-curves " +
                          (dir / "bad.txt").string(), &out),
              1);
    EXPECT_NE(out.find("mavr: error: " + (dir / "bad.txt").string() + ":3"), std::string::npos) << out;
    EXPECT_FALSE(std::filesystem::exists(dir / "o.mesh"));
    // detected creases written, then fed back as user curves
    const std::string creases = (dir / "creases.txt").string();
    ASSERT_EQ(run_cli("remesh " + cube + " -o " + (dir / "a.mesh").string() +
                          " --size 0.3 --iterations 2 --cycles 1 -q --features angle --write-features " + creases,
                      &out),
              0)
        << out;
    const FeatureSet written = read_feature_file(creases);
    EXPECT_EQ(written.polylines.size(), 12u);
    ASSERT_EQ(run_cli("remesh " + cube + " -o " + (dir / "b.vtu").string() +
                          " --size 0.3 --iterations 2 --cycles 1 -q --feature-curves " + creases,
                      &out),
              0)
        << out;
    const MeshData b = read_mesh(dir / "b.vtu");
    EXPECT_FALSE(b.edges.empty());  // VTK line cells
    EXPECT_GE(b.corners.size(), 8u);
}

// A session keeps the creases auto found on the input at every step (later
// steps get them as curves: a previous output has no imaginary region).
TEST(FeaturesCli, SessionKeepsTheInputsCreasesAtEveryStep) {
    const CubeFolder folder("mavr_test_features_session", 6);
    const auto& dir = folder.dir;
    const std::string& cube = folder.cube;
    std::string out;
    ASSERT_EQ(run_cli("remesh " + cube + " -o " + (dir / "s.mesh").string() + " --size 0.4,0.2 --iterations 2 --cycles 1",
                      &out),
              0)
        << out;
    EXPECT_NE(out.find("creases by auto, angle 40: 6 regions, 12 feature polylines"), std::string::npos) << out;
    EXPECT_NE(out.find("feature curves: 12 polylines"), std::string::npos) << out;
    for (const char* step : {"s.step1.mesh", "s.step2.mesh"}) {
        const MeshData m = read_mesh(dir / step);
        expect_features_on_unit_cube_edges(m, step);
        EXPECT_GE(distinct_corners(m), 8u) << step;
    }
}

// A single run from a previous output with --reference finds the creases on
// the reference (a previous output has no imaginary region to find them in)
// and keeps them; where the previous output lost them (remeshed without
// features: its corners are rounded off) the run goes on without them.
TEST(FeaturesCli, ReferenceRunKeepsTheReferencesCreases) {
    const CubeFolder folder("mavr_test_features_reference", 6);
    const auto& dir = folder.dir;
    const std::string& cube = folder.cube;
    const std::string common = " --iterations 2 --cycles 1";
    std::string out;
    for (const bool coarse_features : {true, false}) {
        const std::string coarse = (dir / "coarse.mesh").string(), fine = (dir / "fine.mesh").string();
        ASSERT_EQ(run_cli("remesh " + cube + " -o " + coarse + " --size 0.4" + common +
                              (coarse_features ? "" : " --features none"),
                          &out),
                  0)
            << out;
        ASSERT_EQ(run_cli("remesh " + coarse + " -o " + fine + " --reference " + cube + " --size 0.2" + common, &out), 0)
            << out;
        EXPECT_NE(out.find("reference: creases by auto, angle 40: 6 regions, 12 feature polylines"), std::string::npos)
            << out;
        const MeshData m = read_mesh(fine);
        if (coarse_features) {
            expect_features_on_unit_cube_edges(m, "fine.mesh");
            EXPECT_GE(distinct_corners(m), 8u);
        } else {
            EXPECT_NE(out.find("the reference's creases cannot be embedded in this mesh"), std::string::npos) << out;
            EXPECT_TRUE(m.edges.empty());
        }
        EXPECT_TRUE(TetMesh::from_mesh_data(m).validate().ok());
    }
}

// The default, --features auto, keeps no crease of a faceted low-poly surface
// (open creases, sharp turns): the output is the one without features.
TEST(FeaturesCli, AutoKeepsNoCreaseOfAFacetedSurface) {
    const std::filesystem::path octopus = std::filesystem::path(MAVR_SHARED_DIR) / "data/meshes/octopus-low.mesh";
    if (!std::filesystem::exists(octopus)) GTEST_SKIP() << "no " << octopus;
    const auto dir = std::filesystem::temp_directory_path() / "mavr_test_features_auto";
    std::filesystem::create_directories(dir);
    const std::string common = " --size-rel 2 --iterations 1 --cycles 0";
    std::string out;
    ASSERT_EQ(run_cli("remesh " + octopus.string() + " -o " + (dir / "auto.mesh").string() + common, &out), 0) << out;
    EXPECT_NE(out.find("creases by auto, angle 40: none kept"), std::string::npos) << out;
    ASSERT_EQ(run_cli("remesh " + octopus.string() + " -o " + (dir / "none.mesh").string() + common + " -q --features none",
                      &out),
              0)
        << out;
    auto bytes = [](const std::filesystem::path& p) {
        std::ifstream f(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(f), {});
    };
    EXPECT_EQ(bytes(dir / "auto.mesh"), bytes(dir / "none.mesh"));
    std::filesystem::remove_all(dir);
}

// A free curve on the sphere: 3/4 of the circle of latitude z = 0.15, at none
// of the input's vertices, drawn on the sphere the input's boundary vertices
// lie on (radius 0.5) or on the input's facets, must come out of coarsening
// and refinement as one chain of feature edges with corner ends, near the
// curve, the topology kept; frozen, every point of the curve is kept exactly.
TEST(FeaturesCli, FreeCurveOnTheSphereSurvivesAsOneChain) {
    const std::filesystem::path sphere = std::filesystem::path(MAVR_SHARED_DIR) / "data/meshes/cgal_sphere.mesh";
    if (!std::filesystem::exists(sphere)) GTEST_SKIP() << "no " << sphere;
    const auto dir = std::filesystem::temp_directory_path() / "mavr_test_features_sphere";
    std::filesystem::create_directories(dir);
    const MeshData input = read_mesh(sphere);
    const double z = 0.15, r = std::sqrt(0.25 - z * z), start = 0.3, sweep = 1.5 * std::numbers::pi;
    // on the smooth sphere (up to 1e-2 outside the input's facets)
    std::vector<Vec3> smooth;
    for (int k = 0; k <= 48; ++k) {
        const double a = start + sweep * k / 48;
        smooth.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
    // on the input's facets: the middle of each boundary triangle's cut by the plane z = 0.15
    std::vector<std::pair<double, Vec3>> cut;
    for (const auto& t : input.triangles) {
        std::vector<Vec3> ends;
        for (int k = 0; k < 3; ++k) {
            const Vec3 &p = input.points[t[k]], &q = input.points[t[(k + 1) % 3]];
            if ((p.z() - z) * (q.z() - z) < 0) ends.push_back(p + (z - p.z()) / (q.z() - p.z()) * (q - p));
        }
        if (ends.size() != 2) continue;
        const Vec3 m = 0.5 * (ends[0] + ends[1]);
        double a = std::atan2(m.y(), m.x());
        while (a < start) a += 2 * std::numbers::pi;
        if (a <= start + sweep) cut.push_back({a, m});
    }
    std::sort(cut.begin(), cut.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<Vec3> on_facets;
    for (const auto& [a, m] : cut) on_facets.push_back(m);
    ASSERT_GT(on_facets.size(), 10u);
    for (const auto* curve : {&smooth, &on_facets}) {
        std::ofstream f(dir / (curve == &smooth ? "latitude.txt" : "facets.txt"));
        f << "polyline " << curve->size() << "\n";
        f.precision(17);
        for (const Vec3& p : *curve) f << p.x() << " " << p.y() << " " << p.z() << "\n";
        for (const Vec3& p : *curve)
            for (const Vec3& q : input.points) ASSERT_GT((p - q).norm(), 1e-3);  // free points
    }
    const std::vector<Vec3>* current = &smooth;
    auto distance_to_curve = [&](const Vec3& x) {
        const std::vector<Vec3>& curve = *current;
        double best = std::numeric_limits<double>::max();
        for (std::size_t k = 0; k + 1 < curve.size(); ++k) {
            const Vec3 d = curve[k + 1] - curve[k];
            const double s = std::clamp((x - curve[k]).dot(d) / d.squaredNorm(), 0.0, 1.0);
            best = std::min(best, (curve[k] + s * d - x).norm());
        }
        return best;
    };
    const bool referee = std::filesystem::exists(std::filesystem::path(MAVR_SHARED_DIR) / "tools/meshcheck") &&
                         std::system("/usr/bin/python3 -c 'import numpy, scipy' > /dev/null 2>&1") == 0;
    struct Run { const char* size; bool freeze; bool on_facets; };
    for (const Run run : {Run{"2", false, false}, Run{"0.5", false, false}, Run{"2", true, true}, Run{"0.5", true, true}}) {
        const std::string name = std::string("size ") + run.size + (run.freeze ? " frozen" : "") +
                                 (run.on_facets ? " (points on the facets)" : " (points on the sphere)");
        current = run.on_facets ? &on_facets : &smooth;
        const std::vector<Vec3>& curve = *current;
        const auto out = dir / "out.mesh";
        std::string log;
        ASSERT_EQ(run_cli("remesh " + sphere.string() + " -o " + out.string() + " --size-rel " + run.size +
                              " -q --feature-curves " + (dir / (run.on_facets ? "facets.txt" : "latitude.txt")).string() +
                              " --write-features " +
                              (dir / "written.txt").string() + (run.freeze ? " --freeze-feature-vertices" : ""),
                          &log),
                  0)
            << log;
        EXPECT_FALSE(read_feature_file(dir / "written.txt").polylines.empty()) << name;
        const MeshData m = read_mesh(out);
        ASSERT_FALSE(m.edges.empty()) << name;
        // one simple open chain: two ends of degree 1, every other vertex 2, connected
        std::map<std::uint32_t, std::vector<std::uint32_t>> adj;
        for (const auto& e : m.edges) {
            adj[e[0]].push_back(e[1]);
            adj[e[1]].push_back(e[0]);
        }
        std::vector<std::uint32_t> ends;
        for (const auto& [v, n] : adj) {
            EXPECT_LE(n.size(), 2u) << name;
            if (n.size() == 1) ends.push_back(v);
        }
        ASSERT_EQ(ends.size(), 2u) << name;
        std::set<std::uint32_t> seen{ends[0]};
        for (std::uint32_t prev = ends[0], cur = adj[ends[0]][0];;) {
            seen.insert(cur);
            if (adj[cur].size() == 1) break;
            const std::uint32_t next = adj[cur][0] == prev ? adj[cur][1] : adj[cur][0];
            prev = cur;
            cur = next;
        }
        EXPECT_EQ(seen.size(), adj.size()) << name << ": the feature edges are not one chain";
        // the ends are corners at the curve's end points
        const std::set<std::uint32_t> corners(m.corners.begin(), m.corners.end());
        std::vector<Vec3> end_points;
        for (auto v : ends) {
            EXPECT_TRUE(corners.count(v)) << name;
            end_points.push_back(m.points[v]);
        }
        const double d0 = std::min((end_points[0] - curve.front()).norm(), (end_points[1] - curve.front()).norm());
        const double d1 = std::min((end_points[0] - curve.back()).norm(), (end_points[1] - curve.back()).norm());
        EXPECT_LT(d0, 1e-9) << name;
        EXPECT_LT(d1, 1e-9) << name;
        // every chain vertex near the user's curve: within the distance
        // between the sphere and the input's facets (1.05e-2) on the sphere,
        // within 2.5e-3 (a twentieth of the finest target) on the facets
        double worst = 0;
        for (const auto& [v, n] : adj) worst = std::max(worst, distance_to_curve(m.points[v]));
        EXPECT_LT(worst, run.on_facets ? 2.5e-3 : 1.5e-2) << name;
        // quality: the Remesher's bound next to the curve too (measured
        // 25.1-30.0 degrees in these four runs, 22.4-31.3 on three other
        // curves; 6.9 and 17.2 frozen on the facets before the imaginary
        // layer had Steiner points and the target was graded towards frozen
        // points closer than it), with a margin for the last digits
        double worst_angle = 180;
        for (const auto& t : m.tets)
            worst_angle = std::min(worst_angle, min_dihedral_degrees(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]));
        EXPECT_GT(worst_angle, 20.0) << name;
        if (run.freeze)  // every point of the curve is an output vertex, at its coordinates
            for (const Vec3& p : curve) {
                double best = std::numeric_limits<double>::max();
                for (const Vec3& q : m.points) best = std::min(best, (p - q).norm());
                EXPECT_LT(best, 1e-12) << name << ": " << p.transpose();
            }
        if (referee) {
            const int status = std::system(("/usr/bin/python3 " + std::string(MAVR_SHARED_DIR) + "/tools/meshcheck compare " +
                                            sphere.string() + " " + out.string() + " --json > " +
                                            (dir / "verdict.json").string() + " 2>&1")
                                               .c_str());
            std::ifstream in(dir / "verdict.json");
            const std::string verdict((std::istreambuf_iterator<char>(in)), {});
            EXPECT_EQ(status, 0) << verdict;
            EXPECT_NE(verdict.find("\"topology_preserved\": true"), std::string::npos) << name << ": " << verdict;
        }
    }
    std::filesystem::remove_all(dir);
}

// ---- sharp turns of the curve model (geometry/feature_curves.cpp) ----------

TEST(FeatureCurves, SharpTurnsAreTipsOfTheVertexNearestToThem) {
    const std::vector<Label> square{1, 2, 3}, polygon{1, 2, 4};
    FeatureCurves curves;
    // A closed square: four 90-degree turns.
    const std::array<Vec3, 4> corners{Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(4, 4, 0), Vec3(0, 4, 0)};
    for (int k = 0; k < 4; ++k) curves.add_segment(square, corners[k], corners[(k + 1) % 4]);
    // A closed regular 12-gon (30-degree turns: none is a tip), elsewhere.
    for (int k = 0; k < 12; ++k) {
        auto at = [](int i) { return Vec3(10 + 3 * std::cos(i * std::numbers::pi / 6), 3 * std::sin(i * std::numbers::pi / 6), 0); };
        curves.add_segment(polygon, at(k), at(k + 1));
    }
    curves.finalize();
    EXPECT_EQ(curves.num_tips(), 4u);
    // A vertex on the bottom side near (4, 0, 0) between neighbours at
    // (2, 0, 0) and (4, 2, 0): the tip is nearer to it than to them.
    const auto tip = curves.tip_between(square, Vec3(3.6, 0, 0), Vec3(2, 0, 0), Vec3(4, 2, 0), 2.0);
    ASSERT_TRUE(tip);
    EXPECT_EQ(*tip, Vec3(4, 0, 0));
    // Its neighbour nearer to the tip: not this vertex's.
    EXPECT_FALSE(curves.tip_between(square, Vec3(3.0, 0, 0), Vec3(2, 0, 0), Vec3(3.9, 0.2, 0), 2.0));
    // Out of reach, or another junction's.
    EXPECT_FALSE(curves.tip_between(square, Vec3(3.6, 0, 0), Vec3(2, 0, 0), Vec3(4, 2, 0), 0.3));
    EXPECT_FALSE(curves.tip_between({1, 2, 5}, Vec3(3.6, 0, 0), Vec3(2, 0, 0), Vec3(4, 2, 0), 2.0));
    // The 12-gon has no tip.
    EXPECT_FALSE(curves.tip_between(polygon, Vec3(13, 0, 0), Vec3(12.6, 1.5, 0), Vec3(12.6, -1.5, 0), 2.0));
    // Two tips in reach: the one farther from the chord of the neighbours.
    FeatureCurves zigzag;
    const std::vector<Label> z{1, 2, 3};
    const std::array<Vec3, 5> p{Vec3(0, 0, 0), Vec3(1, 0.5, 0), Vec3(2, 0, 0), Vec3(3, 1.5, 0), Vec3(4, 0, 0)};
    for (int k = 0; k + 1 < 5; ++k) zigzag.add_segment(z, p[k], p[k + 1]);
    zigzag.finalize();
    EXPECT_EQ(zigzag.num_tips(), 2u);  // (2, 0) turns by 83 degrees, (3, 1.5) by 113; (1, 0.5) by 53 only
    const auto far = zigzag.tip_between(z, Vec3(2, 0.2, 0), Vec3(-1, 0, 0), Vec3(5, 0, 0), 3.0);
    ASSERT_TRUE(far);
    EXPECT_EQ(*far, Vec3(3, 1.5, 0));
}

TEST(FeatureCurves, TipQueriesAgreeWithABruteForceSearch) {
    // A random 3D zigzag of 400 points: many turns sharper than the tip
    // angle, so that the grid search (not the scan of all tips) answers
    // queries with a small reach. Each answer must be the tip a brute-force
    // search over the polyline's vertices finds.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const std::vector<Label> key{1, 2, 3};
    std::vector<Vec3> p{Vec3::Zero()};
    for (int k = 1; k < 400; ++k) p.push_back(p.back() + Vec3(1.0 + 0.5 * u(rng), u(rng), u(rng)));
    FeatureCurves curves;
    for (std::size_t k = 0; k + 1 < p.size(); ++k) curves.add_segment(key, p[k], p[k + 1]);
    curves.finalize();
    const double cos_limit = std::cos(FeatureCurves::kTipTurnDegrees * std::numbers::pi / 180.0);
    std::vector<Vec3> tips;
    for (std::size_t k = 1; k + 1 < p.size(); ++k) {
        const Vec3 d0 = (p[k] - p[k - 1]).normalized(), d1 = (p[k + 1] - p[k]).normalized();
        if (d0.dot(d1) < cos_limit) tips.push_back(p[k]);
    }
    ASSERT_EQ(curves.num_tips(), tips.size());
    ASSERT_GT(tips.size(), 50u);
    int answered = 0;
    for (int q = 0; q < 300; ++q) {
        const std::size_t k = 1 + rng() % (p.size() - 2);
        const Vec3 x = p[k] + 0.3 * Vec3(u(rng), u(rng), u(rng));
        const Vec3 a = p[k - 1], b = p[k + 1];
        const double reach = 0.3 + 1.5 * (u(rng) + 1.0);
        const Vec3* expected = nullptr;
        double best = -1;
        for (const Vec3& t : tips) {
            const double d = (t - x).squaredNorm();
            if (d > reach * reach || (t - a).squaredNorm() <= d || (t - b).squaredNorm() <= d) continue;
            const double off = (t - closest_on_segment(t, a, b)).squaredNorm();
            if (off > best) {
                best = off;
                expected = &t;
            }
        }
        const std::optional<Vec3> got = curves.tip_between(key, x, a, b, reach);
        ASSERT_EQ(got.has_value(), expected != nullptr) << "query " << q;
        if (got) {
            EXPECT_EQ(*got, *expected) << "query " << q;
            ++answered;
        }
    }
    EXPECT_GT(answered, 30);
}
