#include "remesh/low_quality.hpp"

#include "geometry/tet_shape.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace mavr {

namespace {

/// Union-find over the low-quality tets, joined through shared vertices.
class Places {
public:
    explicit Places(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), std::size_t{0}); }
    std::size_t find(std::size_t i) {
        while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
        return i;
    }
    void join(std::size_t a, std::size_t b) {
        a = find(a), b = find(b);
        if (a != b) parent_[std::max(a, b)] = std::min(a, b);  // the smaller index: deterministic
    }

private:
    std::vector<std::size_t> parent_;
};

struct Bad {
    TetId tet;
    double angle;      ///< min dihedral, degrees
    double size;       ///< longest edge / local target
    bool on_features;  ///< no volume vertex
};

}  // namespace

LowQualitySummary find_low_quality(const ops::OpContext& ctx, double min_angle) {
    const TetMesh& mesh = ctx.mesh;
    LowQualitySummary out;
    out.threshold = min_angle;
    std::vector<Bad> bad;
    // A tet whose dihedral angles all have a sine of at least sin(min_angle)
    // has them all within [min_angle, 180 - min_angle]: no angle to compute
    // (min_dihedral in remesher.cpp argues the same).
    const double sin_min = min_angle < 90.0 ? std::sin(min_angle * 3.14159265358979323846 / 180.0) : 2.0;
    mesh.for_each_tet([&](TetId t) {
        if (!ctx.is_material(t)) return;
        const auto c = mesh.corners(t);
        if (min_sin_dihedral(c) >= sin_min) return;
        const double angle = min_dihedral_degrees(c[0], c[1], c[2], c[3]);
        if (!(angle < min_angle)) return;
        bool on_features = true, on_junctions = true;
        for (int k = 0; k < 4; ++k) {
            const VertexKind kind = ctx.kind(mesh.vertex(t, k));
            on_features = on_features && kind != VertexKind::Volume;
            on_junctions = on_junctions && (kind == VertexKind::Feature || kind == VertexKind::Corner);
        }
        double size = 0.0;
        for (int a = 0; a < 4; ++a)
            for (int b = a + 1; b < 4; ++b) size = std::max(size, (c[a] - c[b]).norm() / ctx.target_at(c[a], c[b]));
        ++out.tets;
        out.on_features += on_features ? 1 : 0;
        out.on_junctions += on_junctions ? 1 : 0;
        out.not_remeshed += ctx.editable(t) ? 0 : 1;
        bad.push_back({t, angle, size, on_features});
    });
    Places places(bad.size());
    std::unordered_map<std::uint32_t, std::size_t> first_at;  // vertex -> the first bad tet on it
    for (std::size_t i = 0; i < bad.size(); ++i)
        for (int k = 0; k < 4; ++k) {
            const auto [it, fresh] = first_at.emplace(mesh.vertex(bad[i].tet, k).index(), i);
            if (!fresh) places.join(i, it->second);
        }
    std::unordered_map<std::size_t, std::size_t> place_of;  // root -> its place in out.worst (first tet order)
    for (std::size_t i = 0; i < bad.size(); ++i) {
        const auto [it, fresh] = place_of.try_emplace(places.find(i), out.worst.size());
        if (fresh) out.worst.push_back({.on_features = true});
        LowQualityPlace& p = out.worst[it->second];
        const auto c = mesh.corners(bad[i].tet);
        p.center += (c[0] + c[1] + c[2] + c[3]) / 4.0;
        ++p.tets;
        p.min_dihedral = std::min(p.min_dihedral, bad[i].angle);
        p.size = std::max(p.size, bad[i].size);
        p.on_features = p.on_features && bad[i].on_features;
    }
    out.places = out.worst.size();
    for (LowQualityPlace& p : out.worst) p.center /= double(p.tets);
    std::stable_sort(out.worst.begin(), out.worst.end(),
                     [](const LowQualityPlace& a, const LowQualityPlace& b) { return a.min_dihedral < b.min_dihedral; });
    if (out.worst.size() > LowQualitySummary::kReported) out.worst.resize(LowQualitySummary::kReported);
    return out;
}

std::string describe(const LowQualitySummary& s) {
    if (s.tets == 0) return fmt::format("quality: no material tet under {:g} degrees", s.threshold);
    std::string line = fmt::format(
        "quality: {} tet{} under {:g} degrees in {} place{}, {} with every vertex on an interface, junction or corner "
        "(the kept feature complex holds their shape: input features smaller than the target, the paper's section 6)",
        s.tets, s.tets == 1 ? "" : "s", s.threshold, s.places, s.places == 1 ? "" : "s", s.on_features);
    if (s.not_remeshed > 0) line += fmt::format(", {} in materials not remeshed", s.not_remeshed);
    line += "; worst:";
    for (std::size_t i = 0; i < std::min<std::size_t>(3, s.worst.size()); ++i) {
        const LowQualityPlace& p = s.worst[i];
        line += fmt::format("{} {:.1f} degrees at ({:.4g}, {:.4g}, {:.4g}) ({} tet{}, {:.2f} of the target{})", i ? "," : "",
                            p.min_dihedral, p.center.x(), p.center.y(), p.center.z(), p.tets, p.tets == 1 ? "" : "s",
                            p.size, p.on_features ? ", on the feature complex" : "");
    }
    return line;
}

}  // namespace mavr
