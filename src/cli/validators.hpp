// Option checks with messages that name the rule and the value (CLI11's
// PositiveNumber and NonNegativeNumber print the whole double range).
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <string>

namespace mavr::cli {

/// Accepts a number > 0 (finite).
inline CLI::Validator positive() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            double v = 0;
            if (!CLI::detail::lexical_cast(s, v) || !std::isfinite(v) || !(v > 0))
                return "must be a positive number (got " + s + ")";
            return {};
        },
        "POSITIVE");
}

/// Accepts a number >= 0 (finite).
inline CLI::Validator non_negative() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            double v = 0;
            if (!CLI::detail::lexical_cast(s, v) || !std::isfinite(v) || !(v >= 0))
                return "must be a number >= 0 (got " + s + ")";
            return {};
        },
        "NONNEGATIVE");
}

}  // namespace mavr::cli
