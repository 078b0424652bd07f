// Static coarse alignment (levelling, gyrocompassing) and sensor-mount axis mapping.
#include "ohby/ins/align.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/geo/wgs84.hpp"

namespace ohby::ins {

void StaticWindow::add(const Eigen::Vector3d& w_ib_b, const Eigen::Vector3d& f_ib_b, double dt_s) {
    ++n_;
    duration_s_ += dt_s;
    sum_w_ += w_ib_b;
    sum_f_ += f_ib_b;
    sum_w2_ += w_ib_b.cwiseAbs2();
    max_df_ = std::max(max_df_, (f_ib_b - sum_f_ / static_cast<double>(n_)).norm());
    max_w_ = std::max(max_w_, w_ib_b.norm());
}

Eigen::Vector3d StaticWindow::mean_w_ib_b() const { return n_ ? Eigen::Vector3d(sum_w_ / static_cast<double>(n_)) : Eigen::Vector3d::Zero(); }
Eigen::Vector3d StaticWindow::mean_f_ib_b() const { return n_ ? Eigen::Vector3d(sum_f_ / static_cast<double>(n_)) : Eigen::Vector3d::Zero(); }

Eigen::Vector3d StaticWindow::w_std_radps() const {
    if (n_ < 2) return Eigen::Vector3d::Zero();
    const double n = static_cast<double>(n_);
    Eigen::Vector3d mean = sum_w_ / n;
    Eigen::Vector3d var = (sum_w2_ / n - mean.cwiseAbs2()) * (n / (n - 1));
    return var.cwiseMax(0.0).cwiseSqrt();
}

bool BlockAccumulator::add(const ImuSample& s, bool close) {
    if (n_ == 0) t0_ = s.t_s - s.dt_s;
    ++n_;
    dur_ += s.dt_s;
    sw_ += s.w_ib_b;
    sf_ += s.f_ib_b;
    sw2_ += s.w_ib_b.cwiseAbs2();
    sf2_ += s.f_ib_b.cwiseAbs2();
    if (!close && dur_ + 1e-9 < block_s_) return false;
    const double n = static_cast<double>(n_);
    last_.t0_s = t0_;
    last_.t1_s = s.t_s;
    last_.samples = n_;
    last_.mean_w = sw_ / n;
    last_.mean_f = sf_ / n;
    const double c = n > 1 ? n / (n - 1) : 0.0;
    last_.std_w = ((sw2_ / n - last_.mean_w.cwiseAbs2()) * c).cwiseMax(0.0).cwiseSqrt();
    last_.std_f = ((sf2_ / n - last_.mean_f.cwiseAbs2()) * c).cwiseMax(0.0).cwiseSqrt();
    clear();
    return true;
}

void BlockAccumulator::clear() {
    n_ = 0;
    dur_ = 0.0;
    sw_.setZero();
    sf_.setZero();
    sw2_.setZero();
    sf2_.setZero();
}

std::string StillTest::motion(const BlockStats& b, const Eigen::Vector3d& ref_w, const Eigen::Vector3d& ref_f,
                              const RestNoise& noise) const {
    constexpr double r2d = 57.295779513082320876798154814105;
    auto num = [](double v, int prec) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.*g", prec, v);
        return std::string(buf);
    };
    const double rn = std::sqrt(static_cast<double>(std::max<std::size_t>(b.samples, 1)));
    const double thr_w = k_sigma * noise.w_std_radps.norm() / rn + gyro_floor_radps;
    const double thr_f = k_sigma * noise.f_std_mps2.norm() / rn + accel_floor_mps2;
    const double wn = b.mean_w.norm(), tol_w = std::max(gyro_tol_radps, thr_w);
    if (wn > tol_w) {
        return "mean rate " + num(wn * r2d, 3) + " deg/s above the tolerance " + num(tol_w * r2d, 3) + " deg/s";
    }
    const double tol_f = std::max(accel_tol_mps2, thr_f);
    if (rest_f_b) {
        const double df_rest = (b.mean_f - *rest_f_b).norm();
        if (df_rest > tol_f) {
            return "mean specific force " + num(df_rest, 3) + " m/s^2 from gravity's in the attitude, more than the tolerance " +
                   num(tol_f, 3) + " m/s^2";
        }
    } else if (std::abs(b.mean_f.norm() - g_mps2) > tol_f) {
        return "mean |f| " + num(b.mean_f.norm(), 5) + " m/s^2, more than the tolerance " + num(tol_f, 3) +
               " m/s^2 from g";
    }
    const double dw = (b.mean_w - ref_w).norm();
    if (dw > thr_w) {
        return "mean rate moved " + num(dw * r2d, 3) + " deg/s, threshold " + num(thr_w * r2d, 3) +
               " deg/s from the rest noise " + num(noise.w_std_radps.norm() * r2d, 3) + " deg/s";
    }
    const double df = (b.mean_f - ref_f).norm();
    if (df > thr_f) {
        return "mean specific force moved " + num(df, 3) + " m/s^2, threshold " + num(thr_f, 3) +
               " m/s^2 from the rest noise " + num(noise.f_std_mps2.norm(), 3) + " m/s^2";
    }
    if (noise.w_std_radps.isZero() && noise.f_std_mps2.isZero()) return {};  // no reference scatter yet
    const double burst_w = burst_factor * noise.w_std_radps.norm() + gyro_floor_radps;
    if (b.std_w.norm() > burst_w) {
        return "rate scatter " + num(b.std_w.norm() * r2d, 3) + " deg/s, above " + num(burst_w * r2d, 3) + " deg/s";
    }
    const double burst_f = burst_factor * noise.f_std_mps2.norm() + accel_floor_mps2;
    if (b.std_f.norm() > burst_f) {
        return "specific-force scatter " + num(b.std_f.norm(), 3) + " m/s^2, above " + num(burst_f, 3) + " m/s^2";
    }
    return {};
}

void StillFinder::begin_run(const BlockStats& b) {
    window_ = StaticWindow();
    run_samples_.clear();
    run_blocks_.clear();
    sw2_.setZero();
    sf2_.setZero();
    pooled_n_ = 0;
    add_to_run(b);
    start_s_ = b.t0_s;
    state_ = State::gathering;
}

void StillFinder::add_to_run(const BlockStats& b) {
    for (const ImuSample& x : block_samples_) {
        window_.add(x.w_ib_b, x.f_ib_b, x.dt_s);
        run_samples_.push_back(x);
    }
    run_blocks_.push_back(b);
    const double n = static_cast<double>(b.samples);
    sw2_ += b.std_w.cwiseAbs2() * (n - 1);
    sf2_ += b.std_f.cwiseAbs2() * (n - 1);
    pooled_n_ += b.samples - 1;
}

/// Drops the run's last blocks while they lie 2 sigma off the mean of the blocks before them (the
/// start of a smooth motion, seen late at 5 sigma), keeping min_s; their samples go to after().
void StillFinder::trim_run() {
    StillTest t = o_.test;
    t.k_sigma = 2.0;
    const RestNoise rn = noise();
    std::size_t nb = run_blocks_.size(), ns = run_samples_.size();
    while (nb > 1) {
        const BlockStats& last = run_blocks_[nb - 1];
        Eigen::Vector3d sw = Eigen::Vector3d::Zero(), sf = Eigen::Vector3d::Zero();
        std::size_t n = 0;
        for (std::size_t i = 0; i + 1 < nb; ++i) {
            sw += run_blocks_[i].mean_w * static_cast<double>(run_blocks_[i].samples);
            sf += run_blocks_[i].mean_f * static_cast<double>(run_blocks_[i].samples);
            n += run_blocks_[i].samples;
        }
        const double keep_s = run_blocks_[nb - 2].t1_s - start_s_;
        if (keep_s + 1e-9 < o_.min_s) break;
        if (t.motion(last, sw / static_cast<double>(n), sf / static_cast<double>(n), rn).empty()) break;
        --nb;
        ns -= last.samples;
    }
    if (nb == run_blocks_.size()) return;
    std::vector<ImuSample> moved(run_samples_.begin() + static_cast<std::ptrdiff_t>(ns), run_samples_.end());
    moved.insert(moved.end(), after_.begin(), after_.end());
    after_ = std::move(moved);
    run_samples_.resize(ns);
    run_blocks_.resize(nb);
    window_ = StaticWindow();
    for (const ImuSample& x : run_samples_) window_.add(x.w_ib_b, x.f_ib_b, x.dt_s);
    end_s_ = run_blocks_.back().t1_s;
}

RestNoise StillFinder::noise() const {
    RestNoise r;
    if (pooled_n_ == 0) return r;
    const double n = static_cast<double>(pooled_n_);
    r.w_std_radps = (sw2_ / n).cwiseSqrt();
    r.f_std_mps2 = (sf2_ / n).cwiseSqrt();
    r.duration_s = window_.duration_s();
    return r;
}

StillFinder::State StillFinder::add(const ImuSample& s) {
    if (state_ == State::done || state_ == State::failed) {
        after_.push_back(s);
        return state_;
    }
    if (!first_t_s_) first_t_s_ = s.t_s - s.dt_s;
    block_samples_.push_back(s);
    // Close the block early where the window would pass max_s within it.
    const bool close = state_ == State::gathering && window_.duration_s() + blocks_.open_s() + s.dt_s + 1e-9 >= o_.max_s;
    if (!blocks_.add(s, close)) return state_;
    const BlockStats& b = blocks_.block();
    if (state_ == State::searching) {
        const std::string why = o_.test.motion(b, b.mean_w, b.mean_f, RestNoise{});
        if (why.empty()) {
            begin_run(b);
        } else {
            ended_by_ = why;
        }
    } else {
        const std::string why = o_.test.motion(b, window_.mean_w_ib_b(), window_.mean_f_ib_b(), noise());
        if (!why.empty()) {
            char buf[48];
            std::snprintf(buf, sizeof buf, "motion at t = %.3f s: ", b.t0_s);
            ended_by_ = buf + why;
            if (window_.duration_s() + 1e-9 >= o_.min_s) {
                state_ = State::done;
                end_s_ = b.t0_s;
                after_ = block_samples_;
                block_samples_.clear();
                trim_run();
                return state_;
            }
            ++dropped_;
            state_ = State::searching;
            // The block that moved may begin the next still run.
            if (o_.test.motion(b, b.mean_w, b.mean_f, RestNoise{}).empty()) begin_run(b);
        } else {
            add_to_run(b);
        }
    }
    block_samples_.clear();
    if (state_ == State::gathering && window_.duration_s() + 1e-9 >= o_.max_s) {
        state_ = State::done;
        end_s_ = b.t1_s;
        ended_by_.clear();
        return state_;
    }
    if (state_ != State::gathering && s.t_s - *first_t_s_ > o_.search_s) state_ = State::failed;
    return state_;
}

math::Euler level(const Eigen::Vector3d& f, const geo::Llh& llh, double yaw_rad) {
    return level_to(f, -geo::gravity_n(llh), yaw_rad);
}

math::Euler level_to(const Eigen::Vector3d& f, const Eigen::Vector3d& f_n_target, double yaw_rad) {
    math::Euler e;
    e.roll_rad = std::atan2(-f.y(), -f.z());
    e.pitch_rad = std::atan2(f.x(), std::hypot(f.y(), f.z()));
    e.yaw_rad = yaw_rad;
    const Eigen::Vector3d f_n = f_n_target.normalized();
    const Eigen::Vector3d u_b = f.normalized();
    for (int it = 0; it < 4; ++it) {
        // Rotate C_b_n by the small rotation that takes the resolved force onto f_n, then put
        // the heading back (the correction changes it only to second order).
        const Eigen::Matrix3d C = math::euler_to_dcm(e);
        const Eigen::Vector3d u_n = C * u_b;
        const Eigen::Vector3d axis = u_n.cross(f_n);
        const double s = axis.norm();
        if (s < 1e-16) break;
        const Eigen::Matrix3d R = math::rotvec_to_dcm(axis / s * std::asin(std::min(1.0, s)));
        e = math::dcm_to_euler(R * C);
        e.yaw_rad = yaw_rad;
    }
    return e;
}

double gyrocompass_error_radps(const StaticWindow& window, double gyro_bias_std_radps) {
    const double n = static_cast<double>(window.samples());
    const double residual = std::abs(window.mean_w_ib_b().norm() - geo::wgs84::omega_ie_radps);
    return std::max({residual, (window.w_std_radps() / std::sqrt(n)).norm(), gyro_bias_std_radps});
}

StillFinder::Options still_finder_options(double align_s, double align_min_s, double accel_tol_mps2,
                                          double gyro_tol_radps, const std::optional<geo::Llh>& pos) {
    StillFinder::Options fo;
    fo.max_s = align_s;
    fo.min_s = std::min(align_min_s, align_s);
    fo.search_s = std::max(align_s, 30.0);
    fo.test.accel_tol_mps2 = accel_tol_mps2;
    fo.test.gyro_tol_radps = gyro_tol_radps;
    if (pos) fo.test.g_mps2 = geo::normal_gravity_mps2(pos->lat_rad, pos->h_m);
    return fo;
}

Alignment gyrocompass(const Eigen::Vector3d& mean_w, const Eigen::Vector3d& mean_f, const geo::Llh& llh,
                      double gyro_err_radps) {
    const Eigen::Vector3d f_n = -geo::gravity_n(llh);
    const Eigen::Vector3d w_n = geo::w_ie_n(llh.lat_rad);
    auto triad = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        Eigen::Matrix3d T;
        const Eigen::Vector3d t1 = a.normalized();
        const Eigen::Vector3d t2 = a.cross(b).normalized();
        T.col(0) = t1;
        T.col(1) = t2;
        T.col(2) = t1.cross(t2);
        return T;
    };
    const Eigen::Matrix3d C_b_n = triad(f_n, w_n) * triad(mean_f, mean_w).transpose();
    Alignment a;
    a.euler = math::dcm_to_euler(math::orthonormalize(C_b_n));
    a.yaw_from_gyros = true;
    const double horiz = geo::wgs84::omega_ie_radps * std::cos(llh.lat_rad);
    a.yaw_std_rad = horiz > 0 ? gyro_err_radps / horiz : INFINITY;
    return a;
}

Eigen::Matrix3d parse_axis_map(const std::string& map) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    int row = 0;
    bool used[3] = {false, false, false};
    std::size_t i = 0;
    auto bad = [&]() {
        return core::UsageError("axis map \"" + map +
                                "\": expected three of x, y, z, each once, optionally signed, e.g. \"-x,-y,-z\"");
    };
    while (i <= map.size()) {
        std::size_t comma = map.find(',', i);
        std::string item = map.substr(i, comma == std::string::npos ? std::string::npos : comma - i);
        double sign = 1.0;
        if (!item.empty() && (item[0] == '-' || item[0] == '+')) {
            sign = item[0] == '-' ? -1.0 : 1.0;
            item.erase(0, 1);
        }
        if (item.size() != 1 || item[0] < 'x' || item[0] > 'z' || row > 2) throw bad();
        int col = item[0] - 'x';
        if (used[col]) throw bad();
        used[col] = true;
        A(row++, col) = sign;
        if (comma == std::string::npos) break;
        i = comma + 1;
    }
    if (row != 3) throw bad();
    return A;
}

void SensorMount::set_axes(const std::string& map) {
    A_gyro_ = A_accel_ = parse_axis_map(map);
    update();
}

void SensorMount::set_rotation(const math::Euler& e) {
    C_s_b_ = math::euler_to_dcm(e);
    update();
}

void SensorMount::update() {
    Cg_ = C_s_b_ * A_gyro_;
    Ca_ = C_s_b_ * A_accel_;
    identity_ = Cg_ == Eigen::Matrix3d::Identity() && Ca_ == Eigen::Matrix3d::Identity();
}

}  // namespace ohby::ins
