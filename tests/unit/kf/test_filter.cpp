// Filter tests on exact trajectories: truth stays truth, biases converge, gating, outages, smoother.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "kf_sim.hpp"
#include "ohby/core/error.hpp"

using namespace ohby;
using kftest::Data;
using kftest::RunSpec;
using kftest::Score;
using kftest::SensorModel;

namespace {

const sim::Motion& profile() {
    static const sim::Motion m = kftest::load_motion(OHBY_TEST_DATA "/kf/uav-450s.jsonl");
    return m;
}

SensorModel exact_gps() {
    SensorModel sm;
    sm.gps_h_std_m = 0.0;
    sm.gps_v_std_m = 0.0;
    sm.gps_vel_std_mps = 0.0;
    return sm;
}

}  // namespace

TEST_CASE("the issue-5 profile: 450 s, 60 s static, climb 150 m at 15 m/s, +-28 deg banks, about 5 km", "[kf]") {
    const sim::Motion& m = profile();
    CHECK(m.t_end_s() - m.t0_s() == Approx(450.0).margin(5.0));
    double roll_max = 0, dist = 0, h_max = 0;
    for (double t = 0; t < m.t_end_s(); t += 0.1) {
        const sim::Kinematics k = m.at(t);
        roll_max = std::max(roll_max, std::abs(k.euler.roll_rad));
        dist += k.v_eb_n.norm() * 0.1;
        h_max = std::max(h_max, m.height_m(t) - m.start().h_m);
        if (t < 60.0) REQUIRE(k.v_eb_n.norm() == 0.0);
    }
    CHECK(core::rad2deg(roll_max) == Approx(28.0).margin(0.01));
    CHECK(h_max == Approx(150.0).margin(0.01));
    CHECK(dist > 4500.0);
    CHECK(dist < 6000.0);
}

TEST_CASE("a filter with perfect sensors and exact GPS stays at the truth", "[kf]") {
    const Data d = kftest::simulate(profile(), 200.0, exact_gps());
    for (kf::Variant v : {kf::Variant::nav9, kf::Variant::bias15, kf::Variant::scale21}) {
        RunSpec spec;
        spec.options.variant = v;
        const Score sc = kftest::run(d, spec);
        CAPTURE(int(v), sc.horiz_rms_m, sc.horiz_max_m, sc.bg_err_end_dph.transpose(), sc.ba_err_end_mg.transpose());
        CHECK(sc.finite);
        CHECK(sc.horiz_max_m < 0.02);
        CHECK(sc.counts.rejected == 0);
        if (v != kf::Variant::nav9) {
            CHECK(sc.bg_err_end_dph.norm() < 0.5);
            CHECK(sc.ba_err_end_mg.norm() < 0.1);
        }
    }
}

TEST_CASE("gyro and accelerometer biases converge with exact sensors otherwise", "[kf]") {
    SensorModel sm = exact_gps();
    sm.gps_h_std_m = 0.3;
    sm.gps_v_std_m = 0.5;
    sm.gps_vel_std_mps = 0.05;
    sm.bg_b = Eigen::Vector3d(20, -15, 10) * core::dph2radps(1.0);
    sm.ba_b = Eigen::Vector3d(2, -1.5, 1) * core::mg2mps2(1.0);
    const Data d = kftest::simulate(profile(), 200.0, sm);
    RunSpec spec;
    const Score sc = kftest::run(d, spec);
    CAPTURE(sc.bg_err_end_dph.transpose(), sc.ba_err_end_mg.transpose(), sc.horiz_rms_m);
    CHECK(std::abs(sc.bg_err_end_dph.x()) < 2.0);
    CHECK(std::abs(sc.bg_err_end_dph.y()) < 2.0);
    CHECK(std::abs(sc.bg_err_end_dph.z()) < 3.0);
    CHECK(std::abs(sc.ba_err_end_mg.z()) < 0.2);
    CHECK(sc.ba_err_end_mg.head<2>().norm() < 0.5);
    // The 9-state filter cannot estimate them and does worse.
    spec.options.variant = kf::Variant::nav9;
    const Score s9 = kftest::run(d, spec);
    CHECK(s9.horiz_rms_m > sc.horiz_rms_m);
}

TEST_CASE("the chi-square gate rejects an outlier and the count says so", "[kf]") {
    SensorModel sm = exact_gps();
    sm.gps_h_std_m = 1.0;
    sm.gps_v_std_m = 2.0;
    sm.gps_vel_std_mps = 0.1;
    const Data d = kftest::simulate(profile(), 200.0, sm);
    RunSpec spec;
    spec.corrupt_fix = 200;
    spec.corrupt_m = 40.0;
    std::vector<kf::UpdateInfo> infos;
    spec.infos = &infos;
    const Score sc = kftest::run(d, spec);
    CHECK(sc.counts.rejected == 1);
    CHECK(sc.horiz_max_m < 3.0);
    bool found = false;
    for (const auto& i : infos) {
        if (!i.accepted) {
            found = true;
            CHECK(i.kind == kf::Measurement::gps_pos);
            CHECK(i.innovation.x() == Approx(40.0).margin(5.0));
            CHECK(i.nis > i.gate);
        }
    }
    CHECK(found);
    // Without the gate the outlier pulls the solution away.
    spec.options.gate_prob = 0.0;
    const Score open = kftest::run(d, spec);
    CHECK(open.counts.rejected == 0);
    CHECK(open.horiz_max_m > sc.horiz_max_m + 1.0);
}

TEST_CASE("an outage coasts on the INS and re-converges without a jump", "[kf]") {
    SensorModel sm = exact_gps();
    sm.gps_h_std_m = 1.0;
    sm.gps_v_std_m = 2.0;
    sm.gps_vel_std_mps = 0.1;
    sm.bg_b = Eigen::Vector3d(20, -15, 10) * core::dph2radps(1.0);
    sm.ba_b = Eigen::Vector3d(2, -1.5, 1) * core::mg2mps2(1.0);
    sm.arw_radpss = core::dpsh2radpss(0.25);
    sm.vrw_mpsss = core::mpssh2mpsss(0.03);
    sm.outages = {{200.0, 230.0}};
    const Data d = kftest::simulate(profile(), 200.0, sm);
    RunSpec spec;
    spec.outages = sm.outages;
    spec.options.smoother = true;
    const Score sc = kftest::run(d, spec);
    CAPTURE(sc.outage_max_m[0], sc.max_jump_m, sc.horiz_rms_m, sc.smooth_outage_max_m[0]);
    // Coasting: the drift stays within what a tactical IMU does in 30 s; the first fix after the
    // outage corrects by no more than the drift plus the fix noise, and the filter was consistent.
    CHECK(sc.outage_max_m[0] < 5.0);
    CHECK(sc.max_jump_m < sc.outage_max_m[0] + 3.0);
    CHECK(sc.after_outage_m[0] < 1.5);
    CHECK(sc.counts.rejected == 0);
    CHECK(sc.smooth_outage_max_m[0] < sc.outage_max_m[0]);
    CHECK(sc.pos_within3 > 0.97);
}

TEST_CASE("open loop runs and is worse than closed loop over the flight", "[kf]") {
    SensorModel sm = exact_gps();
    sm.gps_h_std_m = 1.0;
    sm.gps_v_std_m = 2.0;
    sm.gps_vel_std_mps = 0.1;
    sm.bg_b = Eigen::Vector3d(20, -15, 10) * core::dph2radps(1.0);
    sm.ba_b = Eigen::Vector3d(2, -1.5, 1) * core::mg2mps2(1.0);
    const Data d = kftest::simulate(profile(), 200.0, sm);
    RunSpec spec;
    const Score closed = kftest::run(d, spec);
    spec.options.closed_loop = false;
    const Score open = kftest::run(d, spec);
    CAPTURE(closed.horiz_rms_m, open.horiz_rms_m);
    CHECK(open.finite);
    CHECK(open.horiz_rms_m >= closed.horiz_rms_m * 0.9);
}

TEST_CASE("zero-velocity and zero-rate updates while static hold the position and see the gyro bias", "[kf]") {
    SensorModel sm;
    sm.bg_b = Eigen::Vector3d(20, -15, 10) * core::dph2radps(1.0);
    sm.arw_radpss = core::dpsh2radpss(0.25);
    sm.vrw_mpsss = core::mpssh2mpsss(0.03);
    sm.gps_rate_hz = 0.0;
    sim::Motion m(0.0, geo::Llh{core::deg2rad(47.4), core::deg2rad(8.55), 500.0}, 0.3, 0.0);
    m.hold(120.0);
    const Data d = kftest::simulate(m, 200.0, sm);
    auto f = kf::make_filter({}, kf::Noise{});
    ins::NavState s0;
    s0.llh = d.truth[0].llh;
    s0.q_b_n = d.truth[0].q_b_n;
    f->init(s0, {});
    kf::StillDetector still;
    // The rest noise per sample, as the engine sets it from the noise model (ARW / sqrt(dt)).
    ins::RestNoise rest;
    rest.w_std_radps.setConstant(sm.arw_radpss / std::sqrt(d.imu[0].dt_s));
    rest.f_std_mps2.setConstant(sm.vrw_mpsss / std::sqrt(d.imu[0].dt_s));
    still.set_noise(rest);
    for (std::size_t k = 0; k < d.imu.size(); ++k) {
        f->predict(d.imu[k]);
        const bool is_still = still.add(f->ins().w_ib_b(), f->ins().f_ib_b(), d.imu[k].dt_s, f->ins().state());
        if (is_still && k % 20 == 0) {
            REQUIRE(f->update_zupt(0.01).accepted);
            f->update_zaru(still.mean_w_ib_b(), core::dph2radps(20.0));
        }
    }
    const kf::Solution s = f->solution();
    const Eigen::Vector3d dp = kftest::ned_error(s.nav.llh, d.truth.back().llh);
    CHECK(dp.norm() < 0.05);
    CHECK(f->counts().zupts > 500);
    // The vertical gyro bias is observable from the zero-rate update only.
    CHECK(std::abs(core::radps2dph(s.imu.bg_b.z()) - 10.0) < 3.0);
}

TEST_CASE("the stillness detector sees a vibrating car pull away smoothly, even in a stretch that began as it did", "[kf]") {
    // A car at rest, its engine shaking the IMU (0.3 m/s^2 per axis and sample), then pulling away
    // with a constant jerk (0.6 m/s^3: 1.2 m/s^2 after 2 s). |f| - g moves by a^2 / 2g only (0.07
    // m/s^2 at 1.2 m/s^2), and a detector whose still stretch began with the pull-away compares the
    // blocks with a mean that follows the acceleration: the test must be on the vector f against
    // gravity in the attitude. It must call the motion before the acceleration passes its
    // tolerance by more than a block's growth, and never be still again while it accelerates (the
    // old |f| test was: 1.5 s in, and a fresh detector saw the motion at 0.67 m/s).
    ins::NavState level;  // level, at rest, at 45 deg latitude
    level.llh = geo::Llh{core::deg2rad(45.0), 0.0, 0.0};
    const double dt = 0.005, jerk = 0.6, g = geo::normal_gravity_mps2(level.llh.lat_rad, level.llh.h_m);
    ins::RestNoise rest;
    rest.w_std_radps.setConstant(core::deg2rad(1.0));
    rest.f_std_mps2.setConstant(0.3);
    std::mt19937 rng(7);
    std::normal_distribution<double> n01;
    for (const double still_before_s : {20.0, 0.0}) {
        kf::StillDetector still;
        still.set_noise(rest);
        double t = -still_before_s, v = 0.0, moved_at_s = -1.0, v_at_detect = 0.0, still_again_s = -1.0;
        bool was_still = false;
        for (; t < 4.0; t += dt) {
            const double a = t > 0 ? jerk * t : 0.0;
            v += a * dt;
            Eigen::Vector3d f, w;  // one draw per statement: the same data from every compiler
            for (int i = 0; i < 3; ++i) f[i] = 0.3 * n01(rng);
            for (int i = 0; i < 3; ++i) w[i] = core::deg2rad(1.0) * n01(rng);
            f += Eigen::Vector3d(a, 0.0, -g);
            const bool is_still = still.add(w, f, dt, level);
            if (t > 0 && was_still && !is_still && moved_at_s < 0) {
                moved_at_s = t;
                v_at_detect = v;
            }
            // Still again while accelerating would be a false stop.
            if (moved_at_s > 0 && is_still && still_again_s < 0) still_again_s = t;
            was_still = is_still;
        }
        INFO("still before the pull-away " << still_before_s << " s: motion seen at " << moved_at_s << " s, speed "
                                         << v_at_detect << " m/s, still again at " << still_again_s << " s");
        REQUIRE(moved_at_s > 0);
        CHECK(still_again_s < 0);
        // The tolerance: 5 sigma of a 20-sample block mean of the 0.52 m/s^2 rest noise (0.58 m/s^2).
        const double tol_mps2 = 5.0 * rest.f_std_mps2.norm() / std::sqrt(20.0) + 0.005;
        CHECK(jerk * moved_at_s < tol_mps2 + jerk * 0.3);
        // The ZUPT's std is undetected_speed_mps (0.29 m/s here): what was missed is within 1.5 of it.
        CHECK(v_at_detect < 1.5 * still.undetected_speed_mps(dt));
    }
}

TEST_CASE("non-holonomic constraint keeps a ground vehicle's side velocity at zero", "[kf]") {
    SensorModel sm;
    sm.ba_b = Eigen::Vector3d(0, 2, 0) * core::mg2mps2(1.0);
    sm.gps_rate_hz = 0.0;
    sim::Motion m(0.0, geo::Llh{core::deg2rad(47.4), core::deg2rad(8.55), 500.0}, 0.3, 10.0);
    m.hold(120.0);
    const Data d = kftest::simulate(m, 200.0, sm);
    for (bool nhc : {false, true}) {
        auto f = kf::make_filter({}, kf::Noise{});
        ins::NavState s0;
        s0.llh = d.truth[0].llh;
        s0.v_eb_n = d.truth[0].v_eb_n;
        s0.q_b_n = d.truth[0].q_b_n;
        f->init(s0, {});
        for (std::size_t k = 0; k < d.imu.size(); ++k) {
            f->predict(d.imu[k]);
            if (nhc && k % 20 == 0) f->update_nhc(0.05);
        }
        const Eigen::Vector3d dp = kftest::ned_error(f->solution().nav.llh, d.truth.back().llh);
        CAPTURE(nhc, dp.transpose());
        if (nhc) CHECK(dp.head<2>().norm() < 5.0);
        else CHECK(dp.head<2>().norm() > 50.0);
    }
}

TEST_CASE("propagating the covariance every 10 samples matches every sample", "[kf]") {
    SensorModel sm = exact_gps();
    sm.gps_h_std_m = 1.0;
    sm.gps_v_std_m = 2.0;
    sm.gps_vel_std_mps = 0.1;
    sm.bg_b = Eigen::Vector3d(20, -15, 10) * core::dph2radps(1.0);
    sm.ba_b = Eigen::Vector3d(2, -1.5, 1) * core::mg2mps2(1.0);
    sm.arw_radpss = core::dpsh2radpss(0.25);
    sm.vrw_mpsss = core::mpssh2mpsss(0.03);
    const Data d = kftest::simulate(profile(), 200.0, sm);
    RunSpec spec;
    spec.options.propagate_every = 1;
    const Score every = kftest::run(d, spec);
    spec.options.propagate_every = 10;
    const Score ten = kftest::run(d, spec);
    spec.options.propagate_every = 40;
    spec.options.max_propagate_dt_s = 0.2;
    const Score forty = kftest::run(d, spec);
    CAPTURE(every.horiz_rms_m, ten.horiz_rms_m, forty.horiz_rms_m);
    CHECK(std::abs(ten.horiz_rms_m - every.horiz_rms_m) < 0.05);
    CHECK(std::abs(forty.horiz_rms_m - every.horiz_rms_m) < 0.1);
    WARN("horizontal RMS with covariance propagation every 1 / 10 / 40 samples: " << every.horiz_rms_m << " / "
         << ten.horiz_rms_m << " / " << forty.horiz_rms_m << " m");
}

TEST_CASE("bad options and bad fixes are clear errors", "[kf]") {
    kf::Options o;
    o.propagate_every = 0;
    CHECK_THROWS_AS(kf::make_filter(o, {}), core::UsageError);
    o = {};
    o.gate_prob = 0.5;
    CHECK_THROWS_AS(kf::make_filter(o, {}), core::UsageError);
    kf::Noise n;
    n.gyro_bias_corr_s = 0.0;
    CHECK_THROWS_AS(kf::make_filter({}, n), core::UsageError);
    CHECK_THROWS_AS(kf::noise_preset("nope"), core::UsageError);
    auto f = kf::make_filter({}, {});
    f->init({}, {});
    kf::GpsFix fix;
    fix.pos_std_n = Eigen::Vector3d(1, 0, 1);
    CHECK_THROWS_AS(f->update_gps(fix), core::DataError);
    ins::ImuSample s{1.0, 0.01, {}, {}};
    auto [a, b] = kf::split_sample(s, 0.995);
    CHECK(a.dt_s + b.dt_s == Approx(0.01));
    CHECK(a.t_s == 0.995);
    CHECK_THROWS_AS(kf::split_sample(s, 1.0), core::UsageError);
}

TEST_CASE("an unaided filter reports a covariance blow-up", "[kf]") {
    kf::Options o;
    o.max_pos_std_m = 100.0;
    kf::Noise n = kf::noise_preset("consumer");
    auto f = kf::make_filter(o, n);
    ins::NavState s0;
    s0.llh = {0.8, 0.1, 100};
    f->init(s0, {});
    ins::ImuSample s{0.0, 0.01, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -9.806)};
    bool threw = false;
    try {
        for (int k = 1; k < 200 * 600; ++k) {
            s.t_s = k * 0.01;
            f->predict(s);
        }
    } catch (const core::DataError& e) {
        threw = true;
        CHECK(std::string(e.what()).find("covariance blow-up") != std::string::npos);
    }
    CHECK(threw);
}

TEST_CASE("unmodelled accelerometer misalignment and scale factor are velocity noise on the kinematic force only", "[kf]") {
    // Level, yaw 0 (body = NED), 10 s of 200 Hz samples with specific force f; a = f + C_n_b g.
    auto var_after = [](const Eigen::Vector3d& f_b, double misalign_rad, double scale) {
        kf::Noise n;
        n.accel_misalign_std_rad = misalign_rad;
        n.accel_scale_noise_std = scale;
        n.accel_force_noise_corr_s = 10.0;
        auto flt = kf::make_filter({}, n);
        ins::NavState s0;
        s0.llh = {0.8, 0.1, 100};
        flt->init(s0, {});
        ins::ImuSample s{0.0, 0.005, Eigen::Vector3d::Zero(), f_b};
        for (int k = 1; k <= 2000; ++k) {
            s.t_s = k * 0.005;
            flt->predict(s);
        }
        flt->mark_epoch(false);
        return Eigen::Vector3d(flt->variances().segment<3>(kf::idx::dvel_n));
    };
    const double g = core::g0_mps2;
    const Eigen::Vector3d rest(0, 0, -g), accel(2.0, 0, -g);
    // At rest the gravity part is the bias's: next to nothing is added (zero rates tilt the INS by
    // the Earth rate, 0.7 mrad in 10 s, so a few mm/s^2 of a: 2e-7 m^2/s^2 against 0.08 below).
    CHECK((var_after(rest, 10e-3, 1e-2) - var_after(rest, 0, 0)).cwiseAbs().maxCoeff() < 1e-6);
    // 2 m/s^2 forward, 10 mrad: sideways and vertical rate-error variance m^2 |a|^2 = 4e-4 (m/s^2)^2,
    // white of PSD 2 var tau: 2 * 10 s * 4e-4 * 10 s = 0.08 m^2/s^2 after 10 s; none along x.
    const Eigen::Vector3d d = var_after(accel, 10e-3, 0) - var_after(accel, 0, 0);
    CHECK(d.x() == Approx(0.0).margin(1e-6));
    CHECK(d.y() == Approx(0.08).epsilon(0.05));
    CHECK(d.z() == Approx(0.08).epsilon(0.05));
    // A 1 % scale factor (no scale states) puts s^2 a_x^2 = 4e-4 along x only.
    const Eigen::Vector3d e = var_after(accel, 0, 1e-2) - var_after(accel, 0, 0);
    CHECK(e.x() == Approx(0.08).epsilon(0.05));
    CHECK(e.y() == Approx(0.0).margin(1e-6));
}
