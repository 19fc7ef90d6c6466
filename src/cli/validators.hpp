// Option checks with messages that name the rule and the value (CLI11's
// PositiveNumber and NonNegativeNumber print the whole double range).
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <string>

namespace mavr::cli {

/// Accepts a finite number that `accept` admits; else "must be `rule` (got s)".
template <class Accept> CLI::Validator finite_number(Accept accept, const std::string& rule, const std::string& name) {
    return CLI::Validator(
        [accept, rule](std::string& s) -> std::string {
            double v = 0;
            if (!CLI::detail::lexical_cast(s, v) || !std::isfinite(v) || !accept(v)) return "must be " + rule + " (got " + s + ")";
            return {};
        },
        name);
}

/// Accepts a number > 0 (finite).
inline CLI::Validator positive() {
    return finite_number([](double v) { return v > 0; }, "a positive number", "POSITIVE");
}

/// Accepts a number >= 0 (finite).
inline CLI::Validator non_negative() {
    return finite_number([](double v) { return v >= 0; }, "a number >= 0", "NONNEGATIVE");
}

}  // namespace mavr::cli
