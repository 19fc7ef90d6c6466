// Atomic output: write to a temporary file beside the target, rename on
// success, remove on failure, so that no half-written output is ever left.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string_view>

namespace mavr::io {

/// Calls `write(stream)` on a temporary binary stream next to `path`, then
/// renames it to `path`. Throws mavr::Error naming `path` on any failure
/// (including exceptions thrown by `write`, which are rethrown after cleanup).
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(std::ostream&)>& write);

/// Convenience: writes a whole string.
void write_text_atomically(const std::filesystem::path& path, std::string_view text);

/// Throws mavr::Error naming `path` when it could not be written there: its
/// folder missing or not writable, or `path` itself a folder. For the
/// commands to check their outputs before long work rather than after it.
void check_writable(const std::filesystem::path& path);

}  // namespace mavr::io
