// Projection operators onto the MLS surface of one interface.
//
// Both follow the "almost orthogonal" iterative scheme of Alexa & Adamson
// 2004 ("On normals and projection operators for surfaces defined by point
// sets"): the local fit is evaluated with the weights of the current point x,
// x moves onto the fitted primitive, and this repeats until the step is below
// 1e-6 h (at most 10 iterations; every other step is Aitken-extrapolated,
// which changes the path, not the fixed point). Weights: w_i = (1 - |x - p_i|^2 / h^2)^4 on
// the support ball of radius h (compact, smooth, no square root).
//
//   - PSS (Alexa et al. 2001/2003, "Point set surfaces" / "Computing and
//     rendering point set surfaces", in the simple form of Adamson & Alexa
//     2003, "Approximating and intersecting surfaces from points"): the
//     fitted primitive is the plane through the weighted centroid
//     a(x) = sum w_i p_i / sum w_i with the weighted mean normal
//     n(x) = sum w_i n_i / |sum w_i n_i| (on a staircase, the weighted vector
//     area: the mean orientation of the smooth surface it aliases, better
//     than the least-covariance direction in our tests: 7 vs 8.5 degrees mean
//     normal error on a 10-voxel-radius ball); the least-covariance direction
//     of sum w_i (p_i - a)(p_i - a)^T is the fallback where the normals
//     cancel. x moves onto that plane. Smooths aliased (voxel staircase)
//     boundaries; shrinks convex shapes by about h^2 / 12R with this kernel.
//   - HPSS, Hermite data (points + normals), Alexa & Adamson 2009
//     ("Interpolatory point set surfaces - convexity and Hermite data"). The
//     first-order Hermite implicit f(x) = sum w_i n_i.(x - p_i) / sum w_i,
//     followed along the weighted normal, blends tangent planes and is biased
//     outwards by about E[d^2] / 2R on a sphere; to remove that bias (the
//     convexity problem of that paper) the local primitive is the algebraic
//     sphere s(y) = u0 + u.y + u4 |y|^2 fitted to the same Hermite data in
//     the closed form of Guennebaud & Gross 2007 ("Algebraic point set
//     surfaces"): u4 = 1/2 (<p.n> - <p>.<n>) / (<p.p> - <p>.<p>),
//     u = <n> - 2 u4 <p>, u0 = -u.<p> - u4 <p.p> (<.> weighted means): the
//     plane through <p> with normal <n> where the normals do not vary, and
//     any sphere exactly. x moves to the nearest point of that sphere (or
//     plane), a Newton-like step along its gradient.
// Fits are computed in local coordinates y = (p - x) / h for conditioning.
#include "geometry/mls_internal.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>

namespace mavr::detail {

namespace {

constexpr int kMaxIterations = 10;
constexpr double kStepTolerance = 1e-6;  ///< of h
/// Sum of weights (each <= 1) below which the support is grown before
/// fitting; a sampled plane gives about 4.5 at h = 2.5 spacings.
constexpr double kMinWeight = 1.0;
/// PSS: below this length of the weighted mean of the unit sample normals,
/// the plane's normal comes from the weighted covariance instead.
constexpr double kMinMeanNormal = 0.3;

/// Weighted moments of the samples in the ball (x, h), in y = (p - x) / h.
struct Moments {
    double w = 0.0;
    Vec3 p = Vec3::Zero();
    Vec3 n = Vec3::Zero();
    double pn = 0.0, pp = 0.0;                     ///< HPSS
    Eigen::Matrix3d ppt = Eigen::Matrix3d::Zero();  ///< PSS fallback
};

/// kMethod: which moments (Pss: w, p, n; Hpss: also p.n, p.p); with
/// `covariance`, also sum w y y^T (the PSS fallback).
template <Projection kMethod, bool kCovariance = false>
Moments gather(const InterfaceModel& m, const Vec3& x, double h, const ProjectionParams& params) {
    Moments s;
    const bool filter = params.facing.squaredNorm() > 0.0 && !m.near_crease.empty();
    const Eigen::Vector3f facing = params.facing.cast<float>();
    const float min_cos = static_cast<float>(params.min_facing_cos);
    const double inv_h = 1.0 / h;
    const Vec3 r = Vec3::Constant(h);
    m.grid.for_each_range(x - r, x + r, [&](std::uint32_t begin, std::uint32_t end) {
        for (std::uint32_t i = begin; i < end; ++i) {
            const Vec3 y = (m.positions[i] - x) * inv_h;
            const double d2 = y.squaredNorm();
            if (d2 >= 1.0) continue;
            if (filter && m.near_crease[i] && m.normals[i].dot(facing) < min_cos) continue;
            const double t = (1.0 - d2) * (1.0 - d2);
            const double w = t * t;
            const Vec3 n = m.normals[i].cast<double>();
            s.w += w;
            s.p += w * y;
            s.n += w * n;
            if constexpr (kCovariance) s.ppt.noalias() += w * y * y.transpose();
            if constexpr (kMethod == Projection::Hpss) {
                s.pn += w * y.dot(n);
                s.pp += w * d2;
            }
        }
    });
    return s;
}

/// Where the fitted primitive puts the current point (y = 0), in y units.
struct Step {
    bool ok = false;
    Vec3 y = Vec3::Zero();
    Vec3 normal = Vec3::Zero();
    double weight = 0.0;
};

std::optional<Step> plane_step(const Vec3& origin_on_plane, const Vec3& normal_dir) {
    const double len = normal_dir.norm();
    if (!(len > 1e-12)) return std::nullopt;
    const Vec3 n = normal_dir / len;
    return Step{true, n.dot(origin_on_plane) * n, n, 0.0};
}

/// PSS fallback where the normals (nearly) cancel, e.g. the two sides of a
/// thin sheet: the direction of least weighted covariance, oriented by what
/// is left of the mean normal.
std::optional<Step> pss_covariance_step(const Moments& s) {
    const Vec3 a = s.p / s.w;
    const Vec3 mean_normal = s.n / s.w;
    const Eigen::Matrix3d c = s.ppt / s.w - a * a.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(c);
    if (!(eig.eigenvalues()[1] > 1e-12)) return plane_step(a, mean_normal);  // collinear samples
    Vec3 n = eig.eigenvectors().col(0);
    if (n.dot(mean_normal) < 0.0) n = -n;
    return plane_step(a, n);
}

/// The plane through the weighted centroid with the weighted mean normal;
/// nullopt when the normals cancel (then the covariance fallback).
std::optional<Step> pss_step(const Moments& s) {
    const Vec3 mean_normal = s.n / s.w;
    if (!(mean_normal.norm() >= kMinMeanNormal)) return std::nullopt;
    return plane_step(s.p / s.w, mean_normal);
}

std::optional<Step> hpss_step(const Moments& s) {
    const Vec3 p = s.p / s.w, n = s.n / s.w;
    const double pn = s.pn / s.w, pp = s.pp / s.w;
    const double spread = pp - p.squaredNorm();
    const double u4 = spread > 1e-12 ? 0.5 * (pn - p.dot(n)) / spread : 0.0;
    const Vec3 u = n - 2.0 * u4 * p;
    const double u0 = -u.dot(p) - u4 * pp;
    if (std::abs(u4) < 1e-12) {  // a plane: u0 + u.y = 0
        const double g2 = u.squaredNorm();
        if (!(g2 > 1e-24)) return std::nullopt;
        return Step{true, -u0 / g2 * u, u / std::sqrt(g2), 0.0};
    }
    const Vec3 center = -u / (2.0 * u4);
    const double dc = center.norm();
    const double r2 = center.squaredNorm() - u0 / u4;
    if (!(r2 > 0.0) || !(dc > 1e-12)) return plane_step(p, n);  // no real sphere: Hermite plane
    // Nearest sphere point to y = 0: along the center's direction, at the
    // signed distance |c| - r, written without cancellation for large spheres.
    const Vec3 y = (u0 / u4) / (dc + std::sqrt(r2)) * (center / dc);
    const Vec3 g = u + 2.0 * u4 * y;
    if (!(g.norm() > 1e-12)) return std::nullopt;
    return Step{true, y, g.normalized(), 0.0};
}

template <Projection kMethod>
Step fit(const InterfaceModel& m, const Vec3& x, double h, const ProjectionParams& params) {
    const Moments s = gather<kMethod>(m, x, h, params);
    if (!(s.w > 0.0)) return {};
    std::optional<Step> step = kMethod == Projection::Pss ? pss_step(s) : hpss_step(s);
    if (!step && kMethod == Projection::Pss) step = pss_covariance_step(gather<kMethod, true>(m, x, h, params));
    if (!step) return {};
    step->weight = s.w;
    return *step;
}

/// Aitken's extrapolation of a linearly converging fixed-point iteration:
/// when two successive steps are (anti)parallel with ratio r, the fixed point
/// lies at step / (1 - r). Only changes the path, not the fixed point.
Vec3 aitken(const Vec3& step, const Vec3& previous) {
    const double pp = previous.squaredNorm(), ss = step.squaredNorm();
    if (!(pp > 0.0) || !(ss > 0.0)) return step;
    const double dot = step.dot(previous);
    const double r = dot / pp;
    if (dot * dot < 0.81 * pp * ss || r <= -0.9 || r >= 0.8) return step;  // not a clean geometric sequence
    return step / (1.0 - r);
}

template <Projection kMethod>
std::optional<MlsPoint> iterate(const InterfaceModel& m, const Vec3& p, const ProjectionParams& params) {
    const double h = m.support;
    // Facing a side: that side's samples within the support itself, or no
    // projection (the caller then fits all samples): a widened support would
    // reach for the facing samples of other parts of the surface.
    const bool facing = params.facing.squaredNorm() > 0.0;
    const double max_h = facing ? h : std::max(1.0, params.reach) * h;
    Vec3 x = p;
    Vec3 normal = Vec3::Zero();
    std::optional<Vec3> previous;  // the last plain step, when not extrapolated
    for (int it = 0; it < kMaxIterations; ++it) {
        double hk = h;
        Step step = fit<kMethod>(m, x, hk, params);
        while (!(step.ok && step.weight >= kMinWeight) && hk < max_h) {
            hk = std::min(2.0 * hk, max_h);  // sparse or off the surface: widen
            step = fit<kMethod>(m, x, hk, params);
        }
        if (!step.ok || (facing && step.weight < kMinWeight)) return std::nullopt;  // nothing within reach (or degenerate)
        const Vec3 move = step.y * hk;
        normal = step.normal;
        if (move.norm() < kStepTolerance * h && hk == h) {
            x += move;
            break;
        }
        const bool plain = hk == h;
        x += (plain && previous) ? aitken(move, *previous) : move;
        previous = (plain && !previous) ? std::optional<Vec3>(move) : std::nullopt;
    }
    return MlsPoint{x, normal};
}

}  // namespace

std::optional<MlsPoint> project_onto(const InterfaceModel& model, const Vec3& p, const ProjectionParams& params) {
    if (model.positions.empty() || !(model.support > 0.0)) return std::nullopt;
    switch (params.method) {
        case Projection::Pss: return iterate<Projection::Pss>(model, p, params);
        case Projection::Hpss: return iterate<Projection::Hpss>(model, p, params);
        default: return std::nullopt;
    }
}

}  // namespace mavr::detail
