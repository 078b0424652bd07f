// Loosely coupled INS/GPS error-state Kalman filter (9, 15 or 21 states) with an RTS smoother.
//
// Error state x = estimate - truth (Groves (2013) section 14.2 convention), NED:
//   dpos_n  position error [m, n] (north, east, down; the curvilinear errors of Groves eq. 14.63
//           scaled by the radii: dN = (R_N + h) dlat, dE = (R_E + h) cos(lat) dlon, dD = -dh)
//   dvel_n  velocity error [m/s, n]
//   dphi_n  attitude error [rad, n]: C_b_n_est = (I + [dphi_n x]) C_b_n (Groves eq. 14.20 sense)
//   bg_b    residual gyro bias [rad/s, b]          (15 and 21 states)
//   ba_b    residual accelerometer bias [m/s^2, b] (15 and 21 states)
//   sg_b    residual gyro scale-factor error [-, b] (21 states)
//   sa_b    residual accelerometer scale-factor error [-, b] (21 states)
// "Residual" means the error left after the current compensation, so the compensated rate is
// w_est = w + bg + diag(w) sg + noise; a closed-loop reset adds bg to the bias estimate.
// The dynamics and measurement models are derived in filter.cpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ohby/core/units.hpp"
#include "ohby/geo/wgs84.hpp"
#include "ohby/ins/align.hpp"
#include "ohby/ins/strapdown.hpp"

namespace ohby::kf {

/// Offsets of the error-state blocks (each 3 long). Variants keep a prefix of this layout.
namespace idx {
constexpr int dpos_n = 0;
constexpr int dvel_n = 3;
constexpr int dphi_n = 6;
constexpr int bg_b = 9;
constexpr int ba_b = 12;
constexpr int sg_b = 15;
constexpr int sa_b = 18;
}  // namespace idx

/// Which states the filter carries: 9 (navigation only, the thesis filter), 15 (+ biases), 21 (+ scale factors).
enum class Variant { nav9 = 9, bias15 = 15, scale21 = 21 };

/// Stochastic sensor model and initial uncertainty, SI units. Biases and scale-factor errors are
/// first-order Gauss-Markov processes (Groves (2013) eq. 14.11 / section 14.2.6): x' = -x/tau + w,
/// with PSD 2 sigma^2 / tau, so sigma is the steady-state std.
struct Noise {
    double gyro_arw_radpss = core::dpsh2radpss(0.25);       ///< angle random walk [rad/sqrt(s)]
    double accel_vrw_mpsss = core::mpssh2mpsss(0.03);           ///< velocity random walk [m/s/sqrt(s)]
    double gyro_bias_std_radps = core::dph2radps(3.5);    ///< Gauss-Markov steady-state std [rad/s]
    double gyro_bias_corr_s = 1000.0;               ///< [s] (the issue-5 flight's: nav-sim --gyro-corr-time-s 1000)
    double accel_bias_std_mps2 = core::mg2mps2(0.1);  ///< [m/s^2]
    double accel_bias_corr_s = 3600.0;              ///< [s]
    double gyro_scale_std = 1e-4;                   ///< [-]
    double gyro_scale_corr_s = 3600.0;              ///< [s]
    double accel_scale_std = 1e-4;                  ///< [-]
    double accel_scale_corr_s = 3600.0;             ///< [s]
    /// Gyro errors with no state, dw = M w_ib_b with M constant (Groves (2013) eq. 4.17), as
    /// rate-proportional attitude noise (filter.cpp, accumulate_rate_noise); 0 = none.
    double gyro_misalign_std_rad = 0.0;             ///< cross-coupling (misalignment) std [rad]
    double gyro_scale_noise_std = 0.0;              ///< scale-factor std, used without scale-factor states [-]
    double gyro_rate_noise_corr_s = 10.0;           ///< correlation time of that rate error, about a turn [s]
    /// Accelerometer errors with no state, df = M f_ib_b (Groves (2013) eq. 4.16), on the kinematic
    /// part of the specific force (the part under gravity reads as a bias, which the bias std takes
    /// in), as force-proportional velocity noise (filter.cpp, accumulate_force_noise); 0 = none.
    double accel_misalign_std_rad = 0.0;            ///< cross-coupling (misalignment) std [rad]
    double accel_scale_noise_std = 0.0;             ///< scale-factor std, used without scale-factor states [-]
    double accel_force_noise_corr_s = 10.0;         ///< correlation time of that force error, about a turn [s]
    // Initial uncertainty.
    double init_pos_std_m = 5.0;                    ///< per axis [m]
    double init_vel_std_mps = 0.5;                  ///< per axis [m/s]
    double init_level_std_rad = core::deg2rad(0.5);  ///< roll, pitch [rad]
    double init_yaw_std_rad = core::deg2rad(5.0);    ///< [rad]
    double init_gyro_bias_std_radps = core::dph2radps(30.0);       ///< turn-on gyro bias std [rad/s]
    double init_accel_bias_std_mps2 = core::mg2mps2(3.0);      ///< turn-on accel bias std [m/s^2]
    double init_gyro_scale_std = 1e-3;              ///< [-]
    double init_accel_scale_std = 1e-3;             ///< [-]
};

/// The noise presets. "default" is Noise{} as declared above (the IMU of the issue-5 flight: ARW
/// 0.25 deg/sqrt(h), Gauss-Markov gyro bias 3.5 deg/h over 1000 s, 30 deg/h and 3 mg turn-on bias std).
/// "perfect", "consumer", "industrial", "tactical", "navigation" match nav-sim's --imu-grade of
/// the same name (docs/nav-sim.md, IMU GRADES): its ARW, VRW, bias instability and correlation
/// time, a turn-on bias std of sqrt(bias std^2 + instability^2), its scale-factor std, and initial
/// attitude stds from what levelling and gyrocompassing with those biases leave (docs/kf-fuse.md).
/// Misalignment (cross-coupling) errors have no state. Throws core::UsageError listing the names
/// for another.
Noise noise_preset(const std::string& name);
/// Names of the presets, "default" first, then the grades in nav-sim's order.
std::vector<std::string> noise_presets();

/// An extra error state of an aid (a mounting angle, a sensor bias), after the core states: it
/// does not enter the INS error dynamics, only the aid's measurement model; a random constant (with
/// an optional random walk) or a first-order Gauss-Markov process. Its estimate is kept by the
/// filter and fed back additively (closed loop: estimate += x), so x is the residual, truth =
/// estimate + x.
struct ExtraState {
    std::string name;            ///< for messages
    double init = 0.0;           ///< initial estimate [SI]
    double init_std = 0.0;       ///< its std [SI]
    double psd = 0.0;            ///< random-walk PSD, without a correlation time [SI^2/s]
    double std = 0.0;            ///< Gauss-Markov steady-state std, with corr_time_s [SI]
    double corr_time_s = 0.0;    ///< Gauss-Markov correlation time, 0 = none [s]
};

/// Filter options.
struct Options {
    Variant variant = Variant::bias15;
    bool closed_loop = true;              ///< feed the estimate back after every update (else open loop)
    int propagate_every = 10;             ///< propagate the covariance every this many IMU samples
    double max_propagate_dt_s = 0.1;      ///< ... or earlier when this much time has gathered [s]
    Eigen::Vector3d lever_arm_b = Eigen::Vector3d::Zero();  ///< GPS antenna position l_ba_b [m, b]
    double gate_prob = 0.9999;            ///< chi-square gate probability (0.99, 0.999, 0.9999, 0.99999), 0 = off
    int max_consecutive_rejects = 5;      ///< after this many rejections in a row, accept the next fix
    double max_pos_std_m = 1e5;           ///< a position std above this is a covariance blow-up [m]
    bool smoother = false;                ///< keep what the RTS smoother needs, per covariance epoch
    std::vector<ExtraState> extra_states; ///< after the core states (15 or 21 only), offset Filter::extra_offset()
    ins::StrapdownOptions strapdown;
};

/// One GPS fix of the antenna at time t_s (its time of validity).
struct GpsFix {
    double t_s = 0.0;                                     ///< time of validity [s]
    geo::Llh llh;                                         ///< antenna position [rad, rad, m]
    Eigen::Vector3d pos_std_n = Eigen::Vector3d::Ones();  ///< position std N, E, D, > 0 [m]
    std::optional<Eigen::Vector3d> v_ea_n;                ///< antenna velocity [m/s, n]
    double vel_std_mps = 0.1;                             ///< velocity std per axis, > 0 [m/s]
};

/// Kinds of measurement update.
enum class Measurement { gps_pos, gps_vel, zupt, zaru, nhc, other };
const char* measurement_name(Measurement m);

/// What one measurement update did (innovation = measured - predicted).
struct UpdateInfo {
    Measurement kind = Measurement::gps_pos;
    double t_s = 0.0;                   ///< epoch [s]
    int dim = 0;                        ///< 2 or 3 components used
    Eigen::Vector3d innovation = Eigen::Vector3d::Zero();      ///< [m, m/s or rad/s]
    Eigen::Vector3d innovation_std = Eigen::Vector3d::Zero();  ///< sqrt(diag S)
    double nis = 0.0;                   ///< y^T S^-1 y [1]
    double gate = 0.0;                  ///< chi-square threshold used (0 = no gate) [1]
    bool accepted = true;
    bool forced = false;                ///< accepted only because too many fixes in a row were rejected
    const char* name = nullptr;         ///< for Measurement::other: the observation's name
    /// For Measurement::other: each component's name and unit suffix (innovation records).
    std::array<const char*, 3> axes{"x", "y", "z"}, units{"si", "si", "si"};
};

/// The name of an update: its Measurement's, or the observation's own for Measurement::other.
inline const char* update_name(const UpdateInfo& i) { return i.name ? i.name : measurement_name(i.kind); }

/// A measurement in the filter's convention (filter.cpp): residual = predicted - measured = H x + v,
/// with x the error state (idx:: offsets, states() long). For aids beyond the built-in ones.
struct Observation {
    Measurement kind = Measurement::other;
    const char* name = "other";    ///< printed in innovation records for Measurement::other
    /// Each component's name and unit suffix in innovation records, e.g. {"h"} and {"m"}: h_m.
    std::array<const char*, 3> axes{"x", "y", "z"}, units{"si", "si", "si"};
    Eigen::VectorXd residual;      ///< predicted - measured, 1 to 3 components [SI]
    Eigen::MatrixXd H;             ///< residual.size() x states()
    Eigen::VectorXd R;             ///< noise variance per component [SI^2]
    bool gated = false;            ///< apply the chi-square gate (no forced acceptance)
};

/// Filter output at one instant: the corrected navigation state and its uncertainty.
struct Solution {
    ins::NavState nav;                        ///< corrected state (time, position, velocity, attitude)
    ins::ImuErrors imu;                       ///< sensor-error estimates (total: compensation + residual)
    Eigen::Vector3d pos_std_n = Eigen::Vector3d::Zero();  ///< [m, n]
    Eigen::Vector3d vel_std_n = Eigen::Vector3d::Zero();  ///< [m/s, n]
    Eigen::Vector3d euler_std = Eigen::Vector3d::Zero();  ///< roll, pitch, yaw std [rad]
    Eigen::Vector3d phi_std_n = Eigen::Vector3d::Zero();  ///< attitude error std [rad, n]
    Eigen::Vector3d bg_std_b = Eigen::Vector3d::Zero();   ///< [rad/s] (0 for 9 states)
    Eigen::Vector3d ba_std_b = Eigen::Vector3d::Zero();   ///< [m/s^2]
    int states = 15;                          ///< which of the sensor-error fields are estimated
    Eigen::VectorXd extra;                    ///< estimates of the extra states (Options::extra_states) [SI]
    Eigen::VectorXd extra_std;                ///< their std [SI]
    Eigen::MatrixXd P_att_extra;              ///< covariance of [dphi_n, extras] (empty without extras)
};

/// Std of roll, pitch, yaw [rad] from an attitude-error covariance in n [rad^2].
Eigen::Vector3d attitude_euler_std(const Eigen::Quaterniond& q_b_n, const Eigen::Matrix3d& P_phi_n);

/// Counts of what the filter did.
struct Counts {
    std::uint64_t samples = 0;       ///< IMU samples integrated
    std::uint64_t propagations = 0;  ///< covariance propagations
    std::uint64_t accepted = 0, rejected = 0, forced = 0;  ///< GPS position/velocity updates
    std::uint64_t zupts = 0, zarus = 0, nhcs = 0;
    /// Adds another run's counts (a filter restarted keeps counting).
    Counts& operator+=(const Counts& o) {
        samples += o.samples;
        propagations += o.propagations;
        accepted += o.accepted;
        rejected += o.rejected;
        forced += o.forced;
        zupts += o.zupts;
        zarus += o.zarus;
        nhcs += o.nhcs;
        return *this;
    }
};

/// The error-state filter. Usage: init(), then for each IMU sample predict(); at a measurement
/// epoch (split the sample with split_sample so that the state time equals the fix time) call
/// update_gps() etc. solution() is valid at any time. Throws core::DataError when the state or
/// covariance becomes non-finite, collapses (a variance <= 0) or blows up (max_pos_std_m).
class Filter {
public:
    virtual ~Filter() = default;

    /// Starts at `state` with sensor-error estimates `imu` (removed from every sample) and the
    /// initial covariance of the Noise given at construction.
    virtual void init(const ins::NavState& state, const ins::ImuErrors& imu) = 0;
    /// Integrates one IMU sample (raw: the filter removes its sensor-error estimates).
    virtual void predict(const ins::ImuSample& raw) = 0;
    /// GPS position (and velocity, when the fix has one) update at the current state time.
    /// Returns one UpdateInfo per update (position first).
    virtual std::vector<UpdateInfo> update_gps(const GpsFix& fix) = 0;
    /// Zero-velocity update with std `std_mps` [m/s].
    virtual UpdateInfo update_zupt(double std_mps) = 0;
    /// Zero-angular-rate update: the mean compensated rate `w_ib_b` of a stationary window minus
    /// the Earth rate should be zero; std [rad/s].
    virtual UpdateInfo update_zaru(const Eigen::Vector3d& mean_w_ib_b, double std_radps) = 0;
    /// Non-holonomic constraint: body-frame lateral and vertical velocity zero, std [m/s].
    virtual UpdateInfo update_nhc(double std_mps) = 0;
    /// Generic update (Observation). Throws core::UsageError for inconsistent sizes.
    virtual UpdateInfo update(const Observation& obs) = 0;
    /// Replaces the yaw (e.g. from the GPS course) and sets its variance, decorrelating it.
    virtual void reset_yaw(double yaw_rad, double yaw_std_rad) = 0;
    /// Propagates the covariance to the current time now (before an output epoch, e.g.) and, with
    /// the smoother, stores an epoch flagged `output`.
    virtual void mark_epoch(bool output) = 0;

    virtual Solution solution() const = 0;
    virtual const ins::Strapdown& ins() const = 0;
    virtual const Counts& counts() const = 0;
    /// Diagonal of the covariance [SI units squared].
    virtual Eigen::VectorXd variances() const = 0;
    virtual int states() const = 0;
    /// Index of the first extra state (Options::extra_states) in the error state.
    virtual int extra_offset() const = 0;
    /// The extra states' estimates (after the last feedback) [SI].
    virtual const Eigen::VectorXd& extra_estimates() const = 0;

    /// Runs the RTS smoother backward over the stored epochs and calls `out` for each epoch flagged
    /// output, in time order. Throws core::UsageError unless Options::smoother was set.
    virtual void smooth(const std::function<void(const Solution&)>& out) = 0;
    /// Bytes stored per smoother epoch (for the memory budget).
    virtual std::size_t smoother_bytes_per_epoch() const = 0;
    virtual std::size_t smoother_epochs() const = 0;
};

/// Makes a filter. Throws core::UsageError for inconsistent options or noise (a std < 0, a
/// correlation time <= 0, propagate_every < 1, an unknown gate probability).
std::unique_ptr<Filter> make_filter(const Options& options, const Noise& noise);

/// Splits an IMU sample at time t_s (t_s - dt_s < t < t_s) into two with the same mean rates.
std::pair<ins::ImuSample, ins::ImuSample> split_sample(const ins::ImuSample& s, double t_s);

/// Chi-square quantile for `dof` (1..6) at probability `p` (one of the gate probabilities).
double chi2_quantile(int dof, double p);

/// Stationarity detector for ZUPT/ZARU on blocks of samples (ins::StillTest, docs/kf-fuse.md, AIDS):
/// still while the blocks of the last window_s agree with each other within the rest noise
/// (set_noise: measured at rest, else the noise model's per-sample std) and with the absolute
/// tolerances (compensated block mean |w| below 0.29 deg/s, f within 0.1 m/s^2 of the specific
/// force at rest in the filter's attitude, both raised with the noise). The flag changes at block
/// ends.
class StillDetector {
public:
    explicit StillDetector(double window_s = 0.5, double block_s = 0.1);
    ins::StillTest& test() { return test_; }
    void set_noise(const ins::RestNoise& n) { noise_ = n; }
    const ins::RestNoise& noise() const { return noise_; }
    /// Adds a compensated sample; returns true while the last window_s were still. `nav`: the
    /// INS state after it, whose attitude and position give the specific force at rest,
    /// C_n_b^T (0, 0, -g), at each block's end.
    bool add(const Eigen::Vector3d& w_ib_b, const Eigen::Vector3d& f_ib_b, double dt_s, const ins::NavState& nav);
    /// Other evidence saw motion now (the still window found at the start ended by motion): the
    /// next still stretch begins after it, not with the samples that moved.
    void moved() {
        blocks_.clear();
        still_s_ = 0.0;
        still_ = false;
        sum_w_.setZero();
        sum_f_.setZero();
    }
    /// Mean rate over the current still stretch [rad/s, b].
    Eigen::Vector3d mean_w_ib_b() const { return still_s_ > 0 ? Eigen::Vector3d(sum_w_ / still_s_) : Eigen::Vector3d::Zero(); }
    double still_s() const { return still_s_; }
    /// Why the last block was not still ("" when it was).
    const std::string& why() const { return why_; }
    /// The speed a steady acceleration below the test's threshold gathers over the window: what a
    /// zero-velocity update may be off by (the ZUPT's noise) [m/s]. dt_s: the sample interval.
    double undetected_speed_mps(double dt_s) const {
        const double n = std::max(1.0, blocks_block_s_ / dt_s);
        return (test_.k_sigma * noise_.f_std_mps2.norm() / std::sqrt(n) + test_.accel_floor_mps2) * window_s_;
    }

private:
    double window_s_;
    double blocks_block_s_;
    ins::BlockAccumulator blocks_;
    ins::StillTest test_;
    ins::RestNoise noise_;
    double still_s_ = 0.0;
    bool still_ = false;
    Eigen::Vector3d sum_w_ = Eigen::Vector3d::Zero(), sum_f_ = Eigen::Vector3d::Zero();
    std::string why_;
};

}  // namespace ohby::kf
