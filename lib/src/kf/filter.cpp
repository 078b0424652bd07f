// Loosely coupled INS/GPS error-state Kalman filter: dynamics, measurement models, resets, RTS smoother.
//
// Error dynamics, x' = F x + G w (x = estimate - truth for position, velocity, attitude; residual
// sensor errors for the rest, see filter.hpp). Derived from the NED mechanisation equations
// (Groves (2013) eqs. 5.46, 5.54, 5.56) by perturbation, and checked term by term against
// Groves (2013) eqs. 14.64-14.72, whose position error is curvilinear (dL, dlambda, dh) and is
// here scaled to metres, dr_n = [(R_N + h) dL, (R_E + h) cos L dlambda, -dh] (as Shin (2005),
// the KF-GINS model). With R_m = R_N + h, R_n = R_E + h, w_in = w_ie + w_en:
//   attitude  dphi' = -[w_in x] dphi - dw_in(dr, dv) + C_b_n (bg + diag(w_ib_b) sg)       (Groves 14.64)
//             where dw_in = A_ie dr + A_en_r dr + A_en_v dv, the partials of
//             w_ie = W [cos L, 0, -sin L] and w_en = [vE/R_n, -vN/R_m, -vE tan L / R_n]:
//               A_ie   column N: W [-sin L, 0, -cos L] / R_m
//               A_en_r column N: [0, 0, -vE / (R_n cos^2 L)] / R_m
//                      column D: [vE / R_n^2, -vN / R_m^2, -vE tan L / R_n^2]   (dh = -dD)
//               A_en_v = [[0, 1/R_n, 0], [-1/R_m, 0, 0], [0, -tan L / R_n, 0]]
//             (Groves's F11 = -Omega_in, F12 = -A_en_v and F13 = -(A_ie + A_en_r) in his
//             coordinates, same signs. The thesis's Appendix B is not in this repository, so
//             its terms were not compared here; this is the textbook model.)
//   velocity  dv' = -[f_n x] dphi + [v x] (A_en_v dv + (2 A_ie + A_en_r) dr) - [(2 w_ie + w_en) x] dv
//                   + dg dr + C_b_n (ba + diag(f_ib_b) sa)                                 (Groves 14.65)
//             with dg = diag(0, 0, 2 g / sqrt(R_m R_n)) (gravity falls with height, Groves eq. 14.67)
//   position  dr' = F_rr dr + dv, F_rr = [[-vD/R_m, 0, vN/R_m], [vE tan L/R_n, -(vD + vN tan L)/R_n, vE/R_n], 0]
//             (Groves 14.70-14.72 in metres; Shin (2005) eq. 2.72)
//   sensors   first-order Gauss-Markov, s' = -s / tau + w, PSD 2 sigma^2 / tau (Groves eq. 14.11).
// Noise: the gyro and accelerometer white noises enter through C_b_n; their PSDs are ARW^2 and
// VRW^2 per axis, isotropic, so C_b_n Q C_b_n^T is diagonal and Q_c is diagonal.
//
// Discretisation over T (several IMU samples, F averaged over them): Phi = I + F T + (F T)^2 / 2
// (Groves eq. 14.72 with the second-order term, which matters for T >= ~0.02 s in turns), and the
// trapezoidal Q_d = (Phi Q_c Phi^T + Q_c) T / 2 (Groves eq. 14.82's first-order form improved),
// applied as P = Phi (P + Q_c T / 2) Phi^T + Q_c T / 2.
//
// Measurement update: z = predicted - measured = H x + v; Joseph form (Groves eq. 3.58),
// symmetrised, with variance floors. Closed loop: the estimate is fed back into the INS and the
// sensor compensation, then zeroed (Groves section 14.1.1; thesis eqs. 5.29-5.31).
#include "ohby/kf/filter.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cstdio>
#include <sstream>

#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/math/rotation.hpp"
#include "ohby/sim/sensors.hpp"
#include "say.hpp"

namespace ohby::kf {

namespace {

using detail::say;

using Eigen::Matrix3d;
using Eigen::Vector3d;
using math::skew;

constexpr double gate_probs[4] = {0.99, 0.999, 0.9999, 0.99999};
// Chi-square quantiles, rows dof 1..6, columns the probabilities above.
constexpr double chi2_table[6][4] = {
    {6.6349, 10.8276, 15.1367, 19.5114},  {9.2103, 13.8155, 18.4207, 23.0259},
    {11.3449, 16.2662, 21.1075, 25.9017}, {13.2767, 18.4668, 23.5127, 28.4733},
    {15.0863, 20.5150, 25.7448, 30.8562}, {16.8119, 22.4577, 27.8563, 33.1071},
};

/// Applies an error estimate to a navigation state: truth = estimate - error (the reset).
void correct(ins::NavState& st, const Vector3d& dpos_n, const Vector3d& dvel_n, const Vector3d& dphi_n) {
    const geo::EarthAt e = geo::earth_at(st.llh.lat_rad, st.llh.h_m);
    st.llh.lat_rad -= dpos_n.x() / (e.R_N_m + st.llh.h_m);
    st.llh.lon_rad -= dpos_n.y() / ((e.R_E_m + st.llh.h_m) * e.cos_lat);
    st.llh.h_m += dpos_n.z();
    st.v_eb_n -= dvel_n;
    // C_true = (I + [dphi x])^-1 C_est ~ exp(-[dphi x]) C_est.
    st.q_b_n = (math::rotvec_to_quat(-dphi_n) * st.q_b_n).normalized();
}

/// Std of roll, pitch, yaw from the attitude-error covariance in n: dphi_n = M d(euler) with
/// M = [R_z R_y e_x, R_z e_y, e_z] (the Euler rotation axes resolved in n).
Vector3d euler_std(const Eigen::Quaterniond& q_b_n, const Matrix3d& P_phi) {
    const math::Euler e = math::quat_to_euler(q_b_n);
    const double cy = std::cos(e.yaw_rad), sy = std::sin(e.yaw_rad);
    const double cp = std::cos(e.pitch_rad), sp = std::sin(e.pitch_rad);
    Matrix3d M;
    M << cy * cp, -sy, 0.0,
         sy * cp, cy, 0.0,
         -sp, 0.0, 1.0;
    if (std::abs(cp) < 1e-6) return P_phi.diagonal().cwiseSqrt();  // gimbal lock: no better answer
    const Matrix3d Mi = M.inverse();
    return (Mi * P_phi * Mi.transpose()).diagonal().cwiseMax(0.0).cwiseSqrt();
}

void check_noise(const Noise& n) {
    const double stds[] = {n.gyro_arw_radpss, n.accel_vrw_mpsss, n.gyro_bias_std_radps, n.accel_bias_std_mps2,
                           n.gyro_scale_std, n.accel_scale_std, n.init_pos_std_m, n.init_vel_std_mps,
                           n.init_level_std_rad, n.init_yaw_std_rad, n.init_gyro_bias_std_radps,
                           n.init_accel_bias_std_mps2, n.init_gyro_scale_std, n.init_accel_scale_std,
                           n.gyro_misalign_std_rad, n.gyro_scale_noise_std, n.accel_misalign_std_rad,
                           n.accel_scale_noise_std};
    const char* names[] = {"gyro ARW", "accel VRW", "gyro bias instability", "accel bias instability",
                           "gyro scale-factor std", "accel scale-factor std", "initial position std",
                           "initial velocity std", "initial roll/pitch std", "initial yaw std",
                           "initial gyro bias std", "initial accel bias std", "initial gyro scale std",
                           "initial accel scale std", "gyro misalignment std", "gyro scale-factor noise std",
                           "accel misalignment std", "accel scale-factor noise std"};
    for (std::size_t i = 0; i < std::size(stds); ++i) {
        if (!(stds[i] >= 0.0) || !std::isfinite(stds[i])) {
            throw core::UsageError(say("{} {} is not a finite number >= 0", names[i], stds[i]));
        }
    }
    const double taus[] = {n.gyro_bias_corr_s, n.accel_bias_corr_s, n.gyro_scale_corr_s, n.accel_scale_corr_s,
                           n.gyro_rate_noise_corr_s, n.accel_force_noise_corr_s};
    for (double t : taus) {
        if (!(t > 0.0) || !std::isfinite(t)) throw core::UsageError(say("correlation time {} s is not > 0", t));
    }
}

/// The filter with `Core` error states (9, 15, 21) and, when N is Eigen::Dynamic, the extra states
/// of Options::extra_states after them (fixed sizes without: the common case stays fast).
template <int Core, int N = Core>
class Esk final : public Filter {
public:
    using MatN = Eigen::Matrix<double, N, N>;
    using VecN = Eigen::Matrix<double, N, 1>;
    static constexpr bool has_bias = Core >= 15;
    static constexpr bool has_scale = Core >= 21;

    Esk(const Options& o, const Noise& n)
        : o_(o), n_(n), ins_(o.strapdown), ns_(Core + static_cast<int>(o.extra_states.size())) {
        P_ = MatN::Identity(ns_, ns_);
        x_ = VecN::Zero(ns_);
        qc_ = VecN::Zero(ns_);
        floor_ = VecN::Zero(ns_);
        extra_est_ = Eigen::VectorXd::Zero(ns_ - Core);
        for (int k = 0; k < ns_ - Core; ++k) {
            const ExtraState& e = o.extra_states[static_cast<std::size_t>(k)];
            qc_(Core + k) = e.corr_time_s > 0 ? 2.0 * sq(e.std) / e.corr_time_s : e.psd;
        }
        qc_.template segment<3>(idx::dphi_n).setConstant(n.gyro_arw_radpss * n.gyro_arw_radpss);
        qc_.template segment<3>(idx::dvel_n).setConstant(n.accel_vrw_mpsss * n.accel_vrw_mpsss);
        if constexpr (has_bias) {
            qc_.template segment<3>(idx::bg_b).setConstant(2.0 * sq(n.gyro_bias_std_radps) / n.gyro_bias_corr_s);
            qc_.template segment<3>(idx::ba_b).setConstant(2.0 * sq(n.accel_bias_std_mps2) / n.accel_bias_corr_s);
        }
        if constexpr (has_scale) {
            qc_.template segment<3>(idx::sg_b).setConstant(2.0 * sq(n.gyro_scale_std) / n.gyro_scale_corr_s);
            qc_.template segment<3>(idx::sa_b).setConstant(2.0 * sq(n.accel_scale_std) / n.accel_scale_corr_s);
        }
        floor_.head(Core).setConstant(1e-30);
        floor_.tail(ns_ - Core).setConstant(1e-24);
        floor_.template segment<3>(idx::dpos_n).setConstant(sq(1e-3));
        floor_.template segment<3>(idx::dvel_n).setConstant(sq(1e-5));
        floor_.template segment<3>(idx::dphi_n).setConstant(sq(1e-7));
        if constexpr (has_bias) {
            floor_.template segment<3>(idx::bg_b).setConstant(sq(1e-9));
            floor_.template segment<3>(idx::ba_b).setConstant(sq(1e-7));
        }
        if constexpr (has_scale) {
            floor_.template segment<3>(idx::sg_b).setConstant(sq(1e-8));
            floor_.template segment<3>(idx::sa_b).setConstant(sq(1e-8));
        }
        rate_noise_ = n.gyro_misalign_std_rad > 0.0 || (!has_scale && n.gyro_scale_noise_std > 0.0);
        force_noise_ = n.accel_misalign_std_rad > 0.0 || (!has_scale && n.accel_scale_noise_std > 0.0);
        reset_accumulators();
    }

    void init(const ins::NavState& state, const ins::ImuErrors& imu) override {
        ins_.init(state);
        est_ = imu;
        ins_.set_imu_errors(est_);
        P_.setZero();
        auto d = [&](int i, double s) { P_.template block<3, 3>(i, i) = Matrix3d::Identity() * sq(s); };
        d(idx::dpos_n, n_.init_pos_std_m);
        d(idx::dvel_n, n_.init_vel_std_mps);
        P_(idx::dphi_n, idx::dphi_n) = P_(idx::dphi_n + 1, idx::dphi_n + 1) = sq(n_.init_level_std_rad);
        P_(idx::dphi_n + 2, idx::dphi_n + 2) = sq(n_.init_yaw_std_rad);
        if constexpr (has_bias) {
            d(idx::bg_b, n_.init_gyro_bias_std_radps);
            d(idx::ba_b, n_.init_accel_bias_std_mps2);
        }
        if constexpr (has_scale) {
            d(idx::sg_b, n_.init_gyro_scale_std);
            d(idx::sa_b, n_.init_accel_scale_std);
        }
        for (int k = 0; k < ns_ - Core; ++k) {
            const ExtraState& e = o_.extra_states[static_cast<std::size_t>(k)];
            P_(Core + k, Core + k) = sq(e.init_std);
            extra_est_(k) = e.init;
        }
        apply_floors();
        x_.setZero();
        reset_accumulators();
        counts_ = {};
        rejects_in_row_ = 0;
        epochs_.clear();
        if (o_.smoother) push_epoch(MatN::Identity(ns_, ns_));
    }

    void predict(const ins::ImuSample& raw) override {
        ins_.update(raw);
        const double dt = raw.dt_s;
        acc_fn_dt_ += ins_.f_ib_n() * dt;
        if (!has_bias && !rate_noise_ && !force_noise_) {
            finish_sample(dt);
            return;
        }
        const Matrix3d C = ins_.state().q_b_n.toRotationMatrix();  // C_b_n, once per sample
        if (rate_noise_) accumulate_rate_noise(C, dt);
        if (force_noise_) accumulate_force_noise(C, dt);
        if constexpr (has_bias) {
            acc_C_dt_ += C * dt;
            if constexpr (has_scale) {
                acc_Cw_dt_ += C * (ins_.w_ib_b() * dt).asDiagonal();
                acc_Cf_dt_ += C * (ins_.f_ib_b() * dt).asDiagonal();
            }
        }
        finish_sample(dt);
    }

    void finish_sample(double dt) {
        acc_dt_ += dt;
        ++acc_n_;
        ++counts_.samples;
        if (acc_n_ >= o_.propagate_every || acc_dt_ >= o_.max_propagate_dt_s) propagate();
    }

    std::vector<UpdateInfo> update_gps(const GpsFix& fix) override {
        for (int i = 0; i < 3; ++i) {
            if (!(fix.pos_std_n[i] > 0.0) || !std::isfinite(fix.pos_std_n[i])) {
                throw core::DataError(say("gps fix at t = {} s: position std {} m is not > 0", fix.t_s, fix.pos_std_n[i]));
            }
        }
        propagate();
        std::vector<UpdateInfo> out;
        const ins::NavState& st = ins_.state();
        const geo::EarthAt e = geo::earth_at(st.llh.lat_rad, st.llh.h_m);
        const Matrix3d C = st.q_b_n.toRotationMatrix();
        const Vector3d l_n = C * o_.lever_arm_b;
        {
            const Vector3d d_meas(
                (fix.llh.lat_rad - st.llh.lat_rad) * (e.R_N_m + st.llh.h_m),
                math::wrap_pi(fix.llh.lon_rad - st.llh.lon_rad) * (e.R_E_m + st.llh.h_m) * e.cos_lat,
                -(fix.llh.h_m - st.llh.h_m));
            Eigen::Matrix<double, 3, N> H = Eigen::Matrix<double, 3, N>::Zero(3, ns_);
            H.template block<3, 3>(0, idx::dpos_n).setIdentity();
            H.template block<3, 3>(0, idx::dphi_n) = -skew(l_n);
            out.push_back(update<3>(Measurement::gps_pos, l_n - d_meas, H, fix.pos_std_n.cwiseAbs2(), true));
        }
        if (fix.v_ea_n) {
            if (!(fix.vel_std_mps > 0.0) || !std::isfinite(fix.vel_std_mps)) {
                throw core::DataError(say("gps fix at t = {} s: velocity std {} m/s is not > 0", fix.t_s, fix.vel_std_mps));
            }
            const ins::NavState& s2 = ins_.state();  // after the position update
            const Matrix3d C2 = s2.q_b_n.toRotationMatrix();
            const Vector3d w = ins_.w_ib_b();
            const Vector3d wl_n = C2 * w.cross(o_.lever_arm_b);
            const Vector3d v_pred = s2.v_eb_n + wl_n - e.w_ie_n.cross(C2 * o_.lever_arm_b);  // Groves eq. 14.122
            Eigen::Matrix<double, 3, N> H = Eigen::Matrix<double, 3, N>::Zero(3, ns_);
            H.template block<3, 3>(0, idx::dvel_n).setIdentity();
            H.template block<3, 3>(0, idx::dphi_n) = -skew(wl_n);
            if constexpr (has_bias) H.template block<3, 3>(0, idx::bg_b) = -C2 * skew(o_.lever_arm_b);
            if constexpr (has_scale) H.template block<3, 3>(0, idx::sg_b) = -C2 * skew(o_.lever_arm_b) * w.asDiagonal();
            out.push_back(update<3>(Measurement::gps_vel, v_pred - *fix.v_ea_n, H,
                                    Vector3d::Constant(sq(fix.vel_std_mps)), true));
        }
        return out;
    }

    UpdateInfo update_zupt(double std_mps) override {
        propagate();
        Eigen::Matrix<double, 3, N> H = Eigen::Matrix<double, 3, N>::Zero(3, ns_);
        H.template block<3, 3>(0, idx::dvel_n).setIdentity();
        ++counts_.zupts;
        return update<3>(Measurement::zupt, ins_.state().v_eb_n, H, Vector3d::Constant(sq(std_mps)), false);
    }

    UpdateInfo update_zaru(const Vector3d& mean_w_ib_b, double std_radps) override {
        UpdateInfo info;
        info.kind = Measurement::zaru;
        info.t_s = ins_.state().t_s;
        if constexpr (has_bias) {
            propagate();
            const ins::NavState& st = ins_.state();
            const Vector3d w_ie_n = geo::w_ie_n(st.llh.lat_rad);
            const Matrix3d C_n_b = st.q_b_n.conjugate().toRotationMatrix();
            const Vector3d w_ie_b = C_n_b * w_ie_n;
            // Still: compensated rate = C_n_b w_ie_n + bg. With C_n_b_est = C_n_b (I - [dphi x]),
            // z = mean - C_n_b_est w_ie_n = bg - C_n_b [w_ie_n x] dphi: the Earth rate resolved
            // through an attitude error (gyrocompassing, Groves (2013) section 5.6.1) is in H too.
            Eigen::Matrix<double, 3, N> H = Eigen::Matrix<double, 3, N>::Zero(3, ns_);
            H.template block<3, 3>(0, idx::bg_b).setIdentity();
            H.template block<3, 3>(0, idx::dphi_n) = -C_n_b * skew(w_ie_n);
            ++counts_.zarus;
            return update<3>(Measurement::zaru, mean_w_ib_b - w_ie_b, H, Vector3d::Constant(sq(std_radps)), false);
        } else {
            (void)mean_w_ib_b;
            (void)std_radps;
            info.accepted = false;  // no gyro-bias state to observe
            return info;
        }
    }

    UpdateInfo update_nhc(double std_mps) override {
        propagate();
        const ins::NavState& st = ins_.state();
        const Matrix3d C_n_b = st.q_b_n.conjugate().toRotationMatrix();
        const Vector3d v_b = C_n_b * st.v_eb_n;
        Eigen::Matrix<double, 2, N> H = Eigen::Matrix<double, 2, N>::Zero(2, ns_);
        H.template block<2, 3>(0, idx::dvel_n) = C_n_b.template bottomRows<2>();
        H.template block<2, 3>(0, idx::dphi_n) = (C_n_b * skew(st.v_eb_n)).template bottomRows<2>();
        ++counts_.nhcs;
        return update<2>(Measurement::nhc, v_b.tail<2>(), H, Eigen::Vector2d::Constant(sq(std_mps)), false);
    }

    UpdateInfo update(const Observation& obs) override {
        const Eigen::Index m = obs.residual.size();
        if (m < 1 || m > 3 || obs.H.rows() != m || obs.H.cols() != ns_ || obs.R.size() != m) {
            throw core::UsageError(say("observation {}: sizes {} (residual), {}x{} (H), {} (R) do not fit {} states",
                                       obs.name, static_cast<int>(m), static_cast<int>(obs.H.rows()),
                                       static_cast<int>(obs.H.cols()), static_cast<int>(obs.R.size()), ns_));
        }
        propagate();
        const Eigen::Matrix<double, Eigen::Dynamic, N> H = obs.H;
        if (obs.kind == Measurement::nhc) ++counts_.nhcs;
        if (obs.kind == Measurement::zupt) ++counts_.zupts;
        if (obs.kind == Measurement::zaru) ++counts_.zarus;
        UpdateInfo i = update<Eigen::Dynamic>(obs.kind, obs.residual, H, obs.R, obs.gated);
        if (obs.kind == Measurement::other) {
            i.name = obs.name;
            i.axes = obs.axes;
            i.units = obs.units;
        }
        return i;
    }

    void reset_yaw(double yaw_rad, double yaw_std_rad) override {
        propagate();
        ins::NavState st = ins_.state();
        math::Euler e = math::quat_to_euler(st.q_b_n);
        const double change = math::wrap_pi(yaw_rad - e.yaw_rad);
        e.yaw_rad = yaw_rad;
        st.q_b_n = math::euler_to_quat(e);
        ins_.set_state(st);
        const int k = idx::dphi_n + 2;
        P_.row(k).setZero();
        P_.col(k).setZero();
        P_(k, k) = sq(yaw_std_rad);
        x_(k) = 0.0;
        if (o_.smoother && !epochs_.empty()) {
            Epoch& ep = epochs_.back();
            ep.nav = ins_.state();
            ep.correction(k) += -change;  // prior - posterior, as a yaw error
            ep.P_post = P_;
            ep.x_post = x_;
        }
    }

    void mark_epoch(bool output) override {
        propagate();
        if (o_.smoother && output && !epochs_.empty()) epochs_.back().output = true;
    }

    Solution solution() const override { return make_solution(ins_.state(), est_, extra_est_, x_, P_); }
    const ins::Strapdown& ins() const override { return ins_; }
    const Counts& counts() const override { return counts_; }
    Eigen::VectorXd variances() const override { return P_.diagonal(); }
    int states() const override { return ns_; }
    int extra_offset() const override { return Core; }
    const Eigen::VectorXd& extra_estimates() const override { return extra_est_; }

    void smooth(const std::function<void(const Solution&)>& out) override {
        if (!o_.smoother) throw core::UsageError("smooth() needs Options::smoother");
        propagate();
        if (epochs_.empty()) return;
        std::vector<Solution> sols;
        const std::size_t K = epochs_.size();
        VecN s = epochs_[K - 1].x_post;
        MatN Ps = epochs_[K - 1].P_post;
        if (epochs_[K - 1].output) sols.push_back(make_solution(epochs_[K - 1].nav, epochs_[K - 1].imu, epochs_[K - 1].extra, s, Ps));
        for (std::size_t k = K - 1; k-- > 0;) {
            const Epoch& E = epochs_[k];
            const Epoch& E1 = epochs_[k + 1];
            // A = P_k|k Phi^T P_k+1|k^-1 (Rauch, Tung and Striebel 1965; Groves (2013) eq. 16.8).
            const MatN A = E1.P_prior.ldlt().solve(E1.Phi * E.P_post).transpose();
            const VecN e_prior = E1.Phi * E.x_post;
            s = E.x_post + A * (s + E1.correction - e_prior);
            Ps = E.P_post + A * (Ps - E1.P_prior) * A.transpose();
            Ps = 0.5 * (Ps + Ps.transpose()).eval();
            if (!s.allFinite()) throw core::DataError(say("smoother diverged at t = {} s", E.nav.t_s));
            if (E.output) sols.push_back(make_solution(E.nav, E.imu, E.extra, s, Ps));
        }
        for (auto it = sols.rbegin(); it != sols.rend(); ++it) {
            Solution& so = *it;
            out(so);
        }
    }

    std::size_t smoother_bytes_per_epoch() const override {
        // Dynamic sizes (extra states) keep the matrices on the heap: Phi, P_prior, P_post, x_post,
        // correction, and the extra estimates.
        const std::size_t n = static_cast<std::size_t>(ns_);
        std::size_t heap = static_cast<std::size_t>(extra_est_.size());
        if constexpr (N == Eigen::Dynamic) heap += 3 * n * n + 2 * n;
        return sizeof(Epoch) + heap * sizeof(double);
    }
    std::size_t smoother_epochs() const override { return epochs_.size(); }

private:
    struct Epoch {
        MatN Phi, P_prior, P_post;   // transition from the previous epoch, covariance before / after updates
        VecN x_post, correction;     // error estimate after updates (open loop), corrections fed back here
        ins::NavState nav;           // nominal state after the feedback
        ins::ImuErrors imu;          // sensor compensation after the feedback
        Eigen::VectorXd extra;       // extra-state estimates after the feedback
        bool output = false;
    };

    static double sq(double v) { return v * v; }

    /// Unmodelled gyro scale-factor (without scale-factor states) and cross-coupling errors,
    /// dw = M w_ib_b with M constant, as rate-proportional attitude noise: per body axis i the
    /// rate error variance sigma_s^2 w_i^2 + sigma_m^2 (|w|^2 - w_i^2), taken as white noise of
    /// PSD 2 var tau_c (a first-order Gauss-Markov rate error of correlation time tau_c seen over
    /// times longer than tau_c; tau_c about a turn's length, so the variance after a turn is close
    /// to the constant error's, sigma^2 (turn angle)^2). Resolved in n: C_b_n diag(var) C_b_n^T.
    void accumulate_rate_noise(const Matrix3d& C, double dt) {
        const double s2 = has_scale ? 0.0 : sq(n_.gyro_scale_noise_std);
        add_coupling_noise(acc_Qw_, C, ins_.w_ib_b(), s2, sq(n_.gyro_misalign_std_rad), n_.gyro_rate_noise_corr_s,
                           dt);
    }

    /// The accelerometers' counterpart, df = M f_ib_b on the kinematic acceleration a_b = f_ib_b +
    /// C_n_b g_n (the gravity part, M C_n_b g_n, is constant while the attitude is and reads as a
    /// bias: the presets' bias std takes it in): per body axis the force error variance
    /// sigma_s^2 a_i^2 + sigma_m^2 (|a|^2 - a_i^2), white of PSD 2 var tau_c into the velocity.
    /// A car's 0.3 g turn with 10 mrad of misalignment is 0.03 m/s^2 sideways: 0.24 m/s over an
    /// 8 s turn, against 0.1 m/s GNSS velocity.
    void accumulate_force_noise(const Matrix3d& C, double dt) {
        // Standard gravity in place of the normal gravity: at most 0.03 m/s^2 of a, a variance term
        // m^2 0.03^2 far below the one of a turn, for a cheap inner loop.
        const Vector3d a = ins_.f_ib_b() + C.row(2).transpose() * core::g0_mps2;
        const double s2 = has_scale ? 0.0 : sq(n_.accel_scale_noise_std);
        add_coupling_noise(acc_Qf_, C, a, s2, sq(n_.accel_misalign_std_rad), n_.accel_force_noise_corr_s, dt);
    }

    /// Adds to `acc` one sample's noise of an error dx = M x (scale std^2 s2, cross-coupling std^2
    /// m2 per element, body axes) taken as white of PSD 2 var tau over dt, resolved in n:
    /// C_b_n diag(var) C_b_n^T with var_i = s2 x_i^2 + m2 (|x|^2 - x_i^2).
    static void add_coupling_noise(Matrix3d& acc, const Matrix3d& C, const Vector3d& x, double s2, double m2,
                                   double tau_s, double dt) {
        const Vector3d x2 = x.cwiseAbs2();
        const Vector3d var = s2 * x2 + m2 * (Vector3d::Constant(x2.sum()) - x2);
        acc += C * (var * (2.0 * tau_s * dt)).asDiagonal() * C.transpose();
    }

    void reset_accumulators() {
        acc_Qw_.setZero();
        acc_Qf_.setZero();
        acc_dt_ = 0.0;
        acc_n_ = 0;
        acc_fn_dt_.setZero();
        acc_C_dt_.setZero();
        acc_Cw_dt_.setZero();
        acc_Cf_dt_.setZero();
    }

    void push_epoch(const MatN& Phi) {
        Epoch ep;
        ep.Phi = Phi;
        ep.P_prior = P_;
        ep.P_post = P_;
        ep.x_post = x_;
        ep.correction = VecN::Zero(ns_);  // sized: with extra states VecN is dynamic (setZero() kept it empty)
        ep.nav = ins_.state();
        ep.imu = est_;
        ep.extra = extra_est_;
        epochs_.push_back(ep);
    }

    /// F T over the samples gathered since the last propagation (module comment).
    MatN transition_FT() const {
        const double T = acc_dt_;
        const ins::NavState& st = ins_.state();
        const double lat = st.llh.lat_rad, h = st.llh.h_m;
        const geo::EarthAt e = geo::earth_at(lat, h);
        const double Rm = e.R_N_m + h, Rn = e.R_E_m + h;
        const double tL = e.sin_lat / e.cos_lat;
        const Vector3d& v = st.v_eb_n;
        const double vN = v.x(), vE = v.y(), vD = v.z();
        const double W = geo::wgs84::omega_ie_radps;
        const Vector3d w_ie = e.w_ie_n;
        const Vector3d w_en = geo::w_en_n(e, h, v);
        Matrix3d A_ie = Matrix3d::Zero();
        A_ie.col(0) << -W * e.sin_lat / Rm, 0.0, -W * e.cos_lat / Rm;
        Matrix3d A_en_r = Matrix3d::Zero();
        A_en_r(2, 0) = -vE / (Rn * e.cos_lat * e.cos_lat) / Rm;
        A_en_r.col(2) << vE / (Rn * Rn), -vN / (Rm * Rm), -vE * tL / (Rn * Rn);
        Matrix3d A_en_v = Matrix3d::Zero();
        A_en_v(0, 1) = 1.0 / Rn;
        A_en_v(1, 0) = -1.0 / Rm;
        A_en_v(2, 1) = -tL / Rn;
        const Matrix3d Sv = skew(v);
        MatN F = MatN::Zero(ns_, ns_);
        // Attitude rows (Groves (2013) eq. 14.64).
        F.template block<3, 3>(idx::dphi_n, idx::dphi_n) = -skew(w_ie + w_en) * T;
        F.template block<3, 3>(idx::dphi_n, idx::dvel_n) = -A_en_v * T;
        F.template block<3, 3>(idx::dphi_n, idx::dpos_n) = -(A_ie + A_en_r) * T;
        // Velocity rows (Groves (2013) eqs. 14.65-14.67).
        F.template block<3, 3>(idx::dvel_n, idx::dphi_n) = -skew(acc_fn_dt_);
        F.template block<3, 3>(idx::dvel_n, idx::dvel_n) = (Sv * A_en_v - skew(2.0 * w_ie + w_en)) * T;
        Matrix3d Fvr = Sv * (2.0 * A_ie + A_en_r);
        Fvr(2, 2) += 2.0 * e.g_n.z() / std::sqrt(Rm * Rn);
        F.template block<3, 3>(idx::dvel_n, idx::dpos_n) = Fvr * T;
        // Position rows (Groves (2013) eqs. 14.70-14.72 in metres; Shin (2005)).
        Matrix3d Frr = Matrix3d::Zero();
        Frr.row(0) << -vD / Rm, 0.0, vN / Rm;
        Frr.row(1) << vE * tL / Rn, -(vD + vN * tL) / Rn, vE / Rn;
        F.template block<3, 3>(idx::dpos_n, idx::dpos_n) = Frr * T;
        F.template block<3, 3>(idx::dpos_n, idx::dvel_n) = Matrix3d::Identity() * T;
        if constexpr (has_bias) {
            F.template block<3, 3>(idx::dphi_n, idx::bg_b) = acc_C_dt_;
            F.template block<3, 3>(idx::dvel_n, idx::ba_b) = acc_C_dt_;
            F.template block<3, 3>(idx::bg_b, idx::bg_b) = Matrix3d::Identity() * (-T / n_.gyro_bias_corr_s);
            F.template block<3, 3>(idx::ba_b, idx::ba_b) = Matrix3d::Identity() * (-T / n_.accel_bias_corr_s);
        }
        if constexpr (has_scale) {
            F.template block<3, 3>(idx::dphi_n, idx::sg_b) = acc_Cw_dt_;
            F.template block<3, 3>(idx::dvel_n, idx::sa_b) = acc_Cf_dt_;
            F.template block<3, 3>(idx::sg_b, idx::sg_b) = Matrix3d::Identity() * (-T / n_.gyro_scale_corr_s);
            F.template block<3, 3>(idx::sa_b, idx::sa_b) = Matrix3d::Identity() * (-T / n_.accel_scale_corr_s);
        }
        if constexpr (N != Core) {  // extra states only in the sizes that have them (no dead loop to warn on)
            for (int k = 0; k < ns_ - Core; ++k) {
                const double tau = o_.extra_states[static_cast<std::size_t>(k)].corr_time_s;
                if (tau > 0) F(Core + k, Core + k) = -T / tau;
            }
        }
        (void)vD;
        return F;
    }

    void propagate() {
        if (acc_n_ == 0) return;
        const double T = acc_dt_;
        const MatN FT = transition_FT();
        MatN Phi = MatN::Identity(ns_, ns_) + FT;
        if (T >= 0.02) Phi.noalias() += 0.5 * FT * FT;
        const VecN q_half = qc_ * (0.5 * T);
        MatN Pq = P_;
        Pq.diagonal() += q_half;
        if (rate_noise_) Pq.template block<3, 3>(idx::dphi_n, idx::dphi_n) += 0.5 * acc_Qw_;
        if (force_noise_) Pq.template block<3, 3>(idx::dvel_n, idx::dvel_n) += 0.5 * acc_Qf_;
        MatN tmp;
        tmp.noalias() = Phi * Pq;
        P_.noalias() = tmp * Phi.transpose();
        P_.diagonal() += q_half;
        if (rate_noise_) P_.template block<3, 3>(idx::dphi_n, idx::dphi_n) += 0.5 * acc_Qw_;
        if (force_noise_) P_.template block<3, 3>(idx::dvel_n, idx::dvel_n) += 0.5 * acc_Qf_;
        P_ = 0.5 * (P_ + P_.transpose()).eval();
        if (!o_.closed_loop) x_ = (Phi * x_).eval();
        ++counts_.propagations;
        reset_accumulators();
        check("propagation");
        if (o_.smoother) push_epoch(Phi);
    }

    void apply_floors() {
        for (int i = 0; i < ns_; ++i) P_(i, i) = std::max(P_(i, i), floor_(i));
    }

    void check(const char* where) const {
        const double t = ins_.state().t_s;
        for (int i = 0; i < ns_; ++i) {
            if (!std::isfinite(P_(i, i))) {
                throw core::DataError(say("filter diverged at t = {} s: variance {} is not finite after {}", t, i, where));
            }
            if (P_(i, i) <= 0.0) {
                throw core::DataError(say("covariance collapse at t = {} s: variance of state {} is {} after {}",
                                                  t, i, P_(i, i), where));
            }
        }
        const double pos_var = P_.template block<3, 3>(idx::dpos_n, idx::dpos_n).trace();
        if (pos_var > sq(o_.max_pos_std_m)) {
            throw core::DataError(say("covariance blow-up at t = {} s: position std {:.4g} m above {} m after {}; "
                                              "the INS is unaided for too long or the noise model is wrong",
                                              t, std::sqrt(pos_var), o_.max_pos_std_m, where));
        }
        if (!x_.allFinite() || !ins_.state().v_eb_n.allFinite() || !std::isfinite(ins_.state().llh.lat_rad)) {
            throw core::DataError(say("filter diverged at t = {} s: the state is not finite after {}", t, where));
        }
    }

    /// Generic update with z = predicted - measured (module comment). `gated` applies the chi-square
    /// gate; GPS updates (gps_pos, gps_vel) count towards the forced acceptance after
    /// max_consecutive_rejects rejections in a row, other gated updates are only rejected.
    template <int M>
    UpdateInfo update(Measurement kind, const Eigen::Matrix<double, M, 1>& z, const Eigen::Matrix<double, M, N>& H,
                      const Eigen::Matrix<double, M, 1>& R_diag, bool gated) {
        UpdateInfo info;
        info.kind = kind;
        info.t_s = ins_.state().t_s;
        const int m = static_cast<int>(z.rows());
        info.dim = m;
        const bool gps = kind == Measurement::gps_pos || kind == Measurement::gps_vel;
        const Eigen::Matrix<double, M, 1> r = z - H * x_;
        const Eigen::Matrix<double, N, M> PHt = P_ * H.transpose();
        Eigen::Matrix<double, M, M> S = H * PHt;
        S.diagonal() += R_diag;
        const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
        if (llt.info() != Eigen::Success || !r.allFinite()) {
            throw core::DataError(say("{} update at t = {} s: innovation covariance not positive definite",
                                              measurement_name(kind), info.t_s));
        }
        info.nis = r.dot(llt.solve(r));
        info.innovation.head(m) = -r;
        info.innovation_std.head(m) = S.diagonal().cwiseSqrt();
        if (gated && o_.gate_prob > 0.0) {
            info.gate = chi2_quantile(m, o_.gate_prob);
            if (info.nis > info.gate) {
                if (gps && rejects_in_row_ >= o_.max_consecutive_rejects) {
                    info.forced = true;
                    ++counts_.forced;
                } else {
                    info.accepted = false;
                    if (gps) {
                        ++rejects_in_row_;
                        ++counts_.rejected;
                    }
                    return info;
                }
            }
        }
        if (gps) {
            ++counts_.accepted;
            if (!info.forced) rejects_in_row_ = 0;
        }
        const Eigen::Matrix<double, N, M> K = llt.solve(PHt.transpose()).transpose();
        const VecN dx = K * r;
        // Joseph form (Groves (2013) eq. 3.58): P = (I - K H) P (I - K H)^T + K R K^T.
        MatN IKH = MatN::Identity(ns_, ns_);
        IKH.noalias() -= K * H;
        MatN tmp;
        tmp.noalias() = IKH * P_;
        P_.noalias() = tmp * IKH.transpose();
        P_.noalias() += K * R_diag.asDiagonal() * K.transpose();
        P_ = 0.5 * (P_ + P_.transpose()).eval();
        apply_floors();
        x_ += dx;
        if (o_.closed_loop) feedback();
        check(measurement_name(kind));
        if (o_.smoother && !epochs_.empty()) {
            Epoch& ep = epochs_.back();
            ep.P_post = P_;
            ep.x_post = x_;
            ep.nav = ins_.state();
            ep.imu = est_;
            ep.extra = extra_est_;
            if (o_.closed_loop) ep.correction += dx;
        }
        return info;
    }

    /// Closed-loop reset (thesis eqs. 5.29-5.31): the estimate goes into the INS and the sensor
    /// compensation, and the error state becomes zero.
    void feedback() {
        ins::NavState st = ins_.state();
        correct(st, x_.template segment<3>(idx::dpos_n), x_.template segment<3>(idx::dvel_n),
                x_.template segment<3>(idx::dphi_n));
        ins_.set_state(st);
        if constexpr (has_bias) {
            est_.bg_b += x_.template segment<3>(idx::bg_b);
            est_.ba_b += x_.template segment<3>(idx::ba_b);
        }
        if constexpr (has_scale) {
            est_.sg_b += x_.template segment<3>(idx::sg_b);
            est_.sa_b += x_.template segment<3>(idx::sa_b);
        }
        if constexpr (has_bias) ins_.set_imu_errors(est_);
        extra_est_ += x_.tail(ns_ - Core);
        x_.setZero();
    }

    Solution make_solution(const ins::NavState& nominal, const ins::ImuErrors& imu, const Eigen::VectorXd& extra,
                           const VecN& x, const MatN& P) const {
        Solution s;
        s.states = Core;
        s.extra = extra + x.tail(ns_ - Core);
        s.extra_std = P.diagonal().tail(ns_ - Core).cwiseSqrt();
        s.nav = nominal;
        correct(s.nav, x.template segment<3>(idx::dpos_n), x.template segment<3>(idx::dvel_n),
                x.template segment<3>(idx::dphi_n));
        s.imu = imu;
        if constexpr (has_bias) {
            s.imu.bg_b += x.template segment<3>(idx::bg_b);
            s.imu.ba_b += x.template segment<3>(idx::ba_b);
            s.bg_std_b = P.diagonal().template segment<3>(idx::bg_b).cwiseSqrt();
            s.ba_std_b = P.diagonal().template segment<3>(idx::ba_b).cwiseSqrt();
        }
        if constexpr (has_scale) {
            s.imu.sg_b += x.template segment<3>(idx::sg_b);
            s.imu.sa_b += x.template segment<3>(idx::sa_b);
        }
        s.pos_std_n = P.diagonal().template segment<3>(idx::dpos_n).cwiseSqrt();
        s.vel_std_n = P.diagonal().template segment<3>(idx::dvel_n).cwiseSqrt();
        s.phi_std_n = P.diagonal().template segment<3>(idx::dphi_n).cwiseSqrt();
        s.euler_std = euler_std(s.nav.q_b_n, P.template block<3, 3>(idx::dphi_n, idx::dphi_n));
        const int K = ns_ - Core;
        if (K > 0) {
            // Covariance of [dphi_n, extras] (a mounting's attitude combines both).
            s.P_att_extra.resize(3 + K, 3 + K);
            s.P_att_extra.topLeftCorner(3, 3) = P.template block<3, 3>(idx::dphi_n, idx::dphi_n);
            s.P_att_extra.topRightCorner(3, K) = P.block(idx::dphi_n, Core, 3, K);
            s.P_att_extra.bottomLeftCorner(K, 3) = P.block(Core, idx::dphi_n, K, 3);
            s.P_att_extra.bottomRightCorner(K, K) = P.block(Core, Core, K, K);
        }
        return s;
    }

    Options o_;
    Noise n_;
    ins::Strapdown ins_;
    ins::ImuErrors est_;
    int ns_;                     // states: Core + extras
    MatN P_;
    VecN x_;
    VecN qc_, floor_;
    Eigen::VectorXd extra_est_;  // estimates of the extra states (fed back, closed loop)
    double acc_dt_ = 0.0;
    int acc_n_ = 0;
    Vector3d acc_fn_dt_;
    Matrix3d acc_C_dt_, acc_Cw_dt_, acc_Cf_dt_;
    Matrix3d acc_Qw_;          // rate-proportional attitude noise gathered since the last propagation [rad^2, n]
    bool rate_noise_ = false;  // any (Noise::gyro_misalign_std_rad, gyro_scale_noise_std)
    Matrix3d acc_Qf_;          // force-proportional velocity noise gathered since the last propagation [m^2/s^2, n]
    bool force_noise_ = false; // any (Noise::accel_misalign_std_rad, accel_scale_noise_std)
    Counts counts_;
    int rejects_in_row_ = 0;
    // A deque, not a vector: growing a vector copies it, and the copy briefly doubles the largest
    // allocation (1 h at 200 Hz with --smooth --drop-imu: 761 MiB peak with a vector, 425 MiB with
    // the deque; examples/reliability.sh load).
    std::deque<Epoch> epochs_;
};

}  // namespace

Eigen::Vector3d attitude_euler_std(const Eigen::Quaterniond& q_b_n, const Eigen::Matrix3d& P_phi_n) {
    return euler_std(q_b_n, P_phi_n);
}

const char* measurement_name(Measurement m) {
    switch (m) {
        case Measurement::gps_pos: return "gps_pos";
        case Measurement::gps_vel: return "gps_vel";
        case Measurement::zupt: return "zupt";
        case Measurement::zaru: return "zaru";
        case Measurement::nhc: return "nhc";
        case Measurement::other: return "other";
    }
    return "?";
}

double chi2_quantile(int dof, double p) {
    if (dof < 1 || dof > 6) throw core::UsageError(say("chi-square quantile for {} degrees of freedom: only 1 to 6", dof));
    for (int j = 0; j < 4; ++j) {
        if (std::abs(p - gate_probs[j]) < 1e-12) return chi2_table[dof - 1][j];
    }
    throw core::UsageError(say("gate probability {} is not one of 0.99, 0.999, 0.9999, 0.99999", p));
}

std::unique_ptr<Filter> make_filter(const Options& o, const Noise& n) {
    check_noise(n);
    if (o.propagate_every < 1) throw core::UsageError(say("propagate every {} samples: must be >= 1", o.propagate_every));
    if (!(o.max_propagate_dt_s > 0.0)) throw core::UsageError(say("max propagation interval {} s: must be > 0", o.max_propagate_dt_s));
    if (o.gate_prob != 0.0) chi2_quantile(3, o.gate_prob);
    if (o.max_consecutive_rejects < 0) throw core::UsageError("max consecutive rejects must be >= 0");
    if (!o.lever_arm_b.allFinite()) throw core::UsageError("lever arm is not finite");
    for (const ExtraState& e : o.extra_states) {
        if (!(e.init_std >= 0.0) || !(e.psd >= 0.0) || !(e.std >= 0.0) || !(e.corr_time_s >= 0.0) || !std::isfinite(e.init)) {
            throw core::UsageError(say("extra state {}: a std, PSD or correlation time is negative or not finite", e.name));
        }
    }
    if (!o.extra_states.empty()) {
        // Extra states make the covariance dynamic-size (Esk<Core, Dynamic>): with 15 or 21 states only.
        if (o.variant == Variant::bias15) return std::make_unique<Esk<15, Eigen::Dynamic>>(o, n);
        if (o.variant == Variant::scale21) return std::make_unique<Esk<21, Eigen::Dynamic>>(o, n);
        throw core::UsageError("extra states (e.g. the mounting) need 15 or 21 error states");
    }
    switch (o.variant) {
        case Variant::nav9: return std::make_unique<Esk<9>>(o, n);
        case Variant::bias15: return std::make_unique<Esk<15>>(o, n);
        case Variant::scale21: return std::make_unique<Esk<21>>(o, n);
    }
    throw core::UsageError("unknown filter variant");
}

std::pair<ins::ImuSample, ins::ImuSample> split_sample(const ins::ImuSample& s, double t_s) {
    const double t0 = s.t_s - s.dt_s;
    if (!(t_s > t0 && t_s < s.t_s)) {
        throw core::UsageError(say("split time {} s is not inside the sample interval ({}, {}) s", t_s, t0, s.t_s));
    }
    ins::ImuSample a = s, b = s;
    a.t_s = t_s;
    a.dt_s = t_s - t0;
    b.dt_s = s.t_s - t_s;
    return {a, b};
}

StillDetector::StillDetector(double window_s, double block_s)
    : window_s_(window_s), blocks_block_s_(block_s), blocks_(block_s) {
    test_.gyro_tol_radps = 0.005;
    test_.accel_tol_mps2 = 0.1;
}

bool StillDetector::add(const Eigen::Vector3d& w_ib_b, const Eigen::Vector3d& f_ib_b, double dt_s,
                        const ins::NavState& nav) {
    ins::ImuSample s;
    s.dt_s = dt_s;
    s.w_ib_b = w_ib_b;
    s.f_ib_b = f_ib_b;
    if (!blocks_.add(s)) return still_;
    const ins::BlockStats& b = blocks_.block();
    const double dur = b.samples * dt_s;
    // Against gravity in the attitude, not |f| against g: a vehicle pulling away changes |f| in the
    // second order only, and a still stretch that began as it did would follow its acceleration.
    const double g = geo::normal_gravity_mps2(nav.llh.lat_rad, nav.llh.h_m);
    test_.rest_f_b = nav.q_b_n.conjugate() * Eigen::Vector3d(0.0, 0.0, -g);
    const bool first = still_s_ == 0.0;
    why_ = first ? test_.motion(b, b.mean_w, b.mean_f, noise_)
                 : test_.motion(b, Eigen::Vector3d(sum_w_ / still_s_), Eigen::Vector3d(sum_f_ / still_s_), noise_);
    if (!why_.empty()) {
        still_s_ = 0.0;
        sum_w_.setZero();
        sum_f_.setZero();
        // The block that moved may begin the next still stretch.
        if (!first && test_.motion(b, b.mean_w, b.mean_f, noise_).empty()) {
            still_s_ = dur;
            sum_w_ = b.mean_w * dur;
            sum_f_ = b.mean_f * dur;
        }
    } else {
        still_s_ += dur;
        sum_w_ += b.mean_w * dur;
        sum_f_ += b.mean_f * dur;
    }
    still_ = still_s_ + 1e-9 >= window_s_;
    return still_;
}

namespace {

/// The filter's model of nav-sim's grade `g` (sim::imu_grades(), the one table of the grades):
/// the same random walks and Gauss-Markov processes (std and correlation time), a turn-on bias
/// std combining the grade's constant bias with the Gauss-Markov part's steady state (nav-sim
/// starts it there), scale-factor stds as the grade's (a constant error: the Gauss-Markov
/// variance starts and stays at its steady state). Initial attitude: what levelling on biased
/// accelerometers leaves, dtheta = b_a / g (at least 0.05 deg), and what gyrocompassing with
/// biased gyros leaves at 45 deg latitude, dpsi = b_g / (omega_ie cos L) (both Groves (2013)
/// section 5.6.1), kept within 0.1 to 5 deg (kf-fuse does not use a worse gyrocompass: the yaw
/// is then given, or taken from the GPS course).
Noise from_grade(const sim::ImuGrade& g) {
    Noise n;
    n.gyro_arw_radpss = g.gyro_arw_radpss;
    n.accel_vrw_mpsss = g.accel_vrw_mpsss;
    n.gyro_bias_std_radps = g.gyro_bias_instability_radps;
    n.gyro_bias_corr_s = g.gyro_corr_time_s;
    n.accel_bias_std_mps2 = g.accel_bias_instability_mps2;
    n.accel_bias_corr_s = g.accel_corr_time_s;
    n.init_gyro_bias_std_radps = std::hypot(g.gyro_bias_std_radps, g.gyro_bias_instability_radps);
    // No state models the accelerometer axes' misalignment; under gravity (a level ground vehicle,
    // a hover) it reads as a constant bias on the horizontal axes, misalignment x g (10 mrad: 10 mg
    // for the consumer grade, as large as its bias), so the bias std takes it in (and so the
    // roll/pitch std of the levelling below).
    n.init_accel_bias_std_mps2 = std::hypot(std::hypot(g.accel_bias_std_mps2, g.accel_bias_instability_mps2),
                                            g.accel_misalign_std_rad * core::g0_mps2);
    n.gyro_scale_std = n.init_gyro_scale_std = g.gyro_scale_std;
    n.accel_scale_std = n.init_accel_scale_std = g.accel_scale_std;
    n.gyro_scale_corr_s = n.accel_scale_corr_s = 3600.0;
    n.gyro_misalign_std_rad = g.gyro_misalign_std_rad;
    n.gyro_scale_noise_std = g.gyro_scale_std;
    n.accel_misalign_std_rad = g.accel_misalign_std_rad;
    n.accel_scale_noise_std = g.accel_scale_std;
    n.init_level_std_rad = std::max(std::atan(n.init_accel_bias_std_mps2 / core::g0_mps2), core::deg2rad(0.05));
    const double gyrocompass_rad = n.init_gyro_bias_std_radps / (geo::wgs84::omega_ie_radps * std::cos(core::deg2rad(45.0)));
    n.init_yaw_std_rad = std::clamp(gyrocompass_rad, core::deg2rad(0.1), core::deg2rad(5.0));
    return n;
}

}  // namespace

Noise noise_preset(const std::string& name) {
    if (name == "default") return Noise{};
    for (const sim::ImuGrade& g : sim::imu_grades()) {
        if (name == g.name) return from_grade(g);
    }
    std::string names;
    for (const std::string& s : noise_presets()) names += (names.empty() ? "" : ", ") + s;
    throw core::UsageError(say("unknown noise preset \"{}\" ({})", name, names));
}

std::vector<std::string> noise_presets() {
    std::vector<std::string> out{"default"};
    for (const sim::ImuGrade& g : sim::imu_grades()) out.push_back(g.name);
    return out;
}

}  // namespace ohby::kf
