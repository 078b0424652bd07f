// The filter against the estimation bound of its sensors: on a straight, level leg, how far can
// any estimator let the position drift in a GPS outage? One horizontal axis, with the
// accelerometer bias known (which only helps), is a linear-Gaussian system whose Kalman
// covariance is the least mean-square error any estimator of it can reach (Anderson & Moore
// (1979), Optimal Filtering, section 3.1); the full filter has more unknowns, so its position
// variance can only be larger, if its model is the truth's. kf-fuse's is not quite: one
// Gauss-Markov state per gyro holds both the constant turn-on bias and the wandering part, and
// its variance relaxes to the Gauss-Markov steady state as if the constant part faded. So after
// 30.9 s its std is 0.994-0.997 times the bound, 0.3-0.6 % overconfident. The test allows 1 %
// below (that, and the different discretisation: the filter's Phi spans 10 samples) and 2 %
// above: a wasteful filter fails (modelling the ARW 20 % too large puts it 1.02-1.09 times the
// bound).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "kf_sim.hpp"

using namespace ohby;

namespace {

/// One horizontal axis of a strapdown INS in straight and level flight, its error states
/// x = (dp [m], dv [m/s], tilt [rad], constant gyro bias [rad/s], Gauss-Markov gyro bias [rad/s])
/// with dp' = dv, dv' = g tilt + w_a, tilt' = b_c + b_m + w_g, b_c' = 0, b_m' = -b_m / tau + w_b
/// (Groves (2013) eqs. 14.63-14.65 reduced to one axis; the Gauss-Markov bias as eq. 14.11), the
/// bias as the simulation makes it: a constant of prior std 30 deg/h (the filter's turn-on std)
/// plus the Gauss-Markov process in its steady state. Sampled every dt (Phi = I + F dt +
/// F^2 dt^2 / 2, Q_k = Q dt), fixes of position and velocity at `rate_hz` for `settle_s`, then
/// none for `coast_s`. Returns the position std at the end [m].
double one_axis_bound_m(const kftest::SensorModel& sm, double settle_s, double coast_s) {
    using Mat = Eigen::Matrix<double, 5, 5>;
    using Vec = Eigen::Matrix<double, 5, 1>;
    const double dt = 0.005, g = core::g0_mps2;
    Mat F = Mat::Zero();
    F(0, 1) = 1.0;
    F(1, 2) = g;
    F(2, 3) = F(2, 4) = 1.0;
    F(4, 4) = -1.0 / sm.gyro_gm_tau_s;
    const Mat Phi = Mat::Identity() + F * dt + F * F * (dt * dt / 2.0);
    Vec q;
    q << 0.0, sm.vrw_mpsss * sm.vrw_mpsss, sm.arw_radpss * sm.arw_radpss, 0.0,
        2.0 * sm.gyro_gm_std_radps * sm.gyro_gm_std_radps / sm.gyro_gm_tau_s;
    const Mat Qk = Mat(q.asDiagonal()) * dt;
    Vec p0;
    p0 << 25.0, 0.25, std::pow(core::deg2rad(0.5), 2), std::pow(core::dph2radps(30.0), 2),
        sm.gyro_gm_std_radps * sm.gyro_gm_std_radps;
    Mat P = p0.asDiagonal();
    Eigen::Matrix<double, 2, 5> H = Eigen::Matrix<double, 2, 5>::Zero();
    H(0, 0) = H(1, 1) = 1.0;
    const Eigen::Matrix2d R = Eigen::Vector2d(sm.gps_h_std_m * sm.gps_h_std_m, sm.gps_vel_std_mps * sm.gps_vel_std_mps).asDiagonal();
    const int per_fix = static_cast<int>(std::lround(1.0 / (sm.gps_rate_hz * dt)));
    for (int k = 0; k < static_cast<int>(settle_s * sm.gps_rate_hz); ++k) {
        const Eigen::Matrix2d S = H * P * H.transpose() + R;
        const Eigen::Matrix<double, 5, 2> K = P * H.transpose() * S.inverse();
        P = (Mat::Identity() - K * H) * P;
        for (int i = 0; i < per_fix; ++i) P = Phi * P * Phi.transpose() + Qk;
    }
    // The loop ended one fix interval after the last fix.
    for (int i = 0; i < static_cast<int>(std::lround(coast_s / dt)) - per_fix; ++i) P = Phi * P * Phi.transpose() + Qk;
    return std::sqrt(P(0, 0));
}

}  // namespace

TEST_CASE("kf position std in an outage on a straight leg: at the one-axis bound, within 0.99-1.02 x", "[kf][bound]") {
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
        CHECK(ratio >= 0.99);
        CHECK(ratio <= 1.02);
    }
}

// The README's "what the bar needs": the bound for other sensors and outage lengths, and the
// chance that a 2-D error of that std per axis stays within 2.0 m. Diagnostic, run with "[.bound]".
TEST_CASE("one-axis bound by ARW, GPS velocity noise and outage length", "[.bound]") {
    for (double arw : {0.25, 0.1, 0.05}) {
        for (double vel : {0.1, 0.05, 0.02}) {
            kftest::SensorModel sm = kftest::issue5_sensors(1);
            sm.arw_radpss = core::dpsh2radpss(arw);
            sm.gps_vel_std_mps = vel;
            std::string line = "ARW " + std::to_string(arw) + " deg/rt(h), GPS velocity " + std::to_string(vel) + " m/s:";
            for (double coast : {10.9, 12.9, 15.9, 20.9, 30.9}) {
                const double s = one_axis_bound_m(sm, 300.0, coast);
                char b[96];
                std::snprintf(b, sizeof b, " %.1f s %.3f m (%.0f %%)", coast, s, 100.0 * (1.0 - std::exp(-4.0 / (2.0 * s * s))));
                line += b;
            }
            WARN(line);
        }
    }
}
