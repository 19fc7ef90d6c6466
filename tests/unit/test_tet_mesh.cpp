// Unit tests of the mesh core: construction, closure by the dummy vertex,
// every topological query, validation and compaction, on hand-made
// configurations.
#include <mavr/predicates.hpp>
#include <mavr/quality.hpp>
#include <mavr/tet_mesh.hpp>

#include "support/configurations.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

using namespace mavr;
using namespace mavr::test;

namespace {

std::size_t count_label(const TetMesh& m, auto pred) {
    std::size_t n = 0;
    m.for_each_tet([&](TetId t) { n += pred(m.label(t)) ? 1 : 0; });
    return n;
}

std::size_t count_edges(const TetMesh& m) {
    std::size_t n = 0;
    m.for_each_edge([&](TetId, VertexId, VertexId) { ++n; });
    return n;
}

std::size_t count_faces(const TetMesh& m) {
    std::size_t n = 0;
    m.for_each_face([&](TetId, int) { ++n; });
    return n;
}

// Euler characteristic of the closed complex (a triangulated 3-sphere): 0.
long long euler(const TetMesh& m) {
    return static_cast<long long>(m.num_vertices()) - static_cast<long long>(count_edges(m)) +
           static_cast<long long>(count_faces(m)) - static_cast<long long>(m.num_tets());
}

}  // namespace

TEST(TetMesh, SingleTetIsClosedByFourDummyTets) {
    const TetMesh m = TetMesh::from_mesh_data(single_tet());
    EXPECT_TRUE(m.validate().ok()) << m.validate().summary();
    EXPECT_EQ(m.num_tets(), 5u);
    EXPECT_EQ(count_label(m, [](Label l) { return l < 0; }), 4u);
    EXPECT_EQ(m.num_vertices(), 5u);  // 4 + dummy
    EXPECT_EQ(count_edges(m), 10u);   // 6 + 4 to the dummy
    EXPECT_EQ(count_faces(m), 10u);   // 4 + 6 dummy faces
    EXPECT_EQ(euler(m), 0);
    std::vector<Label> s;
    m.vertex_labels(VertexId(0u), s);
    EXPECT_EQ(s, (std::vector<Label>{kDummyLabel, 1}));
}

TEST(TetMesh, InvertedInputTetIsReoriented) {
    MeshData d = single_tet();
    std::swap(d.tets[0][0], d.tets[0][1]);
    const TetMesh m = TetMesh::from_mesh_data(d);
    EXPECT_TRUE(m.validate().ok()) << m.validate().summary();
    const auto p = m.corners(TetId(0u));
    EXPECT_GT(orient3d(p[0], p[1], p[2], p[3]), 0);
}

TEST(TetMesh, FlatTetIsReportedUnlessAllowed) {
    MeshData d = single_tet();
    d.points[3] = Vec3(0.3, 0.3, 0.0);
    const TetMesh m = TetMesh::from_mesh_data(d);
    const auto strict = m.validate();
    EXPECT_FALSE(strict.ok());
    EXPECT_EQ(strict.flat_tets, 1u);
    EXPECT_TRUE(m.validate({.allow_flat = true}).ok());
}

class EdgeFan : public ::testing::TestWithParam<int> {};

TEST_P(EdgeFan, ShellIsCyclicAndPositivelyOriented) {
    const int n = GetParam();
    const TetMesh m = TetMesh::from_mesh_data(edge_fan(n));
    ASSERT_TRUE(m.validate().ok()) << m.validate().summary();
    EXPECT_EQ(euler(m), 0);
    const VertexId a(0u), b(1u);
    const TetId start = m.find_edge(a, b);
    ASSERT_TRUE(start.valid());
    std::vector<TetId> shell;
    std::vector<VertexId> ring;
    m.edge_shell(a, b, start, shell, &ring);
    ASSERT_EQ(shell.size(), static_cast<std::size_t>(n));
    ASSERT_EQ(ring.size(), shell.size());
    for (int k = 0; k < n; ++k) {
        // tet k is (a, b, c_k, c_{k+1}) and positively oriented
        EXPECT_TRUE(m.contains(shell[k], ring[k]));
        EXPECT_TRUE(m.contains(shell[k], ring[(k + 1) % n]));
        EXPECT_GT(orient3d(m.position(a), m.position(b), m.position(ring[k]), m.position(ring[(k + 1) % n])), 0);
    }
    EXPECT_EQ(std::set<TetId>(shell.begin(), shell.end()).size(), shell.size());
    // starting elsewhere gives the same cycle, rotated
    std::vector<TetId> shell2;
    m.edge_shell(a, b, shell[n / 2], shell2);
    std::rotate(shell2.begin(), std::find(shell2.begin(), shell2.end(), shell[0]), shell2.end());
    EXPECT_EQ(shell2, shell);
    // a boundary edge of the fan: the shell passes through dummy tets
    const VertexId c(2u), d(3u);
    m.edge_shell(c, d, m.find_edge(c, d), shell);
    EXPECT_EQ(std::count_if(shell.begin(), shell.end(), [&](TetId t) { return m.is_dummy(t); }), 2);
    std::vector<Label> s;
    m.edge_labels(c, d, shell[0], s);
    EXPECT_EQ(s, (std::vector<Label>{kDummyLabel, 1}));
    // one-ring of the axis end: all ring vertices, b and the dummy
    std::vector<VertexId> nb;
    m.vertex_neighbors(a, nb);
    EXPECT_EQ(nb.size(), static_cast<std::size_t>(n) + 2);
    EXPECT_TRUE(std::binary_search(nb.begin(), nb.end(), m.dummy_vertex()));
    std::vector<TetId> ball;
    m.vertex_ball(a, ball);
    EXPECT_EQ(ball.size(), static_cast<std::size_t>(n) * 2);  // n material + n dummy (its n boundary facets)
    std::vector<std::array<VertexId, 3>> link;
    m.link_faces(a, link);
    EXPECT_EQ(link.size(), ball.size());
}

INSTANTIATE_TEST_SUITE_P(ThreeToSeven, EdgeFan, ::testing::Range(3, 8));

TEST(TetMesh, VertexNeighborsAreTheBallsOtherVerticesOnceInOrder) {
    // Small balls (the set that drops repeats) and a large one (the plain
    // sort: the axis end of a 60-tet fan has 120 tets with the dummy ones).
    for (const MeshData& data : {five_tet_cube(), two_material_box(), edge_fan(5), edge_fan(60)}) {
        const TetMesh m = TetMesh::from_mesh_data(data);
        std::vector<VertexId> ring;
        std::vector<TetId> ball;
        for (std::size_t i = 0; i < m.vertex_capacity(); ++i) {
            const VertexId v(static_cast<std::uint32_t>(i));
            if (!m.is_alive(v)) continue;
            m.vertex_ball(v, ball);
            std::set<VertexId> expected;
            for (TetId t : ball)
                for (VertexId w : m.vertices(t))
                    if (w != v) expected.insert(w);
            m.vertex_neighbors(v, ring);
            EXPECT_EQ(ring, std::vector<VertexId>(expected.begin(), expected.end())) << "vertex " << i;
        }
    }
}

TEST(TetMesh, FiveTetCube) {
    const TetMesh m = TetMesh::from_mesh_data(five_tet_cube());
    ASSERT_TRUE(m.validate().ok()) << m.validate().summary();
    EXPECT_EQ(count_label(m, [](Label l) { return l > 0; }), 5u);
    EXPECT_EQ(count_label(m, [](Label l) { return l < 0; }), 12u);  // 2 triangles per cube face
    EXPECT_EQ(euler(m), 0);
    // material edges: 12 cube edges + 6 face diagonals
    std::size_t material_edges = 0;
    m.for_each_edge([&](TetId, VertexId a, VertexId b) { material_edges += !m.is_dummy(a) && !m.is_dummy(b); });
    EXPECT_EQ(material_edges, 18u);
    // corner 0 touches only its corner tet (and dummies); corner 1 is in 4 tets
    std::vector<TetId> ball;
    m.vertex_ball(VertexId(1u), ball);
    EXPECT_EQ(std::count_if(ball.begin(), ball.end(), [&](TetId t) { return !m.is_dummy(t); }), 4);
}

TEST(TetMesh, TwoMaterialBoxLabelSets) {
    const TetMesh m = TetMesh::from_mesh_data(two_material_box(1, 2));
    ASSERT_TRUE(m.validate().ok()) << m.validate().summary();
    EXPECT_EQ(euler(m), 0);
    // vertex (1,0,0) = index 1 lies on the interface and the outer boundary
    std::vector<Label> s;
    m.vertex_labels(VertexId(1u), s);
    EXPECT_EQ(s, (std::vector<Label>{kDummyLabel, 1, 2}));
    // vertex (0,0,0): only material 1 and the outside
    m.vertex_labels(VertexId(0u), s);
    EXPECT_EQ(s, (std::vector<Label>{kDummyLabel, 1}));
    // edge (1,0,0)-(1,1,0) (indices 1, 4) is a feature edge: three labels
    const TetId t = m.find_edge(VertexId(1u), VertexId(4u));
    ASSERT_TRUE(t.valid());
    m.edge_labels(VertexId(1u), VertexId(4u), t, s);
    EXPECT_EQ(s, (std::vector<Label>{kDummyLabel, 1, 2}));
    // export: 10 material tets, 12 points, labels kept
    const MeshData out = m.to_mesh_data();
    EXPECT_EQ(out.tets.size(), 10u);
    EXPECT_EQ(out.points.size(), 12u);
    EXPECT_EQ(std::count(out.tet_labels.begin(), out.tet_labels.end(), 2), 5);
}

TEST(TetMesh, BackgroundTetsAreExportedOnlyWhenAsked) {
    const TetMesh m = TetMesh::from_mesh_data(two_material_box(1, 0));
    ASSERT_TRUE(m.validate().ok());
    EXPECT_EQ(m.to_mesh_data().tets.size(), 5u);
    EXPECT_EQ(m.to_mesh_data({.keep_background = true}).tets.size(), 10u);
}

TEST(TetMesh, NonConformingInputIsRejected) {
    MeshData d = single_tet();
    d.points.emplace_back(0.2, 0.2, -1.0);
    d.points.emplace_back(0.2, 0.2, -2.0);
    d.tets.push_back({0, 2, 1, 4});
    d.tets.push_back({0, 2, 1, 5});  // a third tet on face (0,1,2)
    d.tet_labels = {1, 1, 1};
    EXPECT_THROW(TetMesh::from_mesh_data(d), Error);
}

TEST(TetMesh, TwoTetsTouchingAlongAnEdgeHaveADummyPairingAroundIt) {
    // Two tets sharing only the edge (0,1): the outer boundary is non-manifold
    // there; the dummy tets must pair the four facets around the edge.
    MeshData d;
    d.points = {Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(-1, 0, 0), Vec3(-1, -1, 0)};
    d.tets = {{0, 1, 2, 3}, {0, 1, 4, 5}};
    d.tet_labels = {1, 2};
    const TetMesh m = TetMesh::from_mesh_data(d);
    EXPECT_TRUE(m.validate().ok()) << m.validate().summary();
    std::vector<TetId> shell;
    m.edge_shell(VertexId(0u), VertexId(1u), TetId(0u), shell);
    // one cycle: material, two dummies (outside gap), material, two dummies
    ASSERT_EQ(shell.size(), 6u);
    EXPECT_EQ(std::count_if(shell.begin(), shell.end(), [&](TetId t) { return !m.is_dummy(t); }), 2);
    EXPECT_FALSE(m.is_dummy(shell[3]));
}

TEST(TetMesh, EditingAndCompaction) {
    TetMesh m = TetMesh::from_mesh_data(five_tet_cube({1, 2, 2, 2, 2}));
    const std::size_t before = m.num_tets();
    // remove nothing, compact: identical counts, still valid
    m.compact();
    EXPECT_EQ(m.num_tets(), before);
    EXPECT_TRUE(m.validate().ok());
    // a free slot is reused by add_tet
    const VertexId v = m.add_vertex(Vec3(5, 5, 5));
    EXPECT_EQ(m.num_vertices(), 9u + 1u);
    m.remove_vertex(v);
    EXPECT_EQ(m.num_vertices(), 9u);
    m.compact();
    EXPECT_EQ(m.vertex_capacity(), 9u);
    EXPECT_TRUE(m.validate().ok()) << m.validate().summary();
}

TEST(TetMesh, SpatialRenumberingKeepsTheMeshAndMapsEveryVertex) {
    TetMesh m = TetMesh::from_mesh_data(two_material_box(3, 7));
    // a hole in each array: a removed vertex and tet slots reused later
    const VertexId extra = m.add_vertex(Vec3(9, 9, 9));
    m.remove_vertex(extra);
    const MeshData before = m.to_mesh_data();
    std::vector<Vec3> old_positions(m.vertex_capacity());
    for (std::size_t v = 0; v < old_positions.size(); ++v) old_positions[v] = m.position(VertexId(v));
    const VertexId old_dummy = m.dummy_vertex();
    const std::size_t tets = m.num_tets(), vertices = m.num_vertices();

    const std::vector<VertexId> map = m.renumber_spatially();
    EXPECT_TRUE(m.validate().ok()) << m.validate().summary();
    EXPECT_EQ(m.num_tets(), tets);
    EXPECT_EQ(m.num_vertices(), vertices);
    EXPECT_EQ(m.vertex_capacity(), vertices);  // the holes are gone
    ASSERT_EQ(map.size(), old_positions.size());
    EXPECT_FALSE(map[extra.index()].valid());
    EXPECT_EQ(map[old_dummy.index()], m.dummy_vertex());
    EXPECT_EQ(m.dummy_vertex().index(), vertices - 1);  // the dummy vertex last
    std::set<std::uint32_t> images;
    for (std::size_t v = 0; v < map.size(); ++v) {
        if (!map[v].valid()) continue;
        images.insert(map[v].value);
        if (VertexId(v) != old_dummy) EXPECT_EQ(m.position(map[v]), old_positions[v]);
    }
    EXPECT_EQ(images.size(), vertices);  // a bijection onto 0..n-1
    // the same labeled complex: equal signature and label volumes
    const MeshData after = m.to_mesh_data();
    EXPECT_EQ(topology_signature(after), topology_signature(before));
    auto volume = [](const MeshData& d, Label l) {
        double sum = 0;
        for (std::size_t t = 0; t < d.tets.size(); ++t)
            if (d.tet_labels[t] == l)
                sum += signed_volume(d.points[d.tets[t][0]], d.points[d.tets[t][1]], d.points[d.tets[t][2]], d.points[d.tets[t][3]]);
        return sum;
    };
    EXPECT_NEAR(volume(after, 3), volume(before, 3), 1e-12);
    EXPECT_NEAR(volume(after, 7), volume(before, 7), 1e-12);
    // vertices now in Morton order: the first vertex is the box's lowest corner
    EXPECT_EQ(m.position(VertexId(0u)), Vec3(0, 0, 0));
}

TEST(TetMesh, ValidateNamesBrokenAdjacency) {
    TetMesh m = TetMesh::from_mesh_data(five_tet_cube());
    // break one gluing: face 0 of tet 0 now points to tet 1 face 0
    m.glue(TetId(0u), 0, TetId(1u), 0);
    const auto r = m.validate();
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.summary().find("tet"), std::string::npos);
}

TEST(TetMesh, MemoryPerTetIsSmall) {
    const TetMesh m = TetMesh::from_mesh_data(five_tet_cube());
    // 36 bytes per tet + 28 per vertex plus scratch; generous bound for tiny meshes
    EXPECT_LT(m.memory_bytes(), m.tet_capacity() * 60 + m.vertex_capacity() * 40 + 256);
}

TEST(ReallocArray, GrowsCopiesMovesAndShrinksKeepingTheElements) {
    struct Pod {
        std::uint32_t a = 7;
        double b = 0.5;
    };
    ReallocArray<Pod> x;
    EXPECT_TRUE(x.empty());
    for (std::uint32_t i = 0; i < 100000; ++i) x.push_back({i, 2.0 * i});  // many reallocations
    ASSERT_EQ(x.size(), 100000u);
    EXPECT_GE(x.capacity(), x.size());
    bool same = true;
    for (std::uint32_t i = 0; i < x.size(); ++i) same = same && x[i].a == i && x[i].b == 2.0 * i;
    EXPECT_TRUE(same);
    x.resize(100003);  // new elements value-initialised (default member initialisers)
    EXPECT_EQ(x[100001].a, 7u);
    EXPECT_EQ(x[100002].b, 0.5);
    ReallocArray<Pod> copy = x;
    x[5].a = 99;
    EXPECT_EQ(copy[5].a, 5u);
    ReallocArray<Pod> moved = std::move(x);
    EXPECT_EQ(moved[5].a, 99u);
    EXPECT_EQ(x.size(), 0u);
    moved.resize(10);
    moved.shrink_to_fit();
    EXPECT_EQ(moved.capacity(), 10u);
    EXPECT_EQ(moved[9].a, 9u);
    moved.push_back(moved[9]);  // an element of the array itself, at a reallocation
    EXPECT_EQ(moved.size(), 11u);
    EXPECT_EQ(moved[10].a, 9u);
    moved.resize(10);
    copy = moved;
    EXPECT_EQ(copy.size(), 10u);
    std::size_t k = 0, same_as_moved = 0;
    for (const Pod& p : copy) same_as_moved += p.a == moved[k++].a ? 1 : 0;
    EXPECT_EQ(same_as_moved, 10u);
    EXPECT_EQ(copy[5].a, 99u);  // copied after the change
}
