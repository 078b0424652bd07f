// Track plots: records collected per layer in bounded memory and drawn as one SVG document.
//
// Layers (each an SVG group <g id="layer-..."> in the top view, "side-..." in the side view):
// way-points (numbered red dots), planned path (red), obstacles (black), no-fly zones (blue,
// translucent), mission envelope (grey, dashed), GPS fixes (green dots), and one track per nav
// source: ins (red), kf (blue), smoother (purple), truth (black, dashed), reference (grey,
// dashed), others in further colours. Time-series panels: nav_error records against time with
// their +-3 sigma, and the bias estimates of nav records that carry them.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ohby/rec/records.hpp"

namespace ohby::plot {

/// Which panels a plot has, top to bottom.
struct Panels {
    bool top = false;     ///< top view: north up, equal metric scale, lat/lon grid, scale bar
    bool side = false;    ///< side view: height against along-track distance
    bool errors = false;  ///< nav_error: north, east, down position error and +-3 sigma against time
    bool biases = false;  ///< gyro [deg/h] and accelerometer [mg] bias estimates against time
    bool operator==(const Panels& o) const {
        return top == o.top && side == o.side && errors == o.errors && biases == o.biases;
    }
};

/// "auto" (nullopt) or a comma-separated list of top, side, errors, biases; throws
/// core::UsageError naming an unknown panel.
std::optional<Panels> parse_panels(std::string_view list);

struct PlotOptions {
    std::string title;            ///< drawn above the panels (XML-escaped); empty: none
    int width_px = 1000;          ///< document width [px]
    int height_px = 0;            ///< document height [px]; 0: from the top view's aspect and the panels
    std::optional<Panels> panels; ///< empty: auto_panels()
};

/// The records of a plot, kept per layer: nav tracks, GPS fixes, error and bias series are
/// decimated (Decimator) to at most about max_points each, so memory does not grow with the
/// stream; way-points, obstacles and zones are kept whole.
class Scene {
public:
    explicit Scene(std::size_t max_points_per_layer = 5000);
    ~Scene();
    Scene(Scene&&) noexcept;
    Scene& operator=(Scene&&) noexcept;

    /// Starts the records of a further input; `label` names its nav_error series in the legend.
    void begin_input(const std::string& label);
    /// Takes one record; returns false for types that are not drawn (imu, header, plan, ...), and
    /// for nav records of a source (or gps fixes) already drawn from an earlier input: pipeline
    /// stages pass truth and fixes through, so they are taken from the first input holding them.
    /// Plan records mark the current mission as planned (its way-points drawn as a path).
    bool add(const rec::Record& r);

    /// Panels with something to show: top when there is any positioned record; side when a
    /// track's or a mission's height varies by more than 2 m; errors with nav_error records;
    /// biases when nav records carry bias estimates.
    Panels auto_panels() const;

    /// The SVG document (deterministic: the same records and options give the same bytes).
    /// Throws core::DataError when a requested panel has nothing to show (where = "--panels").
    std::string render(const PlotOptions& opt) const;

    /// Nav sources seen, in order of first appearance.
    std::vector<std::string> sources() const;

    struct Impl;  ///< the layers' data (lib/src/plot/scene_impl.hpp), not part of the API

private:
    std::unique_ptr<Impl> impl_;
};

/// Layer id of a nav source: "nav-" + the source with characters other than [a-z0-9_-] as '_'.
std::string nav_layer(std::string_view source);

}  // namespace ohby::plot
