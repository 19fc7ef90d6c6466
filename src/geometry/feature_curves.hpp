// The input's 1-junctions as polylines (segments grouped by the label set
// S(e) around them), with a closest-point query restricted to one junction:
// feature vertices slide along their curve and are put back exactly on the
// input curve (Faraj et al. 2016, section 4.5, feature vertices; projecting on
// the input polyline is exact where the paper averages MLS projections).
#pragma once

#include <mavr/types.hpp>

#include <array>
#include <map>
#include <optional>
#include <unordered_map>
#include <vector>

namespace mavr {

class FeatureCurves {
public:
    /// Adds segment (p, q) of the junction whose label set is `labels` (sorted).
    void add_segment(const std::vector<Label>& labels, const Vec3& p, const Vec3& q);
    /// Builds the spatial index; call once after all segments are added.
    void finalize();
    /// Closest point of the junction's curves to x, nullopt if the junction is
    /// unknown or has no segment within a few cells of x.
    std::optional<Vec3> project(const std::vector<Label>& labels, const Vec3& x) const;
    std::size_t num_segments() const;
    /// The segments of every junction, junction by junction.
    std::vector<std::array<Vec3, 2>> all_segments() const;

private:
    struct Curve {
        std::vector<std::array<Vec3, 2>> segments;
        std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
    };
    std::uint64_t cell_key(const Vec3& x) const;
    std::map<std::vector<Label>, Curve> curves_;
    double cell_ = 1.0;
    Vec3 origin_ = Vec3::Zero();
};

}  // namespace mavr
