// tools/kf-fuse.cpp — fuse IMU and GPS records with an error-state Kalman filter.
#include "ohby/app/kf_fuse.hpp"
#include "ohby/cli/run.hpp"
#include "ohby/kf/filter.hpp"

int main(int argc, char** argv) {
    ohby::cli::Common common;
    ohby::app::KfFuseOptions opt;
    CLI::App cmd{"Fuse IMU and GPS records with a loosely coupled error-state Kalman filter (and RTS smoother).\n"
                 "Reads imu and gps records (ins-run output or raw), and mag and baro records when present; writes nav records (source kf or smoother)\n"
                 "with standard deviations and sensor-error estimates, and passes every other record through.",
                 "kf-fuse"};
    ohby::cli::add_common(cmd, common);
    auto* f = cmd.add_option_group("Filter");
    f->add_option("--states", opt.states, "Error states: 9 (navigation), 15 (+ biases), 21 (+ scale factors) [count]")
        ->capture_default_str()->check(CLI::IsMember({9, 15, 21}));
    f->add_flag("--open-loop", opt.open_loop, "Feed-forward correction instead of closed-loop feedback");
    f->add_option("--propagate-every", opt.propagate_every, "Covariance propagation every N imu samples [count]")
        ->capture_default_str()->check(CLI::Range(1, 1000));
    f->add_option("--gate-prob", opt.gate_prob, "Chi-square gate probability: 0.99, 0.999, 0.9999, 0.99999, or 0 (off) [1]")
        ->capture_default_str()->check(CLI::IsMember({0.0, 0.99, 0.999, 0.9999, 0.99999}));
    f->add_option("--lever-arm-m", opt.lever_arm_m, "GPS antenna position in the body frame x y z (absent: 0 0 0, the IMU's) [m]")->expected(3);
    f->add_option("--gps-delay-s", opt.gps_delay_s,
                  "GPS time offset: time stamp minus time of validity, either sign (a latency is > 0) [s]")
        ->capture_default_str()->check(CLI::Range(-2.0, 2.0));
    f->add_option("--gps-std-scale", opt.gps_std_scale, "Multiply the receiver's position and velocity stds by this [1]")
        ->capture_default_str()->check(ohby::cli::positive);
    f->add_option("--gps-std-floor-m", opt.gps_std_floor_m, "Position std at least this, after the scale [m]")
        ->capture_default_str()->check(ohby::cli::non_negative);
    f->add_option("--gps-float-factor", opt.gps_float_factor,
                  "Fixes of type rtk_float: stds multiplied by this too (a float fix's std is optimistic) [1]")
        ->capture_default_str()->check(CLI::Range(1.0, 1000.0));
    f->add_option("--gps-pos-std-m", opt.gps_pos_std_m, "Position std for fixes without one; 0: such a fix is an error [m]")
        ->capture_default_str()->check(ohby::cli::non_negative);
    f->add_option("--gps-vel-std-mps", opt.gps_vel_std_mps, "Velocity std for fixes without one; 0: such velocity is unused [m/s]")
        ->capture_default_str()->check(ohby::cli::non_negative);
    f->add_flag("--no-gps-vel", opt.no_gps_vel, "Use GPS position only");
    f->add_option("--gps-outage", opt.gps_outages,
                  "Simulated outage START:END in the stream's time base (repeatable): fixes inside are neither used "
                  "nor passed on, and an outage record marks the window [s]")
        ->allow_extra_args(false);
    auto* n = cmd.add_option_group("Noise (preset, then --config, then these; absent: the preset's value)");
    n->add_option("--preset", opt.preset, "Noise model: default (the issue-5 IMU), or a nav-sim grade (table below)")
        ->capture_default_str()->check(CLI::IsMember(ohby::kf::noise_presets()));
    n->add_option("--config", opt.config, "JSON noise file, keys with units (see docs/kf-fuse.md)");
    n->add_option("--gyro-arw-dpsh", opt.gyro_arw_dpsh, "Gyro angle random walk [deg/sqrt(h)]")->check(ohby::cli::non_negative);
    n->add_option("--accel-vrw-mpsh", opt.accel_vrw_mpsh, "Accelerometer velocity random walk [m/s/sqrt(h)]")->check(ohby::cli::non_negative);
    n->add_option("--gyro-bias-instability-dph", opt.gyro_bias_instability_dph, "Gauss-Markov gyro bias std [deg/h]")
        ->check(ohby::cli::non_negative);
    n->add_option("--accel-bias-instability-mg", opt.accel_bias_instability_mg, "Gauss-Markov accel bias std [mg]")
        ->check(ohby::cli::non_negative);
    n->add_option("--gyro-bias-dph", opt.gyro_bias_dph, "Initial (turn-on) gyro bias std [deg/h]")->check(ohby::cli::non_negative);
    n->add_option("--accel-bias-mg", opt.accel_bias_mg, "Initial (turn-on) accel bias std [mg]")->check(ohby::cli::non_negative);
    n->add_option("--corr-time-s", opt.corr_time_s, "Gauss-Markov correlation time of the biases [s]")->check(ohby::cli::positive);
    auto* i = cmd.add_option_group("Initial state (default: the stream's first ins nav record, else alignment)");
    i->add_option("--lat-deg", opt.lat_deg, "Initial latitude [deg]")->check(CLI::Range(-90.0, 90.0));
    i->add_option("--lon-deg", opt.lon_deg, "Initial longitude [deg]")->check(CLI::Range(-180.0, 360.0));
    i->add_option("--h-m", opt.h_m, "Initial ellipsoidal height [m]");
    i->add_option("--roll-deg", opt.roll_deg, "Initial roll [deg]")->check(CLI::Range(-180.0, 180.0));
    i->add_option("--pitch-deg", opt.pitch_deg, "Initial pitch [deg]")->check(CLI::Range(-90.0, 90.0));
    i->add_option("--yaw-deg", opt.yaw_deg, "Initial yaw; with alignment, replaces gyrocompassing [deg]")
        ->check(CLI::Range(-180.0, 360.0));
    i->add_option("--vel-ned-mps", opt.vel_ned_mps, "Initial velocity north east down, with the attitude given [m/s]")
        ->expected(3);
    i->add_option("--init-source", opt.init_source,
                  "Initial state: auto (the first ins nav record of an ins-run stream, else the attitude options, else "
                  "alignment), nav (require the nav record), align (align again on the raw imu records)")
        ->capture_default_str()->check(CLI::IsMember({"auto", "nav", "align"}));
    i->add_option("--align-s", opt.align_s,
                  "Longest still window to level on: found at the start, it ends at this length or at the first motion "
                  "(docs/ins-run.md, ALIGNMENT) [s]")
        ->capture_default_str()->check(ohby::cli::non_negative);
    i->add_option("--align-min-s", opt.align_min_s, "Shortest still window that motion may end [s]")
        ->capture_default_str()->check(ohby::cli::positive);
    i->add_option("--align-accel-tol-mps2", opt.align_accel_tol_mps2,
                  "Absolute motion test: 0.1 s mean |f| within this of g (raised with the rest noise) [m/s^2]")
        ->capture_default_str();
    i->add_option("--align-gyro-tol-dps", opt.align_gyro_tol_dps,
                  "Absolute motion test: 0.1 s mean |w| below this (raised with the rest noise) [deg/s]")
        ->capture_default_str();
    i->add_option("--max-yaw-std-deg", opt.max_yaw_std_deg, "Gyrocompass only below this expected yaw error [deg]")
        ->capture_default_str();
    i->add_option("--yaw-course-std-deg", opt.yaw_course_std_deg,
                  "Smallest std of the yaw taken from the GPS course: how far heading and course may differ [deg]")
        ->capture_default_str()->check(CLI::Range(0.1, 90.0));
    i->add_flag("--restart-at-yaw", opt.restart_at_yaw,
                "Unknown yaw: fuse no fixes while moving (faster than --zupt-speed-mps) until the course gives the yaw, "
                "then restart the filter there from the fix (the default without --smooth; with it, an error)");
    i->add_flag("--no-restart-at-yaw", opt.no_restart_at_yaw,
                "Unknown yaw: fuse the fixes through the unknown yaw and reset the yaw to the course (the default with --smooth)");
    i->add_flag("--align-gyro-bias", opt.align_gyro_bias,
                "Initial gyro bias = the alignment window's mean rate minus the Earth rate (MEMS gyros)");
    i->add_option("--yaw-speed-mps", opt.yaw_speed_mps, "Unknown yaw: take the GPS course once faster than this [m/s]")
        ->capture_default_str()->check(ohby::cli::positive);
    auto* a = cmd.add_option_group("Aids");
    a->add_flag("--zupt", opt.zupt, "Zero-velocity and zero-rate updates when the IMU is still (and GPS slow)");
    a->add_option("--zupt-speed-mps", opt.zupt_speed_mps, "ZUPT only while the last GPS speed is below this [m/s]")
        ->capture_default_str();
    a->add_option("--zupt-gps-age-s", opt.zupt_gps_age_s,
                  "The GPS speed test applies while the last fix is younger than this; in longer gaps the IMU decides [s]")
        ->capture_default_str()->check(ohby::cli::positive);
    a->add_flag("--nhc", opt.nhc,
                "Non-holonomic constraint: no sideways or vertical body velocity (ground vehicles); the IMU's axes "
                "(after --mount-rpy-deg) are taken for the body's: add --estimate-mount unless the mounting is known "
                "to a fraction of a degree (1 deg is 0.2 m/s sideways at 12 m/s)");
    a->add_flag("--estimate-mount", opt.estimate_mount,
                "With --nhc: estimate the IMU-to-body misalignment left after --mount-rpy-deg (3 states; the roll about "
                "the body x axis is not observable by the constraint: --level-stops, --level-start give it); estimate "
                "and std on stderr at the end, attitude output in body axes");
    a->add_option("--mount-std-deg", opt.mount_std_deg, "Initial std of the misalignment per axis [deg]")
        ->capture_default_str()->check(CLI::Range(0.01, 30.0));
    a->add_flag("--level-start", opt.level_start,
                "With --estimate-mount: the vehicle stands level at the start (in the alignment window), so the IMU's "
                "levelled tilt there is the mounting's roll and pitch (as an autopilot's level calibration); the only "
                "way to the roll, which no velocity constraint observes");
    a->add_option("--level-start-std-deg", opt.level_start_std_deg,
                  "How level the vehicle stands with --level-start: std of its roll and pitch there [deg]")
        ->capture_default_str()->check(CLI::Range(0.01, 10.0));
    a->add_flag("--level-stops", opt.level_stops,
                "With --estimate-mount: the vehicle stands level in roll at every stop (still for 2 s and slow), so "
                "the filter's roll there is the mounting's; one gated update per stop (once the roll is known, from "
                "earlier stops or --level-start, a banked stop is rejected and named on stderr; the first takes "
                "any bank within the gate); with --level-start too, the start's roll and pitch");
    a->add_option("--level-stops-std-deg", opt.level_stops_std_deg,
                  "The road's bank at a stop with --level-stops, std [deg] (a road crowned at 2 % is 1.1 deg)")
        ->capture_default_str()->check(CLI::Range(0.01, 10.0));
    a->add_option("--health", opt.health,
                  "When the gnss disagrees with the filter (rejections in a row, a high median NIS): recover (warn once "
                  "and re-initialise from the fix) or warn (only)")
        ->capture_default_str()->check(CLI::IsMember({"recover", "warn"}));
    auto* m = cmd.add_option_group("Mounting (raw imu records; ins-run forwards them in body axes already)");
    m->add_option("--axes", opt.axes, "Axis map from sensor to body axes, e.g. -x,-y,-z (body x = minus sensor x ...)");
    m->add_option("--mount-rpy-deg", opt.mount_rpy_deg,
                  "Sensor orientation relative to the body: roll pitch yaw of C_s_b (ZYX: yaw about body z, then pitch "
                  "about the new y, then roll), applied as w_b = C_s_b (A w_s) after --axes A. Example: a sensor whose x "
                  "axis points to the body's right reads a forward push as -y: give 0 0 90 (absent: 0 0 0) [deg]")
        ->expected(3);
    auto* ma = cmd.add_option_group("Magnetometer and barometer (fused when their records are present; docs/kf-fuse.md)");
    ma->add_flag("--no-mag", opt.no_mag, "Do not fuse the mag records (they still pass through)");
    ma->add_option("--declination-deg", opt.declination_deg, "Magnetic declination, east positive (default: the WMM's) [deg]")
        ->check(CLI::Range(-180.0, 180.0));
    ma->add_option("--wmm-year", opt.wmm_year, "Date of the flight for the World Magnetic Model [decimal year]")
        ->capture_default_str()->check(CLI::Range(1900.0, 2100.0));
    ma->add_option("--mag-heading-std-deg", opt.mag_heading_std_deg, "Std of one magnetometer heading [deg]")
        ->capture_default_str()->check(ohby::cli::positive);
    ma->add_option("--mag-rate-hz", opt.mag_rate_hz, "Fuse magnetometer headings at most this often [Hz]")
        ->capture_default_str()->check(ohby::cli::positive);
    ma->add_option("--mag-hard-iron-gauss", opt.mag_hard_iron_gauss, "Hard-iron field X Y Z, body (default: estimated in flight) [gauss]")
        ->expected(3);
    ma->add_option("--mag-hard-iron-std-gauss", opt.mag_hard_iron_std_gauss, "Prior std per axis of the estimated hard iron [gauss]")
        ->capture_default_str()->check(ohby::cli::positive);
    ma->add_option("--mag-strength-tol", opt.mag_strength_tol,
                  "Disturbed: the field's strength off the model's by more than this share [1]")
        ->capture_default_str()->check(ohby::cli::positive);
    ma->add_option("--mag-inclination-tol-deg", opt.mag_inclination_tol_deg,
                  "Disturbed: the field's inclination off the model's by more than this [deg]")
        ->capture_default_str()->check(ohby::cli::positive);
    ma->add_flag("--no-baro", opt.no_baro, "Do not fuse the baro records (they still pass through)");
    ma->add_option("--baro-noise-std-m", opt.baro_noise_std_m, "Barometric altitude noise [m]")
        ->capture_default_str()->check(ohby::cli::positive);
    ma->add_option("--baro-bias-std-m", opt.baro_bias_std_m, "Barometer bias drift std over --baro-bias-corr-time-s [m]")
        ->capture_default_str()->check(ohby::cli::non_negative);
    ma->add_option("--baro-bias-corr-time-s", opt.baro_bias_corr_s, "Time constant of that drift [s]")
        ->capture_default_str()->check(ohby::cli::positive);
    ma->add_option("--baro-rate-hz", opt.baro_rate_hz, "Fuse barometric heights at most this often [Hz]")
        ->capture_default_str()->check(ohby::cli::positive);
    auto* o = cmd.add_option_group("Output");
    o->add_option("--rate-hz", opt.rate_hz, "nav output rate [Hz]")->capture_default_str()->check(ohby::cli::positive);
    o->add_flag("--smooth", opt.smooth, "Write RTS-smoothed nav records (source smoother) after the other records");
    o->add_flag("--drop-imu", opt.drop_imu, "Do not forward the imu records");
    o->add_option("--gps", opt.gps_file, "Separate gps record file, merged by time");
    o->add_option("--innovations", opt.innovations, "Write per-update diagnostics (innovation records, JSONL) here");
    o->add_option("--max-gap-s", opt.max_gap_s, "Largest gap between imu samples [s]")->capture_default_str()
        ->check(ohby::cli::positive);
    cmd.footer(ohby::app::kf_fuse_presets_help() + "\n" + ohby::cli::exit_status_footer);
    return ohby::cli::run(cmd, argc, argv, [&] {
        auto report = ohby::cli::stderr_reporter("kf-fuse", common);
        return ohby::app::kf_fuse(opt, common, *report);
    });
}
