// Fly a way-point mission: turn a list of way-points into an analytic Motion (rotary-wing style).
//
// The vehicle starts at rest at the first way-point pointing at the next one, accelerates to the
// leg speed, climbs or descends at the start of each leg, and at each way-point either
//  - flies by with a coordinated turn of the chosen bank (or rate), started early so that the
//    symmetric turn ends pointing at the following way-point (the turn is found by a fixed-point
//    iteration on its exit point), or
//  - stops there (hold time, last way-point, a vertical leg next, or a turn sharper than
//    stop_turn_rad): decelerates to rest on the way-point, hovers for the hold time, and yaws on
//    the spot towards the next way-point.
// A loiter way-point (loiter_turns and loiter_radius_m) is a stop too: after its hold the vehicle
// flies out to a start point chosen so that the steady part of its circles is centred on the
// way-point (the speed and turn-rate ramps are simulated on a trial motion and compensated),
// flies the turns clockwise at the leg speed or slower (bank within the mission bank), stops, and
// goes on. Entry and exit ramps leave the circle for about a transition time each.
// Legs of less than 1 m horizontally are flown vertically at rest. Geometry is planned in a flat
// local NED frame at the first way-point; the truth is then integrated on the ellipsoid, so the
// vehicle passes a way-point within centimetres for legs of a few km (more for long legs).
#pragma once

#include <string>
#include <vector>

#include "ohby/geo/wgs84.hpp"
#include "ohby/sim/motion.hpp"

namespace ohby::sim {

/// A way-point for the simulator (SI, ellipsoidal height).
struct MissionPoint {
    geo::Llh llh;                 ///< position [rad, rad, m]
    double hold_s = 0.0;          ///< hover time at the way-point [s] (> 0: stop there; the first: before leaving)
    double speed_mps = 0.0;       ///< speed on the leg to here, 0 = the mission speed [m/s]
    double loiter_turns = 0.0;    ///< > 0 (with loiter_radius_m): circles about the way-point after the hold [1]
    double loiter_s = 0.0;        ///< > 0 instead of loiter_turns: circle for this long [s]
    double loiter_radius_m = 0.0; ///< radius of those circles [m]
    bool counter_clockwise = false; ///< circle the other way (MAVLink NAV_LOITER_TURNS with a negative radius)
    /// Land here (MAVLink NAV_LAND, and NAV_RETURN_TO_LAUNCH at home): fly to the way-point at the
    /// height the vehicle has, stop, descend vertically to llh.h_m, then rest for hold_s.
    bool land = false;
    /// With loiter_turns (or loiter_s) and loiter_radius_m: circle about llh without flying to it
    /// (MAVLink NAV_LOITER_TURNS round a building): the vehicle stops before it, flies to the
    /// circle at the point nearest it, flies the turns and stops on the circle.
    bool orbit_only = false;
    std::string where;            ///< "file:line" for messages
};

struct MissionOptions {
    double t0_s = 0.0;                 ///< start time [s]
    double speed_mps = 10.0;           ///< leg speed [m/s]
    double bank_rad = 0.349065850398865915;  ///< bank of fly-by turns (20 deg) [rad]
    double turn_rate_radps = 0.0;      ///< turn rate instead of the bank, 0 = use the bank [rad/s]
    double yaw_rate_radps = 0.523598775598298873;  ///< yaw rate when turning on the spot (30 deg/s) [rad/s]
    double climb_rate_mps = 2.0;       ///< vertical speed of climbs and descents [m/s]
    double transition_s = 2.0;         ///< ramp time of every change [s]
    double stop_turn_rad = 2.35619449019234492;  ///< stop and yaw on the spot for turns above this (135 deg) [rad]
};

/// The motion that flies `points` in order. Throws core::DataError (fewer than 2 points, a
/// non-positive speed) naming the way-point, or core::UsageError for bad options.
Motion mission_motion(const std::vector<MissionPoint>& points, const MissionOptions& options);

}  // namespace ohby::sim
