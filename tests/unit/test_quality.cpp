// Tests of src/report: element quality (dihedral angles, radius ratio), the
// topological signature and the quality report, on hand-made configurations
// with known answers and against the referee ../shared/tools/meshcheck (key by
// key: integers, histograms and the signature exactly, floats to 1e-9).
#include <mavr/io.hpp>
#include <mavr/quality.hpp>

#include <gtest/gtest.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <unistd.h>

namespace mavr {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kShared = MAVR_SHARED_DIR;
const fs::path kMeshcheck = kShared / "tools" / "meshcheck";
const fs::path kMeshes = kShared / "data" / "meshes";

// ---- test helpers ---------------------------------------------------------

/// TEST HELPER: writes exactly the given points, tets and labels as Medit
/// ASCII for meshcheck (no conventions applied, unlike a mesh writer may).
void write_medit_for_test(const fs::path& path, const MeshData& m) {
    std::ofstream out(path);
    out << "MeshVersionFormatted 2\nDimension 3\nVertices\n" << m.points.size() << '\n';
    for (const auto& p : m.points) out << fmt::format("{:.17g} {:.17g} {:.17g} 0\n", p.x(), p.y(), p.z());
    out << "Tetrahedra\n" << m.tets.size() << '\n';
    for (std::size_t t = 0; t < m.tets.size(); ++t) {
        const auto& q = m.tets[t];
        out << fmt::format("{} {} {} {} {}\n", q[0] + 1, q[1] + 1, q[2] + 1, q[3] + 1, m.tet_labels[t]);
    }
    out << "End\n";
}

bool have_meshcheck() { return fs::exists(kMeshcheck); }

/// `meshcheck stats FILE --json [--target L]`, parsed.
json meshcheck_stats(const fs::path& file, const std::string& target = "") {
    const std::string cmd = fmt::format("/usr/bin/python3 '{}' stats '{}' --json{} 2>&1", kMeshcheck.string(),
                                        file.string(), target.empty() ? "" : " --target " + target);
    std::FILE* pipe = ::popen(cmd.c_str(), "r");
    if (!pipe) throw std::runtime_error("cannot run " + cmd);
    std::string out;
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
    const int rc = ::pclose(pipe);
    if (rc != 0) throw std::runtime_error(fmt::format("{} failed ({}): {}", cmd, rc, out));
    return json::parse(out);
}

/// Checks every key of meshcheck's output (but "file") against ours: objects
/// below the top level must have the same keys; integers exact, floats 1e-9.
void expect_matches(const json& want, const json& got, const std::string& where = "") {
    if (want.is_object()) {
        ASSERT_TRUE(got.is_object()) << where << ": expected an object, got " << got.dump();
        for (const auto& [key, value] : want.items()) {
            if (where.empty() && key == "file") continue;
            if (!got.contains(key)) {
                ADD_FAILURE() << where << "/" << key << ": missing (meshcheck: " << value.dump() << ")";
                continue;
            }
            expect_matches(value, got.at(key), where + "/" + key);
        }
        if (!where.empty()) {
            for (const auto& [key, value] : got.items())
                EXPECT_TRUE(want.contains(key)) << where << "/" << key << ": extra " << value.dump();
        }
    } else if (want.is_array()) {
        ASSERT_TRUE(got.is_array()) << where;
        ASSERT_EQ(want.size(), got.size()) << where << ": " << want.dump() << " vs " << got.dump();
        for (std::size_t i = 0; i < want.size(); ++i)
            expect_matches(want[i], got[i], fmt::format("{}[{}]", where, i));
    } else if (want.is_number_float()) {
        ASSERT_TRUE(got.is_number()) << where;
        const double a = want.get<double>(), b = got.get<double>();
        EXPECT_LE(std::abs(a - b), 1e-9 * std::max(std::abs(a), std::abs(b)))
            << where << ": meshcheck " << fmt::format("{:.17g}", a) << ", mavr " << fmt::format("{:.17g}", b);
    } else if (want.is_number()) {
        ASSERT_TRUE(got.is_number_integer()) << where << ": " << got.dump();
        EXPECT_EQ(want.get<long long>(), got.get<long long>()) << where;
    } else {
        EXPECT_EQ(want, got) << where;
    }
}

/// A temporary file removed at scope exit.
struct TempFile {
    fs::path path;
    explicit TempFile(const std::string& stem)
        : path(fs::temp_directory_path() / fmt::format("mavr_test_quality_{}_{}", ::getpid(), stem)) {}
    ~TempFile() { std::error_code ec; fs::remove(path, ec); }
};

// Angle ties. An angle that is exactly 60 or 90 degrees in exact arithmetic
// (BCC lattices, Kuhn cubes) is computed within an ulp of the bin edge, and
// which side it lands on depends on the last bit of acos: glibc's acos is
// correctly rounded, the AVX-512 (Intel SVML) arccos that numpy 1.24 uses on
// this machine is not (e.g. it gives acos(0.5) one ulp below pi/3, so
// meshcheck bins such angles in [50, 60)). Such angles may therefore sit in
// either adjacent bin; everything else must agree exactly. kTie bounds the
// ambiguity far above the ulp-level disagreement and far below any real
// angle difference.
constexpr double kTie = 1e-10;  // degrees

/// Per-tet angles of the material tets, with our own dihedral_angles().
std::vector<std::array<double, 6>> material_angles(const MeshData& m) {
    const bool any = std::any_of(m.tet_labels.begin(), m.tet_labels.end(), [](Label l) { return l > 0; });
    std::vector<std::array<double, 6>> out;
    for (std::size_t t = 0; t < m.tets.size(); ++t) {
        if (any && m.tet_labels[t] <= 0) continue;
        const auto& q = m.tets[t];
        out.push_back(dihedral_angles(m.points[q[0]], m.points[q[1]], m.points[q[2]], m.points[q[3]]));
    }
    return out;
}

/// The dihedral histogram: equal bin by bin, except for angles within kTie of
/// an interior bin edge, which may have moved across that edge.
void expect_dihedral_hist_matches(const json& want, const json& got, const std::vector<std::array<double, 6>>& angles) {
    ASSERT_EQ(want.size(), 18u);
    ASSERT_EQ(got.size(), 18u);
    std::array<long long, 19> ties{};  // per edge 10 k
    for (const auto& tet : angles)
        for (const double a : tet) {
            const long k = std::lround(a / 10.0);
            if (k > 0 && k < 18 && std::abs(a - 10.0 * k) <= kTie) ++ties[k];
        }
    long long moved = 0, total = 0;  // net count moved across edge k, downwards in meshcheck
    for (int i = 0; i < 18; ++i) {
        const long long diff = want[i].get<long long>() - got[i].get<long long>();
        total += diff;
        if (i + 1 < 18) {
            moved += diff;
            EXPECT_LE(std::abs(moved), ties[i + 1])
                << "dihedral_hist_deg: meshcheck " << want.dump() << ", mavr " << got.dump() << "; across "
                << 10 * (i + 1) << " degrees " << moved << " angles differ but only " << ties[i + 1]
                << " lie within " << kTie << " degrees of it";
            if (moved != 0)
                std::printf("    %lld angle(s) within %g deg of %d deg binned on the other side by meshcheck\n",
                            std::abs(moved), kTie, 10 * (i + 1));
        }
    }
    EXPECT_EQ(total, 0) << "dihedral_hist_deg totals differ";
}

/// Threshold counts: equal, up to the tets whose extreme angle ties the threshold.
void expect_threshold_counts_match(const json& want, const json& got, const std::vector<std::array<double, 6>>& angles,
                                   bool use_min, const std::string& what) {
    ASSERT_EQ(want.size(), got.size()) << what;
    for (const auto& [key, value] : want.items()) {
        ASSERT_TRUE(got.contains(key)) << what << "/" << key;
        const double threshold = std::stod(key);
        long long ties = 0;
        for (const auto& tet : angles) {
            const double a = use_min ? *std::min_element(tet.begin(), tet.end()) : *std::max_element(tet.begin(), tet.end());
            ties += std::abs(a - threshold) <= kTie;
        }
        EXPECT_LE(std::abs(value.get<long long>() - got.at(key).get<long long>()), ties)
            << what << "/" << key << ": meshcheck " << value << ", mavr " << got.at(key);
    }
}

/// meshcheck's stats of `mesh` (a JSON object) against our report: every key
/// exactly (floats 1e-9), the angle counts up to ties at the bin edges.
void expect_report_matches(json want, const MeshData& mesh, const QualityReport& report) {
    json got = to_json(report);
    const auto angles = material_angles(mesh);
    expect_dihedral_hist_matches(want.at("dihedral_hist_deg"), got.at("dihedral_hist_deg"), angles);
    expect_threshold_counts_match(want.at("tets_min_dihedral_below"), got.at("tets_min_dihedral_below"), angles, true,
                                  "tets_min_dihedral_below");
    expect_threshold_counts_match(want.at("tets_max_dihedral_above"), got.at("tets_max_dihedral_above"), angles, false,
                                  "tets_max_dihedral_above");
    for (const char* key : {"dihedral_hist_deg", "tets_min_dihedral_below", "tets_max_dihedral_above"}) {
        want.erase(key);
        got.erase(key);
    }
    expect_matches(want, got);
}

/// Our report of `m` against meshcheck's on the same mesh written to a file.
void expect_meshcheck_agrees(const MeshData& m, const std::string& name) {
    if (!have_meshcheck()) GTEST_SKIP() << "no meshcheck at " << kMeshcheck;
    TempFile file(name + ".mesh");
    write_medit_for_test(file.path, m);
    SCOPED_TRACE(name);
    expect_report_matches(meshcheck_stats(file.path), m, quality_report(m));
}

// ---- hand-made configurations -----------------------------------------

MeshData tets_mesh(std::vector<Vec3> points, std::vector<std::array<std::uint32_t, 4>> tets,
                   std::vector<Label> labels) {
    MeshData m;
    m.points = std::move(points);
    m.tets = std::move(tets);
    m.tet_labels = std::move(labels);
    return m;
}

MeshData single_tet(Label label = 1) {
    return tets_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 2, 3}}, {label});
}

/// The 5-tet decomposition of the unit cube (corner k at (k&1, k>>1&1, k>>2&1)):
/// the central tet 1,2,4,7 and the corner tets at 0, 3, 5, 6.
MeshData five_tet_cube(Label central, Label corners) {
    MeshData m;
    for (int k = 0; k < 8; ++k) m.points.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
    m.tets = {{1, 2, 4, 7}, {0, 1, 2, 4}, {3, 2, 1, 7}, {5, 1, 4, 7}, {6, 4, 2, 7}};
    m.tet_labels = {central, corners, corners, corners, corners};
    return m;
}

/// An n x n x n grid of unit cubes, each split into the 6 Kuhn tets (all
/// positively oriented); the label of a cube comes from `label(x, y, z)`.
template <class LabelOf>
MeshData kuhn_grid(int n, LabelOf label) {
    MeshData m;
    auto id = [n](int x, int y, int z) { return static_cast<std::uint32_t>(x + (n + 1) * (y + (n + 1) * z)); };
    for (int z = 0; z <= n; ++z)
        for (int y = 0; y <= n; ++y)
            for (int x = 0; x <= n; ++x) m.points.emplace_back(x, y, z);
    const std::array<std::array<int, 3>, 6> perms{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x)
                for (const auto& p : perms) {
                    std::array<int, 3> c{x, y, z};
                    std::array<std::uint32_t, 4> q{};
                    q[0] = id(c[0], c[1], c[2]);
                    for (int s = 0; s < 3; ++s) {
                        ++c[p[s]];
                        q[s + 1] = id(c[0], c[1], c[2]);
                    }
                    // the parity of the permutation decides the orientation
                    const bool odd = (p[0] == 0 && p[1] == 2) || (p[0] == 1 && p[1] == 0) ||
                                     (p[0] == 2 && p[1] == 1);
                    if (odd) std::swap(q[2], q[3]);
                    m.tets.push_back(q);
                    m.tet_labels.push_back(label(x, y, z));
                }
    return m;
}

constexpr double kDeg = 180.0 / std::numbers::pi;

// ---- element quality --------------------------------------------------

TEST(TetQuality, RegularTet) {
    const Vec3 a(1, 1, 1), b(1, -1, -1), c(-1, 1, -1), d(-1, -1, 1);
    for (const double angle : dihedral_angles(a, b, c, d)) EXPECT_NEAR(angle, 70.52877936550931, 1e-9);
    const auto q = tet_quality(a, b, c, d);
    EXPECT_NEAR(q.radius_ratio, 1.0, 1e-12);
    EXPECT_NEAR(q.min_dihedral, std::acos(1.0 / 3.0) * kDeg, 1e-9);
    EXPECT_NEAR(q.max_dihedral, 70.5288, 1e-4);
    EXPECT_NEAR(std::abs(q.volume), 8.0 / 3.0, 1e-12);
}

TEST(TetQuality, RightCornerTet) {
    const auto angles = dihedral_angles({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
    const double slanted = std::acos(1.0 / std::sqrt(3.0)) * kDeg;  // 54.7356...
    EXPECT_NEAR(slanted, 54.7356, 1e-4);
    const std::array<double, 6> expected{90, 90, 90, slanted, slanted, slanted};  // edges 01,02,03,12,13,23
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(angles[k], expected[k], 1e-9) << "edge " << k;
    const auto q = tet_quality({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
    EXPECT_NEAR(q.volume, 1.0 / 6.0, 1e-15);
    EXPECT_NEAR(q.min_dihedral, slanted, 1e-9);
    EXPECT_NEAR(q.max_dihedral, 90.0, 1e-9);
    // r_in = 1 / (3 + sqrt 3), R = sqrt(3) / 2
    EXPECT_NEAR(q.radius_ratio, 3.0 / (3.0 + std::sqrt(3.0)) / (std::sqrt(3.0) / 2.0), 1e-12);
}

TEST(TetQuality, FlatAndDegenerateTetsGiveNoNaN) {
    // four coplanar points: the faces fold onto each other
    const auto flat = tet_quality({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0});
    EXPECT_EQ(flat.volume, 0.0);
    EXPECT_EQ(flat.radius_ratio, 0.0);
    for (const double a : dihedral_angles({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0})) {
        EXPECT_FALSE(std::isnan(a));
        EXPECT_TRUE(std::abs(a) < 1e-6 || std::abs(a - 180.0) < 1e-6) << a;
    }
    // collinear and coincident points: zero normals
    for (const auto& pts : {std::array<Vec3, 4>{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(0, 1, 0)},
                            std::array<Vec3, 4>{Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0)}}) {
        const auto q = tet_quality(pts[0], pts[1], pts[2], pts[3]);
        EXPECT_EQ(q.radius_ratio, 0.0);
        EXPECT_FALSE(std::isnan(q.min_dihedral) || std::isnan(q.max_dihedral));
        for (const double a : dihedral_angles(pts[0], pts[1], pts[2], pts[3])) {
            EXPECT_FALSE(std::isnan(a));
            EXPECT_GE(a, 0.0);
            EXPECT_LE(a, 180.0);
        }
    }
}

TEST(QualityReport, CountsFlatAndInvertedTets) {
    MeshData m = tets_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}},
                           {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 1, 2, 4}}, {1, 1, 1});
    const auto inverted = tet_quality(m.points[0], m.points[2], m.points[1], m.points[3]);
    EXPECT_NEAR(inverted.volume, -1.0 / 6.0, 1e-15);
    EXPECT_NEAR(inverted.radius_ratio, tet_quality(m.points[0], m.points[1], m.points[2], m.points[3]).radius_ratio,
                1e-15);
    const auto r = quality_report(m);
    EXPECT_EQ(r.tets, 3u);
    EXPECT_EQ(r.inverted_or_flat, 2u);  // the inverted and the flat tet
    EXPECT_EQ(r.radius_ratio_min, 0.0);
    EXPECT_EQ(r.dihedral_min, 0.0);
    EXPECT_NEAR(r.dihedral_max, 180.0, 1e-9);
    expect_meshcheck_agrees(m, "inverted");
}

TEST(QualityReport, HistogramsAndEdgesOfTheRightCornerTet) {
    const auto r = quality_report(single_tet(), {.target_edge_length = 1.0});
    ASSERT_EQ(r.dihedral_hist.size(), 18u);
    ASSERT_EQ(r.radius_ratio_hist.size(), 10u);
    EXPECT_EQ(r.dihedral_hist[5], 3u);  // 54.7 degrees
    EXPECT_EQ(r.dihedral_hist[9], 3u);  // exactly 90 falls in [90, 100)
    EXPECT_EQ(r.radius_ratio_hist[7], 1u);  // 0.732
    EXPECT_EQ(r.vertices, 4u);
    EXPECT_EQ(r.edge_length_min, 1.0);
    EXPECT_EQ(r.edge_length_max, std::sqrt(2.0));
    EXPECT_NEAR(r.edge_length_mean, (3 + 3 * std::sqrt(2.0)) / 6, 1e-15);
    ASSERT_TRUE(r.edges_within_target);
    EXPECT_DOUBLE_EQ(*r.edges_within_target, 0.5);  // 1 in [0.8, 4/3], sqrt 2 above
    EXPECT_DOUBLE_EQ(r.edges_shorter_than_target.value_or(-1), 0.0);
    EXPECT_DOUBLE_EQ(r.edges_longer_than_target.value_or(-1), 0.5);
    // against a target of 1.5: 1 is short, sqrt 2 within
    const auto coarse = quality_report(single_tet(), {.target_edge_length = 1.5});
    EXPECT_DOUBLE_EQ(coarse.edges_shorter_than_target.value_or(-1), 0.5);
    EXPECT_DOUBLE_EQ(coarse.edges_longer_than_target.value_or(-1), 0.0);
    EXPECT_EQ(r.tets_min_dihedral_below.at(30), 0u);
    EXPECT_EQ(r.tets_max_dihedral_above.at(150), 0u);
    const auto j = to_json(r);
    EXPECT_DOUBLE_EQ(j.at("edges_within_4/5_4/3_of_target").get<double>(), 0.5);
    EXPECT_DOUBLE_EQ(j.at("edges_above_4/3_of_target").get<double>(), 0.5);
    EXPECT_DOUBLE_EQ(j.at("edges_below_4/5_of_target").get<double>(), 0.0);
}

// ---- topological signature -------------------------------------------

TopologySignature::Cell cell(int components, long long euler) { return {components, euler}; }

TEST(Signature, SingleTet) {
    const auto s = topology_signature(single_tet());
    EXPECT_EQ(s.labels, (std::map<Label, TopologySignature::Cell>{{1, cell(1, 1)}}));
    EXPECT_EQ(s.interfaces, (std::map<std::string, TopologySignature::Cell>{{"0-1", cell(1, 2)}}));
    EXPECT_TRUE(s.polylines.empty());
    EXPECT_EQ(s.corners, 0);
    EXPECT_EQ(s.feature_edges, 0);
    EXPECT_EQ(s.nonmanifold_faces, 0);
    expect_meshcheck_agrees(single_tet(), "single");
}

TEST(Signature, FiveTetCubeOneLabel) {
    const auto m = five_tet_cube(3, 3);
    const auto s = topology_signature(m);
    EXPECT_EQ(s.labels, (std::map<Label, TopologySignature::Cell>{{3, cell(1, 1)}}));
    EXPECT_EQ(s.interfaces, (std::map<std::string, TopologySignature::Cell>{{"0-3", cell(1, 2)}}));
    EXPECT_EQ(s.feature_edges, 0);
    expect_meshcheck_agrees(m, "cube1");
}

TEST(Signature, FiveTetCubeCentralTetOtherMaterial) {
    // the four corner tets touch each other only along the central tet's edges:
    // 4 face components, but V - E + F - T = 8 - 18 + 16 - 4 = 2
    const auto m = five_tet_cube(2, 1);
    const auto s = topology_signature(m);
    EXPECT_EQ(s.labels.at(1), cell(4, 2));
    EXPECT_EQ(s.labels.at(2), cell(1, 1));
    EXPECT_EQ(s.interfaces.at("1-2"), cell(1, 2));  // the central tet's boundary
    // the central tet's six edges meet the outside and both materials
    EXPECT_EQ(s.feature_edges, 6);
    EXPECT_EQ(s.corners, 4);
    EXPECT_EQ(s.polylines, (std::map<std::string, int>{{"0/1/2", 6}}));
    expect_meshcheck_agrees(m, "cube_central");
}

TEST(Signature, BoxSplitIntoTwoMaterials) {
    // 2 x 1 x 1 cubes of Kuhn tets: the middle square is the 1-2 interface,
    // its four edges form one closed 0/1/2 junction loop without corners
    const auto m = kuhn_grid(2, [](int x, int, int) { return x == 0 ? 1 : 2; });
    // keep only the y == 0, z == 0 row: relabel the rest as background
    MeshData box = m;
    for (std::size_t t = 0; t < box.tets.size(); ++t) {
        const std::size_t cube = t / 6;
        const int y = static_cast<int>(cube / 2 % 2), z = static_cast<int>(cube / 4);
        if (y != 0 || z != 0) box.tet_labels[t] = 0;
    }
    const auto s = topology_signature(box);
    EXPECT_EQ(s.labels, (std::map<Label, TopologySignature::Cell>{{1, cell(1, 1)}, {2, cell(1, 1)}}));
    EXPECT_EQ(s.interfaces, (std::map<std::string, TopologySignature::Cell>{
                                {"0-1", cell(1, 1)}, {"0-2", cell(1, 1)}, {"1-2", cell(1, 1)}}));
    EXPECT_EQ(s.feature_edges, 4);
    EXPECT_EQ(s.corners, 0);
    EXPECT_EQ(s.polylines, (std::map<std::string, int>{{"0/1/2", 1}}));
    const auto r = quality_report(box);
    EXPECT_EQ(r.tets_background, 36u);
    EXPECT_EQ(r.tets, 12u);
    EXPECT_EQ(r.vertices, 12u);
    expect_meshcheck_agrees(box, "box2");
}

TEST(Signature, TwoSeparateTetsSameLabel) {
    const auto m = tets_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}, {5, 0, 1}},
                             {{0, 1, 2, 3}, {4, 5, 6, 7}}, {1, 1});
    const auto s = topology_signature(m);
    EXPECT_EQ(s.labels.at(1), cell(2, 2));
    EXPECT_EQ(s.interfaces.at("0-1"), cell(2, 4));
    expect_meshcheck_agrees(m, "separate");
}

TEST(Signature, TetsTouchingAtAVertex) {
    const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
    const auto same = tets_mesh(pts, {{0, 1, 2, 3}, {0, 4, 6, 5}}, {1, 1});
    auto s = topology_signature(same);
    EXPECT_EQ(s.labels.at(1), cell(2, 1));           // 7 - 12 + 8 - 2
    EXPECT_EQ(s.interfaces.at("0-1"), cell(2, 3));   // 7 - 12 + 8
    EXPECT_EQ(s.feature_edges, 0);
    expect_meshcheck_agrees(same, "vertex_same");

    const auto two = tets_mesh(pts, {{0, 1, 2, 3}, {0, 4, 6, 5}}, {1, 2});
    s = topology_signature(two);
    EXPECT_EQ(s.labels, (std::map<Label, TopologySignature::Cell>{{1, cell(1, 1)}, {2, cell(1, 1)}}));
    EXPECT_EQ(s.interfaces, (std::map<std::string, TopologySignature::Cell>{{"0-1", cell(1, 2)}, {"0-2", cell(1, 2)}}));
    EXPECT_EQ(s.corners, 0);
    expect_meshcheck_agrees(two, "vertex_two");
}

TEST(Signature, NonManifoldFace) {
    const auto m = tets_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {1, 1, 1}},
                             {{0, 1, 2, 3}, {0, 2, 1, 4}, {0, 1, 2, 5}}, {1, 1, 2});
    const auto s = topology_signature(m);
    EXPECT_EQ(s.nonmanifold_faces, 1);
    expect_meshcheck_agrees(m, "nonmanifold");
}

TEST(Signature, SingleMaterialConventionAndBackground) {
    auto m = five_tet_cube(0, 0);
    const auto r = quality_report(m);
    EXPECT_EQ(r.tets_background, 0u);
    EXPECT_EQ(r.tets, 5u);
    EXPECT_EQ(r.tets_per_label, (std::map<Label, std::size_t>{{1, 5}}));
    EXPECT_EQ(r.signature.labels.at(1), cell(1, 1));
    expect_meshcheck_agrees(m, "all_zero");

    m = five_tet_cube(1, -1);  // dummy tets around a material tet
    const auto s = topology_signature(m);
    EXPECT_EQ(s.labels, (std::map<Label, TopologySignature::Cell>{{1, cell(1, 1)}}));
    EXPECT_EQ(s.interfaces, (std::map<std::string, TopologySignature::Cell>{{"0-1", cell(1, 2)}}));
    EXPECT_EQ(quality_report(m).tets_background, 4u);
    expect_meshcheck_agrees(m, "dummies");
}

TEST(Signature, OctantsOfAGridHaveCornersAndJunctionCurves) {
    // 8 materials by octant, one octant left as background: junction curves
    // along the three mid-planes' intersections, corners where they meet
    const auto m = kuhn_grid(4, [](int x, int y, int z) {
        const int octant = (x >= 2) + 2 * (y >= 2) + 4 * (z >= 2);
        return octant == 7 ? 0 : octant + 1;
    });
    const auto s = topology_signature(m);
    EXPECT_GT(s.corners, 0);
    EXPECT_FALSE(s.polylines.empty());
    expect_meshcheck_agrees(m, "octants");
    // and the same with the background octant filled
    expect_meshcheck_agrees(kuhn_grid(4, [](int x, int y, int z) { return 1 + (x >= 2) + 2 * (y >= 2) + 4 * (z >= 3); }),
                            "octants_full");
}

// ---- output formats -------------------------------------------------------

TEST(QualityReport, JsonTextAndSummary) {
    const auto r = quality_report(five_tet_cube(2, 1));
    const auto j = to_json(r);
    for (const char* key : {"vertices", "tets", "tets_background", "inverted_or_flat", "dihedral_min", "dihedral_max",
                            "dihedral_hist_deg", "tets_min_dihedral_below", "tets_max_dihedral_above",
                            "radius_ratio_min", "radius_ratio_mean", "radius_ratio_hist", "edge_length_mean",
                            "edge_length_min", "edge_length_max", "tets_per_label", "feature_edges", "signature",
                            "summary"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_FALSE(j.contains("edges_within_4/5_4/3_of_target"));
    EXPECT_EQ(j.at("tets_min_dihedral_below").at("5"), 0);
    EXPECT_EQ(j.at("tets_per_label").at("1"), 4);
    EXPECT_EQ(j.at("summary").at("interfaces"), 2);
    EXPECT_EQ(j.at("summary").at("junction_curves"), 6);
    EXPECT_EQ(j.at("summary").at("corners"), 4);
    EXPECT_EQ(j.at("signature"), to_json(r.signature));

    const auto text = to_text(r);
    for (const char* part : {"label", "dihedral angle: min", "radius ratio", "edge length", "inverted or flat tets: 0",
                             "2 interfaces", "6 curves", "4 corners", "interface 1-2", "0/1/2"})
        EXPECT_NE(text.find(part), std::string::npos) << part << " not in\n" << text;
}

TEST(QualityReport, SvgIsSelfContainedWellFormedXml) {
    const auto r = quality_report(kuhn_grid(3, [](int x, int, int) { return x + 1; }));
    const auto svg = to_svg(r, "grid <3> & \"quotes\"");
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
    EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
    EXPECT_NE(svg.find("#2ca02c"), std::string::npos);  // dihedral bars: green
    EXPECT_NE(svg.find("#ff7f0e"), std::string::npos);  // radius ratio bars: orange
    EXPECT_NE(svg.find("grid &lt;3&gt; &amp; &quot;quotes&quot;"), std::string::npos);
    EXPECT_NE(svg.find("dihedral angle (degrees)"), std::string::npos);
    EXPECT_NE(svg.find("radius ratio"), std::string::npos);
    EXPECT_EQ(svg.find("href"), std::string::npos);
    EXPECT_EQ(svg.find("<script"), std::string::npos);
    // 18 + 10 bars
    std::size_t rects = 0;
    for (auto p = svg.find("<rect"); p != std::string::npos; p = svg.find("<rect", p + 1)) ++rects;
    EXPECT_EQ(rects, 1u + 18u + 10u);

    TempFile file("picture.svg");
    std::ofstream(file.path) << svg;
    const std::string cmd =
        fmt::format("/usr/bin/python3 -c 'import sys, xml.dom.minidom; xml.dom.minidom.parse(sys.argv[1])' '{}'",
                    file.path.string());
    if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no python3 to parse the SVG";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << svg;
}

// ---- agreement with meshcheck on the shared meshes ------------------------

TEST(Meshcheck, AgreesOnSharedMeshes) {
    if (!have_meshcheck() || !fs::is_directory(kMeshes)) GTEST_SKIP() << "no shared data at " << kShared;
    const std::set<std::string> required = {"cgal_sphere", "cgal_elephant", "ircad_tets_labled", "cleaver_spheres",
                                            "mmg_cube", "t16", "octopus-low", "selfintersecting_ring"};
    std::set<std::string> done;
    for (const auto& entry : fs::directory_iterator(kMeshes)) {
        const auto& path = entry.path();
        if (path.extension() != ".mesh") continue;
        const std::string stem = path.stem().string();
        // larger files only on request (MAVR_TEST_ALL_MESHES=1), to keep the suite fast
        if (!required.count(stem) && fs::file_size(path) > 1'500'000 && !std::getenv("MAVR_TEST_ALL_MESHES")) continue;
        SCOPED_TRACE(path.filename().string());
        const MeshData mesh = read_mesh(path);
        const auto start = std::chrono::steady_clock::now();
        const auto plain = quality_report(mesh);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("  %-28s %8zu tets  quality_report %.3f s\n", path.filename().c_str(), mesh.num_tets(), seconds);
        // a target near the mean edge length, written once and read by both
        const std::string target = fmt::format("{:.6g}", plain.edge_length_mean);
        const auto report = quality_report(mesh, {.target_edge_length = std::stod(target)});
        expect_report_matches(meshcheck_stats(path, target), mesh, report);
        EXPECT_EQ(to_json(report.signature), to_json(topology_signature(mesh)));
        done.insert(stem);
    }
    for (const auto& name : required) EXPECT_TRUE(done.count(name)) << name << ".mesh not found in " << kMeshes;
}

// ---- performance ----------------------------------------------------------

TEST(QualityReport, OneMillionTetsInAboutASecond) {
    const int n = 55;  // 55^3 cubes * 6 = 998250 tets
    const auto m = kuhn_grid(n, [](int x, int y, int z) { return 1 + (x * 7 / 55) + 7 * (y * 5 / 55) + (z > 40); });
    const auto start = std::chrono::steady_clock::now();
    const auto r = quality_report(m);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("  quality_report of %zu tets, %zu labels: %.3f s\n", m.num_tets(), r.tets_per_label.size(), seconds);
    EXPECT_EQ(r.tets, m.num_tets());
    EXPECT_EQ(r.inverted_or_flat, 0u);
    EXPECT_EQ(r.signature.nonmanifold_faces, 0);
    // generous bound (also for unoptimised builds): catches a quadratic pass
    EXPECT_LT(seconds, 20.0);
}

}  // namespace
}  // namespace mavr
