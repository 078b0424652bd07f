// Magnetometer and barometer aids of the fusion engine (sensor_aids.hpp).
#include "ohby/kf/sensor_aids.hpp"

#include <cmath>

#include "ohby/core/error.hpp"
#include "ohby/geo/magnetic.hpp"
#include "ohby/math/rotation.hpp"

namespace ohby::kf {

namespace {
/// Samples older than this when they come to be applied (queued before the filter started) are
/// not fused: the attitude they would correct is not the one of their time [s].
constexpr double stale_s = 0.2;
/// The field model is evaluated again after this long or this far [s, rad].
constexpr double field_refresh_s = 60.0, field_refresh_rad = 1e-4;
}  // namespace

MagAid::MagAid(const MagAidOptions& o) : o_(o) {
    if (!(o_.heading_std_rad > 0.0)) throw core::UsageError("magnetometer heading std must be > 0");
    if (!(o_.rate_hz > 0.0)) throw core::UsageError("magnetometer fusion rate must be > 0");
    if (!(o_.gate.strength_tol > 0.0 && o_.gate.inclination_tol_rad > 0.0))
        throw core::UsageError("magnetometer disturbance tolerances must be > 0");
    if (!(o_.hard_iron_std_t > 0.0)) throw core::UsageError("magnetometer hard-iron std must be > 0");
    if (o_.hard_iron_t) st_.hard_iron_t = *o_.hard_iron_t;
}

std::vector<ExtraState> MagAid::extra_states() const {
    if (o_.hard_iron_t) return {};
    std::vector<ExtraState> x(3);
    const char* names[3] = {"hard_iron_x", "hard_iron_y", "hard_iron_z"};
    for (int k = 0; k < 3; ++k) {
        x[k].name = names[k];
        x[k].init_std = o_.hard_iron_std_t;
        x[k].psd = o_.hard_iron_walk_tpss * o_.hard_iron_walk_tpss;
    }
    return x;
}

void MagAid::push(double t_s, const Eigen::Vector3d& m_b_t) {
    constexpr std::size_t max_queue = 10000;
    if (queue_.size() >= max_queue) {
        queue_.pop_front();
        ++st_.samples;
        ++st_.before_start;
    }
    queue_.emplace_back(t_s, m_b_t);
}

void MagAid::after_sample(AidContext& ctx, std::vector<UpdateInfo>& updates) {
    const double t_now = ctx.filter.ins().state().t_s;
    while (!queue_.empty() && queue_.front().first <= t_now + 1e-9) {
        const auto [t, m] = queue_.front();
        queue_.pop_front();
        apply(ctx, t, m, updates);
    }
}

void MagAid::apply(AidContext& ctx, double t_s, const Eigen::Vector3d& m_b, std::vector<UpdateInfo>& updates) {
    ++st_.samples;
    const ins::NavState& nav = ctx.filter.ins().state();
    if (nav.t_s - t_s > stale_s) {
        ++st_.before_start;
        return;
    }
    if (t_s - last_fused_t_ < 1.0 / o_.rate_hz - 1e-9) {
        ++st_.skipped_rate;
        return;
    }
    // The field model where the vehicle is (cached: it changes slowly).
    if (std::abs(t_s - field_t_) > field_refresh_s || std::abs(nav.llh.lat_rad - field_llh_.x()) > field_refresh_rad ||
        std::abs(nav.llh.lon_rad - field_llh_.y()) > field_refresh_rad) {
        const geo::MagneticField f = geo::wmm_field(nav.llh, o_.year);
        model_F_ = f.total_t;
        model_I_ = f.inclination_rad;
        model_D_ = f.declination_rad;
        field_t_ = t_s;
        field_llh_ = Eigen::Vector3d(nav.llh.lat_rad, nav.llh.lon_rad, nav.llh.h_m);
    }
    const bool estimated = extra_index() >= 0;
    const int k_b = ctx.filter.extra_offset() + extra_index();
    const Eigen::Vector3d b = estimated ? Eigen::Vector3d(ctx.filter.extra_estimates().segment<3>(extra_index()))
                                        : *o_.hard_iron_t;
    const double D = o_.declination_rad.value_or(model_D_);
    st_.declination_rad = D;
    st_.strength_t = model_F_;
    const Eigen::Matrix3d C_b_n = math::quat_to_dcm(nav.q_b_n);
    const Eigen::Vector3d m = m_b - b;
    const MagResidual r = mag_residual(m, C_b_n, D);
    // While the hard iron is uncertain the field's strength and inclination are too: 3 sigma of its
    // covariance along and across the field widen the disturbance tolerances.
    Eigen::Matrix3d P_b = Eigen::Matrix3d::Zero();
    if (estimated) P_b = ctx.filter.variances().segment<3>(k_b).asDiagonal();
    const Eigen::Vector3d u = m.normalized();
    const double along = u.dot(P_b * u);
    const double slack_F = 3.0 * std::sqrt(std::max(0.0, along));
    const double slack_I = 3.0 * std::sqrt(std::max(0.0, P_b.trace() - along)) / std::max(model_F_, 1e-9);
    if (mag_disturbed(r.field, model_F_, model_I_, o_.gate, slack_F, slack_I)) {
        ++st_.disturbed;
        return;
    }
    last_fused_t_ = t_s;
    const Solution sol = ctx.filter.solution();
    if (st_.yaw_resets == 0 && sol.euler_std.z() > o_.yaw_reset_above_rad) {
        // A yaw the filter does not know (no gyrocompassing with a MEMS gyro, no course while
        // hovering): the first heading sets it, once, at the filter's roll and pitch, with the
        // heading's std and what the hard iron's uncertainty adds to it.
        const math::Euler e = math::quat_to_euler(nav.q_b_n);
        const MagHeading h = mag_heading(m, e.roll_rad, e.pitch_rad, D);
        const double var = o_.heading_std_rad * o_.heading_std_rad + (r.H_m * P_b * r.H_m.transpose())(0, 0);
        ctx.filter.reset_yaw(h.yaw_rad, 2.0 * std::sqrt(var));
        ctx.motion.yaw_from_aid = true;
        ++st_.yaw_resets;
        return;
    }
    // Residual = predicted - measured = H x + v (filter.hpp Observation). Heading: the field's in the
    // estimated n frame minus the declination (kf/mag.hpp, mag_residual). With the hard iron
    // estimated (extra states, truth = estimate + x), also the strength |m_b - b| - F: with
    // m_b - b_est = (m_b - b) + x, both move by their gradient times x (+H_m for the heading,
    // +u for the strength).
    const int dim = estimated ? 2 : 1;
    Observation obs;
    obs.kind = Measurement::other;
    obs.name = "mag";
    obs.axes = {"yaw", "strength", "z"};  // the heading, and with the hard iron estimated the field's strength
    obs.units = {"rad", "t", "si"};
    obs.residual = Eigen::VectorXd::Zero(dim);
    obs.H = Eigen::MatrixXd::Zero(dim, ctx.filter.states());
    obs.R = Eigen::VectorXd::Zero(dim);
    obs.residual(0) = r.y_rad;
    obs.H.block<1, 3>(0, idx::dphi_n) = r.H_dphi;
    obs.R(0) = o_.heading_std_rad * o_.heading_std_rad;
    if (estimated) {
        obs.H.block<1, 3>(0, k_b) = r.H_m;
        obs.residual(1) = m.norm() - model_F_;
        obs.H.block<1, 3>(1, k_b) = u.transpose();
        obs.R(1) = o_.noise_std_t * o_.noise_std_t + std::pow(o_.strength_std * model_F_, 2);
    }
    obs.gated = true;
    const UpdateInfo i = ctx.filter.update(obs);
    updates.push_back(i);
    if (i.accepted) {
        ++st_.fused;
        if (estimated) ++st_.strength_fused;
    } else {
        ++st_.gated;
    }
}

MagAidStats MagAid::stats(const Filter* filter) const {
    MagAidStats s = st_;
    if (extra_index() >= 0 && filter) {
        const Solution sol = filter->solution();
        s.hard_iron_t = sol.extra.segment<3>(extra_index());
        s.hard_iron_std_t = sol.extra_std.segment<3>(extra_index());
    }
    return s;
}

BaroAid::BaroAid(const BaroAidOptions& o) : o_(o), bias_(o.model) {
    if (!(o_.rate_hz > 0.0)) throw core::UsageError("barometer fusion rate must be > 0");
    if (!(o_.model.noise_std_m > 0.0) || !(o_.model.bias_std_m >= 0.0) || !(o_.model.bias_corr_s > 0.0))
        throw core::UsageError("barometer noise must be > 0, bias std >= 0, correlation time > 0");
}

void BaroAid::push(double t_s, double alt_m) {
    constexpr std::size_t max_queue = 10000;  // waiting for the filter to start
    if (queue_.size() >= max_queue) queue_.pop_front();
    queue_.emplace_back(t_s, alt_m);
}

void BaroAid::gnss_height(double t_s, double h_m, double std_m) {
    // Only the heights since the last baro sample are needed: a barometer that stopped must not
    // make this grow (a few minutes of 10 Hz fixes).
    constexpr std::size_t max_heights = 4096;
    if (heights_.size() >= max_heights) heights_.pop_front();
    heights_.push_back({t_s, {h_m, std_m}});
}

void BaroAid::after_sample(AidContext& ctx, std::vector<UpdateInfo>& updates) {
    const ins::NavState& nav = ctx.filter.ins().state();
    while (!queue_.empty() && queue_.front().first <= nav.t_s + 1e-9) {
        const auto [t, H] = queue_.front();
        queue_.pop_front();
        ++st_.samples;
        // GNSS heights between the previous baro sample and this one observe the bias, with the
        // barometric altitude interpolated to their time.
        while (!heights_.empty() && heights_.front().first <= t) {
            const auto [tg, hs] = heights_.front();
            heights_.pop_front();
            if (!prev_ || tg < prev_->first) continue;  // no baro sample before it
            const double w = t > prev_->first ? (tg - prev_->first) / (t - prev_->first) : 1.0;
            bias_.observe(tg, prev_->second + w * (H - prev_->second), hs.first, hs.second);
        }
        prev_ = std::make_pair(t, H);
        if (!bias_.initialised()) {
            ++st_.before_bias;
            continue;
        }
        if (nav.t_s - t > stale_s) continue;
        if (t - last_fused_t_ < 1.0 / o_.rate_hz - 1e-9) {
            ++st_.skipped_rate;
            continue;
        }
        last_fused_t_ = t;
        bias_.predict(t);
        // H = h + b + v; the error state's down error dD = -(h_est - h): residual = predicted -
        // measured = (h_est + b_est) - H = -dD + (b_est - b) - v.
        Observation obs;
        obs.kind = Measurement::other;
        obs.name = "baro";
        obs.axes = {"h", "y", "z"};
        obs.units = {"m", "si", "si"};
        obs.residual = Eigen::VectorXd::Constant(1, nav.llh.h_m + bias_.bias_m() - H);
        obs.H = Eigen::MatrixXd::Zero(1, ctx.filter.states());
        obs.H(0, idx::dpos_n + 2) = -1.0;
        const double sd = bias_.bias_std_m();
        obs.R = Eigen::VectorXd::Constant(1, o_.model.noise_std_m * o_.model.noise_std_m + sd * sd);
        obs.gated = true;
        const UpdateInfo i = ctx.filter.update(obs);
        updates.push_back(i);
        if (i.accepted) ++st_.fused;
        else ++st_.gated;
    }
}

BaroAidStats BaroAid::stats() const {
    BaroAidStats s = st_;
    s.bias_observations = bias_.observations();
    s.bias_rejected = bias_.rejected();
    s.bias_m = bias_.bias_m();
    s.bias_std_m = bias_.bias_std_m();
    return s;
}

}  // namespace ohby::kf
