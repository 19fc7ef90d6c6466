// The quality report of a labeled mesh, with the definitions of meshcheck
// (../shared/tools/meshcheck, stats()):
//   * material tets are those with label > 0 (if no label is positive, all
//     tets are one material); tets_background counts the others;
//   * dihedral statistics over all six angles of every material tet, histogram
//     in 18 bins of 10 degrees; per-tet min/max angle thresholds;
//   * radius ratio 3 r_in / R (Shewchuk 2002), histogram in 10 bins on [0, 1];
//   * inverted_or_flat: volume <= 0;
//   * edge lengths over the unique edges of the material tets; with a target
//     length L, the fraction of edges with 4/5 <= length / L <= 4/3;
//   * vertices: distinct vertices of the material tets;
//   * the topological signature (see signature.cpp).
// Histograms follow numpy.histogram with explicit edges: bin i holds
// e_i <= x < e_(i+1), the last bin also x == e_n, values outside are dropped;
// the radius-ratio edges are numpy.linspace(0, 1, 11), i.e. i * 0.1.
#include "report/complex_scan.hpp"
#include "report/tet_measures.hpp"

#include <mavr/quality.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace mavr {
namespace {

constexpr std::array<int, 5> kMinAngleThresholds{5, 10, 15, 20, 30};
constexpr std::array<int, 3> kMaxAngleThresholds{150, 160, 170};

class Histogram {
public:
    explicit Histogram(std::vector<double> edges)
        : edges_(std::move(edges)), counts_(edges_.size() - 1, 0),
          scale_(static_cast<double>(counts_.size()) / (edges_.back() - edges_.front())) {}

    void add(double x) {
        if (!(x >= edges_.front() && x <= edges_.back())) return;
        const auto last = static_cast<long>(counts_.size()) - 1;
        long i = std::clamp(static_cast<long>((x - edges_.front()) * scale_), 0L, last);
        while (i > 0 && x < edges_[i]) --i;
        while (i < last && x >= edges_[i + 1]) ++i;
        ++counts_[i];
    }

    const std::vector<std::size_t>& counts() const { return counts_; }

private:
    std::vector<double> edges_;
    std::vector<std::size_t> counts_;
    double scale_;
};

std::vector<double> dihedral_edges() {
    std::vector<double> e;
    for (int i = 0; i <= 180; i += 10) e.push_back(i);
    return e;
}

std::vector<double> radius_ratio_edges() {
    std::vector<double> e;
    for (int i = 0; i < 10; ++i) e.push_back(static_cast<double>(i) * 0.1);
    e.push_back(1.0);
    return e;
}

/// Neumaier-compensated sum, so that means agree with numpy's pairwise sums.
class Sum {
public:
    void add(double x) {
        const double t = sum_ + x;
        comp_ += std::abs(sum_) >= std::abs(x) ? (sum_ - t) + x : (x - t) + sum_;
        sum_ = t;
    }
    double value() const { return sum_ + comp_; }

private:
    double sum_ = 0.0, comp_ = 0.0;
};

class EdgeLengths final : public report::EdgeSink {
public:
    EdgeLengths(const std::vector<Vec3>& points, std::optional<double> target,
                const std::function<double(const Vec3&)>* sizing = nullptr)
        : points_(points), target_(target), sizing_(sizing && *sizing ? sizing : nullptr) {}

    void edge(std::uint32_t u, std::uint32_t v) override {
        const Vec3& p = points_[u];
        const Vec3& q = points_[v];
        const double dx = p.x() - q.x(), dy = p.y() - q.y(), dz = p.z() - q.z();
        const double len = std::sqrt((dx * dx + dy * dy) + dz * dz);
        min_ = std::min(min_, len);
        max_ = std::max(max_, len);
        sum_.add(len);
        ++count_;
        if (target_) {
            const double r = len / *target_;
            if (r >= 0.8 && r <= 4.0 / 3.0) ++within_;
            if (!sizing_) count_miss(r);
        }
        if (sizing_) {
            const double r = len / (*sizing_)(0.5 * (p + q));
            if (r >= 0.8 && r <= 4.0 / 3.0) ++within_local_;
            count_miss(r);
        }
    }

    void store(QualityReport& r) const {
        if (count_ == 0) return;
        r.edge_length_min = min_;
        r.edge_length_max = max_;
        r.edge_length_mean = sum_.value() / static_cast<double>(count_);
        if (target_) r.edges_within_target = static_cast<double>(within_) / static_cast<double>(count_);
        if (sizing_) r.edges_within_local_target = static_cast<double>(within_local_) / static_cast<double>(count_);
        if (target_ || sizing_) {
            r.edges_shorter_than_target = static_cast<double>(shorter_) / static_cast<double>(count_);
            r.edges_longer_than_target = static_cast<double>(longer_) / static_cast<double>(count_);
        }
    }

private:
    void count_miss(double r) {
        if (r < 0.8) ++shorter_;
        else if (r > 4.0 / 3.0) ++longer_;
    }

    const std::vector<Vec3>& points_;
    std::optional<double> target_;
    const std::function<double(const Vec3&)>* sizing_ = nullptr;
    std::size_t within_local_ = 0, shorter_ = 0, longer_ = 0;
    double min_ = std::numeric_limits<double>::infinity();
    double max_ = -std::numeric_limits<double>::infinity();
    Sum sum_;
    std::size_t count_ = 0, within_ = 0;
};

/// Element quality over the material tets.
class ElementStats {
public:
    ElementStats() : dihedral_(dihedral_edges()), radius_ratio_(radius_ratio_edges()) {}

    void add(const report::TetMeasures& m) {
        ++count_;
        if (m.vol6 / 6.0 <= 0) ++inverted_;
        double lo = m.angles[0], hi = m.angles[0];
        for (const double a : m.angles) {
            dihedral_.add(a);
            lo = std::min(lo, a);
            hi = std::max(hi, a);
        }
        angle_min_ = std::min(angle_min_, lo);
        angle_max_ = std::max(angle_max_, hi);
        for (std::size_t k = 0; k < kMinAngleThresholds.size(); ++k)
            if (lo < kMinAngleThresholds[k]) ++below_[k];
        for (std::size_t k = 0; k < kMaxAngleThresholds.size(); ++k)
            if (hi > kMaxAngleThresholds[k]) ++above_[k];
        radius_ratio_.add(m.radius_ratio);
        rr_min_ = std::min(rr_min_, m.radius_ratio);
        rr_sum_.add(m.radius_ratio);
    }

    void store(QualityReport& r) const {
        r.tets = count_;
        r.inverted_or_flat = inverted_;
        r.dihedral_hist = dihedral_.counts();
        r.radius_ratio_hist = radius_ratio_.counts();
        for (std::size_t k = 0; k < kMinAngleThresholds.size(); ++k)
            r.tets_min_dihedral_below[kMinAngleThresholds[k]] = below_[k];
        for (std::size_t k = 0; k < kMaxAngleThresholds.size(); ++k)
            r.tets_max_dihedral_above[kMaxAngleThresholds[k]] = above_[k];
        if (count_ == 0) return;
        r.dihedral_min = angle_min_;
        r.dihedral_max = angle_max_;
        r.radius_ratio_min = rr_min_;
        r.radius_ratio_mean = rr_sum_.value() / static_cast<double>(count_);
    }

private:
    Histogram dihedral_, radius_ratio_;
    std::size_t count_ = 0, inverted_ = 0;
    std::array<std::size_t, kMinAngleThresholds.size()> below_{};
    std::array<std::size_t, kMaxAngleThresholds.size()> above_{};
    double angle_min_ = std::numeric_limits<double>::infinity();
    double angle_max_ = -std::numeric_limits<double>::infinity();
    double rr_min_ = std::numeric_limits<double>::infinity();
    Sum rr_sum_;
};

}  // namespace

QualityReport quality_report(const MeshData& mesh, const QualityReportOptions& options) {
    const auto labels = report::effective_labels(mesh);
    QualityReport r;
    if (options.target_edge_length && *options.target_edge_length > 0)
        r.target_edge_length = options.target_edge_length;

    ElementStats elements;
    auto per_label = r.tets_per_label.end();
    for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
        const Label l = labels[t];
        if (l <= 0) {
            ++r.tets_background;
            continue;
        }
        if (per_label == r.tets_per_label.end() || per_label->first != l)
            per_label = r.tets_per_label.try_emplace(l, 0).first;
        ++per_label->second;
        const auto& q = mesh.tets[t];
        elements.add(report::tet_measures(mesh.points[q[0]], mesh.points[q[1]], mesh.points[q[2]],
                                          mesh.points[q[3]]));
    }
    elements.store(r);

    EdgeLengths lengths(mesh.points, r.target_edge_length, &options.sizing);
    auto scan = report::scan_complex(mesh, labels, &lengths);
    lengths.store(r);
    r.vertices = scan.vertices;
    r.signature = std::move(scan.signature);
    return r;
}

}  // namespace mavr
