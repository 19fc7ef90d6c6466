// MLS model of the material interfaces, Faraj, Thiery, Boubekeur 2016
// ("Multi-Material Adaptive Volume Remesher", section 3.5): one point set
// surface per 2-junction, PSS (Alexa et al. 2001/2003) for aliased voxel
// boundaries, Hermite PSS (Alexa & Adamson 2009) otherwise. Sampling in
// mls_sampling.cpp, projection operators in mls_projection.cpp.
#include "geometry/mls_internal.hpp"

#include "geometry/closest_point.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mavr {

using detail::InterfaceModel;

struct MlsModel::Impl {
    Projection projection = Projection::None;
    double reach = 4.0;
    std::vector<InterfaceModel> interfaces;  ///< sorted by key
    std::size_t samples = 0;

    const InterfaceModel* find(InterfaceKey key) const {
        key = detail::normalized(key);
        const auto it = std::lower_bound(interfaces.begin(), interfaces.end(), key,
                                         [](const InterfaceModel& m, InterfaceKey k) { return m.key < k; });
        return it != interfaces.end() && it->key == key ? &*it : nullptr;
    }
};

namespace {

void check_options(const MlsOptions& o) {
    if (!(o.sample_spacing > 0.0) || !(o.hpss_support > 0.0) || !(o.pss_support > 0.0) || !(o.reach >= 1.0))
        throw Error(fmt::format("MLS options: sample_spacing ({}), hpss_support ({}), pss_support ({}) must be "
                                "positive and reach ({}) at least 1",
                                o.sample_spacing, o.hpss_support, o.pss_support, o.reach));
}

Projection resolve(Projection requested, const std::vector<Vec3>& points, const std::vector<BoundaryFacet>& facets) {
    if (requested != Projection::Auto) return requested;
    return is_voxel_staircase(points, facets) ? Projection::Pss : Projection::Hpss;
}

/// Grid cells of side 2h: a ball query always spans 2x2x2 cells; measured
/// 10-40% faster than cells of side h (27 cells, mostly empty lookups).
constexpr double kCellPerSupport = 2.0;

/// Grids the samples and stores them in cell order.
InterfaceModel make_model(detail::InterfaceSamples&& s, double support_factor) {
    InterfaceModel m;
    m.key = s.key;
    m.support = support_factor * s.spacing;
    const std::vector<std::uint32_t> order = m.grid.build(s.positions, kCellPerSupport * m.support);
    m.positions.reserve(order.size());
    for (std::uint32_t i : order) m.positions.push_back(s.positions[i]);
    s.positions = {};  // release before the next copy: lower peak memory
    m.normals.reserve(order.size());
    for (std::uint32_t i : order) m.normals.push_back(s.normals[i]);
    return m;
}

/// Flags the samples within kCreaseReach supports of a crease segment.
void mark_near_creases(InterfaceModel& m, std::span<const std::array<Vec3, 2>> creases) {
    const double r = MlsOptions::kCreaseReach * m.support;
    if (creases.empty() || m.positions.empty() || !(r > 0.0)) return;
    m.near_crease.assign(m.positions.size(), 0);
    bool any = false;
    for (const auto& [p, q] : creases) {
        // Boxes of side 2r along the segment, a step of r apart, cover its
        // r-neighbourhood.
        const int steps = int(std::min(1e6, std::ceil((q - p).norm() / r)));
        for (int k = 0; k <= steps; ++k) {
            const Vec3 c = p + (q - p) * (steps > 0 ? double(k) / steps : 0.0);
            m.grid.for_each_range(c - Vec3::Constant(r), c + Vec3::Constant(r), [&](std::uint32_t begin, std::uint32_t end) {
                for (std::uint32_t i = begin; i < end; ++i)
                    if (!m.near_crease[i] && (closest_on_segment(m.positions[i], p, q) - m.positions[i]).norm() < r) {
                        m.near_crease[i] = 1;
                        any = true;
                    }
            });
        }
    }
    if (!any) m.near_crease = {};
}

/// Keys only (Projection::None): has() answers, nothing is sampled.
std::vector<InterfaceModel> keys_only(const std::vector<BoundaryFacet>& facets) {
    std::vector<InterfaceKey> keys;
    for (const BoundaryFacet& f : facets) keys.push_back(detail::normalized(f.key));
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    std::vector<InterfaceModel> out(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i) out[i].key = keys[i];
    return out;
}

}  // namespace

MlsModel::MlsModel() : impl_(std::make_unique<Impl>()) {}
MlsModel::~MlsModel() = default;
MlsModel::MlsModel(MlsModel&&) noexcept = default;
MlsModel& MlsModel::operator=(MlsModel&&) noexcept = default;

MlsModel MlsModel::build(const std::vector<Vec3>& points, const std::vector<BoundaryFacet>& facets,
                         const MlsOptions& options) {
    check_options(options);
    MlsModel model;
    Impl& impl = *model.impl_;
    impl.projection = resolve(options.projection, points, facets);
    impl.reach = options.reach;
    if (impl.projection == Projection::None) {
        impl.interfaces = keys_only(facets);
        return model;
    }
    const bool pss = impl.projection == Projection::Pss;
    const detail::SamplingParams params{options.sample_spacing, !pss && options.phong_samples};
    auto sampled = detail::sample_interfaces(points, facets, params);
    impl.interfaces.reserve(sampled.size());
    for (auto& s : sampled) {
        impl.samples += s.positions.size();
        impl.interfaces.push_back(make_model(std::move(s), pss ? options.pss_support : options.hpss_support));
        mark_near_creases(impl.interfaces.back(), pss ? options.pss_creases : options.creases);
    }
    std::vector<std::vector<BoundaryFacet>> by_interface(impl.interfaces.size());
    for (const BoundaryFacet& f : facets)
        if (const InterfaceModel* m = impl.find(f.key)) by_interface[m - impl.interfaces.data()].push_back(f);
    for (std::size_t i = 0; i < by_interface.size(); ++i)
        impl.interfaces[i].staircase = is_voxel_staircase(points, by_interface[i]);
    return model;
}

Projection MlsModel::projection() const { return impl_->projection; }

bool MlsModel::has(InterfaceKey key) const { return impl_->find(key) != nullptr; }

std::optional<Vec3> MlsModel::project(const Vec3& p, InterfaceKey key, const Vec3& facing) const {
    const std::optional<MlsPoint> q = project_with_normal(p, key, facing);
    if (!q) return std::nullopt;
    return q->position;
}

std::optional<MlsPoint> MlsModel::project_with_normal(const Vec3& p, InterfaceKey key, const Vec3& facing) const {
    if (impl_->projection == Projection::None) return std::nullopt;
    const InterfaceModel* m = impl_->find(key);
    if (!m) return std::nullopt;
    detail::ProjectionParams params{impl_->projection, impl_->reach};
    if (!m->near_crease.empty() && facing.squaredNorm() > 0.0) {
        params.facing = facing.normalized();
        static const double min_facing_cos = std::cos(kFacingAngleDegrees * std::numbers::pi / 180.0);
        params.min_facing_cos = min_facing_cos;
        if (std::optional<MlsPoint> q = detail::project_onto(*m, p, params)) return q;
        params = {impl_->projection, impl_->reach};
    }
    return detail::project_onto(*m, p, params);
}

double MlsModel::support(InterfaceKey key) const {
    const InterfaceModel* m = impl_->find(key);
    return m ? m->support : 0.0;
}

std::vector<InterfaceKey> MlsModel::sampled_keys() const {
    std::vector<InterfaceKey> keys;
    for (const InterfaceModel& m : impl_->interfaces)
        if (!m.positions.empty()) keys.push_back(m.key);
    return keys;
}

std::span<const Vec3> MlsModel::samples(InterfaceKey key) const {
    const InterfaceModel* m = impl_->find(key);
    return m ? std::span<const Vec3>(m->positions) : std::span<const Vec3>();
}

void MlsModel::samples_in_box(InterfaceKey key, const Vec3& lo, const Vec3& hi, std::vector<Vec3>& out) const {
    const InterfaceModel* m = impl_->find(key);
    if (!m) return;
    m->grid.for_each_range(lo, hi, [&](std::uint32_t begin, std::uint32_t end) {
        for (std::uint32_t i = begin; i < end; ++i) {
            const Vec3& x = m->positions[i];
            if ((x.array() >= lo.array()).all() && (x.array() <= hi.array()).all()) out.push_back(x);
        }
    });
}

bool MlsModel::is_staircase(InterfaceKey key) const {
    const InterfaceModel* m = impl_->find(key);
    return m && m->staircase;
}

std::size_t MlsModel::num_samples() const { return impl_->samples; }

bool is_voxel_staircase(const std::vector<Vec3>& points, const std::vector<BoundaryFacet>& facets) {
    constexpr double axis_cos = 0.99619469809174553;  // cos 5 degrees
    double total = 0.0, aligned = 0.0;
    for (const BoundaryFacet& f : facets) {
        if (f.v[0] >= points.size() || f.v[1] >= points.size() || f.v[2] >= points.size()) continue;
        const Vec3& a = points[f.v[0]];
        const Vec3 c = (points[f.v[1]] - a).cross(points[f.v[2]] - a);
        const double len = c.norm();  // twice the area
        total += len;
        if (len > 0.0 && c.cwiseAbs().maxCoeff() >= axis_cos * len) aligned += len;
    }
    return total > 0.0 && aligned >= 0.9 * total;
}

}  // namespace mavr
