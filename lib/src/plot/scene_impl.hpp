// Internal: the per-layer data of a plot::Scene, shared by scene.cpp and render.cpp.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "ohby/mission/mission.hpp"
#include "ohby/plot/decimate.hpp"
#include "ohby/plot/plot.hpp"

namespace ohby::plot {

constexpr double geo_pi = 3.14159265358979323846;

/// Way-point i's altitude above home (way-point 0), the reference of the side view's obstacle
/// heights: amsl or ellipsoid through home's own altitude (mission::home_alt_in_m); as given when
/// it cannot be related. [m]
inline double above_home_m(const std::vector<rec::Waypoint>& wps, std::size_t i) {
    const auto h = mission::home_alt_in_m(wps[i].alt_ref, wps.front());
    return wps[i].alt_m - h.value_or(0.0);
}

/// A positioned stream (one nav source, or the GPS fixes): lat, lon, h, t, along-track distance.
struct Track {
    Track(std::string src, std::size_t max_points) : source(std::move(src)), pts(5, max_points) {}
    /// Appends a point; the along-track distance grows only when the point is `min_step_m` or
    /// more from the last point that counted (so that the noise of GPS fixes at rest does not
    /// add up to distance).
    void add(double t_s, double lat_rad, double lon_rad, double h_m, double min_step_m = 0.0);

    std::string source;
    int input_no = 0;  ///< a source in a further input is a further track (its line does not join)
    Decimator pts;  ///< lat [rad], lon [rad], h [m], t [s], along-track distance [m]
    std::optional<Decimator> bias;  ///< t [s], bg x y z [rad/s], ba x y z [m/s^2] (NaN absent)
    bool have_prev = false;
    double prev_lat_rad = 0, prev_lon_rad = 0;
    double dist_m = 0;
    double h_min_m = std::numeric_limits<double>::infinity();
    double h_max_m = -std::numeric_limits<double>::infinity();
};

/// The nav_error records of one input.
struct ErrorSeries {
    ErrorSeries(std::string l, int input, std::size_t max_points) : label(std::move(l)), input_no(input), d(7, max_points) {}
    std::string label;
    int input_no;
    Decimator d;  ///< t [s], dn de dd [m], pos n e d std [m] (NaN absent)
};

/// A mission: its record (if any), way-points in order, and whether a planner made it.
struct MissionData {
    std::optional<rec::Mission> mission;
    std::vector<rec::Waypoint> wps;
    bool planned = false;
    int input_no = 0;
};

struct Scene::Impl {
    std::size_t max_points = 5000;
    int input_no = 0;
    std::string input_label;
    std::vector<Track> tracks;   ///< nav sources in order of first appearance
    std::optional<Track> gps;
    std::vector<ErrorSeries> errors;
    std::vector<MissionData> missions;
    std::vector<rec::Obstacle> obstacles;
    std::vector<rec::Nofly> nofly;

    MissionData& mission_for_waypoint(std::int64_t seq);
    bool has_position() const;
    bool height_varies() const;
};

}  // namespace ohby::plot
