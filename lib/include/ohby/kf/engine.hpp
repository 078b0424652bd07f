// The INS/GNSS fusion engine: initialisation, GNSS updates, aids (ZUPT/ZARU, NHC, ...) and the
// health of the filter, fed with one measurement at a time. kf-fuse maps records to these calls.
//
// Usage: make an Engine with its options and a Reporter (which receives the engine's messages);
// feed it, in time order, nav_state() (a candidate initial state, e.g. ins-run's first nav
// record), gnss() and imu(); call finish() at the end of the input. Outputs arrive through the
// callbacks: on_nav (a forward solution at the output rate, or nothing with the smoother until
// smooth()), on_update (every measurement update), on_start (the filter has started: records
// held while aligning may be written now). Library code: it never prints; errors are
// core::DataError / core::UsageError without a place (the caller adds file:line).
//
// An aid (class Aid) is a measurement model with its gating and health: after every integrated
// IMU sample the engine runs each aid in order; an aid updates the filter through
// Filter::update(Observation) (or a built-in update) and returns what it did. Aids that read
// their own records (a barometer, a magnetometer) keep a queue that the caller fills and apply
// the measurements whose time has come.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ohby/core/report.hpp"
#include "ohby/core/units.hpp"
#include "ohby/ins/align.hpp"
#include "ohby/kf/filter.hpp"

namespace ohby::kf {

/// Where the initial state comes from, unless given.
struct InitOptions {
    std::optional<geo::Llh> llh;                 ///< initial position (else the first gnss fix) [rad, rad, m]
    std::optional<double> roll_rad, pitch_rad;   ///< given together with yaw_rad
    std::optional<double> yaw_rad;               ///< given heading (with alignment: replaces gyrocompassing)
    double align_s = 30.0;                       ///< longest still window to level on (ins::StillFinder) [s]
    double align_min_s = 2.0;                    ///< shortest still window that motion may end [s]
    double align_accel_tol_mps2 = 0.3;           ///< absolute motion test on block-mean |f| - g [m/s^2]
    double align_gyro_tol_radps = core::deg2rad(1.0);  ///< absolute motion test on block-mean |w| [rad/s]
    /// Starting from a nav_state() (ins-run's first nav record): never (align, or the attitude
    /// given), when one comes before the filter starts otherwise, or required (ins-run's stream,
    /// --init-source nav: do not align, wait for it; finish() names its absence).
    enum class NavStart { never, if_first, required };
    NavStart nav_start = NavStart::if_first;
    std::optional<Eigen::Vector3d> v_eb_n;       ///< initial velocity with a given attitude [m/s, n]
    double max_yaw_std_rad = core::deg2rad(5.0);  ///< gyrocompass only below this expected error [rad]
    double yaw_speed_mps = 5.0;                  ///< unknown yaw: from the gnss course above this speed [m/s]
    double yaw_course_std_rad = core::deg2rad(2.0);  ///< smallest std of a yaw from the course [rad]
    bool restart_at_yaw = false;                 ///< unknown yaw: no fixes while moving, restart at the course
    bool align_gyro_bias = false;                ///< initial gyro bias from the window's mean rate
};

/// How gnss records become fixes.
struct GnssOptions {
    double delay_s = 0.0;          ///< time stamp minus time of validity [s]
    double pos_std_m = 0.0;        ///< std of fixes without std fields; 0: such a fix is an error [m]
    double vel_std_mps = 0.0;      ///< std of velocities without one; 0: such a velocity is unused [m/s]
    bool use_velocity = true;      ///< fuse the velocity (the course is used for the yaw either way)
    double std_scale = 1.0;        ///< the receiver's position and velocity stds are multiplied by this [1]
    double std_floor_m = 0.0;      ///< position std at least this (after the scale) [m]
    double float_factor = 3.0;     ///< fixes of type rtk_float: stds multiplied by this too [1]
};

/// The built-in aids.
struct AidOptions {
    bool zupt = false;             ///< zero-velocity and zero-rate updates while still
    double zupt_speed_mps = 0.3;   ///< ... and the gnss speed is below this [m/s]
    double zupt_gps_age_s = 2.0;   ///< the gnss speed tests apply while the last fix is younger [s]
    double speed_window_s = 5.0;   ///< positions of this long give the speed of position-only fixes [s]
    bool nhc = false;              ///< non-holonomic constraint (ground vehicles)
    double nhc_std_mps = 0.1;      ///< its noise [m/s]
    bool estimate_mount = false;   ///< IMU-to-body misalignment states (with nhc)
    double mount_std_rad = core::deg2rad(5.0);  ///< their initial std per axis [rad]
    /// > 0: the vehicle stood level during the alignment window, within this std per axis (the
    /// mounting's roll and pitch from the levelled IMU; needs estimate_mount) [rad]
    double level_start_std_rad = 0.0;
    /// > 0: the vehicle also stands level in roll at every stop (still and slow for level_settle_s;
    /// the road's bank within this std; the pitch is the road's slope, which the NHC observes),
    /// one gated update per stop (the mounting's roll; needs estimate_mount) [rad]
    double level_stops_std_rad = 0.0;
    double level_settle_s = 2.0;   ///< a stop this long is levelled on (the suspension settled) [s]
};

/// The health monitor over the normalised innovations (docs/kf-fuse.md, HEALTH).
struct HealthOptions {
    bool recover = true;               ///< re-initialise from the gnss when inconsistent (not with the smoother)
    std::size_t window = 10;           ///< gnss updates in the NIS window
    double max_median_nis = 3.0;       ///< median NIS per degree of freedom of the window above this: inconsistent [1]
    int max_rejects_in_row = 5;        ///< this many gnss updates rejected in a row: inconsistent
    double max_pos_std_m = 100.0;      ///< horizontal position std above this: warned once [m]
};

struct EngineOptions {
    Options filter;
    Noise noise;
    InitOptions init;
    GnssOptions gnss;
    AidOptions aids;
    HealthOptions health;
    /// Coarse mounting, applied to every raw sample: the filter navigates these axes (the body
    /// frame but for an estimated residual misalignment).
    ins::SensorMount mount;
    double rate_hz = 10.0;         ///< output rate [Hz]
    double max_gap_s = 0.1;        ///< largest gap between imu samples [s]
};

/// One gnss record, as read (SI; optional fields missing when the record has none).
struct GnssInput {
    double t_s = 0.0;                          ///< time stamp [s]
    geo::Llh llh;                              ///< antenna position [rad, rad, m]
    std::optional<Eigen::Vector3d> pos_std_n;  ///< N, E, D std [m]
    std::optional<Eigen::Vector2d> v_ne;       ///< horizontal velocity [m/s, n]
    std::optional<double> vd_mps;              ///< vertical velocity, down [m/s]
    std::optional<double> vel_std_mps;         ///< velocity std per axis [m/s]
    std::optional<std::string> fix;            ///< fix type (rtk_float is inflated)
};

/// A candidate initial state (ins-run's first nav record).
struct InitialState {
    ins::NavState nav;
    ins::ImuErrors imu;            ///< sensor errors the source removed
    std::string source = "ins";
};

/// Evidence about the motion, shared by the aids: IMU stillness and the speed from gnss and the
/// filter, never a default (docs/kf-fuse.md, AIDS).
struct MotionEvidence {
    StillDetector still;                        ///< on the compensated samples, thresholds from the rest noise
    bool still_now = false;                     ///< the IMU has been still for the detector's window
    double last_gnss_t_s = -1e300;              ///< time of validity of the last fix [s]
    std::optional<double> gnss_speed_mps;       ///< horizontal speed the last fix reported, if it had velocity [m/s]
    /// Horizontal speed from the positions: least-squares line through the fixes of the last
    /// speed_window_s (at least 3), and its std from the fixes' position std.
    std::optional<double> fit_speed_mps, fit_speed_std_mps;
    double fit_t_s = -1e300;                    ///< time of the last fix of that fit [s]
    Eigen::Vector2d fit_v_ne = Eigen::Vector2d::Zero();  ///< the fit's velocity [m/s, n]
    double fit_tmean_s = 0.0;                   ///< mean time of its fixes, where the slope is the velocity [s]
    bool stationary_update = false;             ///< a zero-velocity update was applied at this sample
    bool yaw_from_aid = false;                  ///< an aid (the magnetometer) has set the yaw: it is known
    /// True when the speeds known say the vehicle is slower than `speed_mps`: the filter's own
    /// speed (within 3 sigma), the last fix's reported speed and the position fit (within 3 sigma),
    /// each while younger than `age_s`.
    bool slow(const Filter& f, double speed_mps, double age_s) const;
};

/// What an aid sees after an IMU sample.
struct AidContext {
    Filter& filter;
    const ins::ImuSample& sample;  ///< the raw sample just integrated
    MotionEvidence& motion;
    const Noise& noise;
    core::Reporter& report;
};

/// A measurement model with its gating and health (engine.hpp module comment).
class Aid {
public:
    virtual ~Aid() = default;
    virtual const char* name() const = 0;
    /// Extra filter states the aid's model needs (Filter::extra_offset() + extra_index() on).
    virtual std::vector<ExtraState> extra_states() const { return {}; }
    void set_extra_index(int i) { extra_index_ = i; }
    int extra_index() const { return extra_index_; }
    /// Runs after every integrated sample; appends the updates it applied.
    virtual void after_sample(AidContext& ctx, std::vector<UpdateInfo>& updates) = 0;
    /// Every gnss fix as the engine takes it, in input order: its time of validity (after the
    /// delay) and its std as the filter will use it (scaled, float fixes inflated, floored).
    virtual void on_gnss(const GpsFix& fix) { (void)fix; }

private:
    int extra_index_ = -1;
};

/// The fusion engine (module comment).
class Engine {
public:
    Engine(EngineOptions options, core::Reporter& report);
    ~Engine();

    void nav_state(const InitialState& s);
    void gnss(const GnssInput& g);
    void imu(const ins::ImuSample& raw);
    /// End of input: throws core::DataError when the filter never started (naming why).
    void finish();
    /// The stream carries an initial state (ins-run's): wait for it instead of aligning, unless
    /// InitOptions::nav_start is never.
    void expect_nav_state() {
        if (o_.init.nav_start == InitOptions::NavStart::if_first) o_.init.nav_start = InitOptions::NavStart::required;
    }
    /// Adds an aid, run after the built-in ones (before the first imu sample: its extra states
    /// join the filter).
    void add_aid(std::unique_ptr<Aid> aid);
    /// The residual mounting estimate (rotation vector of C_s_b, the filter's axes to the body) and its
    /// std, with AidOptions::estimate_mount [rad].
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> mount_estimate() const;

    bool started() const { return started_; }
    /// An alignment window is being gathered (records of it should be held until on_start).
    bool aligning() const { return aligning_; }
    std::size_t imu_seen() const { return imu_seen_; }
    /// Times the health monitor re-initialised the filter from the gnss.
    int recoveries() const { return recoveries_; }

    /// Runs the RTS smoother (Options::smoother) and calls on_nav per output epoch.
    void smooth();
    std::size_t smoother_epochs() const;
    std::size_t smoother_bytes_per_epoch() const;
    /// Counts of the filter, including those before a restart.
    Counts counts() const;
    const Filter& filter() const { return *filter_; }

    std::function<void(const Solution&)> on_nav;
    std::function<void(const UpdateInfo&)> on_update;
    std::function<void()> on_start;

private:
    struct Fix {
        GpsFix fix;
        std::optional<Eigen::Vector3d> reported_v_n;  ///< velocity as reported (the course), fused or not
        double reported_vel_std_mps = 0.0;
        bool course_from_positions = false;           ///< reported_v_n is the fit of the positions
        double course_std_rad = 0.0;                  ///< std of the course from the fit (0: from the velocity std)
    };
    void try_start(const ins::ImuSample& s);
    void align(const ins::ImuSample& s);
    void start(const ins::NavState& st, const ins::ImuErrors& e, bool yaw_known);
    void update_level(bool at_stop);
    void level_at_stops(const ins::ImuSample& s);
    void step(ins::ImuSample s);
    void predict(const ins::ImuSample& s);
    void apply_fix(const Fix& f);
    void restart(const Fix& f, double course_rad, double yaw_std_rad);
    /// Starts the filter again at `st` with the current sensor-error and extra-state estimates and
    /// the initial covariance of `noise`.
    /// Starts a new filter at `st`; the extra states keep their estimates, and their std too with
    /// keep_extra_std (else the initial std).
    void reinit(const ins::NavState& st, const Noise& noise, const ins::ImuErrors* imu, bool keep_extra_std);
    ins::ImuErrors init_imu_;             ///< sensor-error estimates at the start
    void check_health(const Fix& f, const std::vector<UpdateInfo>& updates);
    void recover(const Fix& f, const std::string& cause);
    std::deque<double> nis_window_;       ///< NIS per degree of freedom of the last gnss updates
    int gnss_rejects_in_row_ = 0;
    int recoveries_ = 0;
    std::vector<std::string> health_warned_;  ///< causes warned about (once each)
    bool sigma_warned_ = false;
    void output();
    void emit_nav(const Solution& s);
    /// The body frame's solution from the filter's (estimated mounting), else `s` itself.
    Solution to_body(const Solution& s) const;
    int mount_index_ = -1;   ///< index of the mounting among the extra states
    double stop_s_ = 0.0;     ///< how long the vehicle has stood (level_stops) [s]
    double moving_s_ = 0.0;   ///< how long the speeds have said it moves (level_stops) [s]
    bool stop_levelled_ = false;  ///< this stop's level update is done
    std::size_t level_stops_used_ = 0, level_stops_rejected_ = 0, level_stops_since_reinit_ = 0;
    std::uint64_t level_count_ = 0;  ///< samples seen by level_at_stops
    double level_dt_s_ = 0.0;        ///< time since its last evaluation [s]
    void log(const UpdateInfo& i);

    EngineOptions o_;
    core::Reporter& report_;
    void update_rest_noise(const ins::ImuSample& s);
    void set_still_noise(const ins::RestNoise& measured, double dt_s);
    ins::RestNoise measured_rest_;   ///< from the alignment window, if any
    bool noise_set_ = false;
    void track_positions(const GnssInput& g, const GpsFix& f);

    std::unique_ptr<Filter> filter_;
    std::unique_ptr<ins::StillFinder> finder_;
    ins::BlockAccumulator rest_blocks_{0.1};     ///< blocks while the gnss says stopped (rest noise)
    Eigen::Vector3d rest_w2_ = Eigen::Vector3d::Zero(), rest_f2_ = Eigen::Vector3d::Zero();
    double rest_s_ = 0.0;
    std::size_t rest_n_ = 0;
    bool rest_used_ = false;
    struct PosFix {
        double t_s;
        Eigen::Vector2d ne_m;   ///< north, east from the first fix [m]
        double std_m;           ///< horizontal std per axis [m]
        double ins_speed_mps;   ///< the INS's horizontal speed then (0 before the start) [m/s]
    };
    /// Alignment on the move (the start moving): the fixes' velocity and the mean specific force
    /// between two fixes give the acceleration to level on, the course the yaw.
    void consider_moving_start(const Fix& f);
    bool start_moving(const ins::ImuSample& s);
    struct MovingStart {
        double t_s = 0.0;
        geo::Llh llh;
        Eigen::Vector3d v_n, f_n, f_b;   ///< velocity, the specific force asked for and measured
        double vel_std_mps = 0.0, level_std_rad = 0.0, yaw_std_rad = 0.0;
    };
    std::optional<std::pair<double, Eigen::Vector3d>> prev_fix_v_;  ///< time and velocity of the last fix before the start
    Eigen::Vector3d pre_f_sum_ = Eigen::Vector3d::Zero();  ///< raw specific force gathered since that fix
    std::size_t pre_n_ = 0;
    std::optional<MovingStart> moving_start_;
    std::deque<PosFix> pos_fixes_;
    double ins_speed_at(double t_s) const;
    std::optional<geo::Llh> pos_origin_;
    std::vector<std::unique_ptr<Aid>> aids_;
    std::deque<Fix> fixes_;
    std::optional<InitialState> init_nav_;
    std::optional<geo::Llh> pos_;
    std::optional<double> last_t_;
    double sample_start_s_ = 0.0;   ///< start of the sample being processed [s]
    MotionEvidence motion_;
    Counts counts_before_;
    double next_out_t_ = 0.0;
    std::size_t imu_seen_ = 0;
    bool attitude_given_ = false, started_ = false, aligning_ = false, yaw_known_ = true;
    std::vector<UpdateInfo> scratch_;
};

/// ZUPT/ZARU (docs/kf-fuse.md, AIDS): while the IMU is still and the gnss speed is low.
std::unique_ptr<Aid> make_zupt_aid(const AidOptions& o);
/// Non-holonomic constraint with the ground-vehicle check (docs/kf-fuse.md, AIDS), and with
/// estimate_mount the residual mounting as three extra states.
std::unique_ptr<Aid> make_nhc_aid(const AidOptions& o);

/// The left Jacobian of SO(3) at rotation vector phi: exp([(phi + d) x]) = exp([J d x]) exp([phi x])
/// to first order in d (Barfoot (2017), State Estimation for Robotics, eq. 7.86).
Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& phi);

}  // namespace ohby::kf
