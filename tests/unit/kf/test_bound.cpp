// The filter against the estimation bound of its sensors: on a straight, level leg, how far can
// any estimator let the position drift in a GPS outage? One horizontal axis, with the
// accelerometer bias known (which only helps), is a linear-Gaussian system whose Kalman
// covariance is the least mean-square error any estimator of it can reach (Anderson & Moore
// (1979), Optimal Filtering, section 3.1); the full filter has more unknowns, so its position
// variance can only be larger. The test checks kf-fuse's own covariance lies between that bound
// and 1.05 times it: below would be an overconfident filter, above a wasteful one (modelling the
// ARW 20 % too large puts it 1.03-1.09 times the bound). The filter, with the true noise model,
// sits at 1.000-1.002 times it: on a straight leg it loses nothing to the bound.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "kf_sim.hpp"

using namespace ohby;

namespace {

/// One horizontal axis of a strapdown INS in straight and level flight, its error states
/// x = (dp [m], dv [m/s], tilt [rad], gyro bias [rad/s]) with dp' = dv, dv' = g tilt + w_a,
/// tilt' = b_g + w_g, b_g' = -b_g / tau + w_b (Groves (2013) eqs. 14.63-14.65 reduced to one axis;
/// the Gauss-Markov bias as eq. 14.82), sampled every dt (Phi = I + F dt + F^2 dt^2 / 2,
/// Q_k = Q dt), fixes of position and velocity at `rate_hz` for `settle_s`, then none for
/// `coast_s`. Returns the position std at the end [m].
double one_axis_bound_m(const kftest::SensorModel& sm, double settle_s, double coast_s) {
    const double dt = 0.005, g = core::g0_mps2;
    Eigen::Matrix4d F = Eigen::Matrix4d::Zero();
    F(0, 1) = 1.0;
    F(1, 2) = g;
    F(2, 3) = 1.0;
    F(3, 3) = -1.0 / sm.gyro_gm_tau_s;
    const Eigen::Matrix4d Phi = Eigen::Matrix4d::Identity() + F * dt + F * F * (dt * dt / 2.0);
    const Eigen::Vector4d q(0.0, sm.vrw_mpsss * sm.vrw_mpsss, sm.arw_radpss * sm.arw_radpss,
                            2.0 * sm.gyro_gm_std_radps * sm.gyro_gm_std_radps / sm.gyro_gm_tau_s);
    const Eigen::Matrix4d Qk = Eigen::Matrix4d(q.asDiagonal()) * dt;
    Eigen::Matrix4d P = Eigen::Vector4d(25.0, 0.25, std::pow(core::deg2rad(0.5), 2), std::pow(core::dph2radps(30.0), 2))
                            .asDiagonal();
    Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
    H(0, 0) = H(1, 1) = 1.0;
    const Eigen::Matrix2d R = Eigen::Vector2d(sm.gps_h_std_m * sm.gps_h_std_m, sm.gps_vel_std_mps * sm.gps_vel_std_mps).asDiagonal();
    const int per_fix = static_cast<int>(std::lround(1.0 / (sm.gps_rate_hz * dt)));
    for (int k = 0; k < static_cast<int>(settle_s * sm.gps_rate_hz); ++k) {
        const Eigen::Matrix2d S = H * P * H.transpose() + R;
        const Eigen::Matrix<double, 4, 2> K = P * H.transpose() * S.inverse();
        P = (Eigen::Matrix4d::Identity() - K * H) * P;
        for (int i = 0; i < per_fix; ++i) P = Phi * P * Phi.transpose() + Qk;
    }
    // The loop ended one fix interval after the last fix.
    for (int i = 0; i < static_cast<int>(std::lround(coast_s / dt)) - per_fix; ++i) P = Phi * P * Phi.transpose() + Qk;
    return std::sqrt(P(0, 0));
}

}  // namespace

TEST_CASE("kf position std in an outage on a straight leg: at the one-axis bound, within 1.05 x", "[kf][bound]") {
    struct Case {
        const char* name;
        double arw_dpsh, gps_vel_std_mps;
    };
    // The issue-5 sensors, and two better ones (the drift falls with them).
    const Case cases[] = {{"issue 5: ARW 0.25 deg/rt(h), GPS velocity 0.1 m/s", 0.25, 0.1},
                          {"ARW 0.1 deg/rt(h), GPS velocity 0.02 m/s", 0.1, 0.02},
                          {"ARW 0.05 deg/rt(h), GPS velocity 0.05 m/s", 0.05, 0.05}};
    const sim::Motion m = kftest::load_motion(OHBY_TEST_DATA "/kf/straight-400s.jsonl");
    for (const Case& c : cases) {
        kftest::SensorModel sm = kftest::issue5_sensors(1);
        sm.arw_radpss = core::dpsh2radpss(c.arw_dpsh);
        sm.gps_vel_std_mps = c.gps_vel_std_mps;
        sm.outages = {{330.0, 360.0}};
        const kftest::Data d = kftest::simulate(m, 200.0, sm);
        kftest::RunSpec spec;
        spec.outages = sm.outages;
        spec.noise = kf::noise_preset("default");  // the issue-5 IMU, with this case's ARW and the true bias process
        spec.noise.gyro_arw_radpss = sm.arw_radpss;
        spec.noise.gyro_bias_corr_s = sm.gyro_gm_tau_s;
        const kftest::Score sc = kftest::run(d, spec);
        // Last fix at 329 s, the filter's std read at 359.9 s.
        const double bound_m = one_axis_bound_m(sm, 300.0, 30.9);
        const double ratio = sc.outage_end_std_m[0] / bound_m;
        char line[200];
        std::snprintf(line, sizeof line, "%s: filter std %.3f m per axis after 30.9 s, bound %.3f m, ratio %.4f", c.name,
                      sc.outage_end_std_m[0], bound_m, ratio);
        WARN(line);
        // The two discretise differently (the filter's Phi spans 10 samples): 1 % below is allowed.
        CHECK(ratio >= 0.99);
        CHECK(ratio <= 1.05);
    }
}
