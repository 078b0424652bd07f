// The INS/GNSS fusion engine: start-up (alignment or a given state), gnss fixes at their own epoch,
// the aids and their checks (engine.hpp).
#include "ohby/kf/engine.hpp"

#include <algorithm>
#include <cmath>

#include "ohby/core/error.hpp"
#include "ohby/geo/wgs84.hpp"
#include "ohby/math/rotation.hpp"
#include "say.hpp"

namespace ohby::kf {

using core::deg2rad;
using core::rad2deg;
using detail::say;

Engine::Engine(EngineOptions o, core::Reporter& report) : o_(std::move(o)), report_(report) {
    if (!(o_.rate_hz > 0)) throw core::UsageError("output rate must be > 0");
    if (!(o_.aids.zupt_gps_age_s > 0)) throw core::UsageError("zupt gps age must be > 0");
    if (o_.init.restart_at_yaw && o_.filter.smoother) {
        throw core::UsageError("restart at yaw cannot be combined with the smoother");
    }
    if (o_.init.roll_rad.has_value() != o_.init.pitch_rad.has_value()) {
        throw core::UsageError("roll and pitch are given together (with the yaw)");
    }
    attitude_given_ = o_.init.roll_rad && o_.init.pitch_rad && o_.init.yaw_rad;
    if (o_.init.roll_rad && !attitude_given_) throw core::UsageError("roll and pitch need the yaw too");
    if (o_.init.llh) pos_ = o_.init.llh;
    if (o_.aids.estimate_mount && !o_.aids.nhc) {
        throw core::UsageError("--estimate-mount needs --nhc: only the constraint on the body velocity observes the mounting");
    }
    if (o_.aids.estimate_mount && o_.filter.variant == Variant::nav9) {
        throw core::UsageError("--estimate-mount needs 15 or 21 states");
    }
    if (o_.aids.level_start_std_rad > 0 && !o_.aids.estimate_mount) {
        throw core::UsageError("--level-start needs --estimate-mount: it gives the mounting's roll and pitch");
    }
    if (o_.aids.level_stops_std_rad > 0 && !o_.aids.estimate_mount) {
        throw core::UsageError("--level-stops needs --estimate-mount: it gives the mounting's roll");
    }
    filter_ = make_filter(o_.filter, o_.noise);  // checks the options before any input is read
    if (o_.aids.zupt) add_aid(make_zupt_aid(o_.aids));
    if (o_.aids.nhc) {
        add_aid(make_nhc_aid(o_.aids));
        if (o_.aids.estimate_mount) mount_index_ = aids_.back()->extra_index();
    }
}

Engine::~Engine() = default;

void Engine::add_aid(std::unique_ptr<Aid> aid) {
    if (started_ || imu_seen_ > 0) throw core::UsageError(say("aid {} added after the first imu sample", aid->name()));
    const std::vector<ExtraState> extra = aid->extra_states();
    if (!extra.empty()) {
        aid->set_extra_index(static_cast<int>(o_.filter.extra_states.size()));
        o_.filter.extra_states.insert(o_.filter.extra_states.end(), extra.begin(), extra.end());
        filter_ = make_filter(o_.filter, o_.noise);
    }
    aids_.push_back(std::move(aid));
}

namespace {

/// The IMU's position from the antenna's and the lever arm resolved in n, l_n = C_b_n l_ba_b.
geo::Llh imu_position(const geo::Llh& antenna, const Eigen::Vector3d& l_n) {
    const double lat = antenna.lat_rad;
    geo::Llh p;
    p.lat_rad = lat - l_n.x() / (geo::meridian_radius_m(lat) + antenna.h_m);
    p.lon_rad = antenna.lon_rad - l_n.y() / ((geo::transverse_radius_m(lat) + antenna.h_m) * std::cos(lat));
    p.h_m = antenna.h_m + l_n.z();
    return p;
}

}  // namespace

Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& phi) {
    const double th = phi.norm();
    const Eigen::Matrix3d S = math::skew(phi);
    if (th < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * S;
    return Eigen::Matrix3d::Identity() + (1.0 - std::cos(th)) / (th * th) * S + (th - std::sin(th)) / (th * th * th) * S * S;
}

std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> Engine::mount_estimate() const {
    if (mount_index_ < 0 || !started_) return std::nullopt;
    const Solution s = filter_->solution();
    return std::make_pair(Eigen::Vector3d(s.extra.segment<3>(mount_index_)), Eigen::Vector3d(s.extra_std.segment<3>(mount_index_)));
}

Solution Engine::to_body(const Solution& s) const {
    if (mount_index_ < 0) return s;
    // C_b_n = C_s_n C_s_b^T; its error dphi_b = dphi_n + C_b_n J_l(rho) x_rho (engine.hpp, NHC aid).
    Solution b = s;
    const Eigen::Vector3d rho = s.extra.segment<3>(mount_index_);
    const Eigen::Quaterniond q_s_b = math::rotvec_to_quat(rho);
    b.nav.q_b_n = (s.nav.q_b_n * q_s_b.conjugate()).normalized();
    const Eigen::Matrix3d C_b_n = math::quat_to_dcm(b.nav.q_b_n);
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>().setIdentity();
    J.rightCols<3>() = C_b_n * so3_left_jacobian(rho);
    Eigen::Matrix<double, 6, 6> P;
    const Eigen::MatrixXd& A = s.P_att_extra;
    const int m = 3 + mount_index_;
    P.topLeftCorner<3, 3>() = A.topLeftCorner(3, 3);
    P.topRightCorner<3, 3>() = A.block(0, m, 3, 3);
    P.bottomLeftCorner<3, 3>() = A.block(m, 0, 3, 3);
    P.bottomRightCorner<3, 3>() = A.block(m, m, 3, 3);
    const Eigen::Matrix3d P_b = J * P * J.transpose();
    b.phi_std_n = P_b.diagonal().cwiseMax(0.0).cwiseSqrt();
    b.euler_std = attitude_euler_std(b.nav.q_b_n, P_b);
    return b;
}

void Engine::emit_nav(const Solution& s) {
    if (on_nav) on_nav(to_body(s));
}

void Engine::nav_state(const InitialState& s) {
    if (!started_ && !init_nav_ && o_.init.nav_start != InitOptions::NavStart::never) init_nav_ = s;
}

void Engine::gnss(const GnssInput& g) {
    if (!pos_) pos_ = g.llh;
    Fix f;
    f.fix.t_s = g.t_s - o_.gnss.delay_s;
    f.fix.llh = g.llh;
    // The receiver's std, scaled (and inflated for a float fix), then floored; a default std given
    // by the user is taken as it is.
    const double scale = o_.gnss.std_scale * (g.fix && *g.fix == "rtk_float" ? o_.gnss.float_factor : 1.0);
    if (g.pos_std_n) {
        f.fix.pos_std_n = *g.pos_std_n;
        for (int i = 0; i < 3; ++i) {
            if (!(f.fix.pos_std_n[i] > 0.0)) {
                throw core::DataError(say("gps record at t = {} s: position std {} m is not > 0", g.t_s, f.fix.pos_std_n[i]));
            }
        }
        f.fix.pos_std_n = (f.fix.pos_std_n * scale).cwiseMax(o_.gnss.std_floor_m);
    } else if (o_.gnss.pos_std_m > 0) {
        f.fix.pos_std_n.setConstant(std::max(o_.gnss.pos_std_m, o_.gnss.std_floor_m));
    } else {
        throw core::DataError(say("gps record at t = {} s has no pos_n/e/d_std_m; give --gps-pos-std-m", g.t_s));
    }
    // The ZUPT speed tests use the reported speed whether or not the velocity is fused; without
    // one, the speed of the positions (never a default).
    motion_.last_gnss_t_s = f.fix.t_s;
    motion_.gnss_speed_mps.reset();
    if (g.v_ne) motion_.gnss_speed_mps = g.v_ne->norm();
    track_positions(g, f.fix);
    if (g.vel_std_mps && !(*g.vel_std_mps > 0.0)) {
        if (o_.gnss.use_velocity && g.v_ne && g.vd_mps) {
            throw core::DataError(say("gps record at t = {} s: velocity std {} m/s is not > 0", g.t_s, *g.vel_std_mps));
        }
    }
    if (o_.gnss.use_velocity && g.v_ne && g.vd_mps) {
        const double sd = g.vel_std_mps ? *g.vel_std_mps * scale : o_.gnss.vel_std_mps;
        if (sd > 0) {
            f.fix.v_ea_n = Eigen::Vector3d(g.v_ne->x(), g.v_ne->y(), *g.vd_mps);
            f.fix.vel_std_mps = sd;
        }
    }
    // The reported velocity gives the course (unknown yaw) even when it is not fused.
    if (g.v_ne) {
        f.reported_v_n = Eigen::Vector3d(g.v_ne->x(), g.v_ne->y(), g.vd_mps.value_or(0.0));
        f.reported_vel_std_mps = g.vel_std_mps ? *g.vel_std_mps * scale : o_.gnss.vel_std_mps;
    } else if (motion_.fit_speed_mps) {
        // A position-only receiver: the course of the positions (the fit of the last speed_window_s).
        // The fit's slope is the velocity at the mean time of its fixes: while the speed changes it
        // lags. The INS's own speed change since then (right in size whatever its yaw error on a
        // straight path) brings it to now; a fifth of that change joins its std. The course's std
        // is the slope's across-track std over the speed.
        const double v_fit = *motion_.fit_speed_mps;
        const double dv = started_ ? filter_->ins().state().v_eb_n.head<2>().norm() - ins_speed_at(motion_.fit_tmean_s) : 0.0;
        const double v_now = std::max(v_fit + dv, 0.0);
        const Eigen::Vector2d dir = v_fit > 0 ? Eigen::Vector2d(motion_.fit_v_ne / v_fit) : Eigen::Vector2d::Zero();
        f.reported_v_n = Eigen::Vector3d(dir.x() * v_now, dir.y() * v_now, 0.0);
        f.reported_vel_std_mps = std::hypot(*motion_.fit_speed_std_mps, 0.2 * dv);
        f.course_std_rad = v_fit > 0 ? *motion_.fit_speed_std_mps / v_fit : 1e9;
        f.course_from_positions = true;
    }
    if (!started_ && !attitude_given_ && o_.init.nav_start != InitOptions::NavStart::required) consider_moving_start(f);
    for (auto& a : aids_) a->on_gnss(f.fix);
    fixes_.push_back(f);
}

/// A moving start (Groves (2013) section 5.6.2, in-motion alignment): two fixes with a speed above
/// yaw_speed_mps at least 0.5 s apart give the acceleration a_n = dv / dt; the specific force the
/// motion asks for is f_n = a_n - g_n, and the mean measured one over the same interval f_b: roll
/// and pitch level f_b onto f_n (ins::level_to), the course is the yaw (the vehicle points where it
/// goes). Their stds: the acceleration's, sqrt(2) sigma_v / dt over g, and the course's.
void Engine::consider_moving_start(const Fix& f) {
    const std::optional<Eigen::Vector3d>& v = f.reported_v_n;
    const double t = f.fix.t_s;
    if (!v || v->head<2>().norm() < o_.init.yaw_speed_mps) {
        prev_fix_v_.reset();
        pre_f_sum_.setZero();
        pre_n_ = 0;
        if (v) prev_fix_v_ = std::make_pair(t, *v);
        return;
    }
    if (prev_fix_v_ && t - prev_fix_v_->first >= 0.5 && pre_n_ > 0 && prev_fix_v_->second.head<2>().norm() >= o_.init.yaw_speed_mps) {
        const double dt = t - prev_fix_v_->first;
        MovingStart m;
        m.t_s = t;
        m.llh = f.fix.llh;
        m.v_n = *v;
        m.f_b = pre_f_sum_ / static_cast<double>(pre_n_);
        m.f_n = (*v - prev_fix_v_->second) / dt - geo::gravity_n(f.fix.llh);
        m.vel_std_mps = std::max(f.reported_vel_std_mps, 0.1);
        m.level_std_rad = std::max(o_.noise.init_level_std_rad, std::atan(std::sqrt(2.0) * m.vel_std_mps / dt / core::g0_mps2));
        const double course_sd = f.course_from_positions ? f.course_std_rad : f.reported_vel_std_mps / v->head<2>().norm();
        m.yaw_std_rad = std::hypot(std::max(course_sd, o_.init.yaw_course_std_rad), mount_index_ >= 0 ? o_.aids.mount_std_rad : 0.0);
        moving_start_ = m;
    }
    prev_fix_v_ = std::make_pair(t, *v);
    pre_f_sum_.setZero();
    pre_n_ = 0;
}

/// Starts from the moving alignment at the start of sample s, unless a still window is on its way.
bool Engine::start_moving(const ins::ImuSample& s) {
    if (!moving_start_ || moving_start_->t_s > s.t_s - s.dt_s + 1e-9) return false;
    if (finder_ && finder_->state() == ins::StillFinder::State::gathering &&
        finder_->window().duration_s() + 1e-9 >= std::min(o_.init.align_min_s, o_.init.align_s)) {
        return false;  // a still window long enough: it ends at the motion and wins
    }
    const MovingStart& m = *moving_start_;
    const double yaw = std::atan2(m.v_n.y(), m.v_n.x());
    const math::Euler e = ins::level_to(m.f_b, m.f_n, yaw);
    ins::NavState st;
    st.t_s = sample_start_s_;
    // The fix's position carried to the sample's start by its velocity (a fraction of a sample).
    const geo::EarthAt ea = geo::earth_at(m.llh.lat_rad, m.llh.h_m);
    const double dt = st.t_s - m.t_s;
    st.llh = m.llh;
    st.llh.lat_rad += m.v_n.x() * dt / (ea.R_N_m + m.llh.h_m);
    st.llh.lon_rad += m.v_n.y() * dt / ((ea.R_E_m + m.llh.h_m) * ea.cos_lat);
    st.llh.h_m -= m.v_n.z() * dt;
    st.v_eb_n = m.v_n;
    st.q_b_n = math::euler_to_quat(e);
    Noise& noise = o_.noise;
    noise.init_level_std_rad = m.level_std_rad;
    noise.init_yaw_std_rad = m.yaw_std_rad;
    noise.init_vel_std_mps = std::max(noise.init_vel_std_mps, m.vel_std_mps);
    report_.warn(say("initial state at t = {} s: aligned on the move (no still window at the start): yaw {:.2f} deg from "
                     "the gps course, roll {:.3f} deg and pitch {:.3f} deg levelled on the specific force less the gps "
                     "acceleration, std {:.3g} and {:.3g} deg, speed {:.3g} m/s", st.t_s, rad2deg(e.yaw_rad),
                     rad2deg(e.roll_rad), rad2deg(e.pitch_rad), rad2deg(m.level_std_rad), rad2deg(m.yaw_std_rad),
                     m.v_n.norm()));
    finder_.reset();
    filter_ = make_filter(o_.filter, noise);
    start(st, {}, true);
    step(s);
    return true;
}

/// The horizontal speed of the positions: a least-squares line N(t), E(t) through the fixes of the
/// last speed_window_s; its slope's std is sigma / sqrt(sum (t - mean t)^2) per axis.
void Engine::track_positions(const GnssInput& g, const GpsFix& f) {
    if (!pos_origin_) pos_origin_ = g.llh;
    const geo::EarthAt e = geo::earth_at(pos_origin_->lat_rad, pos_origin_->h_m);
    const Eigen::Vector2d ne((g.llh.lat_rad - pos_origin_->lat_rad) * (e.R_N_m + pos_origin_->h_m),
                             math::wrap_pi(g.llh.lon_rad - pos_origin_->lon_rad) * (e.R_E_m + pos_origin_->h_m) * e.cos_lat);
    const double ins_speed = started_ ? filter_->ins().state().v_eb_n.head<2>().norm() : 0.0;
    pos_fixes_.push_back({f.t_s, ne, std::max(f.pos_std_n.x(), f.pos_std_n.y()), ins_speed});
    while (!pos_fixes_.empty() && pos_fixes_.front().t_s < f.t_s - o_.aids.speed_window_s - 1e-9) pos_fixes_.pop_front();
    motion_.fit_speed_mps.reset();
    motion_.fit_speed_std_mps.reset();
    if (pos_fixes_.size() < 3) return;
    double tm = 0.0, var = 0.0;
    Eigen::Vector2d pm = Eigen::Vector2d::Zero();
    for (const PosFix& p : pos_fixes_) {
        tm += p.t_s;
        pm += p.ne_m;
        var += p.std_m * p.std_m;
    }
    const double n = static_cast<double>(pos_fixes_.size());
    tm /= n;
    pm /= n;
    double stt = 0.0;
    Eigen::Vector2d stp = Eigen::Vector2d::Zero();
    for (const PosFix& p : pos_fixes_) {
        stt += (p.t_s - tm) * (p.t_s - tm);
        stp += (p.t_s - tm) * (p.ne_m - pm);
    }
    if (!(stt > 0.0)) return;
    motion_.fit_v_ne = stp / stt;
    motion_.fit_tmean_s = tm;
    motion_.fit_speed_mps = motion_.fit_v_ne.norm();
    motion_.fit_speed_std_mps = std::sqrt(var / n / stt);
    motion_.fit_t_s = f.t_s;
}

/// The INS's horizontal speed at t_s, interpolated between the fixes kept [m/s].
double Engine::ins_speed_at(double t_s) const {
    if (pos_fixes_.empty()) return 0.0;
    if (t_s <= pos_fixes_.front().t_s) return pos_fixes_.front().ins_speed_mps;
    for (std::size_t i = 1; i < pos_fixes_.size(); ++i) {
        const PosFix& a = pos_fixes_[i - 1];
        const PosFix& b = pos_fixes_[i];
        if (t_s <= b.t_s) return a.ins_speed_mps + (b.ins_speed_mps - a.ins_speed_mps) * (t_s - a.t_s) / (b.t_s - a.t_s);
    }
    return pos_fixes_.back().ins_speed_mps;
}

bool MotionEvidence::slow(const Filter& f, double speed_mps, double age_s) const {
    const Solution s = f.solution();
    const double v = s.nav.v_eb_n.head<2>().norm();
    // Within 3 sigma, but at most twice the threshold: in an outage the std grows, and a cruise that
    // looks still to the IMU must not pass for a stop.
    if (v > speed_mps + std::min(3.0 * s.vel_std_n.head<2>().norm(), speed_mps)) return false;
    const double t = s.nav.t_s;
    if (t - last_gnss_t_s < age_s && gnss_speed_mps && *gnss_speed_mps >= speed_mps) return false;
    if (t - fit_t_s < age_s && fit_speed_mps && *fit_speed_mps >= speed_mps + 3.0 * *fit_speed_std_mps) return false;
    return true;
}

void Engine::imu(const ins::ImuSample& raw) {
    ins::ImuSample s = raw;
    if (!o_.mount.identity()) {
        s.w_ib_b = o_.mount.gyro_to_body(raw.w_ib_b);
        s.f_ib_b = o_.mount.accel_to_body(raw.f_ib_b);
    }
    ++imu_seen_;
    if (!(s.dt_s > 0)) throw core::DataError(say("imu record at t = {} s: dt_s {} is not > 0", s.t_s, s.dt_s));
    if (last_t_) {
        const double gap = (s.t_s - s.dt_s) - *last_t_;
        // A duplicated or overlapping sample would integrate the same motion twice (as in ins-run).
        if (-gap > 0.5 * s.dt_s) {
            throw core::DataError(say("field \"t_s\": imu sample {} s (dt {} s) starts {:.6g} s before the previous one "
                                      "ended at {} s (a duplicated or overlapping record)", s.t_s, s.dt_s, -gap, *last_t_));
        }
        if (gap > o_.max_gap_s) {
            throw core::DataError(say("gap of {:.6g} s in the imu samples before t = {} s (--max-gap-s {})", gap, s.t_s,
                                      o_.max_gap_s));
        }
    }
    // The start of this sample: the previous one's end, as read (s.t_s - s.dt_s may differ in the
    // last bit, and the first nav record must not precede a record of the same time).
    sample_start_s_ = last_t_ ? *last_t_ : s.t_s - s.dt_s;
    last_t_ = s.t_s;
    if (!started_) {
        try_start(s);
        return;
    }
    step(s);
}

void Engine::finish() {
    if (recoveries_ > 0) {
        report_.warn(say("health: the filter was re-initialised from the gnss {} time(s)", recoveries_));
    }
    if (started_ && o_.aids.level_stops_std_rad > 0) {
        std::string why;
        if (level_stops_used_ + level_stops_rejected_ == 0) {
            why = say(" (no stop of {} s still and below {} m/s after the start: the mounting's roll is {})",
                      o_.aids.level_settle_s, o_.aids.zupt_speed_mps,
                      o_.aids.level_start_std_rad > 0 ? "--level-start's" : "the prior's");
        } else if (level_stops_since_reinit_ < level_stops_used_) {
            why = say("; {} of them after the last re-initialisation, which reset the mounting's std",
                      level_stops_since_reinit_);
        }
        report_.warn(say("--level-stops: levelled on {} stop(s), {} rejected as not level{}", level_stops_used_,
                         level_stops_rejected_, why));
    }
    if (started_ && !yaw_known_) {
        report_.warn(say("the yaw was never known: no fix reported, nor did the positions show, a speed above {} m/s "
                         "(--yaw-speed-mps); the heading is a guess with a 60 deg std", o_.init.yaw_speed_mps));
    }
    if (started_) return;
    if (o_.init.nav_start == InitOptions::NavStart::required && !init_nav_) {
        throw core::DataError("no nav record of source ins to start from (an ins-run stream, or --init-source nav); give "
                              "--init-source align to align again");
    }
    if (aligning_) {
        const double have = finder_ ? finder_->window().duration_s() : 0.0;
        throw core::DataError(say("input ended while gathering the still window ({:.3f} s of still data, {:.3f} s needed at least; "
                                  "--align-s {} is its longest, a window ended by motion needs {} s); give a shorter --align-s or the initial attitude",
                                  have, std::min(o_.init.align_s, o_.init.align_min_s), o_.init.align_s,
                                  o_.init.align_min_s));
    }
    if (imu_seen_ == 0) throw core::DataError("no imu records in the input");
    throw core::DataError("no initial position: no gps or nav record; give --lat-deg --lon-deg --h-m");
}

void Engine::try_start(const ins::ImuSample& s) {
    if (init_nav_ && init_nav_->nav.t_s <= s.t_s - s.dt_s + 1e-9) {
        const math::Euler e = math::quat_to_euler(init_nav_->nav.q_b_n);
        report_.warn(say("initial state from the {} nav record at t = {} s: roll {:.3f}, pitch {:.3f}, yaw {:.3f} deg, "
                         "speed {:.3g} m/s", init_nav_->source, init_nav_->nav.t_s, rad2deg(e.roll_rad),
                         rad2deg(e.pitch_rad), rad2deg(e.yaw_rad), init_nav_->nav.v_eb_n.norm()));
        start(init_nav_->nav, init_nav_->imu, true);
        step(s);
        return;
    }
    if (o_.init.nav_start == InitOptions::NavStart::required) return;  // its first nav record comes after its window
    if (attitude_given_) {
        if (!pos_) return;
        report_.warn(say("initial state at t = {} s: the attitude given, position from {}", sample_start_s_,
                         o_.init.llh ? "the options" : "the first gps record"));
        ins::NavState st;
        st.t_s = sample_start_s_;
        st.llh = *pos_;
        st.q_b_n = math::euler_to_quat({*o_.init.roll_rad, *o_.init.pitch_rad, *o_.init.yaw_rad});
        if (o_.init.v_eb_n) st.v_eb_n = *o_.init.v_eb_n;
        start(st, {}, true);
        step(s);
        return;
    }
    if (!(o_.init.align_s > 0)) {
        throw core::UsageError("no initial attitude: give --roll-deg --pitch-deg --yaw-deg, or --align-s > 0");
    }
    pre_f_sum_ += s.f_ib_b;
    ++pre_n_;
    if (start_moving(s)) return;
    align(s);
}

/// Static alignment on the still window found at the start (ins::StillFinder, shared with ins-run):
/// levelling and gyrocompassing (ins::level, ins::gyrocompass) on its means; the rest noise measured
/// there sets the stillness test of the aids.
void Engine::align(const ins::ImuSample& s) {
    const InitOptions& io = o_.init;
    aligning_ = true;
    if (!finder_) {
        finder_ = std::make_unique<ins::StillFinder>(ins::still_finder_options(io.align_s, io.align_min_s, io.align_accel_tol_mps2,
                                                                               io.align_gyro_tol_radps, pos_));
    }
    const ins::StillFinder::State state = finder_->add(s);
    if (state == ins::StillFinder::State::failed) {
        throw core::DataError(say("no still window of at least {:.3g} s in the first {:.3g} s of imu samples (last: {}); "
                                  "start at a stationary interval or give --roll-deg --pitch-deg --yaw-deg",
                                  std::min(io.align_min_s, io.align_s), std::max(io.align_s, 30.0), finder_->ended_by()));
    }
    if (state != ins::StillFinder::State::done) return;
    const ins::StaticWindow& window = finder_->window();
    if (!pos_) {
        throw core::DataError("no initial position at the end of the alignment window: give --lat-deg --lon-deg "
                              "--h-m or a gps record within the window");
    }
    math::Euler e = ins::level(window.mean_f_ib_b(), *pos_, io.yaw_rad ? *io.yaw_rad : 0.0);
    bool yaw_known = true;
    Noise& noise = o_.noise;
    double yaw_std = noise.init_yaw_std_rad;
    std::string yaw_from = "given";
    if (io.yaw_rad) {
        e.yaw_rad = *io.yaw_rad;
    } else {
        const double err = ins::gyrocompass_error_radps(window, noise.gyro_bias_std_radps);
        const ins::Alignment a = ins::gyrocompass(window.mean_w_ib_b(), window.mean_f_ib_b(), *pos_, err);
        if (a.yaw_std_rad <= io.max_yaw_std_rad) {
            e = a.euler;
            yaw_std = std::max(yaw_std, a.yaw_std_rad);
            yaw_from = say("gyrocompassing, expected accuracy {:.3g} deg", rad2deg(a.yaw_std_rad));
        } else {
            yaw_known = false;
            e.yaw_rad = 0.0;
            yaw_from = say("unknown (gyrocompassing would be good to {:.3g} deg only): from the gps course above {} m/s",
                           rad2deg(a.yaw_std_rad), io.yaw_speed_mps);
        }
    }
    const ins::RestNoise rest = finder_->noise();
    report_.warn(say("initial state at t = {} s: levelled on the still window {:.3f} to {:.3f} s ({:.1f} s, {}): roll "
                     "{:.4f} deg, pitch {:.4f} deg; yaw {:.3f} deg, {}; rest noise {:.3g} deg/s, {:.3g} m/s^2 per sample",
                     finder_->end_s(), finder_->start_s(), finder_->end_s(), window.duration_s(),
                     finder_->ended_by().empty() ? "--align-s reached" : finder_->ended_by(), rad2deg(e.roll_rad),
                     rad2deg(e.pitch_rad), rad2deg(e.yaw_rad), yaw_from, rad2deg(rest.w_std_radps.norm()),
                     rest.f_std_mps2.norm()));
    ins::NavState st;
    st.t_s = finder_->end_s();
    st.llh = *pos_;
    st.q_b_n = math::euler_to_quat(e);
    aligning_ = false;
    noise.init_yaw_std_rad = yaw_known ? yaw_std : deg2rad(60.0);
    ins::ImuErrors e0;
    if (io.align_gyro_bias && o_.filter.variant != Variant::nav9) {
        // Still IMU: w_ib_b = C_n_b w_ie_n + b_g (Groves (2013) section 5.6.1, the bias kept), so
        // b_g = mean rate - C_n_b w_ie_n. With the yaw unknown the horizontal Earth rate
        // (omega_ie cos lat) has an unknown direction: it bounds the error, as does the mean's noise.
        const Eigen::Matrix3d C_b_n = math::quat_to_dcm(st.q_b_n);
        e0.bg_b = window.mean_w_ib_b() - C_b_n.transpose() * geo::w_ie_n(st.llh.lat_rad);
        const double n = static_cast<double>(window.samples());
        const double horiz = yaw_known ? 0.0 : geo::wgs84::omega_ie_radps * std::cos(st.llh.lat_rad);
        const double sd = std::max({horiz, (window.w_std_radps() / std::sqrt(n)).maxCoeff(), noise.gyro_bias_std_radps});
        noise.init_gyro_bias_std_radps = sd;
        report_.info(say("gyro bias from the alignment window: {:.1f} {:.1f} {:.1f} deg/h, std {:.3g} deg/h",
                         core::radps2dph(e0.bg_b.x()), core::radps2dph(e0.bg_b.y()), core::radps2dph(e0.bg_b.z()),
                         core::radps2dph(sd)));
    }
    filter_ = make_filter(o_.filter, noise);
    measured_rest_ = rest;
    start(st, e0, yaw_known);
    // The samples read after the window's end (the block that moved) are integrated from there.
    const std::vector<ins::ImuSample> after = finder_->after();
    const bool ended_by_motion = !finder_->ended_by().empty();
    finder_.reset();
    // The finder saw those samples move: the aids' stillness test, whose per-block test may miss a
    // slow start under vibration, begins its next still stretch after them (it took them for still
    // and fired a ZUPT at the finder's "motion at 21.1 s" on a car creeping off at 0.2 m/s, seed 17
    // of the car montecarlo).
    for (const ins::ImuSample& x : after) {
        step(x);
        if (ended_by_motion) motion_.still.moved();
    }
}

/// --level-start: the vehicle stood level at the initial epoch (in the alignment window, as
/// ArduPilot's "calibrate level" and PX4's level-horizon calibration assume), so the body's down
/// axis was the local vertical: u_b = C_s_b C_n_s e_d, e_d = (0, 0, 1), has no x or y component.
/// One update at the initial epoch (the window's mean is what was levelled on), its model the NHC's
/// with e_d in place of v_n:
/// H_dphi = C_s_b C_n_s [e_d x], H_rho = [u_b x] J_l(rho), rows x and y. It ties the mounting's
/// roll and pitch to the levelled attitude (whose error, the accelerometer bias over g, stays
/// correlated with them): the NHC cannot observe the roll (NhcAid).
///
/// --level-stops (at_stop): the same model at every stop, row y only (the body's roll; a stop on a
/// hill has the road's pitch, which the NHC observes on the move), gated: once the roll is known
/// (earlier stops, --level-start) a stop on a banked road is rejected. At a stop after the turns the filter's roll is better known than the levelling's
/// (the accelerometer bias is then observable), and the stops are independent draws of the road's
/// bank: the roll's accuracy grows with the stops, to the road's mean bank (a crowned road's
/// 1-2 %, 0.6-1.1 deg, is a bias of the side the vehicle drives on).
void Engine::update_level(bool at_stop) {
    const ins::NavState& st = filter_->ins().state();
    const int k = filter_->extra_offset() + mount_index_;
    const Eigen::Vector3d rho = filter_->extra_estimates().segment<3>(mount_index_);
    const Eigen::Matrix3d C_n_b = math::rotvec_to_dcm(rho) * math::quat_to_dcm(st.q_b_n).transpose();
    const Eigen::Vector3d e_d(0.0, 0.0, 1.0), u_b = C_n_b * e_d;
    const int r0 = at_stop ? 1 : 0, rows = at_stop ? 1 : 2;
    Observation obs;
    obs.name = "level";
    obs.axes = at_stop ? std::array<const char*, 3>{"y", "", ""} : std::array<const char*, 3>{"x", "y", ""};
    obs.units = {"rad", "rad", "si"};  // x, y of the body's down axis in body axes: about -pitch and roll
    obs.residual = u_b.segment(r0, rows);
    obs.H = Eigen::MatrixXd::Zero(rows, filter_->states());
    obs.H.block(0, idx::dphi_n, rows, 3) = (C_n_b * math::skew(e_d)).middleRows(r0, rows);
    obs.H.block(0, k, rows, 3) = (math::skew(u_b) * so3_left_jacobian(rho)).middleRows(r0, rows);
    const double sd = at_stop ? o_.aids.level_stops_std_rad : o_.aids.level_start_std_rad;
    obs.R = Eigen::VectorXd::Constant(rows, sd * sd);
    obs.gated = at_stop;
    const UpdateInfo i = filter_->update(obs);
    log(i);
    const Solution s = filter_->solution();
    if (!at_stop) {
        report_.warn(say("--level-start: the body taken as level at t = {} s (std {:.3g} deg): mounting x {:.3f} deg, "
                         "y {:.3f} deg (std {:.3g}, {:.3g} deg)", st.t_s, rad2deg(sd), rad2deg(s.extra[mount_index_]),
                         rad2deg(s.extra[mount_index_ + 1]), rad2deg(s.extra_std[mount_index_]),
                         rad2deg(s.extra_std[mount_index_ + 1])));
    } else if (i.accepted) {
        ++level_stops_used_;
        ++level_stops_since_reinit_;
        report_.info(say("--level-stops: the body taken as level in roll at the stop at t = {} s (std {:.3g} deg): "
                         "mounting x {:.3f} deg (std {:.3g} deg)", st.t_s, rad2deg(sd), rad2deg(s.extra[mount_index_]),
                         rad2deg(s.extra_std[mount_index_])));
    } else {
        ++level_stops_rejected_;
        report_.warn(say("--level-stops: the stop at t = {} s is not level (the body's roll {:.2f} deg off, std {:.3g} "
                         "deg, NIS {:.1f} above the gate {:.1f}): not used", st.t_s, rad2deg(-i.innovation(0)),
                         i.innovation_std(0) * rad2deg(1.0), i.nis, i.gate));
    }
}

/// --level-stops: one level update per stop, once the vehicle has stood still (the IMU) and slow
/// (the gnss and the filter, MotionEvidence::slow) for level_settle_s. A stop ends when the speeds
/// have said "moving" for level_settle_s, not when the IMU's stillness test or one noisy gnss speed
/// flickers (one stop's bank is one draw).
void Engine::level_at_stops(const ins::ImuSample& s) {
    // Every 20th sample, as the ZUPT (slow() forms the filter's solution).
    level_dt_s_ += s.dt_s;
    if (++level_count_ % 20 != 0) return;
    const double dt = level_dt_s_;
    level_dt_s_ = 0.0;
    if (!motion_.slow(*filter_, o_.aids.zupt_speed_mps, o_.aids.zupt_gps_age_s)) {
        stop_s_ = 0.0;
        moving_s_ += dt;
        if (moving_s_ >= o_.aids.level_settle_s) stop_levelled_ = false;
        return;
    }
    moving_s_ = 0.0;
    if (!motion_.still_now) {
        stop_s_ = 0.0;
        return;
    }
    stop_s_ += dt;
    if (stop_levelled_ || stop_s_ < o_.aids.level_settle_s) return;
    stop_levelled_ = true;
    update_level(true);
}

void Engine::start(const ins::NavState& st, const ins::ImuErrors& e, bool yaw_known) {
    filter_->init(st, e);
    if (o_.aids.level_start_std_rad > 0) update_level(false);
    // The stand the filter starts at (an alignment window, a parked ins-run start) is not a stop
    // of --level-stops: it counts from the first drive-off (level_at_stops), so one bank is not
    // taken twice (with --level-start, or a window that --align-s ended while still standing).
    stop_levelled_ = true;
    init_imu_ = e;
    started_ = true;
    aligning_ = false;
    if (on_start) on_start();  // the window's records come before the first nav record
    yaw_known_ = yaw_known;
    next_out_t_ = st.t_s;
    // Fixes before the start only gave the position.
    while (!fixes_.empty() && fixes_.front().fix.t_s < st.t_s - 1e-9) fixes_.pop_front();
    output();
}

/// Integrates one sample, applying the fixes that fall inside it at their own epoch (one at its end
/// after it: the state is then at the fix's time).
void Engine::step(ins::ImuSample s) {
    for (;;) {
        if (fixes_.empty() || fixes_.front().fix.t_s >= s.t_s - 1e-9) break;
        const Fix f = fixes_.front();
        fixes_.pop_front();
        const double t0 = s.t_s - s.dt_s;
        if (f.fix.t_s > t0 + 1e-9 && f.fix.t_s < s.t_s - 1e-9) {
            auto [a, b] = split_sample(s, f.fix.t_s);
            predict(a);
            s = b;
        }
        apply_fix(f);
    }
    predict(s);
    while (!fixes_.empty() && fixes_.front().fix.t_s <= s.t_s + 1e-9) {
        const Fix f = fixes_.front();
        fixes_.pop_front();
        apply_fix(f);
    }
}

void Engine::predict(const ins::ImuSample& s) {
    filter_->predict(s);
    if (!aids_.empty()) {
        const ins::Strapdown& ins = filter_->ins();
        if (!noise_set_) set_still_noise(measured_rest_, s.dt_s);
        update_rest_noise(s);
        motion_.still_now = motion_.still.add(ins.w_ib_b(), ins.f_ib_b(), s.dt_s, ins.state());
        motion_.stationary_update = false;
        AidContext ctx{*filter_, s, motion_, o_.noise, report_};
        for (auto& a : aids_) {
            scratch_.clear();
            a->after_sample(ctx, scratch_);
            for (const UpdateInfo& i : scratch_) log(i);
        }
        if (o_.aids.level_stops_std_rad > 0) level_at_stops(s);
    }
    if (filter_->ins().state().t_s + 1e-9 >= next_out_t_) output();
}

/// The stillness test's rest noise: measured (the alignment window, a stop), at least the noise
/// model's white noise per sample (ARW / sqrt(dt), VRW / sqrt(dt)).
void Engine::set_still_noise(const ins::RestNoise& measured, double dt_s) {
    ins::RestNoise n = measured;
    const double rdt = 1.0 / std::sqrt(dt_s);
    n.w_std_radps = n.w_std_radps.cwiseMax(o_.noise.gyro_arw_radpss * rdt);
    n.f_std_mps2 = n.f_std_mps2.cwiseMax(o_.noise.accel_vrw_mpsss * rdt);
    motion_.still.set_noise(n);
    noise_set_ = true;
}

/// A stop the gnss sees (its speed, reported or from the positions, and the filter's low for 2 s)
/// measures the rest noise again: the engine may run now and not at the alignment.
void Engine::update_rest_noise(const ins::ImuSample& s) {
    const ins::Strapdown& ins = filter_->ins();
    ins::ImuSample c = s;
    c.w_ib_b = ins.w_ib_b();
    c.f_ib_b = ins.f_ib_b();
    if (!rest_blocks_.add(c)) return;
    const ins::BlockStats& b = rest_blocks_.block();
    const double t = ins.state().t_s;
    const bool gnss_says = t - motion_.last_gnss_t_s < o_.aids.zupt_gps_age_s &&
                           (motion_.gnss_speed_mps || motion_.fit_speed_mps);
    if (!gnss_says || !motion_.slow(*filter_, o_.aids.zupt_speed_mps, o_.aids.zupt_gps_age_s)) {
        rest_w2_.setZero();
        rest_f2_.setZero();
        rest_s_ = 0.0;
        rest_n_ = 0;
        rest_used_ = false;
        return;
    }
    const double n = static_cast<double>(b.samples);
    rest_w2_ += b.std_w.cwiseAbs2() * (n - 1);
    rest_f2_ += b.std_f.cwiseAbs2() * (n - 1);
    rest_n_ += b.samples - 1;
    rest_s_ += b.t1_s - b.t0_s;
    if (rest_used_ || rest_s_ < 2.0 || rest_n_ == 0) return;
    rest_used_ = true;
    ins::RestNoise r;
    r.w_std_radps = (rest_w2_ / static_cast<double>(rest_n_)).cwiseSqrt();
    r.f_std_mps2 = (rest_f2_ / static_cast<double>(rest_n_)).cwiseSqrt();
    r.duration_s = rest_s_;
    const ins::RestNoise before = motion_.still.noise();
    set_still_noise(r, s.dt_s);
    const ins::RestNoise& now = motion_.still.noise();
    if (std::abs(now.w_std_radps.norm() - before.w_std_radps.norm()) > 0.2 * before.w_std_radps.norm() ||
        std::abs(now.f_std_mps2.norm() - before.f_std_mps2.norm()) > 0.2 * before.f_std_mps2.norm()) {
        report_.info(say("rest noise measured over 2 s stopped at t = {:.1f} s: {:.3g} deg/s, {:.3g} m/s^2 per sample "
                         "(was {:.3g}, {:.3g})", t, rad2deg(now.w_std_radps.norm()), now.f_std_mps2.norm(),
                         rad2deg(before.w_std_radps.norm()), before.f_std_mps2.norm()));
    }
}

void Engine::apply_fix(const Fix& f) {
    if (!yaw_known_ && motion_.yaw_from_aid) yaw_known_ = true;  // no course yaw, no restart
    if (!yaw_known_) {
        const std::optional<Eigen::Vector3d>& v = f.reported_v_n;
        const double speed = v ? v->head<2>().norm() : 0.0;
        if (v && speed >= o_.init.yaw_speed_mps) {
            const double course = std::atan2(v->y(), v->x());
            // The course is the body's heading; with the mounting estimated, the filter's axes may be
            // off the body's by its (unknown) yaw: that uncertainty joins the course's.
            const double mount_sd = mount_index_ >= 0 ? o_.aids.mount_std_rad : 0.0;
            const double course_sd = f.course_from_positions ? f.course_std_rad : f.reported_vel_std_mps / speed;
            const double sd = std::hypot(std::max(course_sd, o_.init.yaw_course_std_rad), mount_sd);
            yaw_known_ = true;
            report_.warn(say("yaw {:.2f} deg (std {:.3g} deg) from the gps course{} at t = {} s", rad2deg(course),
                             rad2deg(sd), f.course_from_positions ? " of the positions" : "", f.fix.t_s));
            if (o_.init.restart_at_yaw) {
                restart(f, course, sd);
                return;
            }
            filter_->reset_yaw(course, sd);
        } else if (o_.init.restart_at_yaw && (!v || speed >= o_.aids.zupt_speed_mps)) {
            return;  // moving with the yaw unknown: a fix would pull the other states through a wrong yaw
        }
    }
    const std::vector<UpdateInfo> u = filter_->update_gps(f.fix);
    for (const UpdateInfo& i : u) log(i);
    check_health(f, u);
}

/// The health of the filter against the gnss: a run of rejections, or a median NIS per degree of
/// freedom far above 1 over the last updates, means the filter no longer agrees with the receiver
/// (a wrong aid, a wrong mounting or noise model): warned once per cause with the time, and the
/// filter re-initialised from the fix (recover()).
void Engine::check_health(const Fix& f, const std::vector<UpdateInfo>& updates) {
    const HealthOptions& h = o_.health;
    std::string cause, kind;
    double worst = 0.0;
    for (const UpdateInfo& i : updates) {
        nis_window_.push_back(i.nis / std::max(i.dim, 1));
        while (nis_window_.size() > h.window) nis_window_.pop_front();
        gnss_rejects_in_row_ = i.accepted && !i.forced ? 0 : gnss_rejects_in_row_ + 1;
        worst = std::max(worst, i.nis);
    }
    if (gnss_rejects_in_row_ >= h.max_rejects_in_row) {
        kind = "rejections";
        cause = say("{} gps updates in a row rejected by the chi-square gate (NIS up to {:.3g})", gnss_rejects_in_row_, worst);
    } else if (nis_window_.size() == h.window) {
        std::vector<double> v(nis_window_.begin(), nis_window_.end());
        std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
        const double median = v[v.size() / 2];
        if (median > h.max_median_nis) {
            kind = "nis";
            cause = say("the median NIS per degree of freedom of the last {} gps updates is {:.3g} (about 0.8 expected)",
                        h.window, median);
        }
    }
    if (cause.empty()) return;
    const bool can = h.recover && !o_.filter.smoother;
    if (std::find(health_warned_.begin(), health_warned_.end(), kind) == health_warned_.end()) {
        health_warned_.push_back(kind);
        report_.warn(say("health: at t = {} s {}: the filter disagrees with the gnss{}", f.fix.t_s, cause,
                         can ? "; re-initialised from this fix (position, velocity, covariance, the sensor errors of the "
                               "start, the yaw from the course when moving; warned once, every re-initialisation counted at the end)"
                             : o_.filter.smoother ? " (not re-initialised: --smooth needs one filter run)"
                                                  : " (not re-initialised: --health warn)"));
    }
    nis_window_.clear();
    gnss_rejects_in_row_ = 0;
    if (can) recover(f, cause);
}

/// Re-initialisation from the gnss fix: position (antenna moved to the IMU), velocity (reported, or
/// of the positions, else kept), roll and pitch kept, the yaw from the course when faster than
/// yaw_speed_mps (else kept), the sensor-error estimates those of the start (a wrong aid corrupts
/// them first), the initial covariance with the yaw std at least 10 deg and the position and
/// velocity std at least the fix's, the roll and pitch std at least 2 deg (a wrong aid tilts it).
void Engine::recover(const Fix& f, const std::string& cause) {
    const Solution s = filter_->solution();
    ins::NavState st = s.nav;
    const Eigen::Matrix3d C_b_n = math::quat_to_dcm(st.q_b_n);
    st.llh = imu_position(f.fix.llh, C_b_n * o_.filter.lever_arm_b);
    Noise noise = o_.noise;
    if (f.reported_v_n) {
        st.v_eb_n = *f.reported_v_n - C_b_n * filter_->ins().w_ib_b().cross(o_.filter.lever_arm_b);
        noise.init_vel_std_mps = std::max(noise.init_vel_std_mps, f.reported_vel_std_mps);
    } else {
        noise.init_vel_std_mps = std::max(noise.init_vel_std_mps, 2.0);
    }
    noise.init_pos_std_m = std::max(noise.init_pos_std_m, f.fix.pos_std_n.maxCoeff());
    noise.init_yaw_std_rad = std::max(noise.init_yaw_std_rad, deg2rad(10.0));
    noise.init_level_std_rad = std::max(noise.init_level_std_rad, deg2rad(2.0));
    // Moving: the yaw from the course (the vehicle points where it goes, as for an unknown yaw).
    if (f.reported_v_n && f.reported_v_n->head<2>().norm() >= o_.init.yaw_speed_mps) {
        math::Euler e = math::quat_to_euler(st.q_b_n);
        e.yaw_rad = std::atan2(f.reported_v_n->y(), f.reported_v_n->x());
        st.q_b_n = math::euler_to_quat(e);
    }
    reinit(st, noise, &init_imu_, false);  // the mounting may be what was wrong
    ++recoveries_;
    // The mounting's std is the prior's again: the stop the vehicle may stand at counts anew.
    level_stops_since_reinit_ = 0;
    stop_levelled_ = false;
    stop_s_ = 0.0;
    moving_s_ = 0.0;
    report_.info(say("health: filter re-initialised from the gps fix at t = {} s ({})", f.fix.t_s, cause));
}

void Engine::reinit(const ins::NavState& st, const Noise& noise, const ins::ImuErrors* imu, bool keep_extra_std) {
    const Solution s = filter_->solution();
    Options fo = o_.filter;
    for (std::size_t k = 0; k < fo.extra_states.size(); ++k) {
        const auto i = static_cast<Eigen::Index>(k);
        fo.extra_states[k].init = s.extra(i);
        if (keep_extra_std) fo.extra_states[k].init_std = std::min(fo.extra_states[k].init_std, s.extra_std(i));
    }
    const Counts before = filter_->counts();
    filter_ = make_filter(fo, noise);
    filter_->init(st, imu ? *imu : s.imu);
    counts_before_ += before;
}

/// Restart at the course yaw: starts the filter again at the fix: its position and reported
/// velocity moved from the antenna to the IMU (by l_n = C_b_n l_ba_b, and the velocity by w x l as
/// in Groves (2013) eq. 14.122 without the Earth-rate term), the current roll and pitch (the gyros
/// integrate them whatever the yaw), the course as yaw, the sensor-error estimates, and the
/// initial covariance but for the extra states' std.
void Engine::restart(const Fix& f, double course_rad, double yaw_std_rad) {
    const Solution s = filter_->solution();
    ins::NavState st = s.nav;
    math::Euler e = math::quat_to_euler(st.q_b_n);
    e.yaw_rad = course_rad;
    st.q_b_n = math::euler_to_quat(e);
    const Eigen::Matrix3d C_b_n = math::quat_to_dcm(st.q_b_n);
    st.llh = imu_position(f.fix.llh, C_b_n * o_.filter.lever_arm_b);
    st.v_eb_n = *f.reported_v_n - C_b_n * filter_->ins().w_ib_b().cross(o_.filter.lever_arm_b);
    Noise& noise = o_.noise;
    noise.init_yaw_std_rad = yaw_std_rad;
    noise.init_pos_std_m = std::max(noise.init_pos_std_m, f.fix.pos_std_n.maxCoeff());
    noise.init_vel_std_mps = std::max(noise.init_vel_std_mps, f.reported_vel_std_mps);
    // What the mounting states learnt (--level-start's roll and pitch) is kept: the course yaw
    // says nothing of them.
    reinit(st, noise, nullptr, true);
    report_.info(say("filter restarted at t = {} s with the course yaw", st.t_s));
}

void Engine::output() {
    const double step = 1.0 / o_.rate_hz;
    while (next_out_t_ <= filter_->ins().state().t_s + 1e-9) next_out_t_ += step;
    filter_->mark_epoch(true);
    const Solution s = filter_->solution();
    if (!sigma_warned_ && s.pos_std_n.head<2>().norm() > o_.health.max_pos_std_m) {
        sigma_warned_ = true;
        report_.warn(say("health: at t = {} s the horizontal position std is {:.4g} m, above {} m (the last gps fix "
                         "was at t = {} s): the INS is unaided too long for its sensors", s.nav.t_s,
                         s.pos_std_n.head<2>().norm(), o_.health.max_pos_std_m, motion_.last_gnss_t_s));
    }
    if (!o_.filter.smoother) emit_nav(s);
}

void Engine::log(const UpdateInfo& i) {
    if (on_update && i.dim > 0) on_update(i);
}

void Engine::smooth() {
    filter_->smooth([&](const Solution& s) { emit_nav(s); });
}

std::size_t Engine::smoother_epochs() const { return filter_->smoother_epochs(); }
std::size_t Engine::smoother_bytes_per_epoch() const { return filter_->smoother_bytes_per_epoch(); }

Counts Engine::counts() const {
    Counts c = filter_->counts();  // plus those before a restart
    c += counts_before_;
    return c;
}

namespace {

/// ZUPT/ZARU: every 20th sample while the IMU is still and slow.
class ZuptAid final : public Aid {
public:
    explicit ZuptAid(const AidOptions& o) : o_(o) {}
    const char* name() const override { return "zupt"; }

    void after_sample(AidContext& ctx, std::vector<UpdateInfo>& out) override {
        block_w_dt_ += ctx.filter.ins().w_ib_b() * ctx.sample.dt_s;
        block_s_ += ctx.sample.dt_s;
        if (++count_ % 20 != 0) return;
        // Zero-rate update from the mean rate of this block of samples only (blocks have
        // independent noise, std ARW / sqrt(block length); the still stretch's running mean would
        // reuse the same samples in every update).
        const Eigen::Vector3d block_w = block_w_dt_ / block_s_;
        const double block_s = block_s_;
        const std::uint64_t block_n = 20;
        block_w_dt_.setZero();
        block_s_ = 0.0;
        // The speed tests guard against a smooth motion that looks still to the IMU (a steady
        // cruise): the filter's own speed, and while the last fix is younger than zupt_gps_age_s
        // its reported speed or, without velocity, the speed of the positions (MotionEvidence::slow).
        const MotionEvidence& m = ctx.motion;
        if (!m.still_now || !m.slow(ctx.filter, o_.zupt_speed_mps, o_.zupt_gps_age_s)) return;
        // Its noise: 0.02 m/s, or what the stillness test may miss when the IMU vibrates (a steady
        // acceleration under its threshold over its window: a car creeping off at a stop).
        out.push_back(ctx.filter.update_zupt(std::max(0.02, m.still.undetected_speed_mps(ctx.sample.dt_s))));
        // Its noise: the block mean's, from the ARW or, when larger, the rest noise per sample over
        // the block's samples (a vibrating engine: the block mean of the oscillation is far above the
        // ARW's; taken at the ARW's, the update would pull the gyro biases and the attitude). Floored
        // (0.02 deg/h, below a navigation-grade ARW over a block): an error-free preset (ARW 0) would
        // otherwise give the update a zero noise.
        constexpr double zaru_std_floor_radps = 1e-7;
        const double rest_radps = ctx.motion.still.noise().w_std_radps.maxCoeff() / std::sqrt(static_cast<double>(block_n));
        out.push_back(ctx.filter.update_zaru(block_w, std::max({ctx.noise.gyro_arw_radpss / std::sqrt(block_s),
                                                                 rest_radps, zaru_std_floor_radps})));
        ctx.motion.stationary_update = true;
    }

private:
    AidOptions o_;
    std::uint64_t count_ = 0;
    Eigen::Vector3d block_w_dt_ = Eigen::Vector3d::Zero();
    double block_s_ = 0.0;
};

/// NHC every 20th sample (unless a zero-velocity update was applied), with the ground-vehicle check.
/// With estimate_mount the body frame b is the filter's frame s rotated by the residual mounting
/// C_s_b = exp([rho x]) (three extra states, truth = estimate + x): v_b = C_s_b C_n_s v_n, and the
/// model of the update (z = v_b(lateral, vertical), predicted - 0 = H x):
///   H_dv = C_s_b C_n_s, H_dphi = C_s_b C_n_s [v_n x], H_rho = [v_b x] J_l(rho)
/// (from C_n_s_est = C_n_s (I - [dphi x]) and C_s_b_true = exp([J_l x x]) C_s_b_est, Barfoot (2017)
/// eq. 7.86). A rotation about the body x axis leaves v_b = (u, 0, 0) unchanged: the mounting's roll
/// is not observable by the constraint (its std stays at the prior).
class NhcAid final : public Aid {
public:
    explicit NhcAid(const AidOptions& o) : o_(o) {}
    const char* name() const override { return "nhc"; }

    std::vector<ExtraState> extra_states() const override {
        if (!o_.estimate_mount) return {};
        std::vector<ExtraState> v;
        for (const char* n : {"mount_x", "mount_y", "mount_z"}) {
            ExtraState e;
            e.name = n;
            e.init_std = o_.mount_std_rad;
            v.push_back(e);
        }
        return v;
    }

    void after_sample(AidContext& ctx, std::vector<UpdateInfo>& out) override {
        if (++count_ % 20 != 0 || ctx.motion.stationary_update) return;
        const UpdateInfo i = extra_index() >= 0 ? update_with_mount(ctx.filter) : ctx.filter.update_nhc(o_.nhc_std_mps);
        out.push_back(i);
        check_ground_vehicle(ctx, i);
    }

private:
    UpdateInfo update_with_mount(Filter& f) {
        const ins::NavState& st = f.ins().state();
        const int k = f.extra_offset() + extra_index();
        const Eigen::Vector3d rho = f.extra_estimates().segment<3>(extra_index());
        const Eigen::Matrix3d C_s_b = math::rotvec_to_dcm(rho);
        const Eigen::Matrix3d C_n_b = C_s_b * math::quat_to_dcm(st.q_b_n).transpose();
        const Eigen::Vector3d v_b = C_n_b * st.v_eb_n;
        Observation obs;
        obs.kind = Measurement::nhc;
        obs.residual = v_b.tail<2>();
        obs.H = Eigen::MatrixXd::Zero(2, f.states());
        obs.H.block<2, 3>(0, idx::dvel_n) = C_n_b.bottomRows<2>();
        obs.H.block<2, 3>(0, idx::dphi_n) = (C_n_b * math::skew(st.v_eb_n)).bottomRows<2>();
        obs.H.block<2, 3>(0, k) = (math::skew(v_b) * so3_left_jacobian(rho)).bottomRows<2>();
        obs.R = Eigen::Vector2d::Constant(o_.nhc_std_mps * o_.nhc_std_mps);
        return f.update(obs);
    }

    /// --nhc is for ground vehicles: warns once when the motion clearly is not (docs/kf-fuse.md,
    /// AIDS): a roll or pitch above 30 deg, or the constraint's NIS averaging above 25 (2 expected)
    /// over 10 updates in a row.
    void check_ground_vehicle(AidContext& ctx, const UpdateInfo& i) {
        if (warned_) return;
        const math::Euler e = math::quat_to_euler(ctx.filter.ins().state().q_b_n);
        const double limit = deg2rad(30.0);
        std::string why;
        if (std::abs(e.roll_rad) > limit || std::abs(e.pitch_rad) > limit) {
            why = say("roll {:.1f} deg, pitch {:.1f} deg", rad2deg(e.roll_rad), rad2deg(e.pitch_rad));
        }
        nis_sum_ += i.nis;
        if (++nis_n_ == 10) {
            const double mean = nis_sum_ / nis_n_;
            if (mean > 25.0 && why.empty()) {
                why = say("the sideways and vertical body velocity violate the constraint (mean NIS {:.3g} over 10 "
                          "updates, 2 expected)", mean);
            }
            nis_sum_ = 0.0;
            nis_n_ = 0;
        }
        if (why.empty()) return;
        warned_ = true;
        ctx.report.warn(say("--nhc: at t = {} s {}: the motion does not look like a ground vehicle's, for which the "
                            "non-holonomic constraint is meant{}", i.t_s, why,
                            extra_index() >= 0 ? "" : ", or the IMU is mounted off the body axes (--estimate-mount)"));
    }

    AidOptions o_;
    std::uint64_t count_ = 0;
    bool warned_ = false;
    double nis_sum_ = 0.0;
    int nis_n_ = 0;
};

}  // namespace

std::unique_ptr<Aid> make_zupt_aid(const AidOptions& o) { return std::make_unique<ZuptAid>(o); }
std::unique_ptr<Aid> make_nhc_aid(const AidOptions& o) { return std::make_unique<NhcAid>(o); }

}  // namespace ohby::kf
