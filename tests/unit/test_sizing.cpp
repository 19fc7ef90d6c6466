// Sizing fields (issue 4): the distance-field formula on a known distance,
// every user field read and applied by the remesher (fine regions refined,
// coarse ones coarsened), bad inputs rejected with clear errors, the
// gradation bound, and a remeshing session keeping the topology.
#include "geometry/closest_point.hpp"

#include <mavr/image.hpp>
#include <mavr/io.hpp>
#include <mavr/quality.hpp>
#include <mavr/remesh.hpp>
#include <mavr/sizing.hpp>
#include <mavr/tet_mesh.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>

namespace fs = std::filesystem;
using namespace mavr;

namespace {

/// The box [0,s]^3 cut into n^3 cubes of 6 tets (Freudenthal), labels from a
/// function of the tet centroid.
template <class LabelOf>
MeshData box_mesh(int n, double s, LabelOf label_of) {
    MeshData m;
    auto id = [n](int i, int j, int k) { return static_cast<std::uint32_t>(i + (n + 1) * (j + (n + 1) * k)); };
    for (int k = 0; k <= n; ++k)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) m.points.emplace_back(s * i / n, s * j / n, s * k / n);
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                for (const auto& p : perms) {
                    int c[3] = {i, j, k};
                    std::array<std::uint32_t, 4> t;
                    t[0] = id(c[0], c[1], c[2]);
                    for (int s2 = 0; s2 < 3; ++s2) {
                        ++c[p[s2]];
                        t[s2 + 1] = id(c[0], c[1], c[2]);
                    }
                    const Vec3 &a = m.points[t[0]], &b = m.points[t[1]], &cc = m.points[t[2]], &d = m.points[t[3]];
                    if ((b - a).cross(cc - a).dot(d - a) < 0) std::swap(t[2], t[3]);
                    m.tets.push_back(t);
                    m.tet_labels.push_back(label_of(0.25 * (a + b + cc + d)));
                }
    return m;
}

MeshData unit_box(int n = 6) {
    return box_mesh(n, 1.0, [](const Vec3&) { return Label{1}; });
}

/// Mean length of the unique edges of the tets with `label` whose midpoint satisfies `where`.
template <class Where>
double mean_edge(const MeshData& m, Where where, Label label = 0) {
    std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (std::size_t t = 0; t < m.tets.size(); ++t) {
        if (label != 0 && m.tet_labels[t] != label) continue;
        if (m.tet_labels[t] <= 0) continue;
        for (int a = 0; a < 4; ++a)
            for (int b = a + 1; b < 4; ++b) {
                auto u = m.tets[t][a], v = m.tets[t][b];
                if (where(0.5 * (m.points[u] + m.points[v]))) edges.insert({std::min(u, v), std::max(u, v)});
            }
    }
    double sum = 0;
    for (auto [u, v] : edges) sum += (m.points[u] - m.points[v]).norm();
    return edges.empty() ? 0.0 : sum / edges.size();
}

/// A distance-field spec: l_B at the interfaces, l_V farthest from them.
std::shared_ptr<SizingSpec> distance_spec(double boundary, double volume, int grid) {
    auto spec = std::make_shared<SizingSpec>();
    spec->boundary = boundary;
    spec->volume = volume;
    spec->distance_grid = grid;
    return spec;
}

RemeshOptions quick_options(std::shared_ptr<const SizingSpec> spec) {
    RemeshOptions o;
    o.sizing_spec = std::move(spec);
    o.iterations = 4;
    o.cycles = 1;
    return o;
}

fs::path temp_dir() {
    const fs::path d = fs::temp_directory_path() / ("mavr_sizing_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

void write_text(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

/// A float INR image covering [0,1]^3 (voxel centres at (i + 0.5) / n), value f(centre).
template <class F>
void write_float_inr(const fs::path& p, int n, F f, double extent = 1.0) {
    const double vx = extent / n;
    std::string h = fmt::format(
        "#INRIMAGE-4#{{\nXDIM={0}\nYDIM={0}\nZDIM={0}\nVDIM=1\nTYPE=float\nPIXSIZE=32 bits\nCPU=decm\nVX={1}\nVY={1}\n"
        "VZ={1}\nTX={2}\nTY={2}\nTZ={2}\n",
        n, vx, 0.5 * vx);
    const std::size_t total = (h.size() + 4 + 255) / 256 * 256;
    h.append(total - 4 - h.size(), '\n');
    h += "##}\n";
    std::ofstream out(p, std::ios::binary);
    out << h;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const float v = static_cast<float>(f(Vec3((i + 0.5) * vx, (j + 0.5) * vx, (k + 0.5) * vx)));
                out.write(reinterpret_cast<const char*>(&v), 4);
            }
}

template <class F>
void expect_error(F&& f, const std::string& part) {
    try {
        f();
        ADD_FAILURE() << "no error; expected one mentioning '" << part << "'";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << "expected '" << part << "' in: " << e.what();
    }
}

const auto left_half = [](const Vec3& x) { return x.x() < 0.35; };
const auto right_half = [](const Vec3& x) { return x.x() > 0.65; };


}  // namespace

// ---- the distance field ----------------------------------------------------

TEST(DistanceField, NodesHoldTheDistanceToTheBoundaryAndTheFormula) {
    const MeshData box = unit_box(4);
    SizingSpec spec;
    spec.boundary = 0.1;
    spec.volume = 0.5;
    spec.distance_grid = 20;
    const SizingField f = SizingField::build(box, spec);
    const auto& s = f.stats();
    ASSERT_EQ(f.distance().size(), f.node_labels().size());
    EXPECT_GT(s.distance_max, 0.4);
    EXPECT_LE(s.distance_max, 0.5 + 1e-12);
    EXPECT_DOUBLE_EQ(s.boundary, 0.1);
    EXPECT_DOUBLE_EQ(s.volume, 0.5);
    int inside = 0;
    for (int k = 0; k < f.nodes()[2]; ++k)
        for (int j = 0; j < f.nodes()[1]; ++j)
            for (int i = 0; i < f.nodes()[0]; ++i) {
                const Vec3 p = f.node_position(i, j, k);
                // the exact distance to the cube's surface
                const Vec3 q = p.cwiseMax(Vec3::Zero()).cwiseMin(Vec3::Ones());
                double d = (p - q).norm();
                const bool in = (p.array() > 0).all() && (p.array() < 1).all();
                if (in) {
                    d = std::min({p.x(), p.y(), p.z(), 1 - p.x(), 1 - p.y(), 1 - p.z()});
                    ++inside;
                    EXPECT_EQ(f.node_labels()[f.index(i, j, k)], 1);
                }
                // D = 0 within the boundary band, then linear up to d_max
                const double D = std::clamp((d - s.band) / (s.distance_max - s.band), 0.0, 1.0);
                EXPECT_NEAR(f.distance()[f.index(i, j, k)], D, 1e-6) << p.transpose();
                EXPECT_NEAR(f.node_value(i, j, k), (0.5 - 0.1) * D + 0.1, 1e-6);
            }
    EXPECT_GT(inside, 1000);
    // the band is half a cell diagonal, at most l_B / 4
    EXPECT_NEAR(s.band, std::min(0.5 * std::sqrt(3.0) * f.cell(), 0.25 * 0.1), 1e-12);
    // trilinear between nodes; at the surface l_B, deep inside close to l_V
    // (off by at most the slope times the part of a cell diagonal the band does not hold)
    const double err = (0.5 - 0.1) / (s.distance_max - s.band) * (std::sqrt(3.0) * f.cell() - s.band);
    EXPECT_NEAR(f(Vec3(0.0, 0.5, 0.5)), 0.1, err);
    EXPECT_NEAR(f(Vec3(0.5, 1.0, 0.3)), 0.1, err);
    EXPECT_GT(f(Vec3(0.5, 0.5, 0.5)), 0.45);
    // outside the grid: clamped, still finite and positive
    EXPECT_GT(f(Vec3(-10, 40, 3)), 0.0);
}

TEST(DistanceField, InterfacesGetTheBoundarySizeOnACurvedInterface) {
    // A ball (label 2) in a box (label 1): at points of the interface facets the
    // interpolated target is l_B up to the part of the slope the band does not
    // absorb (corners of a cell lie within a cell diagonal of its points, the
    // band holds half of it), and never more than the unbanded error.
    const MeshData m = box_mesh(12, 1.0, [](const Vec3& c) {
        return (c - Vec3(0.5, 0.5, 0.5)).norm() < 0.3 ? Label{2} : Label{1};
    });
    SizingSpec spec;
    spec.boundary = 0.05;
    spec.volume = 0.4;
    spec.distance_grid = 24;
    const SizingField f = SizingField::build(m, spec);
    const auto& s = f.stats();
    ASSERT_GT(s.band, 0.0);
    const double slope = (spec.volume - spec.boundary) / (s.distance_max - s.band);
    const double bound = slope * (std::sqrt(3.0) * f.cell() - s.band);
    const TetMesh mesh = TetMesh::from_mesh_data(m);
    int points = 0;
    double worst = 0;
    mesh.for_each_face([&](TetId t, int i) {
        const Label a = mesh.label(t), b = mesh.label(mesh.neighbor(t, i));
        if (a == b || std::max(a, b) <= 0) return;
        Vec3 c[3];
        for (int k = 0; k < 3; ++k) c[k] = mesh.position(mesh.vertex(t, kTetFace[i][k]));
        for (const Vec3& w : {Vec3(Vec3::Constant(1.0 / 3.0)), Vec3(0.6, 0.2, 0.2), Vec3(0.2, 0.2, 0.6), Vec3(1, 0, 0)}) {
            const double h = f(w[0] * c[0] + w[1] * c[1] + w[2] * c[2]);
            EXPECT_GE(h, spec.boundary - 1e-12);
            worst = std::max(worst, h - spec.boundary);
            ++points;
        }
    });
    EXPECT_GT(points, 1000);
    EXPECT_LE(worst, bound + 1e-9);
    EXPECT_LT(worst, slope * std::sqrt(3.0) * f.cell());  // what the field without the band allowed
}

TEST(DistanceField, RelativeSizesFollowTable3) {
    const MeshData box = unit_box(4);  // boundary edges: 0.25 and 0.25 sqrt 2
    SizingSpec spec;
    spec.boundary_rel = 2.0;
    spec.volume_rel = 3.0;
    const SizingField f = SizingField::build(box, spec);
    const double l0 = f.stats().l0;
    EXPECT_GT(l0, 0.25);
    EXPECT_LT(l0, 0.25 * std::sqrt(2.0));
    EXPECT_NEAR(f.stats().boundary, 2.0 * l0, 1e-12);
    EXPECT_NEAR(f.stats().volume, 6.0 * l0, 1e-12);
    EXPECT_DOUBLE_EQ(l0, mean_boundary_edge_length(box));
}

TEST(DistanceField, AdaptiveRemeshIsFineAtTheBoundaryAndCoarseInside) {
    const MeshData box = unit_box(8);
    const RemeshResult r = remesh(box, quick_options(distance_spec(0.08, 0.4, 32)));
    ASSERT_TRUE(r.summary.sizing_stats);
    const double near = mean_edge(r.mesh, [](const Vec3& x) {
        return std::min({x.x(), x.y(), x.z(), 1 - x.x(), 1 - x.y(), 1 - x.z()}) < 0.03;
    });
    const double deep = mean_edge(r.mesh, [](const Vec3& x) { return (x - Vec3::Constant(0.5)).norm() < 0.2; });
    EXPECT_LT(near, 0.12);
    EXPECT_GT(deep, 0.22);
    EXPECT_TRUE(same_topology(topology_signature(r.mesh), topology_signature(box)));
    QualityReportOptions qo;
    qo.sizing = r.summary.sizing;
    const QualityReport q = quality_report(r.mesh, qo);
    ASSERT_TRUE(q.edges_within_local_target);
    EXPECT_GT(*q.edges_within_local_target, 0.5);
}

TEST(DistanceField, GradedFieldsGetMoreIterationsByDefault) {
    // The loop's default: 5 iterations, and ceil(log2(l_max / l_min)) more
    // for a sizing field (here sizes 0.1 .. 0.4 on the grid: 2 more); a
    // caller's count is kept as given.
    const MeshData box = unit_box(6);
    auto iterations = [](const RemeshResult& r) {
        return std::count_if(r.summary.phases.begin(), r.summary.phases.end(),
                             [](const RemeshPhaseStats& p) { return p.phase == "iteration"; });
    };
    RemeshOptions graded;
    graded.sizing_spec = distance_spec(0.1, 0.4, 16);
    graded.cycles = 0;
    const RemeshResult r = remesh(box, graded);
    ASSERT_TRUE(r.summary.sizing_stats);
    const double span = r.summary.sizing_stats->max_size / r.summary.sizing_stats->min_size;
    EXPECT_NEAR(span, 4.0, 1e-9);
    EXPECT_EQ(iterations(r), 7);
    graded.iterations = 3;
    EXPECT_EQ(iterations(remesh(box, graded)), 3);
    RemeshOptions uniform;
    uniform.target_edge_length = 0.2;
    uniform.cycles = 0;
    EXPECT_EQ(iterations(remesh(box, uniform)), 5);
}

TEST(DistanceField, MatchesTheBruteForceDistanceOnCurvedInterfaces) {
    // a voxelised ball (label 2) in a box (label 1): a staircase interface and the outer boundary
    const MeshData m = box_mesh(10, 1.0, [](const Vec3& c) {
        return (c - Vec3(0.45, 0.5, 0.55)).norm() < 0.3 ? Label{2} : Label{1};
    });
    std::vector<std::array<Vec3, 3>> facets;  // interface facets, by brute force over the tet faces
    {
        std::map<std::array<std::uint32_t, 3>, std::vector<Label>> faces;
        for (std::size_t t = 0; t < m.tets.size(); ++t)
            for (int i = 0; i < 4; ++i) {
                std::array<std::uint32_t, 3> f;
                for (int k = 0, n = 0; k < 4; ++k)
                    if (k != i) f[n++] = m.tets[t][k];
                std::sort(f.begin(), f.end());
                faces[f].push_back(m.tet_labels[t]);
            }
        for (const auto& [f, ls] : faces)
            if (ls.size() == 1 || ls[0] != ls[1]) facets.push_back({m.points[f[0]], m.points[f[1]], m.points[f[2]]});
    }
    SizingSpec spec;
    spec.boundary = 0.05;
    spec.volume = 0.4;
    spec.distance_grid = 24;
    const SizingField f = SizingField::build(m, spec);
    const double dmax = f.stats().distance_max, band = f.stats().band;
    double worst = 0;
    for (int k = 0; k < f.nodes()[2]; ++k)
        for (int j = 0; j < f.nodes()[1]; ++j)
            for (int i = 0; i < f.nodes()[0]; ++i) {
                const Vec3 p = f.node_position(i, j, k);
                double d = std::numeric_limits<double>::infinity();
                for (const auto& t : facets) d = std::min(d, (p - closest_on_triangle(p, t[0], t[1], t[2])).norm());
                const double D = std::clamp((d - band) / (dmax - band), 0.0, 1.0);
                worst = std::max(worst, std::abs(f.distance()[f.index(i, j, k)] - D) * (dmax - band));
            }
    EXPECT_LT(worst, 0.05 * f.cell()) << "cell " << f.cell();
}

// ---- gradation ----------------------------------------------------------------

TEST(Gradation, BoundHoldsBetweenNeighbouringNodes) {
    const MeshData box = unit_box(4);
    SizingSpec spec;
    spec.uniform = 1.0;
    spec.distance_grid = 24;
    SizingRegion r = parse_sizing_region("sphere:0.5,0.5,0.5,0.1=0.01");
    spec.regions.push_back(r);
    spec.gradation = 1.3;
    const SizingField f = SizingField::build(box, spec);
    const auto n = f.nodes();
    int limited = 0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                const double h = f.node_value(i, j, k);
                EXPECT_LE(h, 1.0 + 1e-12);
                if (h < 1.0 - 1e-9) ++limited;
                if (r.contains(f.node_position(i, j, k))) EXPECT_DOUBLE_EQ(h, 0.01);
                for (int dk = -1; dk <= 1; ++dk)
                    for (int dj = -1; dj <= 1; ++dj)
                        for (int di = -1; di <= 1; ++di) {
                            const int a = i + di, b = j + dj, c = k + dk;
                            if (a < 0 || b < 0 || c < 0 || a >= n[0] || b >= n[1] || c >= n[2]) continue;
                            const double dist = f.cell() * std::sqrt(double(di * di + dj * dj + dk * dk));
                            EXPECT_LE(f.node_value(a, b, c), h + 0.3 * dist + 1e-12);
                        }
            }
    EXPECT_GT(limited, 100);  // the small sphere spread out
}

TEST(Gradation, DistanceFieldIsGradedAtSlopeOneUnlessToldOtherwise) {
    // l_V - l_B = 0.75 over a largest distance of 0.5: the raw field grows
    // 1.5 times faster than the distance. By default it is limited to slope 1
    // (G = 2); --gradation 0 gives the paper's formula as it is.
    const MeshData box = unit_box(4);
    SizingSpec spec;
    spec.boundary = 0.05;
    spec.volume = 0.8;
    spec.distance_grid = 20;
    auto steepest = [](const SizingField& f) {
        const auto n = f.nodes();
        double slope = 0;
        for (int k = 0; k + 1 < n[2]; ++k)
            for (int j = 0; j < n[1]; ++j)
                for (int i = 0; i < n[0]; ++i)
                    slope = std::max(slope, std::abs(f.node_value(i, j, k + 1) - f.node_value(i, j, k)) / f.cell());
        return slope;
    };
    const SizingField graded = SizingField::build(box, spec);
    EXPECT_DOUBLE_EQ(graded.stats().gradation, SizingSpec::kDistanceGradation);
    EXPECT_LE(steepest(graded), 1.0 + 1e-9);
    spec.gradation = 0.0;
    const SizingField raw = SizingField::build(box, spec);
    EXPECT_DOUBLE_EQ(raw.stats().gradation, 0.0);
    EXPECT_GT(steepest(raw), 1.3);
    // the gradation only lowers sizes: the interfaces keep theirs, the inside gets smaller
    EXPECT_DOUBLE_EQ(graded.stats().min_size, raw.stats().min_size);
    EXPECT_LT(graded.stats().max_size, raw.stats().max_size);
    for (int k = 0; k < raw.nodes()[2]; ++k)
        for (int j = 0; j < raw.nodes()[1]; ++j)
            for (int i = 0; i < raw.nodes()[0]; ++i) EXPECT_LE(graded.node_value(i, j, k), raw.node_value(i, j, k));
    // user fields alone are not graded unless asked
    SizingSpec user;
    user.uniform = 1.0;
    user.distance_grid = 20;
    user.regions.push_back(parse_sizing_region("sphere:0.5,0.5,0.5,0.2=0.01"));
    EXPECT_DOUBLE_EQ(SizingField::build(box, user).stats().gradation, 0.0);
}

TEST(Gradation, DijkstraOnAHandMadeLine) {
    std::vector<double> h = {5, 5, 1, 5, 5, 0.5};
    apply_gradation(h, {6, 1, 1}, 1.0, 2.0);  // slope 1 per cell
    const std::vector<double> expected = {3, 2, 1, 2, 1.5, 0.5};
    for (std::size_t i = 0; i < h.size(); ++i) EXPECT_DOUBLE_EQ(h[i], expected[i]) << i;
}

// ---- user fields, read and applied ------------------------------------------

TEST(UserFields, LabelSizesRefineOneMaterialAndCoarsenTheOther) {
    const MeshData box = box_mesh(6, 1.0, [](const Vec3& c) { return c.x() < 0.5 ? Label{1} : Label{2}; });
    auto spec = std::make_shared<SizingSpec>();
    spec->label_sizes = parse_label_sizes("1=0.08,2=0.45");
    spec->distance_grid = 32;
    const double input = mean_edge(box, [](const Vec3&) { return true; });
    const RemeshResult r = remesh(box, quick_options(spec));
    EXPECT_LT(mean_edge(r.mesh, left_half, 1), 0.7 * input);   // split
    EXPECT_GT(mean_edge(r.mesh, right_half, 2), 1.3 * input);  // collapsed
    EXPECT_TRUE(same_topology(topology_signature(r.mesh), topology_signature(box)));
}

TEST(UserFields, RegionBoxIsFineInsideAndTheBaseSizeOutside) {
    const MeshData box = unit_box(6);
    auto spec = std::make_shared<SizingSpec>();
    spec->regions.push_back(parse_sizing_region("box:-1,-1,-1,0.4,2,2=0.08"));
    spec->distance_grid = 32;
    RemeshOptions o = quick_options(spec);
    o.target_edge_length = 0.45;  // the base of the min
    const double input = mean_edge(box, [](const Vec3&) { return true; });
    const RemeshResult r = remesh(box, o);
    EXPECT_LT(mean_edge(r.mesh, [](const Vec3& x) { return x.x() < 0.3; }), 0.7 * input);
    EXPECT_GT(mean_edge(r.mesh, [](const Vec3& x) { return x.x() > 0.75; }), 1.3 * input);
}

TEST(UserFields, SizingImageIsReadAndApplied) {
    const fs::path dir = temp_dir();
    const fs::path path = dir / "size.inr";
    write_float_inr(path, 10, [](const Vec3& c) { return c.x() < 0.5 ? 0.08 : 0.45; });
    const MeshData box = unit_box(6);
    auto spec = std::make_shared<SizingSpec>();
    spec->image = read_scalar_image(path);
    spec->image_name = path.string();
    spec->distance_grid = 32;
    const double input = mean_edge(box, [](const Vec3&) { return true; });
    const RemeshResult r = remesh(box, quick_options(spec));
    EXPECT_LT(mean_edge(r.mesh, left_half), 0.7 * input);
    EXPECT_GT(mean_edge(r.mesh, right_half), 1.3 * input);
}

TEST(UserFields, BackgroundMeshSolIsReadAndApplied) {
    const fs::path dir = temp_dir();
    BackgroundSizing bg;
    bg.mesh = box_mesh(3, 1.0, [](const Vec3&) { return Label{1}; });
    std::string sol = fmt::format("MeshVersionFormatted 2\nDimension 3\n\nSolAtVertices\n{}\n1 1\n", bg.mesh.points.size());
    for (const Vec3& p : bg.mesh.points) sol += p.x() < 0.5 ? "0.08\n" : "0.45\n";
    sol += "End\n";
    write_text(dir / "size.sol", sol);
    bg.values = read_medit_sol(dir / "size.sol", bg.mesh.points.size());
    ASSERT_EQ(bg.values.size(), 64u);
    bg.name = (dir / "size.sol").string();
    const MeshData box = unit_box(6);
    auto spec = std::make_shared<SizingSpec>();
    spec->background = std::move(bg);
    spec->distance_grid = 32;
    const double input = mean_edge(box, [](const Vec3&) { return true; });
    const RemeshResult r = remesh(box, quick_options(spec));
    EXPECT_LT(mean_edge(r.mesh, [](const Vec3& x) { return x.x() < 0.3; }), 0.7 * input);
    EXPECT_GT(mean_edge(r.mesh, [](const Vec3& x) { return x.x() > 0.7; }), 1.3 * input);
}

TEST(UserFields, FieldsCombineByTheMinimum) {
    const MeshData box = box_mesh(4, 1.0, [](const Vec3& c) { return c.x() < 0.5 ? Label{1} : Label{2}; });
    SizingSpec spec;
    spec.uniform = 1.0;
    spec.label_sizes = {{2, 0.5}};
    spec.regions.push_back(parse_sizing_region("sphere:0.75,0.5,0.5,0.2=0.2"));
    spec.distance_grid = 40;
    const SizingField f = SizingField::build(box, spec);
    EXPECT_NEAR(f(Vec3(0.2, 0.5, 0.5)), 1.0, 1e-9);   // material 1: the base
    EXPECT_NEAR(f(Vec3(0.9, 0.1, 0.1)), 0.5, 1e-9);   // material 2
    EXPECT_NEAR(f(Vec3(0.75, 0.5, 0.5)), 0.2, 1e-9);  // the sphere
}

// ---- bad inputs ----------------------------------------------------------------

TEST(SizingErrors, BadValuesNameTheValue) {
    expect_error([] { parse_label_sizes("3=-1"); }, "-1");
    expect_error([] { parse_label_sizes("3=0"); }, "positive");
    expect_error([] { parse_label_sizes("3=nan"); }, "nan");
    expect_error([] { parse_label_sizes("x=1"); }, "'x'");
    expect_error([] { parse_label_sizes("3"); }, "label=size");
    expect_error([] { parse_sizing_region("box:0,0,0,1,1=0.1"); }, "6 numbers");
    expect_error([] { parse_sizing_region("sphere:0,0,0,1=-2"); }, "-2");
    expect_error([] { parse_sizing_region("cone:0,0,0,1=2"); }, "cone");
    expect_error([] { parse_sizing_region("sphere:0,0,0,-1=2"); }, "radius");
    SizingSpec s;
    s.boundary = 0.1;
    expect_error([&] { s.validate(); }, "--size-volume");
    s.volume = -1;
    expect_error([&] { s.validate(); }, "-1");
    SizingSpec g;
    g.uniform = 1;
    g.gradation = 0.5;
    expect_error([&] { g.validate(); }, "--gradation");
    SizingSpec n;
    n.uniform = std::nan("");
    expect_error([&] { n.validate(); }, "nan");
}

TEST(SizingErrors, UnknownLabelNamesItAndTheMaterials) {
    SizingSpec spec;
    spec.uniform = 1;
    spec.label_sizes = {{9, 0.5}};
    expect_error([&] { SizingField::build(unit_box(2), spec); }, "label 9 is not a material of the mesh (materials: 1)");
}

TEST(SizingErrors, FilesThatDoNotCoverTheMeshNameTheFile) {
    const fs::path dir = temp_dir();
    const fs::path small = dir / "small.inr";
    write_float_inr(small, 4, [](const Vec3&) { return 0.2; }, 0.5);  // covers [0, 0.5]^3 only
    SizingSpec spec;
    spec.image = read_scalar_image(small);
    spec.image_name = small.string();
    expect_error([&] { SizingField::build(unit_box(2), spec); }, "small.inr does not cover the mesh");

    SizingSpec sol;
    BackgroundSizing bg;
    bg.mesh = box_mesh(2, 0.5, [](const Vec3&) { return Label{1}; });
    bg.values.assign(bg.mesh.points.size(), 0.2);
    bg.name = "half.sol";
    sol.background = bg;
    expect_error([&] { SizingField::build(unit_box(2), sol); }, "half.sol does not cover the mesh");

    SizingSpec neg;
    bg.mesh = box_mesh(2, 1.0, [](const Vec3&) { return Label{1}; });
    bg.values.assign(bg.mesh.points.size(), 0.2);
    bg.values[3] = -0.1;
    neg.background = bg;
    expect_error([&] { SizingField::build(unit_box(2), neg); }, "vertex 4 has size -0.1");

    const fs::path zero = dir / "zero.inr";
    write_float_inr(zero, 4, [](const Vec3& c) { return c.x() < 0.3 ? 0.0 : 0.2; });
    SizingSpec z;
    z.image = read_scalar_image(zero);
    z.image_name = zero.string();
    expect_error([&] { SizingField::build(unit_box(2), z); }, "zero.inr: voxel (0, 0, 0) holds size 0");
}

TEST(SizingErrors, MalformedSolFilesNameTheFileAndLine) {
    const fs::path dir = temp_dir();
    write_text(dir / "neg.sol", "MeshVersionFormatted 2\nDimension 3\nSolAtVertices\n2\n1 1\n0.5\n-3\nEnd\n");
    expect_error([&] { read_medit_sol(dir / "neg.sol"); }, "neg.sol:7: vertex 2 has size -3");
    write_text(dir / "nan.sol", "MeshVersionFormatted 2\nDimension 3\nSolAtVertices\n2\n1 1\n0.5\nnan\nEnd\n");
    expect_error([&] { read_medit_sol(dir / "nan.sol"); }, "nan.sol:7");
    write_text(dir / "tensor.sol", "MeshVersionFormatted 2\nDimension 3\nSolAtVertices\n1\n1 3\n1 0 1 0 0 1\nEnd\n");
    expect_error([&] { read_medit_sol(dir / "tensor.sol"); }, "solution type 3");
    write_text(dir / "count.sol", "MeshVersionFormatted 2\nDimension 3\nSolAtVertices\n2\n1 1\n0.5\n0.5\nEnd\n");
    expect_error([&] { read_medit_sol(dir / "count.sol", 5); }, "2 values for a mesh of 5 vertices");
    write_text(dir / "short.sol", "MeshVersionFormatted 2\nDimension 3\nSolAtVertices\n3\n1 1\n0.5\n");
    expect_error([&] { read_medit_sol(dir / "short.sol"); }, "unexpected end of file");
    expect_error([&] { read_medit_sol(dir / "missing.sol"); }, "missing.sol: cannot open");
}

TEST(SizingErrors, RegionOutsideTheGridIsReported) {
    SizingSpec spec;
    spec.uniform = 1;
    spec.regions.push_back(parse_sizing_region("sphere:50,50,50,0.01=0.1"));
    expect_error([&] { SizingField::build(unit_box(2), spec); }, "holds no node of the sizing grid");
}

// ---- sessions ------------------------------------------------------------------

TEST(Session, CoarseThenFineFromTheReferenceKeepsTheTopology) {
    // two materials: a voxelised ball inside a box
    const MeshData original = box_mesh(8, 1.0, [](const Vec3& c) {
        return (c - Vec3(0.5, 0.5, 0.5)).norm() < 0.3 ? Label{2} : Label{1};
    });
    const TopologySignature sig = topology_signature(original);
    RemeshOptions o;
    o.iterations = 3;
    o.cycles = 1;
    MeshData current = original;
    for (double s : {3.0, 2.0, 1.0}) {
        o.relative_size = s;
        o.reference = &original;
        const RemeshResult r = remesh(current, o);
        EXPECT_TRUE(same_topology(topology_signature(r.mesh), sig)) << "step at size-rel " << s;
        // l_0 (relative sizes) comes from the reference, not from the coarse previous step
        EXPECT_NEAR(r.summary.target_edge_length, s * mean_boundary_edge_length(original), 1e-12);
        current = r.mesh;
    }
}
