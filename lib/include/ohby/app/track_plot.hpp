// track-plot: draw records (tracks, GPS fixes, missions, obstacles, errors, biases) as SVG and PNG.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "ohby/cli/common.hpp"
#include "ohby/core/report.hpp"

namespace ohby::app {

struct TrackPlotOptions {
    std::vector<std::string> inputs;     ///< record streams, "-" stdin; empty: common.input
    std::vector<std::string> obstacles;  ///< .geojson, else obstacle/nofly record files
    std::string svg = "-";               ///< SVG output, "-" stdout
    std::string png;                     ///< PNG output; empty: none
    std::string png_with = "auto";       ///< auto (rsvg-convert, else Chromium), rsvg-convert, chromium
    std::optional<std::string> title;    ///< default: the inputs' file names
    int width_px = 1000;                 ///< [px]
    int height_px = 0;                   ///< [px]; 0: from the top view's aspect and the panels
    std::string panels = "auto";         ///< auto, or a list of top, side, errors, biases
    std::size_t max_points = 5000;       ///< points kept per layer (decimation limit)
    std::optional<double> from_s, to_s;  ///< draw only timed records within [from_s, to_s] [s]
};

/// Runs track-plot; returns the exit status (1 when records were skipped with -k).
int track_plot(const TrackPlotOptions& opt, const cli::Common& common, core::Reporter& report);

/// Renders the SVG file `svg_path` to `png_path` at width x height [px] with rsvg-convert or
/// headless Chromium (`with`: auto, rsvg-convert, chromium). Throws core::UnavailableError when the
/// renderer is not installed, core::CantCreateError when it fails, core::TimeoutError after 120 s.
void svg_to_png(const std::string& svg_path, const std::string& png_path, int width_px, int height_px,
                const std::string& with, core::Reporter& report);

}  // namespace ohby::app
