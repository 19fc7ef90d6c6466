// mavr command line: `info`, `convert`, `remesh`.
//
// Every failure the user can cause (bad file, bad option, impossible request)
// ends with one line "mavr: error: ..." naming the file, line or value, and a
// non-zero exit code; outputs are written atomically.
#include "cli/cleanup_options.hpp"
#include "cli/input.hpp"
#include "cli/validators.hpp"
#include "io/atomic_file.hpp"

#include <mavr/features.hpp>
#include <mavr/io.hpp>
#include <mavr/quality.hpp>
#include <mavr/remesh.hpp>
#include <mavr/sizing.hpp>
#include <mavr/tet_mesh.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <new>

namespace mavr::cli {
namespace {

namespace fs = std::filesystem;

struct ReportOutputs {
    std::string json, svg;
    void add_to(CLI::App& app) {
        app.add_option("--report", json, "Write the quality and topology report as JSON to this file");
        app.add_option("--svg", svg, "Write the dihedral-angle and radius-ratio histograms as an SVG picture");
    }
    /// Before the work: the report files' folders exist and are writable.
    void check_writable() const {
        if (!json.empty()) io::check_writable(json);
        if (!svg.empty()) io::check_writable(svg);
    }
    /// `extra`: sections added to the JSON report (e.g. "cleanup", "remesh").
    void write(const QualityReport& report, const std::string& title, const nlohmann::json& extra = nullptr) const {
        if (!json.empty()) {
            nlohmann::json j = to_json(report);
            if (extra.is_object())
                for (const auto& [key, value] : extra.items()) j[key] = value;
            io::write_text_atomically(json, j.dump(1) + "\n");
        }
        if (!svg.empty()) io::write_text_atomically(svg, to_svg(report, title));
    }
};

/// The remesher's own record of a run: phases, collapse refusals, models used.
nlohmann::json summary_json(const RemeshSummary& s) {
    nlohmann::json phases = nlohmann::json::array();
    for (const RemeshPhaseStats& p : s.phases)
        phases.push_back({{"phase", p.phase}, {"iteration", p.iteration}, {"splits", p.splits},
                          {"collapses", p.collapses}, {"flips", p.flips}, {"moves", p.moves}, {"tets", p.tets},
                          {"min_dihedral", p.min_dihedral}, {"seconds", p.seconds},
                          {"operation_seconds",
                           {{"split", p.split_seconds}, {"collapse", p.collapse_seconds}, {"flip", p.flip_seconds},
                            {"smooth", p.smooth_seconds}}}});
    const LowQualitySummary& q = s.low_quality;
    nlohmann::json places = nlohmann::json::array();
    for (const LowQualityPlace& p : q.worst)
        places.push_back({{"center", {p.center.x(), p.center.y(), p.center.z()}}, {"tets", p.tets},
                          {"min_dihedral", p.min_dihedral}, {"size_over_target", p.size}, {"on_features", p.on_features}});
    const nlohmann::json low_quality = {{"threshold_deg", q.threshold}, {"tets", q.tets}, {"on_features", q.on_features},
                                        {"on_junctions", q.on_junctions}, {"not_remeshed", q.not_remeshed},
                                        {"places", q.places}, {"worst_places", places}};
    const RemeshSummary::PreprocessSeconds& pre = s.preprocess;
    const nlohmann::json preprocess = {{"imaginary_layer", pre.imaginary_layer}, {"sizing", pre.sizing},
                                       {"features", pre.features}, {"models", pre.models}, {"total", pre.total}};
    return {{"target_edge_length", s.target_edge_length}, {"imaginary_layer", s.imaginary_layer},
            {"projection", s.projection}, {"features", s.features}, {"preprocess_seconds", preprocess},
            {"phases", phases},
            {"collapse_attempts", s.collapse_attempts}, {"low_quality", low_quality}, {"seconds", s.seconds}};
}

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
            ->check(cli::positive());
        image.add_to(*app);
        outputs.add_to(*app);
        app->callback([this] { run(); });
    }
    void run() const {
        outputs.check_writable();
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
        cleanup.add_to(*app, HasTarget::No);
        app->callback([this] { run(); });
    }
    void run() const {
        io::check_writable(output);
        const MeshData mesh = load_clean_input(input, image, cleanup, {}, &std::cerr).mesh;
        write_mesh(output, mesh);
        std::cerr << fmt::format("mavr: wrote {} ({} vertices, {} tets)\n", output, mesh.points.size(), mesh.tets.size());
    }
};

// ---- remesh ----------------------------------------------------------------
/// Output name of step k (1-based) of n: the name itself for one step, else
/// "stem.stepK.ext" (out.mesh -> out.step1.mesh, out.step2.mesh, ...).
std::string step_output_name(const std::string& output, int k, int n) {
    if (n == 1) return output;
    const fs::path p(output);
    return (p.parent_path() / fmt::format("{}.step{}{}", p.stem().string(), k, p.extension().string())).string();
}

std::string signature_difference(const TopologySignature& a, const TopologySignature& b) {
    std::string d;
    auto add = [&](const std::string& s) { d += (d.empty() ? "" : "; ") + s; };
    if (a.labels != b.labels) add("materials");
    if (a.interfaces != b.interfaces) add("interfaces");
    if (a.polylines != b.polylines) add("1-junction curves");
    if (a.corners != b.corners) add(fmt::format("corners {} vs {}", a.corners, b.corners));
    if (a.nonmanifold_faces != b.nonmanifold_faces) add("non-manifold faces");
    return d;
}

struct RemeshCommand {
    std::string input, output, reference;
    std::vector<double> sizes, sizes_rel;
    RemeshOptions options;
    std::string projection = "auto";
    std::string labels;
    bool keep_imaginary = false, no_layer = false, no_slivers = false, quiet = false, session_layer = false;
    std::string features = "auto", feature_curves, write_features;
    bool no_open_creases = false;
    // sizing fields (mavr/sizing.hpp)
    SizingSpec spec;
    std::string label_sizes, sizing_image;
    std::vector<std::string> sizing_sol, regions;
    ImageInputOptions image;
    CleanupCliOptions cleanup;
    ReportOutputs outputs;

    void add_to(CLI::App& root) {
        auto* app = root.add_subcommand("remesh", "Remesh to a target edge length, preserving every material, interface, "
                                                  "1-junction curve and corner");
        app->add_option("input", input, "Tet mesh or label image")->required();
        app->add_option("-o,--output", output,
                        "Output mesh (.mesh .meshb .vtu .msh); with a list of sizes either one name (written as "
                        "NAME.step1.EXT, NAME.step2.EXT, ...) or one name per step, comma separated")
            ->required();
        auto* abs = app->add_option("--size", sizes,
                                    "Target edge length (absolute, in the mesh's units); a list 4,2,1 runs a session, "
                                    "each step from the previous output with the input as reference")
                        ->delimiter(',');
        auto* rel = app->add_option("--size-rel", sizes_rel,
                                    "Target edge length relative to the mean input boundary edge length (the paper's "
                                    "s); a list runs a session")
                        ->delimiter(',');
        abs->excludes(rel);
        app->add_option("--reference", reference,
                        "The original input (mesh or image) when INPUT is a previous output: the interface model, the "
                        "1-junction curves, l0, the sizing field and the creases (--features) come from it");
        auto* sb = app->add_option("--size-boundary", spec.boundary, "Adaptive: edge length l_B at the interfaces");
        auto* sv = app->add_option("--size-volume", spec.volume,
                                   "Adaptive: edge length l_V farthest from the interfaces (distance field)");
        auto* sbr = app->add_option("--size-boundary-rel", spec.boundary_rel, "Adaptive: l_B = S * l0 (Table 3's s_B)");
        auto* svr = app->add_option("--size-volume-rel", spec.volume_rel, "Adaptive: l_V = S * l_B (Table 3's s_V)");
        for (auto* o : {sb, sv, sbr, svr}) o->excludes(abs)->excludes(rel)->check(cli::positive());
        sb->excludes(sbr);
        sv->excludes(svr);
        app->add_option("--distance-grid", spec.distance_grid,
                        "Sizing grid: cells along the longest side of the enlarged bounding box (default 64)");
        app->add_option("--label-size", label_sizes, "Per-material edge length, e.g. 3=0.5,7=2");
        app->add_option("--sizing-image", sizing_image,
                        "Edge length as a scalar image (.inr .nii .nrrd .mha ...), physical coordinates, trilinear");
        app->add_option("--sizing-sol", sizing_sol,
                        "Edge length per vertex of a background tet mesh: MESH SOL (Medit .sol, SolAtVertices, one "
                        "scalar), interpolated in its tets")
            ->expected(2);
        app->add_option("--size-region", regions,
                        "Region with its own edge length: box:x0,y0,z0,x1,y1,z1=h or sphere:cx,cy,cz,r=h (repeatable)")
            ->expected(1)
            ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
        app->add_option("--gradation", spec.gradation,
                        "Limit size growth: h(y) <= h(x) + (G-1)|x-y| (MMG's hgrad, e.g. 1.3); 0: none. Default: 2 "
                        "with a distance field (--size-boundary/--size-volume), else none");
        app->add_option("--iterations", options.iterations,
                        "Split/collapse/flip/smooth iterations (default 5; with a sizing field whose sizes span a "
                        "factor R, 5 + ceil(log2 R))")
            ->check(CLI::Range(0, 1000));
        app->add_option("--cycles", options.cycles, "Cycles after the iterations: collapse, flip, smooth, no splits (default 3)")
            ->check(CLI::Range(0, 1000));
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
        app->add_flag("--session-imaginary-layer", session_layer,
                      "Sessions (--reference, size lists): always build the imaginary layer (by default a step from a "
                      "previous output first runs without it and is redone with it if the topology changes)");
        app->add_flag("-q,--quiet", quiet, "No progress on stderr");
        // features (issue 5)
        app->add_option("--features", features,
                        "Sharp creases of the outer boundary to preserve: auto (default: by angle, kept only when "
                        "every crease bounds a region and none turns sharply, as the edges of a box, a machined part "
                        "or an image's border), angle (dihedral threshold), vsa (Variational Shape Approximation "
                        "regions), none")
            ->check(CLI::IsMember({"none", "angle", "vsa", "auto"}));
        app->add_option("--feature-angle", options.features.angle,
                        "Crease angle in degrees between adjacent boundary facet normals (default 40); with vsa, "
                        "regions whose common border is smoother are merged (0: keep every proxy)")
            ->check(CLI::Range(0.0, 180.0));
        app->add_option("--vsa-proxies", options.features.vsa_proxies, "VSA: number of proxies (default: error bound)")
            ->check(cli::positive());
        app->add_option("--vsa-error", options.features.vsa_error,
                        "VSA: L2,1 error per unit area at which proxy insertion stops (default 0.02)")
            ->check(cli::positive());
        app->add_option("--min-crease-length", options.features.min_crease_length,
                        "Detected creases that dangle or close on themselves and are shorter than this many target "
                        "edge lengths are dropped: below the output's resolution (default 1; 0 keeps every crease)")
            ->check(cli::non_negative());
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
        cleanup.add_to(*app, HasTarget::Yes);
        outputs.add_to(*app);
        app->callback([this] { run(); });
    }

    void run() {
        for (double s : sizes)
            if (!(s > 0) || !std::isfinite(s)) throw Error(fmt::format("--size: the size must be positive (got {})", s));
        for (double s : sizes_rel)
            if (!(s > 0) || !std::isfinite(s)) throw Error(fmt::format("--size-rel: the size must be positive (got {})", s));
        if (!label_sizes.empty()) spec.label_sizes = parse_label_sizes(label_sizes);
        for (const auto& r : regions) spec.regions.push_back(parse_sizing_region(r));
        spec.validate();
        const bool fields = spec.has_distance() || spec.has_user_fields() || !sizing_image.empty() || !sizing_sol.empty();
        if (sizes.empty() && sizes_rel.empty() && !fields)
            throw Error("remesh: give a target edge length with --size L or --size-rel S (or a sizing field)");
        const int steps = static_cast<int>(std::max<std::size_t>(1, std::max(sizes.size(), sizes_rel.size())));
        // output names, checked before working
        std::vector<std::string> names;
        if (output.find(',') != std::string::npos) {
            for (std::string_view name : split(output, ',')) names.emplace_back(name);
            if (static_cast<int>(names.size()) != steps)
                throw Error(fmt::format("-o: {} output names for {} steps", names.size(), steps));
        } else {
            for (int k = 1; k <= steps; ++k) names.push_back(step_output_name(output, k, steps));
        }
        for (const auto& n : names) {
            mesh_format_from_path(n);
            io::check_writable(n);
        }
        outputs.check_writable();

        if (!sizing_image.empty()) {
            spec.image = read_scalar_image(sizing_image);
            spec.image_name = sizing_image;
        }
        if (!sizing_sol.empty()) {
            BackgroundSizing bg;
            bg.mesh = read_mesh(sizing_sol[0]);
            bg.values = read_medit_sol(sizing_sol[1], bg.mesh.points.size());
            bg.name = sizing_sol[1];
            spec.background = std::move(bg);
        }
        spec.validate();

        const CleanInput cleaned =
            load_clean_input(input, image, cleanup, {sizes.empty() ? 0.0 : sizes.back(), sizes_rel.empty() ? 0.0 : sizes_rel.back()},
                             quiet ? nullptr : &std::cerr);
        const MeshData& original = cleaned.mesh;  // the clean-up, if asked, is the new original
        MeshData reference_data;
        if (!reference.empty()) reference_data = load_input(reference, image);
        const MeshData& reference_mesh = reference.empty() ? original : reference_data;
        const TopologySignature reference_signature = topology_signature(reference_mesh);

        options.projection = projection == "pss"    ? ProjectionMode::Pss
                             : projection == "hpss" ? ProjectionMode::Hpss
                             : projection == "none" ? ProjectionMode::None
                                                    : ProjectionMode::Auto;
        if (!labels.empty()) options.only_labels = parse_label_list(labels, "--labels");
        options.imaginary_layer = !no_layer;
        options.sliver_removal = !no_slivers;
        if (!quiet) options.progress = &std::cerr;
        options.features.detection = features == "angle" ? FeatureDetection::Angle
                                     : features == "vsa"  ? FeatureDetection::Vsa
                                     : features == "auto" ? FeatureDetection::Auto
                                                          : FeatureDetection::None;
        options.features.keep_open_creases = !no_open_creases;
        if (!feature_curves.empty()) options.features.curves = read_feature_file(feature_curves);
        if (!write_features.empty() && !options.features.active())
            throw Error("--write-features: no features requested (use --features, --feature-curves or --use-input-features)");
        if (spec.needs_grid()) options.sizing_spec = std::make_shared<const SizingSpec>(spec);

        // A sequence refuses a smallest size the machine cannot hold before
        // its first step, not after writing the steps before it.
        if (steps > 1) {
            const double smallest = sizes.empty() ? *std::min_element(sizes_rel.begin(), sizes_rel.end()) *
                                                        mean_boundary_edge_length(reference_mesh)
                                                  : *std::min_element(sizes.begin(), sizes.end());
            check_uniform_target(original, smallest);
        }
        MeshData previous;
        bool topology_ok = true;
        for (int k = 0; k < steps; ++k) {
            options.target_edge_length = sizes.empty() ? 0.0 : sizes[k];
            options.relative_size = sizes_rel.empty() ? 0.0 : sizes_rel[k];
            // step 1 from the input (with the user's reference, if any); later steps from the previous output
            options.reference = !reference.empty() || k > 0 ? &reference_mesh : nullptr;
            if (!quiet && steps > 1)
                std::cerr << fmt::format("mavr: step {}/{}: {} {}\n", k + 1, steps, sizes.empty() ? "--size-rel" : "--size",
                                         sizes.empty() ? sizes_rel[k] : sizes[k]);
            const MeshData& step_input = k == 0 ? original : previous;
            struct Step {
                RemeshResult result;
                QualityReport report;
                std::string diff;
            };
            auto run_step = [&](bool layer) {
                RemeshOptions o = options;
                o.imaginary_layer = layer;
                Step st{remesh(step_input, o, {.keep_imaginary = keep_imaginary}), {}, {}};
                QualityReportOptions qo;
                if (st.result.summary.sizing_stats) qo.sizing = st.result.summary.sizing;
                else qo.target_edge_length = st.result.summary.target_edge_length;
                st.report = quality_report(st.result.mesh, qo);
                if (!same_topology(st.report.signature, reference_signature))
                    st.diff = signature_difference(st.report.signature, reference_signature);
                return st;
            };
            // A step from a previous output (no label-0 tets) first runs without the
            // imaginary layer: a layer built on the coarse boundary holds flat tets
            // that block the moves projecting the refined boundary onto the original's
            // MLS surface. If that changes the topology or leaves a complex that
            // cannot be rebuilt, the step is redone with the layer.
            const bool try_without_layer =
                options.reference && options.imaginary_layer && !session_layer &&
                std::none_of(step_input.tet_labels.begin(), step_input.tet_labels.end(), [](Label l) { return l == 0; });
            std::optional<Step> step;
            if (try_without_layer) {
                std::string why;
                try {
                    step = run_step(false);
                    if (!step->diff.empty()) why = "the topology changed (" + step->diff + ")";
                    else TetMesh::from_mesh_data(step->result.mesh);
                } catch (const Error& e) {
                    why = e.what();
                }
                if (!why.empty()) {
                    if (!quiet)
                        std::cerr << fmt::format("mavr: without the imaginary layer {}; step redone with it\n", why);
                    step.reset();
                }
            }
            if (!step) step = run_step(options.imaginary_layer);
            const RemeshResult& result = step->result;
            const QualityReport& report = step->report;
            const std::string& diff = step->diff;
            write_mesh(names[k], result.mesh);
            // later steps keep the interface model the first step resolved from the input
            if (k == 0 && options.projection == ProjectionMode::Auto)
                options.projection = result.summary.projection == "PSS"           ? ProjectionMode::Pss
                                     : result.summary.projection == "Hermite PSS" ? ProjectionMode::Hpss
                                                                                  : options.projection;
            // Later steps keep the creases step 1 found on the input (or the
            // remesher on the reference), as curves, or none when it found
            // none: a step from a previous output would otherwise look for
            // them on the reference again (its imaginary layer and the
            // detection: 0.6 s of hand's 1.0 s step 2).
            if (k == 0 && steps > 1 && options.features.detection != FeatureDetection::None) {
                if (!result.input_features.polylines.empty()) options.features.curves = result.input_features;
                options.features.detection = FeatureDetection::None;
            }
            topology_ok = topology_ok && diff.empty();
            if (!quiet) {
                const double within = report.edges_within_local_target ? *report.edges_within_local_target
                                      : report.edges_within_target   ? *report.edges_within_target
                                                                     : 0.0;
                std::cerr << fmt::format("mavr: wrote {} ({} tets, dihedral [{:.1f}, {:.1f}], {} inverted, {:.1f}% edges "
                                         "within [4/5, 4/3] of the {}target, {:.2f} s)\n",
                                         names[k], report.tets, report.dihedral_min, report.dihedral_max,
                                         report.inverted_or_flat, 100.0 * within,
                                         result.summary.sizing_stats ? "local " : "", result.summary.seconds);
                std::cerr << (diff.empty() ? fmt::format("mavr: topology: equal to the {}'s\n",
                                                         reference.empty() ? "input" : "reference")
                                           : fmt::format("mavr: topology: DIFFERS from the {}'s ({})\n",
                                                         reference.empty() ? "input" : "reference", diff));
            }
            if (k + 1 == steps) {
                if (!write_features.empty()) write_feature_file(write_features, result.input_features);
                nlohmann::json extra = {{"remesh", summary_json(result.summary)}};
                if (const nlohmann::json c = cleaned.json(); !c.is_null()) extra["cleanup"] = c;
                outputs.write(report, names[k], extra);
            } else {
                previous = result.mesh;
            }
        }
        if (!topology_ok && !quiet) std::cerr << "mavr: warning: the topology changed in at least one step\n";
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
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
        // A wrong option fails as every other error does (README): named, exit 1.
        std::cerr << "mavr: error: " << e.what() << "\nRun with --help for more information.\n";
        return 1;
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
