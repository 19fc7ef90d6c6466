// The small-component merge shared by tet meshes and voxel images: a
// segmentation tool's "islands" filter (3D Slicer's Islands effect, the
// small-feature removal that Faraj et al. 2016, section 6, suggest as a
// preprocess), written once over an abstract cell complex.
//
// A Domain has cells 0..size()-1 with
//   double volume(std::size_t c) const;
//   template <class F> void for_each_face(std::size_t c, F f) const;
//       f(neighbour cell or kOutside, face area) for each face of c
// and the labels live in a separate vector. Components are maximal sets of
// cells of one label > 0 joined by faces. In each round the components below
// the bound are taken smallest first (volume, label, first cell); each is
// relabelled to the neighbouring label of largest shared area (ties: smaller
// label). A candidate next to a component changed (or waiting) earlier in the
// round waits for the next round, so that what each merge sees is exactly
// what a one-at-a-time smallest-first merge would see.
#pragma once

#include <mavr/cleanup.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <vector>

namespace mavr::cleanup {

inline constexpr std::size_t kOutside = std::numeric_limits<std::size_t>::max();

struct MergeSettings {
    double bound = 0.0;
    Label outside_label = kBackground;  ///< the label a face with no neighbour cell sees
    int first_round = 1;
};

struct MergeResult {
    std::vector<ComponentChange> changes;
    int rounds = 0;  ///< rounds that changed something
};

template <class Domain>
MergeResult merge_small_components(const Domain& domain, std::vector<Label>& labels, const MergeSettings& s) {
    constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    const std::size_t n = labels.size();
    MergeResult result;
    if (!(s.bound > 0)) return result;
    std::vector<std::uint32_t> comp(n);
    std::vector<std::size_t> order;  // cells grouped by component, in discovery order
    order.reserve(n);
    for (int round = s.first_round;; ++round) {
        // Components, numbered by their lowest cell.
        std::fill(comp.begin(), comp.end(), kNone);
        order.clear();
        struct Component { Label label; std::size_t begin, end; double volume; };
        std::vector<Component> comps;
        std::size_t material_cells = 0;
        for (std::size_t c0 = 0; c0 < n; ++c0) {
            if (labels[c0] <= 0 || comp[c0] != kNone) continue;
            const auto id = static_cast<std::uint32_t>(comps.size());
            Component k{labels[c0], order.size(), 0, 0.0};
            comp[c0] = id;
            order.push_back(c0);
            for (std::size_t q = k.begin; q < order.size(); ++q) {
                const std::size_t c = order[q];
                k.volume += domain.volume(c);
                domain.for_each_face(c, [&](std::size_t nb, double) {
                    if (nb != kOutside && comp[nb] == kNone && labels[nb] == k.label) {
                        comp[nb] = id;
                        order.push_back(nb);
                    }
                });
            }
            k.end = order.size();
            material_cells += k.end - k.begin;
            comps.push_back(k);
        }
        std::vector<std::uint32_t> candidates;
        for (std::uint32_t id = 0; id < comps.size(); ++id)
            if (comps[id].volume < s.bound) candidates.push_back(id);
        std::sort(candidates.begin(), candidates.end(), [&](std::uint32_t a, std::uint32_t b) {
            const Component &x = comps[a], &y = comps[b];
            if (x.volume != y.volume) return x.volume < y.volume;
            if (x.label != y.label) return x.label < y.label;
            return order[x.begin] < order[y.begin];
        });

        std::vector<char> touched(comps.size(), 0);
        bool changed = false;
        for (const std::uint32_t id : candidates) {
            const Component& k = comps[id];
            std::map<Label, double> area;
            std::vector<std::uint32_t> adjacent;
            double boundary = 0.0;
            for (std::size_t q = k.begin; q < k.end; ++q)
                domain.for_each_face(order[q], [&](std::size_t nb, double a) {
                    if (nb != kOutside && comp[nb] == id) return;
                    boundary += a;
                    if (nb == kOutside) {
                        area[s.outside_label] += a;
                        return;
                    }
                    area[labels[nb]] += a;
                    if (comp[nb] != kNone) adjacent.push_back(comp[nb]);
                });
            std::sort(adjacent.begin(), adjacent.end());
            adjacent.erase(std::unique(adjacent.begin(), adjacent.end()), adjacent.end());
            auto touch_neighbours = [&] {
                for (auto a : adjacent) touched[a] = 1;
            };
            if (touched[id]) {  // its neighbourhood changed this round: wait
                touch_neighbours();
                continue;
            }
            if (area.empty()) continue;  // nothing around it to merge into
            auto best = area.begin();    // largest area, ties to the smaller label (map order)
            for (auto it = area.begin(); it != area.end(); ++it)
                if (it->second > best->second) best = it;
            const Label to = best->first;
            const std::size_t cells = k.end - k.begin;
            if (to <= 0 && cells == material_cells) continue;  // the last material stays
            for (std::size_t q = k.begin; q < k.end; ++q) labels[order[q]] = to;
            if (to <= 0) material_cells -= cells;
            ComponentChange change;
            change.round = round;
            change.first_element = order[k.begin];
            change.from = k.label;
            change.to = to;
            change.elements = cells;
            change.volume = k.volume;
            change.interface_area = best->second;
            change.boundary_area = boundary;
            result.changes.push_back(change);
            touch_neighbours();
            changed = true;
        }
        if (!changed) break;
        ++result.rounds;
    }
    return result;
}

}  // namespace mavr::cleanup
