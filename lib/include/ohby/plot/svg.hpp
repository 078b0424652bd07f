// Small SVG/XML text helpers: escaping, fixed-precision coordinates, "nice" axis steps.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace ohby::plot {

/// Text with &, <, >, " and ' replaced by XML entities (valid in text and attribute values).
std::string xml_escape(std::string_view text);

/// A coordinate rounded to 0.1 (px) without trailing zeros: 12.3, 4, -0.5 ("-0" reads "0").
std::string px(double v);

/// A "nice" step 1, 2 or 5 x 10^k such that `span` / step is about `count` (at least 1 tick).
double nice_step(double span, int count);

/// Multiples of `step` within [lo, hi].
std::vector<double> ticks(double lo, double hi, double step);

/// A tick label for value `v` on an axis with this step: enough decimals to tell ticks apart.
std::string tick_label(double v, double step);

}  // namespace ohby::plot
