#include "cli/input.hpp"
#include "cli/validators.hpp"

#include <mavr/io.hpp>

#include <fmt/format.h>

#include <charconv>

namespace mavr::cli {

namespace {
Label parse_label(std::string_view s, const std::string& option) {
    Label v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || end != s.data() + s.size())
        throw Error(fmt::format("{}: '{}' is not an integer label", option, s));
    return v;
}

}  // namespace

std::vector<std::string_view> split(std::string_view text, char sep) {
    std::vector<std::string_view> parts;
    while (!text.empty()) {
        const auto k = text.find(sep);
        parts.push_back(text.substr(0, k));
        if (k == std::string_view::npos) break;
        text.remove_prefix(k + 1);
    }
    return parts;
}

std::vector<Label> parse_label_list(const std::string& text, const std::string& option) {
    std::vector<Label> labels;
    for (auto part : split(text, ',')) labels.push_back(parse_label(part, option));
    return labels;
}

void ImageInputOptions::add_to(CLI::App& app) {
    app.add_option("--background", background,
                   "Image input: the voxel value that is background (default 0; Cleaver's mickey.nrrd uses 1)");
    app.add_flag("--no-crop", no_crop, "Image input: mesh the whole image box, not just the labeled region");
    app.add_option("--margin", margin, "Image input: background voxels kept around the labeled region (default 1)")
        ->check(cli::non_negative());
    app.add_option("--relabel", relabel, "Image input: change labels first, e.g. 84=85,3=0");
    app.add_option("--drop-labels", drop_labels, "Image input: labels turned into background, e.g. 3,4");
}

NaiveMeshOptions ImageInputOptions::resolve() const {
    NaiveMeshOptions o;
    o.background = background;
    o.crop = !no_crop;
    o.margin = margin;
    for (auto pair : split(relabel, ',')) {
        const auto eq = pair.find('=');
        if (eq == std::string_view::npos)
            throw Error(fmt::format("--relabel: '{}' is not of the form from=to", pair));
        o.relabel[parse_label(pair.substr(0, eq), "--relabel")] = parse_label(pair.substr(eq + 1), "--relabel");
    }
    if (!drop_labels.empty()) o.drop = parse_label_list(drop_labels, "--drop-labels");
    return o;
}

MeshData load_input(const std::string& path, const ImageInputOptions& image) {
    if (is_image_path(path)) return naive_mesh(read_label_image(path), image.resolve());
    return read_mesh(path);
}

}  // namespace mavr::cli
