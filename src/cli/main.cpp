// mavr command line: `info`, `convert`, `remesh`.
//
// Every failure the user can cause (bad file, bad option, impossible request)
// ends with one line "mavr: error: ..." naming the file, line or value, and a
// non-zero exit code; outputs are written atomically.
#include "cli/cleanup_options.hpp"
#include "cli/input.hpp"
#include "io/atomic_file.hpp"

#include <mavr/features.hpp>
#include <mavr/io.hpp>
#include <mavr/quality.hpp>
#include <mavr/remesh.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <new>

namespace mavr::cli {
namespace {

struct ReportOutputs {
    std::string json, svg;
    void add_to(CLI::App& app) {
        app.add_option("--report", json, "Write the quality and topology report as JSON to this file");
        app.add_option("--svg", svg, "Write the dihedral-angle and radius-ratio histograms as an SVG picture");
    }
    /// `cleanup`: the clean-up report, written under "cleanup" when not null.
    void write(const QualityReport& report, const std::string& title, const nlohmann::json& cleanup = nullptr) const {
        if (!json.empty()) {
            nlohmann::json j = to_json(report);
            if (!cleanup.is_null()) j["cleanup"] = cleanup;
            io::write_text_atomically(json, j.dump(1) + "\n");
        }
        if (!svg.empty()) io::write_text_atomically(svg, to_svg(report, title));
    }
};

// ---- info ------------------------------------------------------------------
struct InfoCommand {
    std::string input;
    double target = 0.0;
    ImageInputOptions image;
    ReportOutputs outputs;

    void add_to(CLI::App& root) {
        auto* app = root.add_subcommand("info", "Print quality, edge-length and topology statistics of a mesh or image");
        app->add_option("input", input, "Tet mesh (.mesh .meshb .vtu .vtk .msh) or label image (.inr[.gz] .nii[.gz] .nrrd .nhdr .mha .mhd)")
            ->required();
        app->add_option("--target", target, "Target edge length: also report the fraction of edges in [4/5, 4/3] of it")
            ->check(CLI::PositiveNumber);
        image.add_to(*app);
        outputs.add_to(*app);
        app->callback([this] { run(); });
    }
    void run() const {
        const MeshData mesh = load_input(input, image);
        QualityReportOptions options;
        if (target > 0) options.target_edge_length = target;
        const QualityReport report = quality_report(mesh, options);
        std::cout << input << "\n" << to_text(report);
        outputs.write(report, input);
    }
};

// ---- convert ---------------------------------------------------------------
struct ConvertCommand {
    std::string input, output;
    ImageInputOptions image;
    CleanupCliOptions cleanup;

    void add_to(CLI::App& root) {
        auto* app = root.add_subcommand("convert", "Convert between mesh formats, or mesh a label image (naive 5-tet mesh)");
        app->add_option("input", input, "Tet mesh or label image")->required();
        app->add_option("output", output, "Output mesh (.mesh .meshb .vtu .msh); background tets are kept")->required();
        image.add_to(*app);
        cleanup.add_to(*app, false);
        app->callback([this] { run(); });
    }
    void run() const {
        const MeshData mesh = load_clean_input(input, image, cleanup, {}, &std::cerr).mesh;
        write_mesh(output, mesh);
        std::cerr << fmt::format("mavr: wrote {} ({} vertices, {} tets)\n", output, mesh.points.size(), mesh.tets.size());
    }
};

// ---- remesh ----------------------------------------------------------------
struct RemeshCommand {
    std::string input, output;
    double size = 0.0, size_rel = 0.0;
    RemeshOptions options;
    std::string projection = "auto";
    std::string labels;
    bool keep_imaginary = false, no_layer = false, no_slivers = false, quiet = false;
    std::string features = "none", feature_curves, write_features;
    bool no_open_creases = false;
    ImageInputOptions image;
    CleanupCliOptions cleanup;
    ReportOutputs outputs;

    void add_to(CLI::App& root) {
        auto* app = root.add_subcommand("remesh", "Remesh to a target edge length, preserving every material, interface, "
                                                  "1-junction curve and corner");
        app->add_option("input", input, "Tet mesh or label image")->required();
        app->add_option("-o,--output", output, "Output mesh (.mesh .meshb .vtu .msh)")->required();
        auto* abs = app->add_option("--size", size, "Target edge length (absolute, in the mesh's units)")
                        ->check(CLI::PositiveNumber);
        auto* rel = app->add_option("--size-rel", size_rel,
                                    "Target edge length relative to the mean input boundary edge length (the paper's s)")
                        ->check(CLI::PositiveNumber);
        abs->excludes(rel);
        app->add_option("--iterations", options.iterations, "Split/collapse/flip/smooth iterations (default 5)")
            ->check(CLI::NonNegativeNumber);
        app->add_option("--cycles", options.cycles, "Flip+smooth cycles after the iterations (default 3)")
            ->check(CLI::NonNegativeNumber);
        app->add_option("--min-angle", options.min_angle,
"Quality bound in degrees (default 25): collapses and moves may lower the local minimum dihedral "
                        "angle only while it stays above it")
            ->check(CLI::Range(0.0, 70.0));
        app->add_option("--sliver-angle", options.sliver_angle,
                        "Sliver removal improves every tet whose minimum dihedral angle is below this (degrees, default 30)")
            ->check(CLI::Range(0.0, 70.0));
        app->add_flag("--no-sliver-removal", no_slivers, "Skip the final sliver removal");
        app->add_option("--projection", projection,
                        "Interface model: auto (PSS for voxel staircases, Hermite PSS otherwise), pss, hpss, none")
            ->check(CLI::IsMember({"auto", "pss", "hpss", "none"}));
        app->add_flag("--protect-boundaries", options.protect_boundaries,
                      "Freeze every interface exactly; only the volumes are remeshed");
        app->add_option("--labels", labels, "Remesh only these materials, e.g. 2,5 (the others are left untouched)");
        app->add_flag("--keep-imaginary", keep_imaginary, "Also write the background (label 0, imaginary) tets");
        app->add_flag("--no-imaginary-layer", no_layer,
                      "Do not add the imaginary layer around inputs that do not fill their convex hull");
        app->add_flag("-q,--quiet", quiet, "No progress on stderr");
        // features (issue 5)
        app->add_option("--features", features,
                        "Sharp creases of the outer boundary to preserve: none (default), angle (dihedral threshold), "
                        "vsa (Variational Shape Approximation regions)")
            ->check(CLI::IsMember({"none", "angle", "vsa"}));
        app->add_option("--feature-angle", options.features.angle,
                        "Crease angle in degrees between adjacent boundary facet normals (default 40); with vsa, "
                        "regions whose common border is smoother are merged (0: keep every proxy)")
            ->check(CLI::Range(0.0, 180.0));
        app->add_option("--vsa-proxies", options.features.vsa_proxies, "VSA: number of proxies (default: error bound)")
            ->check(CLI::PositiveNumber);
        app->add_option("--vsa-error", options.features.vsa_error,
                        "VSA: L2,1 error per unit area at which proxy insertion stops (default 0.02)")
            ->check(CLI::PositiveNumber);
        app->add_flag("--no-open-creases", no_open_creases,
                      "angle: drop crease edges that do not separate two regions (default: kept as polylines)");
        app->add_option("--feature-curves", feature_curves,
                        "User feature polylines and corners to preserve: a Medit file (Edges, Corners, "
                        "RequiredVertices) or the polyline text format (see README)");
        app->add_flag("--use-input-features", options.features.use_input_features,
                      "Preserve the input's own Medit Edges/Ridges/Corners/RequiredVertices (Gmsh/VTK lines and "
                      "vertices) as feature polylines and corners");
        app->add_flag("--freeze-feature-vertices", options.features.freeze_vertices,
                      "Keep the input feature vertices (user polylines, detected creases) exactly: they become corners");
        app->add_option("--write-features", write_features,
                        "Write the input's feature polylines (detected creases and user curves) to this file "
                        "(polyline text format, or Medit for .mesh)");
        image.add_to(*app);
        cleanup.add_to(*app, true);
        outputs.add_to(*app);
        app->callback([this] { run(); });
    }

    void run() {
        if (size <= 0 && size_rel <= 0) throw Error("remesh: give a target edge length with --size L or --size-rel S");
        mesh_format_from_path(output);  // fail on a bad output name before working
        const CleanInput cleaned = load_clean_input(input, image, cleanup, {size, size_rel}, quiet ? nullptr : &std::cerr);
        const MeshData& mesh = cleaned.mesh;
        options.target_edge_length = size;
        options.relative_size = size_rel;
        options.projection = projection == "pss"    ? ProjectionMode::Pss
                             : projection == "hpss" ? ProjectionMode::Hpss
                             : projection == "none" ? ProjectionMode::None
                                                    : ProjectionMode::Auto;
        if (!labels.empty()) options.only_labels = parse_label_list(labels, "--labels");
        options.imaginary_layer = !no_layer;
        options.sliver_removal = !no_slivers;
        if (!quiet) options.progress = &std::cerr;
        options.features.detection = features == "angle" ? FeatureDetection::Angle
                                     : features == "vsa" ? FeatureDetection::Vsa
                                                         : FeatureDetection::None;
        options.features.keep_open_creases = !no_open_creases;
        if (!feature_curves.empty()) options.features.curves = read_feature_file(feature_curves);
        if (!write_features.empty() && !options.features.active())
            throw Error("--write-features: no features requested (use --features, --feature-curves or --use-input-features)");
        const RemeshResult result = remesh(mesh, options, {.keep_imaginary = keep_imaginary});
        if (!write_features.empty()) write_feature_file(write_features, result.input_features);
        write_mesh(output, result.mesh);
        const QualityReport report = quality_report(result.mesh, {.target_edge_length = result.summary.target_edge_length});
        if (!quiet)
            std::cerr << fmt::format("mavr: wrote {} ({} tets, dihedral [{:.1f}, {:.1f}], {} inverted, {:.2f} s)\n",
                                     output, report.tets, report.dihedral_min, report.dihedral_max,
                                     report.inverted_or_flat, result.summary.seconds);
        outputs.write(report, output, cleaned.json());
    }
};

int run(int argc, char** argv) {
    CLI::App app{"mavr: multi-material adaptive volume remesher (Faraj, Thiery, Boubekeur 2016)", "mavr"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "mavr 0.1.0");
    InfoCommand info;
    ConvertCommand convert;
    RemeshCommand remesh_cmd;
    info.add_to(app);
    convert.add_to(app);
    remesh_cmd.add_to(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    return 0;
}

}  // namespace
}  // namespace mavr::cli

int main(int argc, char** argv) {
    try {
        return mavr::cli::run(argc, argv);
    } catch (const mavr::Error& e) {
        std::cerr << "mavr: error: " << e.what() << "\n";
    } catch (const std::bad_alloc&) {
        std::cerr << "mavr: error: out of memory\n";
    } catch (const std::exception& e) {
        std::cerr << "mavr: error: " << e.what() << "\n";
    }
    return 1;
}
