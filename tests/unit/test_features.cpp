// Features (issue 5): crease detection by angle and by VSA on a cube and a
// cylinder, the imaginary-tet labelling, user polylines from every source,
// the Table 2 rules on tagged edges, malformed feature files, and remeshing
// runs that must keep creases and user curves.
#include "features/features.hpp"
#include "ops/collapse.hpp"
#include "ops/smooth.hpp"
#include "ops/split.hpp"
#include "remesh/feature_complex.hpp"
#include "remesh/imaginary_layer.hpp"

#include <mavr/features.hpp>
#include <mavr/io.hpp>
#include <mavr/remesh.hpp>
#include <mavr/tet_mesh.hpp>

#define TETLIBRARY
#include <tetgen.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <fstream>
#include <numbers>
#include <cstdlib>
#include <iterator>
#include <set>
#include <sys/wait.h>

using namespace mavr;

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

VertexId vertex_at(const TetMesh& m, const Vec3& p) {
    for (std::size_t v = 0; v < m.vertex_capacity(); ++v)
        if (m.is_alive(VertexId(v)) && !m.is_dummy(VertexId(v)) && (m.position(VertexId(v)) - p).norm() < 1e-12)
            return VertexId(v);
    return VertexId{};
}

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
    EXPECT_TRUE(features::open_creases(boundary, region, 40).empty());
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
    const auto p = features::prepare_features(mesh, data, {.use_input_features = true});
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

TEST(UserFeatures, PolylineTextAndMeditFeatureFiles) {
    const MeshData data = cube_grid(4);
    const auto dir = std::filesystem::temp_directory_path() / "mavr_test_features";
    std::filesystem::create_directories(dir);
    const FeatureSet set = middle_line_set(data);
    for (const char* name : {"line.txt", "line.mesh"}) {
        write_feature_file(dir / name, set);
        FeatureOptions options;
        options.curves = read_feature_file(dir / name);
        ASSERT_EQ(options.curves.polylines.size(), 1u) << name;
        TetMesh mesh = TetMesh::from_mesh_data(data);
        const auto p = features::prepare_features(mesh, data, options);
        EXPECT_EQ(tagged_edges(p), 4u) << name;
    }
    // a point off the mesh, named by file and line
    std::ofstream(dir / "off.txt") << "# a comment\npolyline 2\n0 0 0\n0.1 0.0 0.0\n";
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
        const auto p = features::prepare_features(mesh, back, {.use_input_features = true});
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

TEST(RemeshFeatures, CubeCreasesAndCornersSurvive) {
    for (auto detection : {FeatureDetection::Angle, FeatureDetection::Vsa}) {
        RemeshOptions options;
        options.target_edge_length = 0.3;
        options.iterations = 3;
        options.cycles = 1;
        options.features.detection = detection;
        const RemeshResult r = remesh(cube_grid(6), options);
        EXPECT_EQ(r.input_features.polylines.size(), 12u);
        // output: feature edges all on cube edges, the 8 corners kept exactly
        ASSERT_FALSE(r.mesh.edges.empty());
        for (const auto& e : r.mesh.edges)
            for (auto v : e) {
                const Vec3& p = r.mesh.points[v];
                int on = 0;
                for (int k = 0; k < 3; ++k) on += (std::abs(p[k]) < 1e-9 || std::abs(p[k] - 1) < 1e-9) ? 1 : 0;
                EXPECT_GE(on, 2) << p.transpose();
            }
        std::set<std::array<double, 3>> corners;
        for (auto v : r.mesh.corners) corners.insert({r.mesh.points[v].x(), r.mesh.points[v].y(), r.mesh.points[v].z()});
        EXPECT_EQ(corners.size(), 8u);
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

// ---- command line --------------------------------------------------------------

namespace {
int run_cli(const std::string& args, std::string* output) {
    const auto log = std::filesystem::temp_directory_path() / "mavr_test_features_cli.log";
    const int status = std::system((std::string(MAVR_BINARY) + " " + args + " > " + log.string() + " 2>&1").c_str());
    std::ifstream in(log);
    output->assign(std::istreambuf_iterator<char>(in), {});
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
}  // namespace

TEST(FeaturesCli, MalformedFeatureFileAndRoundTrip) {
    const auto dir = std::filesystem::temp_directory_path() / "mavr_test_features_cli";
    std::filesystem::create_directories(dir);
    const std::string cube = (dir / "cube.mesh").string();
    write_mesh(cube, cube_grid(4));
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
    std::filesystem::remove_all(dir);
}
