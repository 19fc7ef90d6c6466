// The clean-up options of `convert` and `remesh` (issue 6): small components
// merged and voxel diagonal contacts resolved before remeshing, off by
// default (exact topology preservation stays the default). Kept apart from
// main.cpp so that each command only adds the options and one load call.
#pragma once

#include "cli/input.hpp"

#include <mavr/cleanup.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <iosfwd>
#include <optional>
#include <string>

namespace mavr::cli {

/// The uniform target of the command, for --min-component-size.
struct TargetLength {
    double size = 0.0;      ///< --size (absolute)
    double size_rel = 0.0;  ///< --size-rel (times the input's mean boundary edge length)
};

/// Whether a command has a target edge length, which --min-component-size
/// is relative to.
enum class HasTarget { No, Yes };

struct CleanupCliOptions {
    double min_volume = 0.0, min_size = 0.0;
    bool fix_diagonal_contacts = false;

    /// With a target, --min-component-size is offered too.
    void add_to(CLI::App& app, HasTarget target);
    bool active() const;

private:
    CLI::Option* volume_option_ = nullptr;
    CLI::Option* size_option_ = nullptr;
};

struct CleanInput {
    MeshData mesh;
    std::optional<CleanupReport> report;  ///< when a clean-up option was given
    double min_component_size = 0.0;      ///< the relative bound, when given
    double target_edge_length = 0.0;      ///< the target it was relative to
    /// The "cleanup" entry of --report (null without clean-up).
    nlohmann::json json() const;
};

/// load_input, then the clean-up when asked: on the voxels for an image (before
/// the naive mesh), on the tets for a mesh. Prints the report summary on `log`
/// (if not null). Throws mavr::Error naming the option and value.
CleanInput load_clean_input(const std::string& path, const ImageInputOptions& image, const CleanupCliOptions& cleanup,
                            const TargetLength& target, std::ostream* log);

}  // namespace mavr::cli
