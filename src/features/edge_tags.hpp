// Tagged feature edges (Faraj et al. 2016, section 4.8 "Marked features",
// Table 2): user polylines are not junctions of labels, so their edges are
// tagged explicitly. Each tagged edge carries the id (>= 1) of its polyline;
// every polyline is a 1-junction of its own. The feature complex (build_star,
// classify) treats a tagged edge as a feature edge; split re-tags the two
// halves, collapse moves the tags of the vanishing vertex to the survivor,
// edge removal refuses tagged edges.
#pragma once

#include <mavr/ids.hpp>
#include <mavr/types.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

namespace mavr {

class EdgeTags {
public:
    bool empty() const { return tags_.empty(); }
    std::size_t size() const { return tags_.size(); }
    /// The polyline id of edge (a, b), 0 if it is not tagged.
    std::int32_t get(VertexId a, VertexId b) const {
        if (tags_.empty()) return 0;
        const auto it = tags_.find(key(a, b));
        return it == tags_.end() ? 0 : it->second;
    }
    void set(VertexId a, VertexId b, std::int32_t id) { tags_[key(a, b)] = id; }
    void erase(VertexId a, VertexId b) { tags_.erase(key(a, b)); }
    /// Edge (a, b) was split at m: a tagged edge's two halves carry its polyline id.
    void split(VertexId a, VertexId b, VertexId m) {
        if (const std::int32_t id = get(a, b)) {
            erase(a, b);
            set(a, m, id);
            set(m, b, id);
        }
    }
    /// Calls f(a, b, id) for every tagged edge, in increasing (a, b) order.
    template <class F> void for_each(F&& f) const {
        std::vector<std::pair<std::uint64_t, std::int32_t>> all(tags_.begin(), tags_.end());
        std::sort(all.begin(), all.end());
        for (const auto& [k, id] : all)
            f(VertexId(static_cast<std::uint32_t>(k >> 32)), VertexId(static_cast<std::uint32_t>(k & 0xffffffffu)), id);
    }
    /// The key under which FeatureCurves stores polyline `id` (label sets of
    /// junctions never start with this value).
    static std::vector<Label> curve_key(std::int32_t id) { return {std::numeric_limits<Label>::min(), id}; }

private:
    static std::uint64_t key(VertexId a, VertexId b) {
        std::uint64_t x = a.value, y = b.value;
        if (y < x) std::swap(x, y);
        return x << 32 | y;
    }
    std::unordered_map<std::uint64_t, std::int32_t> tags_;
};

}  // namespace mavr
