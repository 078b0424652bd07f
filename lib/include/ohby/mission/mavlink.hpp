// The one mapping of way-point tasks and rally points to MAVLink mission items (MAV_CMD and
// MAV_FRAME of MAVLink common.xml), used by every interchange format and by mission-upload.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "ohby/rec/records.hpp"

namespace ohby::mission {

/// MAVLink command numbers of the tasks (MAV_CMD, common.xml).
namespace mav {
constexpr int nav_waypoint = 16;
constexpr int nav_loiter_unlim = 17;
constexpr int nav_loiter_turns = 18;
constexpr int nav_loiter_time = 19;
constexpr int nav_return_to_launch = 20;
constexpr int nav_land = 21;
constexpr int nav_takeoff = 22;
constexpr int do_change_speed = 178;
/// DO_CHANGE_SPEED param2 values that are not a speed (common.xml): keep the current speed, or
/// return to the vehicle's default speed.
constexpr double speed_unchanged = -1.0;
constexpr double speed_default = -2.0;
constexpr int nav_rally_point = 5100;
/// MAV_FRAME values the mapping writes.
constexpr int frame_global = 0;               ///< altitude above mean sea level
constexpr int frame_mission = 2;              ///< no position (DO_* items, RTL)
constexpr int frame_global_relative_alt = 3;  ///< altitude relative to home
}  // namespace mav

/// One MAVLink mission item in its wire units (the MISSION_ITEM fields). A NaN parameter is
/// unset: a .plan writes null, WPL 0, and MAVLink reads NaN yaw as "unchanged".
struct MavItem {
    int command = mav::nav_waypoint;
    int frame = mav::frame_global_relative_alt;
    double p[4] = {0, 0, 0, std::numeric_limits<double>::quiet_NaN()};  ///< param1..param4
    double lat_deg = 0, lon_deg = 0;  ///< [deg]
    double alt_m = 0;                 ///< [m], in the frame's reference
};

/// MAV_FRAME of an altitude reference: home (default) -> GLOBAL_RELATIVE_ALT (3), amsl ->
/// GLOBAL (0). Throws core::DataError(`where`) for ellipsoid, which MAVLink has no frame for.
int frame_of(const std::optional<std::string>& alt_ref, const std::string& where);

/// The items of way-point `w` (its task mapped as docs/mission-edit.md tabulates; its speed_mps
/// is written by leg_items, which knows the speed in effect). Throws core::DataError naming the way-point and
/// the task or field no item expresses: search_building, locate_window and search_area have no
/// MAVLink command (a search is flown as way-points made by search-area); a parameter the task's
/// command has no slot for (loiter with hold_s, land with radius_m, ...) is refused, not dropped.
std::vector<MavItem> waypoint_items(const rec::Waypoint& w);

/// The items of way-points first..n in order. speed_mps (the speed of the leg to a way-point)
/// becomes DO_CHANGE_SPEED (178) where the leg speed changes, and DO_CHANGE_SPEED -2 (back to
/// the vehicle's default) before the first way-point without one after a way-point with one,
/// since a MAVLink speed change holds until the next.
std::vector<MavItem> leg_items(const std::vector<rec::Waypoint>& waypoints, std::size_t first);

/// leg_items from way-point 1 (home, way-point 0, is carried by each format or vehicle in its
/// own way: see home_item).
std::vector<MavItem> mission_items(const std::vector<rec::Waypoint>& waypoints);

/// Home as an item (NAV_WAYPOINT, no parameters), for WPL line 0 and ArduPilot's item 0.
MavItem home_item(const rec::Waypoint& home);

/// One NAV_RALLY_POINT (5100) per rally point (mission type RALLY), in the frame of its alt_ref.
/// Throws core::DataError naming the rally point for an ellipsoidal altitude.
std::vector<MavItem> rally_items(const std::vector<rec::Rally>& rally);

/// "waypoint 3", "rally 1": the names errors and findings use.
std::string waypoint_name(const rec::Waypoint& w);
std::string rally_name(const rec::Rally& r);

}  // namespace ohby::mission
