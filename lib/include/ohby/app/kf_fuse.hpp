// kf-fuse: loosely coupled INS/GPS Kalman filter (and RTS smoother) over a record stream.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ohby/cli/common.hpp"
#include "ohby/core/report.hpp"

namespace ohby::app {

struct KfFuseOptions {
    // Filter.
    int states = 15;                      ///< 9, 15 or 21
    bool open_loop = false;               ///< feed-forward instead of closed-loop feedback
    int propagate_every = 10;             ///< covariance propagation every this many imu samples
    double gate_prob = 0.9999;            ///< chi-square gate probability, 0 = off
    std::vector<double> lever_arm_m;      ///< antenna in body axes x y z [m]
    double gps_delay_s = 0.0;             ///< gps time stamp minus time of validity, either sign [s]
    double gps_std_scale = 1.0;           ///< the receiver's stds times this [1]
    double gps_std_floor_m = 0.0;         ///< position std at least this [m]
    double gps_float_factor = 3.0;        ///< rtk_float fixes: stds times this too [1]
    double gps_pos_std_m = 0.0;           ///< position std when a fix has none (0: a fix without std is an error) [m]
    double gps_vel_std_mps = 0.0;         ///< velocity std when a fix has none (0: velocity without std is not used) [m/s]
    bool no_gps_vel = false;              ///< ignore gps velocity
    std::vector<std::string> gps_outages; ///< "START:END" in the stream's time base [s]: fixes inside are not used
    // Noise: preset, then the config file, then these options (NaN = not given).
    std::string preset = "default";       ///< kf::noise_presets()
    std::string config;                   ///< JSON file, keys with units (docs/kf-fuse.md)
    std::optional<double> gyro_arw_dpsh, accel_vrw_mpsh, gyro_bias_instability_dph, accel_bias_instability_mg;
    std::optional<double> gyro_bias_dph, accel_bias_mg, corr_time_s;  ///< initial (turn-on) bias std, GM time
    // Initial state (else the first nav record of the stream, else alignment like ins-run).
    std::optional<double> lat_deg, lon_deg, h_m;
    std::optional<double> roll_deg, pitch_deg, yaw_deg;
    std::vector<double> vel_ned_mps;      ///< initial velocity with the attitude given [m/s]
    // Mounting (raw imu records; ins-run's are in body axes already).
    std::string axes;                     ///< axis map, e.g. "-x,-y,-z"
    std::vector<double> mount_rpy_deg;    ///< sensor orientation relative to the body, ZYX [deg]
    bool estimate_mount = false;          ///< residual mounting as filter states (with --nhc)
    double mount_std_deg = 5.0;           ///< their initial std [deg]
    bool level_start = false;             ///< the vehicle stood level at the start (mounting roll and pitch)
    double level_start_std_deg = 0.3;     ///< how level, std per axis [deg]
    bool level_stops = false;             ///< ... and in roll at every stop (the mounting's roll)
    double level_stops_std_deg = 0.5;     ///< the road's bank at a stop, std [deg]
    std::string init_source = "auto";     ///< auto (ins-run's nav record, else given or aligned), nav, align
    double align_s = 30.0;                ///< longest still window to level on (found at the start) [s]
    double align_min_s = 2.0;             ///< shortest still window that motion may end [s]
    double align_accel_tol_mps2 = 0.3;    ///< absolute test, block-mean |f| - g [m/s^2]
    double align_gyro_tol_dps = 1.0;      ///< absolute test, block-mean |w| [deg/s]
    double max_yaw_std_deg = 5.0;         ///< gyrocompass only below this expected yaw error [deg]
    double yaw_speed_mps = 5.0;           ///< unknown yaw: take it from the gps course above this speed [m/s]
    bool restart_at_yaw = false;          ///< unknown yaw: no fixes while moving; restart the filter at the course yaw
    bool no_restart_at_yaw = false;       ///< ... off (the default without --smooth is on)
    double yaw_course_std_deg = 2.0;      ///< smallest std of a yaw taken from the gps course (heading vs course) [deg]
    bool align_gyro_bias = false;         ///< initial gyro bias from the alignment window's mean rate
    // Aids.
    bool zupt = false;                    ///< zero-velocity and zero-rate updates when stationary
    double zupt_speed_mps = 0.3;          ///< ... and the last gps speed is below this [m/s]
    double zupt_gps_age_s = 2.0;          ///< the gps speed test applies while the last fix is younger than this [s]
    bool nhc = false;                     ///< non-holonomic constraint (ground vehicles)
    std::string health = "recover";       ///< health monitor: recover (warn and re-initialise) or warn
    // Magnetometer and barometer (docs/kf-fuse.md, MAGNETOMETER AND BAROMETER): fused whenever
    // their records are in the input, unless switched off.
    bool no_mag = false, no_baro = false;
    std::optional<double> declination_deg;  ///< magnetic declination, east positive; else the WMM's [deg]
    double wmm_year = 2025.0;             ///< date of the flight for the WMM [decimal year]
    double mag_heading_std_deg = 3.0;     ///< std of one magnetometer heading [deg]
    double mag_rate_hz = 10.0;            ///< fuse headings at most this often [Hz]
    std::vector<double> mag_hard_iron_gauss;  ///< hard iron X Y Z, body [gauss]; empty: estimated in flight
    double mag_hard_iron_std_gauss = 0.1; ///< prior std of the estimated hard iron per axis [gauss]
    double mag_strength_tol = 0.1;        ///< disturbance test: |field| within this share of the model's [1]
    double mag_inclination_tol_deg = 8.0; ///< disturbance test: inclination within this of the model's [deg]
    double baro_noise_std_m = 0.5;        ///< barometric altitude noise [m]
    double baro_bias_std_m = 1.0;         ///< barometer bias drift std (random walk 2 s^2 / tau) [m]
    double baro_bias_corr_s = 600.0;      ///< ... its time constant [s]
    double baro_rate_hz = 10.0;           ///< fuse barometric heights at most this often [Hz]
    // Output.
    double rate_hz = 10.0;                ///< nav output rate [Hz]
    bool smooth = false;                  ///< write RTS-smoothed nav records (source smoother) at the end
    bool drop_imu = false;                ///< do not forward imu records
    std::string gps_file;                 ///< separate gps stream merged by time
    std::string innovations;              ///< per-update diagnostics file
    double max_gap_s = 0.1;               ///< largest gap between imu samples [s]
};

/// The --help table of the noise presets, with units (from kf::noise_preset, so it cannot drift).
std::string kf_fuse_presets_help();

/// Runs kf-fuse; returns the exit status (0, or 1 when records were skipped).
int kf_fuse(KfFuseOptions opt, const cli::Common& common, core::Reporter& report);

}  // namespace ohby::app
