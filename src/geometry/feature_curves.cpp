#include "geometry/feature_curves.hpp"

#include "geometry/closest_point.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

namespace mavr {

namespace {
std::uint64_t pack(std::int64_t i, std::int64_t j, std::int64_t k) {
    const auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1fffffu; };
    return (u(i) << 42) | (u(j) << 21) | u(k);
}
}  // namespace

// The grid cell of a point, as integer coordinates.
std::array<std::int64_t, 3> FeatureCurves::cell_of(const Vec3& x) const {
    const Vec3 c = (x - origin_) / cell_;
    return {static_cast<std::int64_t>(std::floor(c.x())), static_cast<std::int64_t>(std::floor(c.y())),
            static_cast<std::int64_t>(std::floor(c.z()))};
}

// The number of grid cells the box [lo, hi] (world coordinates) touches.
double FeatureCurves::count_cells(const Vec3& lo, const Vec3& hi) const {
    const auto a = cell_of(lo), b = cell_of(hi);
    return double(b[0] - a[0] + 1) * double(b[1] - a[1] + 1) * double(b[2] - a[2] + 1);
}

// Calls f(key) for every grid cell the box [lo, hi] (world coordinates) touches.
template <class F> void FeatureCurves::for_each_cell(const Vec3& lo, const Vec3& hi, F&& f) const {
    const auto a = cell_of(lo), b = cell_of(hi);
    for (auto i = a[0]; i <= b[0]; ++i)
        for (auto j = a[1]; j <= b[1]; ++j)
            for (auto l = a[2]; l <= b[2]; ++l) f(pack(i, j, l));
}

void FeatureCurves::add_segment(const std::vector<Label>& labels, const Vec3& p, const Vec3& q) {
    curves_[labels].segments.push_back({p, q});
}

std::size_t FeatureCurves::num_segments() const {
    std::size_t n = 0;
    for (const auto& [key, c] : curves_) n += c.segments.size();
    return n;
}

std::vector<std::array<Vec3, 2>> FeatureCurves::all_segments() const {
    std::vector<std::array<Vec3, 2>> all;
    all.reserve(num_segments());
    for (const auto& [key, c] : curves_) all.insert(all.end(), c.segments.begin(), c.segments.end());
    return all;
}

std::size_t FeatureCurves::num_tips() const {
    std::size_t n = 0;
    for (const auto& [key, c] : curves_) n += c.tips.size();
    return n;
}

// Tips. The curves are the input's polylines, exact; a remeshed curve vertex
// is put back on them by a closest-point projection (smoothing: of the
// midpoint of its curve neighbours; splits: of the edge's midpoint), which
// rounds a sharp turn of the input curve off by up to the local edge length
// (cleaver_spheres' 1-2-3 curve turns by 116 degrees at (14, 14, 14): a
// session's coarse step cut it, and no projection of a midpoint brought it
// back: 4.6e-2 of the diagonal, twice the direct run). A turn sharper than
// kTipTurnDegrees is a tip: the remeshed vertex whose curve neighbours are
// all farther from it (each tip has one such vertex, the curve's vertices
// being ordered along it) sits on it instead, as long as the move keeps
// every tet valid and above the quality bound. Not a corner: the vertex may
// still collapse, and the next smoothing puts a vertex back on the tip.
std::vector<Vec3> FeatureCurves::find_tips(const std::vector<std::array<Vec3, 2>>& segments) {
    const double cos_limit = std::cos(kTipTurnDegrees * std::numbers::pi / 180.0);
    // The segments at each curve vertex (endpoints shared exactly: they are
    // the same mesh vertices' positions), as the directions away from it.
    std::map<std::array<double, 3>, std::vector<Vec3>> away;
    for (const auto& [p, q] : segments) {
        if (p == q) continue;
        away[{p.x(), p.y(), p.z()}].push_back(q - p);
        away[{q.x(), q.y(), q.z()}].push_back(p - q);
    }
    std::vector<Vec3> tips;
    for (const auto& [x, d] : away) {
        if (d.size() != 2) continue;  // an end or a branching: a corner already
        const double cos_turn = -d[0].dot(d[1]) / (d[0].norm() * d[1].norm());
        if (cos_turn < cos_limit) tips.emplace_back(x[0], x[1], x[2]);
    }
    return tips;
}

void FeatureCurves::clear_tips_if(const std::function<bool(const std::vector<Label>&)>& aliased) {
    for (auto& [key, c] : curves_)
        if (aliased(key)) {
            c.tips.clear();
            c.tip_grid.clear();
        }
}

std::optional<Vec3> FeatureCurves::tip_between(const std::vector<Label>& labels, const Vec3& x, const Vec3& a,
                                              const Vec3& b, double reach) const {
    const auto it = curves_.find(labels);
    if (it == curves_.end() || it->second.tips.empty() || !(reach > 0)) return std::nullopt;
    const Curve& c = it->second;
    const Vec3* best = nullptr;
    double best_off = -1;
    auto consider = [&](const Vec3& t) {
        const double d = (t - x).squaredNorm();
        if (d > reach * reach || (t - a).squaredNorm() <= d || (t - b).squaredNorm() <= d) return;
        const double off = (t - closest_on_segment(t, a, b)).squaredNorm();
        if (off > best_off) {
            best = &t;
            best_off = off;
        }
    };
    const Vec3 lo = x - Vec3::Constant(reach), hi = x + Vec3::Constant(reach);
    if (count_cells(lo, hi) > static_cast<double>(c.tips.size())) {  // fewer tips than cells to look in
        for (const Vec3& t : c.tips) consider(t);
    } else {
        for_each_cell(lo, hi, [&](std::uint64_t key) {
            if (const auto cell = c.tip_grid.find(key); cell != c.tip_grid.end())
                for (auto k : cell->second) consider(c.tips[k]);
        });
    }
    if (!best) return std::nullopt;
    return *best;
}

std::uint64_t FeatureCurves::cell_key(const Vec3& x) const {
    const auto c = cell_of(x);
    return pack(c[0], c[1], c[2]);
}

void FeatureCurves::finalize() {
    double total = 0;
    std::size_t n = 0;
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max());
    for (const auto& [key, c] : curves_)
        for (const auto& s : c.segments) {
            total += (s[1] - s[0]).norm();
            ++n;
            lo = lo.cwiseMin(s[0]).cwiseMin(s[1]);
        }
    if (n == 0) return;
    cell_ = std::max(2.0 * total / static_cast<double>(n), 1e-12);
    origin_ = lo;
    for (auto& [key, c] : curves_) {
        c.grid.clear();
        for (std::uint32_t k = 0; k < c.segments.size(); ++k) {
            // register the segment in every cell its bounding box touches
            const auto& s = c.segments[k];
            for_each_cell(s[0].cwiseMin(s[1]), s[0].cwiseMax(s[1]), [&](std::uint64_t key) { c.grid[key].push_back(k); });
        }
        c.tips = find_tips(c.segments);
        c.tip_grid.clear();
        for (std::uint32_t k = 0; k < c.tips.size(); ++k) c.tip_grid[cell_key(c.tips[k])].push_back(k);
    }
}

std::optional<Vec3> FeatureCurves::project(const std::vector<Label>& labels, const Vec3& x) const {
    const auto it = curves_.find(labels);
    if (it == curves_.end()) return std::nullopt;
    const Curve& c = it->second;
    const auto [ci, cj, ck] = cell_of(x);
    double best = std::numeric_limits<double>::max();
    Vec3 result;
    for (int r = 1; r <= 3 && best == std::numeric_limits<double>::max(); ++r)
        for (auto i = ci - r; i <= ci + r; ++i)
            for (auto j = cj - r; j <= cj + r; ++j)
                for (auto l = ck - r; l <= ck + r; ++l) {
                    const auto cell = c.grid.find(pack(i, j, l));
                    if (cell == c.grid.end()) continue;
                    for (auto k : cell->second) {
                        const Vec3 y = closest_on_segment(x, c.segments[k][0], c.segments[k][1]);
                        const double d = (y - x).squaredNorm();
                        if (d < best) { best = d; result = y; }
                    }
                }
    if (best == std::numeric_limits<double>::max()) return std::nullopt;
    return result;
}

}  // namespace mavr
