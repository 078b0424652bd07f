// uav-sim: a simulated rotary-wing vehicle with a MAVLink endpoint that flies uploaded missions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "ohby/cli/common.hpp"
#include "ohby/core/report.hpp"
#include "ohby/plan/clearance.hpp"

namespace ohby::app {

struct UavSimOptions {
    std::string link = "udpin:14550";    ///< where the vehicle listens (or connects)
    std::string port_file;               ///< write the bound local port here (udpin:/tcpin: port 0)
    int sysid = 1, compid = 1;           ///< our MAVLink ids
    std::string mission_path;            ///< take home from way-point 0 of this mission (stream, .plan, .waypoints)
    std::optional<double> home_lat_deg, home_lon_deg;  ///< or this home position (one of the two is required) [deg]
    double home_alt_m = 100.0;           ///< home altitude above MSL [m]
    double speed_mps = 10.0;             ///< cruise speed (3D, straight legs) [m/s]
    double time_scale = 1.0;             ///< simulated seconds per wall-clock second [1]
    double fixed_step_s = 0.0;           ///< test hook: simulated seconds per loop pass, not the wall clock (0: off) [s]
    double max_run_s = 60.0;             ///< wall-clock run time before the vehicle exits [s]
    double telemetry_hz = 4.0;           ///< GLOBAL_POSITION_INT rate, wall clock [Hz]
    double acceptance_m = 1.0;           ///< default acceptance radius [m]
    bool ardupilot = false;              ///< item 0 is home, legacy MISSION_REQUEST, non-final NACKs
    std::size_t max_items = 1000;        ///< larger uploads are refused (NO_SPACE)
    bool exit_on_landed = false;         ///< exit once landed after a flight
    std::string world;                   ///< GeoJSON obstacles the mission does not know (plan::load_geojson)
    double sensor_range_m = 30.0;        ///< camera range: obstacles nearer than this are mapped [m]
    std::string planner = "elos-complete"; ///< replanning algorithm (plan::parse_algorithm)
    double cell_m = 2.0;                 ///< replanning grid cell [m]
    double clearance_m = plan::default_clearance_m;  ///< replanning inflation of mapped obstacles, as solve and elos-plan [m]
    bool replan_3d = false;              ///< replan in 3D (over or around), 26-connected layers
    double layer_m = 5.0;                ///< 3D replanning: layer height [m]
    double max_alt_m = 120.0;            ///< 3D replanning: highest altitude above home [m]
    std::string signing_key;             ///< key file: sign outgoing frames, check signed ones
    bool require_signing = false;        ///< reject unsigned frames
    // The flown trajectory (written when the vehicle exits).
    std::string flown_path;              ///< the path flown as a mission stream (way-points, holds)
    std::string truth_path;              ///< truth nav records of the flown path (nav-sim's library)
    std::string sensors_path;            ///< imu and gps records of the flown path (nav-sim's library)
    std::string imu_grade = "perfect";   ///< nav-sim IMU grade for sensors_path
    std::uint64_t sim_seed = 1;          ///< nav-sim seed for sensors_path
    double truth_rate_hz = 10.0;         ///< truth nav rate [Hz]
};

/// Runs the vehicle until max_run_s (or landed, with exit_on_landed); writes vehicle_event
/// records to common.output. Returns the exit status.
int uav_sim(const UavSimOptions& opt, const cli::Common& common, core::Reporter& report);

}  // namespace ohby::app
