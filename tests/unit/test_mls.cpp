// Unit tests of the MLS model of the interfaces (Faraj et al. 2016, section
// 3.5): PSS (Alexa et al. 2003) and Hermite PSS (Alexa & Adamson 2009) on
// generated surfaces: a triangulated sphere, a voxelised ball (staircase), a
// plane, two nested spheres.
#include "geometry/mls.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <tuple>

using namespace mavr;

namespace {

struct Surface {
    std::vector<Vec3> points;
    std::vector<BoundaryFacet> facets;
};

/// Appends to `s` a geodesic sphere: each icosahedron face subdivided into
/// n^2 triangles (20 n^2 facets), wound outwards; key and lo_to_hi as given.
void add_icosphere(Surface& s, int n, double radius, InterfaceKey key, bool lo_to_hi = true) {
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    const std::array<Vec3, 12> v{Vec3(-1, t, 0), Vec3(1, t, 0),  Vec3(-1, -t, 0), Vec3(1, -t, 0),
                                 Vec3(0, -1, t), Vec3(0, 1, t),  Vec3(0, -1, -t), Vec3(0, 1, -t),
                                 Vec3(t, 0, -1), Vec3(t, 0, 1),  Vec3(-t, 0, -1), Vec3(-t, 0, 1)};
    const int f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                          {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                          {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    std::map<std::tuple<long, long, long>, std::uint32_t> index;
    auto vertex = [&](const Vec3& p) {
        const Vec3 q = radius * p.normalized();
        const auto k = std::make_tuple(std::lround(q.x() * 1e9), std::lround(q.y() * 1e9), std::lround(q.z() * 1e9));
        auto [it, fresh] = index.emplace(k, std::uint32_t(s.points.size()));
        if (fresh) s.points.push_back(q);
        return it->second;
    };
    auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        const Vec3 nrm = (s.points[b] - s.points[a]).cross(s.points[c] - s.points[a]);
        if (nrm.dot(s.points[a] + s.points[b] + s.points[c]) < 0.0) std::swap(b, c);
        s.facets.push_back({{a, b, c}, key, lo_to_hi});
    };
    for (const auto& face : f) {
        const Vec3 a = v[face[0]], b = v[face[1]], c = v[face[2]];
        auto at = [&](int i, int j) { return vertex(a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n)); };
        for (int i = 0; i < n; ++i)
            for (int j = 0; i + j < n; ++j) {
                add(at(i, j), at(i + 1, j), at(i, j + 1));
                if (i + j + 1 < n) add(at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            }
    }
}

Surface icosphere(int n, double radius, InterfaceKey key = {1, 2}, bool lo_to_hi = true) {
    Surface s;
    add_icosphere(s, n, radius, key, lo_to_hi);
    return s;
}

/// The boundary of the voxels (side h) whose centre lies in the ball of
/// radius r at the origin: two triangles per boundary voxel face. Label 1
/// inside, 0 outside; faces wound outwards, i.e. from 1 to 0 (lo_to_hi false).
/// The boundary of the voxels (side h, indices -n .. n-1 per axis) that
/// `inside(i, j, k)` selects, as voxel_ball.
template <class Inside> Surface voxel_set(int n, double h, Inside inside) {
    Surface s;
    std::map<std::array<int, 3>, std::uint32_t> index;
    auto vertex = [&](int i, int j, int k) {
        auto [it, fresh] = index.emplace(std::array<int, 3>{i, j, k}, std::uint32_t(s.points.size()));
        if (fresh) s.points.push_back(Vec3(i * h, j * h, k * h));
        return it->second;
    };
    for (int i = -n; i < n; ++i)
        for (int j = -n; j < n; ++j)
            for (int k = -n; k < n; ++k) {
                if (!inside(i, j, k)) continue;
                for (int axis = 0; axis < 3; ++axis)
                    for (int side = 0; side < 2; ++side) {
                        std::array<int, 3> nb{i, j, k};
                        nb[axis] += side ? 1 : -1;
                        if (inside(nb[0], nb[1], nb[2])) continue;
                        // The face's four corners, then wind them outwards.
                        std::array<int, 3> c0{i, j, k};
                        c0[axis] += side;
                        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
                        std::array<std::array<int, 3>, 4> q{c0, c0, c0, c0};
                        q[1][u] += 1;
                        q[2][u] += 1;
                        q[2][w] += 1;
                        q[3][w] += 1;
                        std::array<std::uint32_t, 4> id{};
                        for (int m = 0; m < 4; ++m) id[m] = vertex(q[m][0], q[m][1], q[m][2]);
                        if (!side) std::swap(id[1], id[3]);
                        s.facets.push_back({{id[0], id[1], id[2]}, {0, 1}, false});
                        s.facets.push_back({{id[0], id[2], id[3]}, {0, 1}, false});
                    }
            }
    return s;
}

Surface voxel_ball(double r, double h) {
    const int n = int(std::ceil(r / h)) + 2;
    return voxel_set(n, h, [&](int i, int j, int k) {
        return Vec3((i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h).norm() < r;
    });
}

/// The cube [-1, 1]^3 as the boundary of 2n x 2n x 2n voxels: flat faces
/// meeting at 90-degree creases, label 1 inside.
Surface voxel_cube(int n) {
    return voxel_set(n + 1, 1.0 / n, [&](int i, int j, int k) {
        return std::max({std::abs(i + 0.5), std::abs(j + 0.5), std::abs(k + 0.5)}) < n;
    });
}

/// An irregular, planar triangulation of [0,1]^2 at height z.
Surface plane(int n, double z, InterfaceKey key = {2, 3}) {
    Surface s;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const bool interior = i > 0 && j > 0 && i < n && j < n;
            const double jx = interior ? 0.3 * std::sin(7.0 * i + 3.0 * j) : 0.0;
            const double jy = interior ? 0.3 * std::cos(5.0 * i - 2.0 * j) : 0.0;
            s.points.push_back(Vec3((i + jx) / n, (j + jy) / n, z));
        }
    auto id = [&](int i, int j) { return std::uint32_t(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            s.facets.push_back({{id(i, j), id(i + 1, j), id(i + 1, j + 1)}, key, true});
            s.facets.push_back({{id(i, j), id(i + 1, j + 1), id(i, j + 1)}, key, true});
        }
    return s;
}

/// Deterministic points at radius in [r - d, r + d], uniform directions.
std::vector<Vec3> points_near_sphere(int count, double r, double d, unsigned seed = 7) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> gauss;
    std::uniform_real_distribution<double> uni(-d, d);
    std::vector<Vec3> out;
    while (int(out.size()) < count) {
        const Vec3 dir(gauss(rng), gauss(rng), gauss(rng));
        if (dir.norm() < 1e-6) continue;
        out.push_back((r + uni(rng)) * dir.normalized());
    }
    return out;
}

MlsOptions with(Projection p) {
    MlsOptions o;
    o.projection = p;
    return o;
}

double max_radial_error(const std::vector<Vec3>& pts, double r) {
    double e = 0.0;
    for (const Vec3& p : pts) e = std::max(e, std::abs(p.norm() - r));
    return e;
}

}  // namespace

TEST(Mls, HpssOnSampledSphereDoesNotShrink) {
    const Surface s = icosphere(10, 1.0);
    ASSERT_EQ(s.facets.size(), 2000u);
    const MlsModel m = MlsModel::build(s.points, s.facets);
    EXPECT_EQ(m.projection(), Projection::Hpss);
    EXPECT_GT(m.num_samples(), s.points.size());
    double worst = 0.0, sum = 0.0;
    for (const Vec3& p : points_near_sphere(500, 1.0, 0.05)) {
        const auto q = m.project(p, {1, 2});
        ASSERT_TRUE(q) << p.transpose();
        worst = std::max(worst, std::abs(q->norm() - 1.0));
        sum += q->norm() - 1.0;
        EXPECT_LT((q->normalized() - p.normalized()).norm(), 0.01);  // moved (almost) radially
    }
    EXPECT_LT(worst, 1e-3);
    EXPECT_LT(std::abs(sum / 500), 5e-4);  // no bias either way
}

TEST(Mls, PssShrinksTheSphereMoreThanHpss) {
    const Surface s = icosphere(10, 1.0);
    const MlsModel hpss = MlsModel::build(s.points, s.facets, with(Projection::Hpss));
    const MlsModel pss = MlsModel::build(s.points, s.facets, with(Projection::Pss));
    double e_h = 0.0, e_p = 0.0;
    for (const Vec3& p : points_near_sphere(100, 1.0, 0.02)) {
        e_h += std::abs(hpss.project(p, {1, 2}).value().norm() - 1.0);
        e_p += std::abs(pss.project(p, {1, 2}).value().norm() - 1.0);
    }
    EXPECT_LT(e_h, 0.5 * e_p);
}

TEST(Mls, ProjectionIsIdempotent) {
    const Surface s = icosphere(10, 1.0);
    for (Projection method : {Projection::Hpss, Projection::Pss}) {
        const MlsModel m = MlsModel::build(s.points, s.facets, with(method));
        const double h = m.support({1, 2});
        ASSERT_GT(h, 0.0);
        for (const Vec3& p : points_near_sphere(50, 1.0, 0.05)) {
            const Vec3 q = m.project(p, {1, 2}).value();
            const Vec3 qq = m.project(q, {1, 2}).value();
            EXPECT_LT((qq - q).norm(), 1e-5 * h);
        }
    }
}

TEST(Mls, PlaneProjectionIsExact) {
    const Surface s = plane(20, 0.25);
    for (Projection method : {Projection::Hpss, Projection::Pss}) {
        const MlsModel m = MlsModel::build(s.points, s.facets, with(method));
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> xy(0.2, 0.8), dz(-0.04, 0.04);
        for (int i = 0; i < 200; ++i) {
            const Vec3 p(xy(rng), xy(rng), 0.25 + dz(rng));
            const auto q = m.project(p, {2, 3});
            ASSERT_TRUE(q);
            EXPECT_NEAR(q->z(), 0.25, 1e-12);
            EXPECT_NEAR(q->x(), p.x(), 1e-12);
            EXPECT_NEAR(q->y(), p.y(), 1e-12);
        }
    }
}

TEST(Mls, InterfacesDoNotMix) {
    Surface s;
    add_icosphere(s, 10, 1.0, {0, 1});
    add_icosphere(s, 12, 1.3, {1, 2});
    const MlsModel m = MlsModel::build(s.points, s.facets);
    EXPECT_TRUE(m.has({0, 1}));
    EXPECT_TRUE(m.has({1, 2}));
    EXPECT_TRUE(m.has({1, 0}));  // either order names the pair
    EXPECT_FALSE(m.has({0, 2}));
    for (const Vec3& p : points_near_sphere(100, 1.12, 0.02)) {
        const auto inner = m.project(p, {0, 1});
        const auto outer = m.project(p, {1, 2});
        ASSERT_TRUE(inner && outer);
        EXPECT_NEAR(inner->norm(), 1.0, 1e-3);
        EXPECT_NEAR(outer->norm(), 1.3, 1e-3);
        EXPECT_FALSE(m.project(p, {0, 2}));
    }
}

TEST(Mls, NormalsAreOrientedLowToHigh) {
    // Outward winding with lo_to_hi, inward winding without: both outwards.
    Surface out = icosphere(8, 1.0, {1, 2}, true);
    Surface flipped = out;
    for (BoundaryFacet& f : flipped.facets) {
        std::swap(f.v[1], f.v[2]);
        f.lo_to_hi = false;
    }
    Surface inward = out;  // outward winding, but it points hi -> lo
    for (BoundaryFacet& f : inward.facets) f.lo_to_hi = false;
    Surface reversed_key = out;  // {2, 1}: the winding points from 2 to 1
    for (BoundaryFacet& f : reversed_key.facets) f.key = {2, 1};

    for (Projection method : {Projection::Hpss, Projection::Pss}) {
        const MlsModel a = MlsModel::build(out.points, out.facets, with(method));
        const MlsModel b = MlsModel::build(flipped.points, flipped.facets, with(method));
        const MlsModel c = MlsModel::build(inward.points, inward.facets, with(method));
        const MlsModel d = MlsModel::build(reversed_key.points, reversed_key.facets, with(method));
        for (const Vec3& p : points_near_sphere(50, 1.0, 0.03)) {
            const Vec3 radial = p.normalized();
            EXPECT_GT(a.project_with_normal(p, {1, 2}).value().normal.dot(radial), 0.99);
            EXPECT_GT(b.project_with_normal(p, {1, 2}).value().normal.dot(radial), 0.99);
            EXPECT_LT(c.project_with_normal(p, {1, 2}).value().normal.dot(radial), -0.99);
            EXPECT_LT(d.project_with_normal(p, {1, 2}).value().normal.dot(radial), -0.99);
        }
    }
}

TEST(Mls, VoxelStaircaseDetection) {
    const Surface ball = voxel_ball(1.0, 0.1);
    const Surface sphere = icosphere(10, 1.0);
    EXPECT_TRUE(is_voxel_staircase(ball.points, ball.facets));
    EXPECT_FALSE(is_voxel_staircase(sphere.points, sphere.facets));
    EXPECT_FALSE(is_voxel_staircase({}, {}));
    EXPECT_EQ(MlsModel::build(ball.points, ball.facets).projection(), Projection::Pss);
}

TEST(Mls, StaircaseIsJudgedPerInterface) {
    // A voxel ball {0, 1} inside a triangulated sphere {1, 2}, one model.
    Surface s = voxel_ball(1.0, 0.1);
    const auto offset = std::uint32_t(s.points.size());
    const Surface sphere = icosphere(10, 1.5);
    s.points.insert(s.points.end(), sphere.points.begin(), sphere.points.end());
    for (BoundaryFacet f : sphere.facets) {
        for (auto& v : f.v) v += offset;
        s.facets.push_back(f);
    }
    const MlsModel m = MlsModel::build(s.points, s.facets, with(Projection::Hpss));
    EXPECT_TRUE(m.is_staircase({0, 1}));
    EXPECT_TRUE(m.is_staircase({1, 0}));
    EXPECT_FALSE(m.is_staircase({1, 2}));
    EXPECT_FALSE(m.is_staircase({0, 2}));  // absent
}

TEST(Mls, SamplesInABoxAreExactlyThoseInside) {
    const Surface s = icosphere(10, 1.0);
    const MlsModel m = MlsModel::build(s.points, s.facets, with(Projection::Hpss));
    const Vec3 lo(0.2, -0.3, 0.5), hi(0.9, 0.4, 1.1);
    std::vector<Vec3> found{Vec3(9, 9, 9)};  // appended to, not replaced
    m.samples_in_box({1, 2}, lo, hi, found);
    ASSERT_EQ(found.front(), Vec3(9, 9, 9));
    found.erase(found.begin());
    std::size_t inside = 0;
    for (const Vec3& x : m.samples({1, 2}))
        inside += (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
    EXPECT_GT(inside, 10u);
    EXPECT_EQ(found.size(), inside);
    for (const Vec3& x : found) EXPECT_TRUE((x.array() >= lo.array()).all() && (x.array() <= hi.array()).all());
    std::vector<Vec3> none;
    m.samples_in_box({0, 1}, lo, hi, none);
    EXPECT_TRUE(none.empty());
}

TEST(Mls, PssSmoothsTheVoxelStaircase) {
    const double voxel = 0.1;
    const Surface ball = voxel_ball(1.0, voxel);
    const MlsModel m = MlsModel::build(ball.points, ball.facets);
    ASSERT_EQ(m.projection(), Projection::Pss);

    // The staircase: its vertices and face centres, and how far they are
    // from the true sphere.
    std::vector<Vec3> stair = ball.points;
    for (const BoundaryFacet& f : ball.facets)
        stair.push_back((ball.points[f.v[0]] + ball.points[f.v[1]] + ball.points[f.v[2]]) / 3.0);
    const double stair_error = max_radial_error(stair, 1.0);
    ASSERT_GT(stair_error, 0.5 * voxel);

    std::vector<Vec3> projected;
    for (const Vec3& p : stair) projected.push_back(m.project(p, {0, 1}).value());
    const double smooth_error = max_radial_error(projected, 1.0);
    EXPECT_LT(smooth_error, 0.5 * voxel);
    EXPECT_LT(smooth_error, 0.5 * stair_error);

    // Smooth rather than stepped: the normals are close to the sphere's
    // (the staircase's are axis-aligned, up to 55 degrees off).
    // The flat terraces near the poles (0.45 wide here) keep some error.
    double worst = 0.0, mean = 0.0;
    const auto near = points_near_sphere(300, 1.0, 0.05);
    for (const Vec3& p : near) {
        const MlsPoint q = m.project_with_normal(p, {0, 1}).value();
        EXPECT_LT(std::abs(q.position.norm() - 1.0), 0.5 * voxel);
        const double cos = std::min(1.0, -q.normal.dot(q.position.normalized()));  // lo = outside: inwards
        const double degrees = std::acos(cos) * 180.0 / std::numbers::pi;
        worst = std::max(worst, degrees);
        mean += degrees / double(near.size());
    }
    EXPECT_LT(worst, 25.0);
    EXPECT_LT(mean, 10.0);
}

// HPSS blends the tangent planes of the samples in its support: beside a
// convex crease it extrapolates the other side's plane and bulges out. Facing
// the point's own side (the remeshed facets' normal), only that side's
// samples near the crease are fitted: the point goes onto its plane. Away
// from the creases, or without creases given to the model, facing changes
// nothing.
/// The 12 edges of the cube [-1, 1]^3.
std::vector<std::array<Vec3, 2>> cube_edges() {
    std::vector<std::array<Vec3, 2>> edges;
    for (int axis = 0; axis < 3; ++axis)
        for (double u : {-1.0, 1.0})
            for (double w : {-1.0, 1.0}) {
                Vec3 p, q;
                p[axis] = -1.0, q[axis] = 1.0;
                p[(axis + 1) % 3] = q[(axis + 1) % 3] = u;
                p[(axis + 2) % 3] = q[(axis + 2) % 3] = w;
                edges.push_back({p, q});
            }
    return edges;
}

TEST(Mls, FacingKeepsACreaseSharp) {
    const Surface s = voxel_cube(8);
    const std::vector<std::array<Vec3, 2>> edges = cube_edges();
    const MlsModel m = MlsModel::build(s.points, s.facets, {.projection = Projection::Hpss, .creases = edges});
    const MlsModel blind = MlsModel::build(s.points, s.facets, {.projection = Projection::Hpss});
    const double h = m.support({0, 1});
    const Vec3 inward(-1, 0, 0);  // the face x = 1, oriented from label 0 (outside) to 1
    double bulge = 0.0;
    for (double from_crease : {0.1, 0.3, 0.6}) {
        const Vec3 p(1.0 + 0.1 * h, 1.0 - from_crease * h, 0.3);
        const Vec3 blended = m.project(p, {0, 1}).value();
        const Vec3 sided = m.project(p, {0, 1}, inward).value();
        bulge = std::max(bulge, blended.x() - 1.0);
        EXPECT_NEAR(sided.x(), 1.0, 1e-3 * h) << from_crease;
        EXPECT_LT(sided.y(), 1.0) << from_crease;
        EXPECT_EQ(blind.project(p, {0, 1}, inward), blended) << "no creases given";
    }
    const Vec3 centre(1.0 + 0.1 * h, 0.0, 0.3);  // farther than kCreaseReach supports from every edge
    EXPECT_EQ(m.project(centre, {0, 1}, inward), m.project(centre, {0, 1}));
    EXPECT_GT(bulge, 0.02 * h) << "the blend bulges (else this test shows nothing)";
}

// PSS fits planes to its samples: beside a box's edge it blends the two
// faces and rounds the edge. Near a curve held sharp (pss_creases) facing the
// point's side fits that face alone: the point goes onto its plane. The
// 1-junctions (`creases`) do not filter PSS: a staircase's steps there have
// the axes as normals, and are all needed.
TEST(Mls, PssFacingKeepsTheCurvesHeldSharp) {
    const Surface s = voxel_cube(8);
    const std::vector<std::array<Vec3, 2>> edges = cube_edges();
    const MlsModel sharp = MlsModel::build(s.points, s.facets, {.projection = Projection::Pss, .pss_creases = edges});
    const MlsModel junctions = MlsModel::build(s.points, s.facets, {.projection = Projection::Pss, .creases = edges});
    const double h = sharp.support({0, 1});
    const Vec3 inward(-1, 0, 0);
    double rounding = 0.0;
    for (double from_crease : {0.1, 0.3, 0.6}) {
        const Vec3 p(1.0 + 0.1 * h, 1.0 - from_crease * h, 0.3);
        const Vec3 blended = sharp.project(p, {0, 1}).value();
        const Vec3 sided = sharp.project(p, {0, 1}, inward).value();
        rounding = std::max(rounding, 1.0 - blended.x());
        EXPECT_NEAR(sided.x(), 1.0, 1e-6 * h) << from_crease;
        EXPECT_EQ(junctions.project(p, {0, 1}, inward), blended) << "1-junctions do not filter PSS";
    }
    EXPECT_GT(rounding, 0.02 * h) << "the blend rounds the edge (else this test shows nothing)";
}

TEST(Mls, NothingNearbyGivesNullopt) {
    const Surface s = icosphere(10, 1.0);
    const MlsModel m = MlsModel::build(s.points, s.facets);
    EXPECT_FALSE(m.project(Vec3(5, 0, 0), {1, 2}));
    EXPECT_FALSE(m.project(Vec3(0, 0, 0), {1, 2}));  // the centre: 1 away from every sample
    EXPECT_FALSE(m.project(Vec3(1, 0, 0), {3, 4}));  // no such interface
    EXPECT_TRUE(m.project(Vec3(1.2 * m.support({1, 2}) + 1.0, 0, 0), {1, 2}));  // a bit off: still projects

    const MlsModel none = MlsModel::build(s.points, s.facets, with(Projection::None));
    EXPECT_EQ(none.projection(), Projection::None);
    EXPECT_TRUE(none.has({1, 2}));
    EXPECT_FALSE(none.project(Vec3(1, 0, 0), {1, 2}));
    EXPECT_FALSE(MlsModel().project(Vec3(1, 0, 0), {1, 2}));
}

TEST(Mls, BuildsAreDeterministic) {
    const Surface sphere = icosphere(9, 1.0);
    const Surface ball = voxel_ball(1.0, 0.125);
    for (const Surface* s : {&sphere, &ball}) {
        const MlsModel a = MlsModel::build(s->points, s->facets);
        const MlsModel b = MlsModel::build(s->points, s->facets);
        ASSERT_EQ(a.num_samples(), b.num_samples());
        const InterfaceKey key = s->facets[0].key;
        for (const Vec3& p : points_near_sphere(200, 1.0, 0.1)) {
            const auto qa = a.project_with_normal(p, key), qb = b.project_with_normal(p, key);
            ASSERT_EQ(bool(qa), bool(qb));
            if (!qa) continue;
            EXPECT_EQ(qa->position, qb->position);  // bitwise
            EXPECT_EQ(qa->normal, qb->normal);
        }
    }
}

TEST(Mls, SamplingIsBounded) {
    // Dense request: the per-interface budget (8 interior samples per facet
    // on average) caps the count.
    const Surface s = icosphere(10, 1.0);
    MlsOptions dense;
    dense.sample_spacing = 0.02;
    const MlsModel m = MlsModel::build(s.points, s.facets, dense);
    EXPECT_LE(m.num_samples(), s.points.size() + 8 * s.facets.size());
    EXPECT_GT(m.num_samples(), s.points.size() + 4 * s.facets.size());

    // Two huge facets among small ones: at most 64 samples each.
    Surface mixed = plane(50, 0.0);
    const std::uint32_t base = std::uint32_t(mixed.points.size());
    for (const Vec3& p : {Vec3(2, 0, 0), Vec3(102, 0, 0), Vec3(102, 100, 0), Vec3(2, 100, 0)}) mixed.points.push_back(p);
    mixed.facets.push_back({{base, base + 1, base + 2}, {2, 3}, true});
    mixed.facets.push_back({{base, base + 2, base + 3}, {2, 3}, true});
    const MlsModel mm = MlsModel::build(mixed.points, mixed.facets);
    // The small facets are under 4 lattice cells each: at most 1 sample.
    EXPECT_LE(mm.num_samples(), 51u * 51u + 4 + 2 * 64 + mixed.facets.size() - 2);
    EXPECT_GE(mm.num_samples(), 51u * 51u + 4 + 2 * 64);  // the huge ones are sampled, capped
}

TEST(Mls, RejectsBadInput) {
    Surface s = icosphere(2, 1.0);
    s.facets.push_back({{0, 1, 100000}, {1, 2}, true});
    EXPECT_THROW(MlsModel::build(s.points, s.facets), Error);
    MlsOptions bad;
    bad.sample_spacing = 0.0;
    EXPECT_THROW(MlsModel::build({}, {}, bad), Error);
    const MlsModel empty = MlsModel::build({}, {});
    EXPECT_EQ(empty.num_samples(), 0u);
    EXPECT_FALSE(empty.project(Vec3::Zero(), {0, 1}));
}
