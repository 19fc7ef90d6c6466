// Loading what the user gives on the command line: a tet mesh in any format
// mavr reads, or a label image turned into the naive 5-tet mesh.
#pragma once

#include <mavr/image.hpp>
#include <mavr/mesh_data.hpp>

#include <CLI/CLI.hpp>

#include <string>
#include <string_view>

namespace mavr::cli {

struct ImageInputOptions {
    Label background = 0;
    bool no_crop = false;
    int margin = 1;
    std::string relabel;      ///< "a=b,c=d"
    std::string drop_labels;  ///< "3,4"

    void add_to(CLI::App& app);
    NaiveMeshOptions resolve() const;
};

/// Reads a mesh, or an image through the naive mesher. Throws mavr::Error.
MeshData load_input(const std::string& path, const ImageInputOptions& image);

/// The parts of "a,b,c" between separators (views into `text`).
std::vector<std::string_view> split(std::string_view text, char sep);

/// Parses "2,5" (labels). Throws mavr::Error naming the value.
std::vector<Label> parse_label_list(const std::string& text, const std::string& option);

}  // namespace mavr::cli
