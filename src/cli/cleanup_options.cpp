// The clean-up options of the command line (issue 6) and the load that
// applies them: see cleanup_options.hpp and include/mavr/cleanup.hpp.
#include "cli/cleanup_options.hpp"

#include <mavr/io.hpp>
#include <mavr/remesh.hpp>

#include <fmt/format.h>

#include <cmath>
#include <ostream>

namespace mavr::cli {
namespace {

void check_non_negative(double v, const char* option) {
    if (!(v >= 0) || !std::isfinite(v)) throw Error(fmt::format("{}: must be a finite number >= 0 (got {})", option, v));
}

}  // namespace

void CleanupCliOptions::add_to(CLI::App& app, HasTarget target) {
    volume_option_ = app.add_option("--min-component-volume", min_volume,
                                    "Clean-up: merge every face-connected component of a material whose volume is "
                                    "below V into the neighbouring label sharing the largest interface (background "
                                    "included); for images on the 6-connected voxel islands");
    if (target == HasTarget::Yes) {
        size_option_ = app.add_option("--min-component-size", min_size,
                                      "Clean-up: the same with the bound S x (target edge length)^3");
        size_option_->excludes(volume_option_);
    }
    app.add_flag("--fix-diagonal-contacts", fix_diagonal_contacts,
                 "Clean-up, images: voxels of one label touching only along an edge or at a vertex are connected "
                 "(materials) or separated (background) by relabelling a voxel (see README)");
}

bool CleanupCliOptions::active() const {
    return fix_diagonal_contacts || (volume_option_ && volume_option_->count() > 0) ||
           (size_option_ && size_option_->count() > 0);
}

nlohmann::json CleanInput::json() const {
    if (!report) return nullptr;
    nlohmann::json j = to_json(*report);
    if (min_component_size > 0) {
        j["min_component_size"] = min_component_size;
        j["target_edge_length"] = target_edge_length;
    }
    return j;
}

CleanInput load_clean_input(const std::string& path, const ImageInputOptions& image, const CleanupCliOptions& cleanup,
                            const TargetLength& target, std::ostream* log) {
    CleanInput in;
    if (!cleanup.active()) {
        in.mesh = load_input(path, image);
        return in;
    }
    check_non_negative(cleanup.min_volume, "--min-component-volume");
    check_non_negative(cleanup.min_size, "--min-component-size");
    // The bound, from the input as read (before any change).
    auto bound_for = [&](const MeshData& before) {
        if (!(cleanup.min_size > 0)) return cleanup.min_volume;
        in.min_component_size = cleanup.min_size;
        if (target.size > 0) in.target_edge_length = target.size;
        else if (target.size_rel > 0) in.target_edge_length = target.size_rel * mean_boundary_edge_length(before);
        else throw Error("--min-component-size: needs the target edge length (--size or --size-rel)");
        return cleanup.min_size * std::pow(in.target_edge_length, 3);
    };
    CleanupReport report;
    if (is_image_path(path)) {
        const NaiveMeshOptions given = image.resolve();
        LabelImage labels = map_image_labels(read_label_image(path), given);
        NaiveMeshOptions mapped;  // labels are mapped already: background 0, no relabel
        mapped.crop = given.crop;
        mapped.margin = given.margin;
        MeshData before = naive_mesh(labels, mapped);
        report = clean_label_image(labels, {.min_component_volume = bound_for(before),
                                            .fix_diagonal_contacts = cleanup.fix_diagonal_contacts});
        in.mesh = report.changed() ? naive_mesh(labels, mapped) : before;
        record_before_after(report, before, in.mesh);
    } else {
        if (cleanup.fix_diagonal_contacts)
            throw Error(fmt::format("--fix-diagonal-contacts: applies to label images, and {} is a tet mesh", path));
        in.mesh = read_mesh(path);
        report = remove_small_components(in.mesh, {.min_component_volume = bound_for(in.mesh)});
    }
    if (log) *log << to_text(report);
    in.report = std::move(report);
    return in;
}

}  // namespace mavr::cli
