#include "geometry/feature_curves.hpp"

#include "geometry/closest_point.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mavr {

namespace {
std::uint64_t pack(std::int64_t i, std::int64_t j, std::int64_t k) {
    const auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1fffffu; };
    return (u(i) << 42) | (u(j) << 21) | u(k);
}
}  // namespace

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

std::uint64_t FeatureCurves::cell_key(const Vec3& x) const {
    const Vec3 c = (x - origin_) / cell_;
    return pack(static_cast<std::int64_t>(std::floor(c.x())), static_cast<std::int64_t>(std::floor(c.y())),
                static_cast<std::int64_t>(std::floor(c.z())));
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
            const Vec3 a = ((s[0].cwiseMin(s[1])) - origin_) / cell_, b = ((s[0].cwiseMax(s[1])) - origin_) / cell_;
            for (auto i = static_cast<std::int64_t>(std::floor(a.x())); i <= static_cast<std::int64_t>(std::floor(b.x())); ++i)
                for (auto j = static_cast<std::int64_t>(std::floor(a.y())); j <= static_cast<std::int64_t>(std::floor(b.y())); ++j)
                    for (auto l = static_cast<std::int64_t>(std::floor(a.z())); l <= static_cast<std::int64_t>(std::floor(b.z())); ++l)
                        c.grid[pack(i, j, l)].push_back(k);
        }
    }
}

std::optional<Vec3> FeatureCurves::project(const std::vector<Label>& labels, const Vec3& x) const {
    const auto it = curves_.find(labels);
    if (it == curves_.end()) return std::nullopt;
    const Curve& c = it->second;
    const Vec3 g = (x - origin_) / cell_;
    const auto ci = static_cast<std::int64_t>(std::floor(g.x())), cj = static_cast<std::int64_t>(std::floor(g.y())),
               ck = static_cast<std::int64_t>(std::floor(g.z()));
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
