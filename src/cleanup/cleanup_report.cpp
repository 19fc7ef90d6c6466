// The clean-up report as JSON (the "cleanup" key of --report) and as a short
// text for stderr: every merged component and relabelled voxel, per-material
// volumes and the topological signature before and after (issue 6: nothing
// changes silently).
#include <mavr/cleanup.hpp>

#include <fmt/format.h>

#include <set>

namespace mavr {
namespace {

nlohmann::json volumes_json(const std::map<Label, double>& v) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [label, volume] : v) j[std::to_string(label)] = volume;
    return j;
}

/// Signature entries that differ, as "key: before -> after".
std::vector<std::string> signature_changes(const TopologySignature& a, const TopologySignature& b) {
    std::vector<std::string> out;
    auto cell = [](const TopologySignature::Cell* c) {
        return c ? fmt::format("{} comp., chi {}", c->components, c->euler) : std::string("absent");
    };
    auto compare_cells = [&](const auto& x, const auto& y, const char* what) {
        std::set<typename std::decay_t<decltype(x)>::key_type> keys;
        for (const auto& [k, _] : x) keys.insert(k);
        for (const auto& [k, _] : y) keys.insert(k);
        for (const auto& k : keys) {
            const auto ix = x.find(k), iy = y.find(k);
            const TopologySignature::Cell* cx = ix == x.end() ? nullptr : &ix->second;
            const TopologySignature::Cell* cy = iy == y.end() ? nullptr : &iy->second;
            if (cx && cy && *cx == *cy) continue;
            out.push_back(fmt::format("{} {}: {} -> {}", what, k, cell(cx), cell(cy)));
        }
    };
    compare_cells(a.labels, b.labels, "label");
    compare_cells(a.interfaces, b.interfaces, "interface");
    std::set<std::string> keys;
    for (const auto& [k, _] : a.polylines) keys.insert(k);
    for (const auto& [k, _] : b.polylines) keys.insert(k);
    for (const auto& k : keys) {
        const int x = a.polylines.contains(k) ? a.polylines.at(k) : 0, y = b.polylines.contains(k) ? b.polylines.at(k) : 0;
        if (x != y) out.push_back(fmt::format("polylines {}: {} -> {}", k, x, y));
    }
    if (a.corners != b.corners) out.push_back(fmt::format("corners: {} -> {}", a.corners, b.corners));
    return out;
}

}  // namespace

nlohmann::json to_json(const CleanupReport& r) {
    nlohmann::json merged = nlohmann::json::array();
    for (const auto& c : r.merged) {
        nlohmann::json j = {{"round", c.round},          {"first_element", c.first_element},
                            {"from", c.from},            {"to", c.to},
                            {"elements", c.elements},    {"volume", c.volume},
                            {"interface_area", c.interface_area}, {"boundary_area", c.boundary_area}};
        if (c.first_voxel[0] >= 0) j["first_voxel"] = c.first_voxel;
        merged.push_back(std::move(j));
    }
    nlohmann::json voxels = nlohmann::json::array();
    for (const auto& v : r.relabelled_voxels)
        voxels.push_back({{"round", v.round}, {"voxel", v.voxel}, {"from", v.from}, {"to", v.to},
                          {"contact_label", v.contact_label}, {"kind", v.kind}});
    std::map<Label, double> removed;  // volume that left each material
    for (const auto& c : r.merged) removed[c.from] += c.volume;
    return {{"domain", r.domain},
            {"min_component_volume", r.min_component_volume},
            {"fix_diagonal_contacts", r.fix_diagonal_contacts},
            {"components_merged", r.merged.size()},
            {"merged", merged},
            {"merged_volume_per_label", volumes_json(removed)},
            {"diagonal_contacts_found", r.diagonal_contacts_found},
            {"diagonal_contacts_remaining", r.diagonal_contacts_remaining},
            {"relabelled_voxels", voxels},
            {"removed_tets", r.removed_tets},
            {"dropped_sections", r.dropped_sections},
            {"volume_before", volumes_json(r.volume_before)},
            {"volume_after", volumes_json(r.volume_after)},
            {"signature_before", to_json(r.signature_before)},
            {"signature_after", to_json(r.signature_after)},
            {"signature_changes", signature_changes(r.signature_before, r.signature_after)}};
}

std::string to_text(const CleanupReport& r, std::size_t max_lines) {
    double volume = 0;
    std::size_t elements = 0;
    for (const auto& c : r.merged) volume += c.volume, elements += c.elements;
    const char* unit = r.domain == "voxels" ? "voxels" : "tets";
    std::string s = fmt::format("mavr: clean-up ({}): {} component(s) below volume {:g} merged ({} {}, volume {:g})",
                                r.domain, r.merged.size(), r.min_component_volume, elements, unit, volume);
    if (r.fix_diagonal_contacts)
        s += fmt::format("; {} diagonal contact(s) resolved by relabelling {} voxel(s), {} remaining",
                         r.diagonal_contacts_found, r.relabelled_voxels.size(), r.diagonal_contacts_remaining);
    if (r.removed_tets > 0) s += fmt::format("; {} tets merged into the outside deleted", r.removed_tets);
    s += "\n";
    std::size_t lines = 0;
    for (const auto& c : r.merged) {
        if (lines++ == max_lines) break;
        s += fmt::format("  round {}: component at {} {}: label {} -> {} ({} {}, volume {:g}, {:.0f}% of its "
                         "boundary shared)\n",
                         c.round, r.domain == "voxels" ? "voxel" : "tet",
                         r.domain == "voxels" ? fmt::format("({}, {}, {})", c.first_voxel[0], c.first_voxel[1],
                                                            c.first_voxel[2])
                                              : std::to_string(c.first_element + 1),
                         c.from, c.to, c.elements, unit, c.volume,
                         c.boundary_area > 0 ? 100.0 * c.interface_area / c.boundary_area : 0.0);
    }
    if (r.merged.size() > max_lines)
        s += fmt::format("  ... {} more merges in the --report JSON (\"cleanup\")\n", r.merged.size() - max_lines);
    const auto changes = signature_changes(r.signature_before, r.signature_after);
    if (changes.empty()) {
        s += "  topological signature unchanged\n";
    } else {
        s += fmt::format("  topological signature: {} entr{} changed", changes.size(), changes.size() == 1 ? "y" : "ies");
        for (std::size_t k = 0; k < changes.size() && k < 8; ++k) s += (k ? "; " : ": ") + changes[k];
        if (changes.size() > 8) s += "; ...";
        s += "\n";
    }
    return s;
}

}  // namespace mavr
