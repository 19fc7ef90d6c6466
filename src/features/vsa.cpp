// Variational Shape Approximation (Cohen-Steiner, Alliez, Desbrun 2004) of the
// outer boundary facets, as Faraj et al. 2016 (section 4.8) use it to find
// the closed creases of the domain:
//   metric     L2,1: E(f, P) = area(f) |n_f - N_P|^2
//   partition  flooding from one seed facet per proxy with one priority queue
//              of (error, facet, proxy), smallest first
//   fitting    N_P = normalized area-weighted mean of the region's normals;
//              the new seed of a region is its facet of smallest error
//   insertion  a new proxy seeded at the worst facet of the worst region,
//              until the proxy count or the error bound is reached
// Every tie is broken by index, so the result is deterministic. Afterwards,
// adjacent regions whose common border is not sharp (fewer than 3/4 of its
// edges with a normal angle above merge_angle) are merged, smoothest first: a
// curved surface approximated by several planar proxies is one region again,
// and only sharp borders stay (the sharp edges of a merged border are kept by
// the caller as open creases).
#include "features/features.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <tuple>

namespace mavr::features {

namespace {

struct Vsa {
    const OuterBoundary& b;
    std::vector<Vec3> proxy;          // proxy normals
    std::vector<std::size_t> seed;    // seed facet per proxy
    std::vector<int> region;

    double error(std::size_t f, std::size_t p) const { return b.area[f] * (b.normal[f] - proxy[p]).squaredNorm(); }

    void partition() {
        region.assign(b.size(), -1);
        using Item = std::tuple<double, std::size_t, std::size_t>;  // error, facet, proxy
        std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
        auto push_neighbours = [&](std::size_t f, std::size_t p) {
            for (int k = 0; k < 3; ++k) {
                const int g = b.neighbor[f][k];
                if (g >= 0 && region[static_cast<std::size_t>(g)] < 0)
                    queue.push({error(static_cast<std::size_t>(g), p), static_cast<std::size_t>(g), p});
            }
        };
        for (std::size_t p = 0; p < seed.size(); ++p) region[seed[p]] = static_cast<int>(p);
        for (std::size_t p = 0; p < seed.size(); ++p) push_neighbours(seed[p], p);
        while (!queue.empty()) {
            const auto [e, f, p] = queue.top();
            queue.pop();
            if (region[f] >= 0) continue;
            region[f] = static_cast<int>(p);
            push_neighbours(f, p);
        }
    }

    void fit() {
        std::vector<Vec3> sum(proxy.size(), Vec3::Zero());
        for (std::size_t f = 0; f < b.size(); ++f) sum[static_cast<std::size_t>(region[f])] += b.area[f] * b.normal[f];
        for (std::size_t p = 0; p < proxy.size(); ++p)
            if (sum[p].norm() > 0) proxy[p] = sum[p].normalized();
        std::vector<double> best(proxy.size(), std::numeric_limits<double>::infinity());
        for (std::size_t f = 0; f < b.size(); ++f) {
            const auto p = static_cast<std::size_t>(region[f]);
            const double e = error(f, p) / std::max(b.area[f], 1e-300);  // per area: the facet most like its proxy
            if (e < best[p]) {
                best[p] = e;
                seed[p] = f;
            }
        }
    }

    double total_error() const {
        double e = 0;
        for (std::size_t f = 0; f < b.size(); ++f) e += error(f, static_cast<std::size_t>(region[f]));
        return e;
    }

    void lloyd(int iterations) {
        for (int it = 0; it < iterations; ++it) {
            const std::vector<int> before = region;
            partition();
            fit();
            if (region == before) break;
        }
    }

    /// Seeds a new proxy at the worst facet of the worst region; false if no
    /// region has any error left.
    bool insert() {
        std::vector<double> region_error(proxy.size(), 0.0);
        for (std::size_t f = 0; f < b.size(); ++f) region_error[static_cast<std::size_t>(region[f])] += error(f, static_cast<std::size_t>(region[f]));
        const auto worst = static_cast<std::size_t>(std::max_element(region_error.begin(), region_error.end()) - region_error.begin());
        if (region_error[worst] <= 0) return false;
        std::size_t facet = b.size();
        double worst_facet = -1;
        for (std::size_t f = 0; f < b.size(); ++f)
            if (static_cast<std::size_t>(region[f]) == worst && error(f, worst) > worst_facet && f != seed[worst]) {
                worst_facet = error(f, worst);
                facet = f;
            }
        if (facet == b.size()) return false;
        proxy.push_back(b.normal[facet]);
        seed.push_back(facet);
        return true;
    }
};

// Merges adjacent regions whose border is smooth, smoothest border first.
std::vector<int> merge_smooth(const OuterBoundary& b, std::vector<int> region, double merge_angle) {
    if (merge_angle <= 0) return region;
    while (true) {
        // length-weighted mean angle over the border of every pair of regions
        struct Border { double edges = 0, sharp = 0, angle = 0; };
        std::map<std::pair<int, int>, Border> border;
        for (std::size_t f = 0; f < b.size(); ++f)
            for (int k = 0; k < 3; ++k) {
                const int g = b.neighbor[f][k];
                if (g < 0 || static_cast<std::size_t>(g) < f) continue;
                const int r = region[f], s = region[static_cast<std::size_t>(g)];
                if (r == s) continue;
                auto& acc = border[{std::min(r, s), std::max(r, s)}];
                const double a = b.angle(f, k);
                acc.edges += 1;
                acc.sharp += a > merge_angle ? 1 : 0;
                acc.angle += a;
            }
        constexpr double kSharpFraction = 0.75;  // a border at least this sharp is a crease
        std::pair<double, double> best{kSharpFraction, 0.0};
        std::pair<int, int> pick{-1, -1};
        for (const auto& [key, acc] : border) {
            const std::pair<double, double> score{acc.sharp / acc.edges, acc.angle / acc.edges};
            if (score < best) {
                best = score;
                pick = key;
            }
        }
        if (pick.first < 0) break;
        for (int& r : region)
            if (r == pick.second) r = pick.first;
    }
    // renumber by first facet
    std::map<int, int> renumber;
    for (int& r : region) {
        const auto [it, inserted] = renumber.try_emplace(r, static_cast<int>(renumber.size()));
        r = it->second;
    }
    return region;
}

}  // namespace

VsaResult segment_vsa(const OuterBoundary& b, const VsaOptions& options) {
    VsaResult result;
    if (b.size() == 0) return result;
    Vsa vsa{b, {}, {}, {}};
    // One proxy per component of the facet graph, seeded at its first facet
    // (the components are numbered in the order of their first facets).
    const std::vector<int> component = segment_by_creases(b, {});
    for (std::size_t s = 0; s < b.size(); ++s)
        if (component[s] == static_cast<int>(vsa.seed.size())) {
            vsa.seed.push_back(s);
            vsa.proxy.push_back(b.normal[s]);
        }
    double total_area = 0;
    for (double a : b.area) total_area += a;
    const double bound = options.error > 0 ? options.error : 0.02;
    vsa.lloyd(options.lloyd_iterations);
    while (true) {
        const int n = static_cast<int>(vsa.proxy.size());
        const double err = vsa.total_error() / std::max(total_area, 1e-300);
        if (options.proxies > 0 ? n >= options.proxies : err <= bound) break;
        if (n >= options.max_proxies || !vsa.insert()) break;
        vsa.lloyd(options.lloyd_iterations);
    }
    result.proxies = static_cast<int>(vsa.proxy.size());
    result.error = vsa.total_error() / std::max(total_area, 1e-300);
    result.region = merge_smooth(b, vsa.region, options.merge_angle);
    result.regions = region_count(result.region);
    return result;
}

}  // namespace mavr::features
