// Way-point tasks and rally points -> MAVLink mission items: the mapping every format and
// mission-upload share (MAV_CMD and MAV_FRAME, MAVLink common.xml).
#include "ohby/mission/mavlink.hpp"

#include "ohby/core/error.hpp"
#include "ohby/geo/longitude.hpp"
#include "ohby/mission/formats.hpp"

namespace ohby::mission {

std::string waypoint_name(const rec::Waypoint& w) { return "waypoint " + std::to_string(w.seq); }
std::string rally_name(const rec::Rally& r) { return "rally " + std::to_string(r.seq); }

int frame_of(const std::optional<std::string>& alt_ref, const std::string& where) {
    const std::string ref = alt_ref.value_or("home");
    if (ref == "home") return mav::frame_global_relative_alt;
    if (ref == "amsl") return mav::frame_global;
    throw core::DataError(where, "alt_ref " + ref + " cannot be expressed in MAVLink (frames are AMSL or relative to home)");
}

std::vector<MavItem> waypoint_items(const rec::Waypoint& w) {
    const std::string where = waypoint_name(w);
    const std::string task = w.task.value_or("none");
    auto no = [&](const char* field, const char* hint = "") {
        throw core::DataError(where, std::string(field) + " has no MAVLink parameter for task " + task + hint);
    };
    MavItem it;
    it.lat_deg = rad_to_deg(w.lat_rad);
    it.lon_deg = rad_to_deg(geo::wrap_lon_rad(w.lon_rad));
    it.alt_m = w.alt_m;
    if (task == "none") {
        it.command = mav::nav_waypoint;
        it.p[0] = w.hold_s.value_or(0);    // hold time [s]
        it.p[1] = w.radius_m.value_or(0);  // acceptance radius [m]
        if (w.loiter_turns) no("loiter_turns");
    } else if (task == "hover") {
        it.command = mav::nav_loiter_time;
        it.p[0] = w.hold_s.value_or(0);
        it.p[2] = w.radius_m.value_or(0);
        if (w.loiter_turns) no("loiter_turns");
    } else if (task == "loiter") {
        if (w.hold_s) no("hold_s", " (a timed loiter is task hover, NAV_LOITER_TIME; or give loiter_turns)");
        it.command = w.loiter_turns ? mav::nav_loiter_turns : mav::nav_loiter_unlim;
        if (w.loiter_turns) it.p[0] = *w.loiter_turns;
        it.p[2] = w.radius_m.value_or(0);
    } else if (task == "land" || task == "takeoff" || task == "rtl") {
        it.command = task == "land" ? mav::nav_land : task == "takeoff" ? mav::nav_takeoff : mav::nav_return_to_launch;
        if (w.hold_s) no("hold_s");
        if (w.loiter_turns) no("loiter_turns");
        if (w.radius_m) no("radius_m");
    } else {
        throw core::DataError(where, "task " + task +
                                         " has no MAVLink command (expand a search with search-area, "
                                         "or set another task)");
    }
    if (task == "rtl") {
        // No position, no parameters: the vehicle returns to its own home.
        it.frame = mav::frame_mission;
        it.p[3] = 0;
        it.lat_deg = it.lon_deg = it.alt_m = 0;
    } else {
        it.frame = frame_of(w.alt_ref, where);
    }
    return {it};
}

namespace {

/// DO_CHANGE_SPEED (178) to `speed_mps`, or back to the vehicle's default speed (-2) when unset.
MavItem change_speed(const std::optional<double>& speed_mps) {
    MavItem s;
    s.command = mav::do_change_speed;
    s.frame = mav::frame_mission;
    s.p[0] = 1;                                // ground speed
    s.p[1] = speed_mps ? *speed_mps : mav::speed_default;  // [m/s]
    s.p[2] = -1;                               // throttle unchanged
    s.p[3] = 0;                                // absolute speed
    return s;
}

}  // namespace

std::vector<MavItem> leg_items(const std::vector<rec::Waypoint>& waypoints, std::size_t first) {
    // speed_mps is the speed of the leg to its way-point; a DO_CHANGE_SPEED holds until the next
    // one (MAVLink), so a change is written where the leg speed changes, and a way-point without
    // speed_mps after one with it gets a change back to the default.
    std::vector<MavItem> items;
    std::optional<double> in_effect;
    for (std::size_t i = first; i < waypoints.size(); ++i) {
        const rec::Waypoint& w = waypoints[i];
        std::vector<MavItem> its = waypoint_items(w);
        if (w.speed_mps != in_effect) {
            items.push_back(change_speed(w.speed_mps));
            in_effect = w.speed_mps;
        }
        for (const MavItem& it : its) items.push_back(it);
    }
    return items;
}

std::vector<MavItem> mission_items(const std::vector<rec::Waypoint>& waypoints) { return leg_items(waypoints, 1); }

MavItem home_item(const rec::Waypoint& home) {
    MavItem it;
    it.command = mav::nav_waypoint;
    it.frame = frame_of(home.alt_ref, waypoint_name(home));
    it.lat_deg = rad_to_deg(home.lat_rad);
    it.lon_deg = rad_to_deg(geo::wrap_lon_rad(home.lon_rad));
    it.alt_m = home.alt_m;
    return it;
}

std::vector<MavItem> rally_items(const std::vector<rec::Rally>& rally) {
    std::vector<MavItem> items;
    for (const rec::Rally& r : rally) {
        MavItem it;
        it.command = mav::nav_rally_point;
        it.frame = frame_of(r.alt_ref, rally_name(r));
        it.p[3] = 0;
        it.lat_deg = rad_to_deg(r.lat_rad);
        it.lon_deg = rad_to_deg(geo::wrap_lon_rad(r.lon_rad));
        it.alt_m = r.alt_m;
        items.push_back(it);
    }
    return items;
}

}  // namespace ohby::mission
