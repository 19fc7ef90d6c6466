#include "io/atomic_file.hpp"

#include <mavr/types.hpp>

#include <fmt/format.h>

#include <fstream>
#include <unistd.h>
#include <random>
#include <system_error>

namespace mavr::io {

namespace {
std::filesystem::path temporary_name(const std::filesystem::path& path) {
    // Deterministic content, unique name: the suffix only avoids clashes with
    // a concurrent writer of the same target.
    static thread_local std::mt19937_64 rng{std::random_device{}()};
    auto tmp = path;
    tmp += fmt::format(".{:08x}.tmp", static_cast<unsigned>(rng()));
    return tmp;
}
}  // namespace

void write_atomically(const std::filesystem::path& path,
                      const std::function<void(std::ostream&)>& write) {
    const auto tmp = temporary_name(path);
    try {
        {
            std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
            if (!out) throw Error(fmt::format("{}: cannot open for writing", path.string()));
            write(out);
            out.flush();
            if (!out) throw Error(fmt::format("{}: write failed (disk full?)", path.string()));
        }
        std::error_code ec;
        std::filesystem::rename(tmp, path, ec);
        if (ec) throw Error(fmt::format("{}: cannot rename temporary file: {}", path.string(), ec.message()));
    } catch (...) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw;
    }
}

void write_text_atomically(const std::filesystem::path& path, std::string_view text) {
    write_atomically(path, [&](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

void check_writable(const std::filesystem::path& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::is_directory(path, ec))
        throw Error(fmt::format("{}: is a folder, not a file to write", path.string()));
    const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
    if (!fs::is_directory(folder, ec))
        throw Error(fmt::format("{}: cannot be written, no folder {}", path.string(), folder.string()));
    if (::access(folder.c_str(), W_OK) != 0)
        throw Error(fmt::format("{}: cannot be written, the folder {} is not writable", path.string(), folder.string()));
}

}  // namespace mavr::io
