// Static coarse alignment (levelling and gyrocompassing) and sensor-mount axis mapping.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ohby/geo/wgs84.hpp"
#include "ohby/ins/strapdown.hpp"
#include "ohby/math/rotation.hpp"

namespace ohby::ins {

/// Accumulates IMU samples of a stationary interval and tests them for motion.
class StaticWindow {
public:
    /// Adds one sample: mean rate [rad/s, b] and specific force [m/s^2, b] over dt_s [s].
    void add(const Eigen::Vector3d& w_ib_b, const Eigen::Vector3d& f_ib_b, double dt_s);
    std::size_t samples() const { return n_; }
    double duration_s() const { return duration_s_; }
    Eigen::Vector3d mean_w_ib_b() const;  ///< [rad/s, b]
    Eigen::Vector3d mean_f_ib_b() const;  ///< [m/s^2, b]
    /// Largest distance of a specific-force sample from the running mean of the samples so far
    /// [m/s^2] (a vector test: it sees horizontal accelerations that hardly change |f|).
    double max_f_deviation_mps2() const { return max_df_; }
    /// Largest |w| seen [rad/s].
    double max_w_radps() const { return max_w_; }
    /// Standard deviation of the gyro samples per axis [rad/s].
    Eigen::Vector3d w_std_radps() const;

private:
    std::size_t n_ = 0;
    double duration_s_ = 0.0;
    Eigen::Vector3d sum_w_ = Eigen::Vector3d::Zero(), sum_f_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d sum_w2_ = Eigen::Vector3d::Zero();
    double max_df_ = 0.0, max_w_ = 0.0;
};

/// Mean and scatter of one block of samples.
struct BlockStats {
    double t0_s = 0.0, t1_s = 0.0;                         ///< start and end of the block [s]
    std::size_t samples = 0;
    Eigen::Vector3d mean_w = Eigen::Vector3d::Zero();      ///< mean rate [rad/s, b]
    Eigen::Vector3d mean_f = Eigen::Vector3d::Zero();      ///< mean specific force [m/s^2, b]
    Eigen::Vector3d std_w = Eigen::Vector3d::Zero();       ///< per-sample std about the mean, per axis [rad/s]
    Eigen::Vector3d std_f = Eigen::Vector3d::Zero();       ///< [m/s^2]
};

/// Gathers samples into blocks of at least block_s.
class BlockAccumulator {
public:
    explicit BlockAccumulator(double block_s = 0.1) : block_s_(block_s) {}
    /// Adds a sample; returns true when it closed a block (then block() holds it). `close` closes
    /// the block with this sample whatever its length.
    bool add(const ImuSample& s, bool close = false);
    /// Duration gathered in the open block [s].
    double open_s() const { return dur_; }
    const BlockStats& block() const { return last_; }
    void clear();

private:
    double block_s_;
    double t0_ = 0.0, dur_ = 0.0;
    std::size_t n_ = 0;
    Eigen::Vector3d sw_ = Eigen::Vector3d::Zero(), sf_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d sw2_ = Eigen::Vector3d::Zero(), sf2_ = Eigen::Vector3d::Zero();
    BlockStats last_;
};

/// The IMU's noise at rest, estimated from a still period: per-sample std per axis (white noise
/// and vibration together). The stillness and alignment tests scale with it.
struct RestNoise {
    Eigen::Vector3d w_std_radps = Eigen::Vector3d::Zero();
    Eigen::Vector3d f_std_mps2 = Eigen::Vector3d::Zero();
    double duration_s = 0.0;  ///< of the period it comes from (0: not measured) [s]
};

/// Thresholds of the stillness tests on block means (docs/ins-run.md, ALIGNMENT): a block is
/// still when its mean rate and specific force stay within k sigma / sqrt(n) + floor of the
/// reference (sigma the rest noise per sample, n the block's samples), its scatter within
/// burst_factor times the rest noise (+ floor), its mean |w| below the gyro tolerance and its mean
/// |f| within the accel tolerance of g (the attitude known: f within it of gravity in the
/// attitude, rest_f_b), each tolerance raised to k sigma / sqrt(n) + floor when the noise is
/// larger (a vibrating vehicle).
struct StillTest {
    double k_sigma = 5.0;                              ///< [1]
    double burst_factor = 3.0;                         ///< [1]
    double gyro_floor_radps = 0.0003490658503988659;   ///< 0.02 deg/s [rad/s]
    double accel_floor_mps2 = 0.005;                   ///< [m/s^2]
    double gyro_tol_radps = 0.017453292519943295;      ///< absolute: block mean |w| at most (1 deg/s) [rad/s]
    double accel_tol_mps2 = 0.3;                       ///< absolute: block mean |f| within this of g [m/s^2]
    double g_mps2 = 9.80665;                           ///< gravity there [m/s^2]
    /// The specific force at rest in body axes when the attitude is known, C_n_b^T (0, 0, -g)
    /// [m/s^2, b]: the absolute test is then on the vector, first order in a horizontal
    /// acceleration (|f| - g is second order: a car pulling away at 1 m/s^2 moves |f| by 0.05 m/s^2).
    std::optional<Eigen::Vector3d> rest_f_b;
    /// Why block `b` is not still against the reference means and the rest noise (empty: still).
    std::string motion(const BlockStats& b, const Eigen::Vector3d& ref_w, const Eigen::Vector3d& ref_f,
                       const RestNoise& noise) const;
};

/// Finds the still window at the start of a stream (`--align-s` its maximum): the first run of
/// blocks that agree with each other within the noise measured in them. A run that ends before
/// min_s is dropped and the search goes on; one of at least min_s ends before the motion: at the
/// block before it, less the blocks before that already 2 sigma off the run's mean (a motion that
/// starts smoothly is seen late). Thresholds from the data: the run's own within-block scatter is
/// the rest noise.
class StillFinder {
public:
    struct Options {
        double max_s = 30.0;       ///< the window ends at this length [s]
        double min_s = 2.0;        ///< shortest window that motion may end [s]
        double search_s = 30.0;    ///< give up when no still run has begun this long after the first sample [s]
        double block_s = 0.1;      ///< [s]
        StillTest test;
    };
    enum class State { searching, gathering, done, failed };
    explicit StillFinder(const Options& o) : o_(o), blocks_(o.block_s) {}
    /// Adds a sample (compensated, body axes). Returns done once the window is complete.
    State add(const ImuSample& s);
    State state() const { return state_; }
    /// The window (valid once done; while gathering, the run so far).
    const StaticWindow& window() const { return window_; }
    double start_s() const { return start_s_; }  ///< start of the window [s]
    double end_s() const { return end_s_; }      ///< end of the window, the initial epoch [s]
    /// Samples read after the window's end (the block that moved): to integrate from end_s().
    const std::vector<ImuSample>& after() const { return after_; }
    /// The rest noise measured in the window.
    RestNoise noise() const;
    /// Why the window ended: "" when it reached max_s, else the motion found (failed: the last motion).
    const std::string& ended_by() const { return ended_by_; }
    /// Still runs shorter than min_s that were dropped, and the time searched before the window [s].
    int dropped() const { return dropped_; }

private:
    void begin_run(const BlockStats& b);
    void add_to_run(const BlockStats& b);
    void trim_run();
    Options o_;
    std::vector<ImuSample> run_samples_;  ///< the run's samples (at most max_s of them)
    std::vector<BlockStats> run_blocks_;
    BlockAccumulator blocks_;
    std::vector<ImuSample> block_samples_, after_;
    StaticWindow window_;
    Eigen::Vector3d sw2_ = Eigen::Vector3d::Zero(), sf2_ = Eigen::Vector3d::Zero();  ///< pooled within-block variance sums
    std::size_t pooled_n_ = 0;
    State state_ = State::searching;
    std::optional<double> first_t_s_;
    double start_s_ = 0.0, end_s_ = 0.0;
    std::string ended_by_;
    int dropped_ = 0;
};

/// Result of a coarse alignment.
struct Alignment {
    math::Euler euler;               ///< roll, pitch, yaw of C_b_n [rad]
    bool yaw_from_gyros = false;     ///< yaw by gyrocompassing (else given)
    double yaw_std_rad = 0.0;        ///< expected yaw accuracy of gyrocompassing [rad]
};

/// Levelling from the mean specific force of a stationary IMU, with the heading given: roll and
/// pitch such that C_b_n f_b points along f_n = -g_n(llh), the normal gravity of the position
/// including its small north component (Groves (2013) eq. 2.140). Starts from the plain
/// levelling roll = atan2(-f_y, -f_z), pitch = atan(f_x / sqrt(f_y^2 + f_z^2)) (eq. 5.101) and
/// corrects the tilt until it vanishes (two or three iterations).
math::Euler level(const Eigen::Vector3d& mean_f_ib_b, const geo::Llh& llh, double yaw_rad);

/// Levelling on the move: roll and pitch such that C_b_n f_b points along `f_n`, the specific force
/// in n the motion asks for (a_n - g_n, a_n from GNSS velocities: Groves (2013) section 5.6.2),
/// with the heading given. level() is level_to(f, -g_n, yaw).
math::Euler level_to(const Eigen::Vector3d& mean_f_ib_b, const Eigen::Vector3d& f_n, double yaw_rad);

/// Gyrocompassing by TRIAD (Groves (2013) section 5.6.1; Shuster and Oh (1981)): C_b_n from the
/// mean specific force and angular rate of a stationary IMU against their models at the position,
/// f_n = -g_n and w_n = w_ie_n; gravity fixes the tilt exactly, the Earth rate the heading.
/// Expected yaw accuracy: gyro_err / (omega_ie cos lat).
Alignment gyrocompass(const Eigen::Vector3d& mean_w_ib_b, const Eigen::Vector3d& mean_f_ib_b, const geo::Llh& llh,
                      double gyro_err_radps);

/// The gyro error that bounds gyrocompassing on a still window (ins-run and kf-fuse): the larger
/// of the mean rate's departure from the Earth rate (| |mean w| - omega_ie |, gyro error), the
/// mean's noise (per-axis std / sqrt(n)) and the gyros' bias std [rad/s].
double gyrocompass_error_radps(const StaticWindow& window, double gyro_bias_std_radps);

/// The still-window search of an alignment (ins-run and kf-fuse): align_s the longest window,
/// align_min_s the shortest that motion may end, searched for max(align_s, 30 s); the absolute
/// tolerances of the block means; gravity at `pos` when it is known.
StillFinder::Options still_finder_options(double align_s, double align_min_s, double accel_tol_mps2,
                                          double gyro_tol_radps, const std::optional<geo::Llh>& pos);

/// Maps sensor axes to body axes: w_b = C_s_b * (A * w_s), where A is a signed permutation from
/// an axis map such as "-x,-y,-z" or "y,x,-z" (body x,y,z = the listed sensor axes), and C_s_b
/// the mounting rotation from roll/pitch/yaw of the sensor relative to the body.
class SensorMount {
public:
    SensorMount() = default;
    /// Throws core::UsageError for a malformed map (each of x, y, z exactly once, optional sign).
    void set_axes(const std::string& map);
    void set_rotation(const math::Euler& sensor_in_body);
    bool identity() const { return identity_; }
    Eigen::Vector3d gyro_to_body(const Eigen::Vector3d& w_s) const { return Cg_ * w_s; }
    Eigen::Vector3d accel_to_body(const Eigen::Vector3d& f_s) const { return Ca_ * f_s; }

private:
    void update();
    Eigen::Matrix3d A_gyro_ = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d A_accel_ = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d C_s_b_ = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d Cg_ = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d Ca_ = Eigen::Matrix3d::Identity();
    bool identity_ = true;
};

/// Parses an axis map "-x,-y,-z" into a signed permutation matrix; throws core::UsageError.
Eigen::Matrix3d parse_axis_map(const std::string& map);

}  // namespace ohby::ins
