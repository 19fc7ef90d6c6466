// The input's 1-junctions as polylines (segments grouped by the label set
// S(e) around them), with a closest-point query restricted to one junction:
// feature vertices slide along their curve and are put back exactly on the
// input curve (Faraj et al. 2016, section 4.5, feature vertices; projecting on
// the input polyline is exact where the paper averages MLS projections).
#pragma once

#include <mavr/types.hpp>

#include <array>
#include <functional>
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
    /// The sharp turn of the junction's curves (a curve vertex where the
    /// curve turns by more than kTipTurnDegrees) that is nearer to x than to
    /// a and b and within `reach` of x; the farthest from segment ab when
    /// several are. Where a remeshed curve vertex at x, between its curve
    /// neighbours a and b, should sit to keep the tip of the input curve (see
    /// the .cpp).
    std::optional<Vec3> tip_between(const std::vector<Label>& labels, const Vec3& x, const Vec3& a, const Vec3& b,
                                    double reach) const;
    /// Forgets the tips of the junctions (label sets, as in add_segment)
    /// `aliased` says are voxel staircases: their turns are the voxels', not
    /// the shape's.
    void clear_tips_if(const std::function<bool(const std::vector<Label>&)>& aliased);
    std::size_t num_segments() const;
    std::size_t num_tips() const;
    static constexpr double kTipTurnDegrees = 60.0;
    /// The segments of every junction, junction by junction.
    std::vector<std::array<Vec3, 2>> all_segments() const;

private:
    struct Curve {
        std::vector<std::array<Vec3, 2>> segments;
        std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
        std::vector<Vec3> tips;
        std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> tip_grid;
    };
    static std::vector<Vec3> find_tips(const std::vector<std::array<Vec3, 2>>& segments);
    std::array<std::int64_t, 3> cell_of(const Vec3& x) const;
    double count_cells(const Vec3& lo, const Vec3& hi) const;
    std::uint64_t cell_key(const Vec3& x) const;
    template <class F> void for_each_cell(const Vec3& lo, const Vec3& hi, F&& f) const;
    std::map<std::vector<Label>, Curve> curves_;
    double cell_ = 1.0;
    Vec3 origin_ = Vec3::Zero();
};

}  // namespace mavr
