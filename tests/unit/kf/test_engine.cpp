// The fusion engine (kf::Engine): the mounting estimated with NHC, ZUPT on evidence with
// position-only GNSS, the health monitor, and the still window found at the start.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "kf_sim.hpp"
#include "ohby/core/report.hpp"
#include "ohby/ins/align.hpp"
#include "ohby/kf/engine.hpp"

using namespace ohby;
using core::deg2rad;
using Eigen::Vector3d;

namespace {

/// Keeps the engine's messages.
class Collect : public core::Reporter {
public:
    void warn(const std::string& m) override { warnings.push_back(m); }
    void info(const std::string&) override {}
    void progress(double, double, std::string_view) override {}
    bool said(const std::string& part) const {
        for (const std::string& w : warnings) {
            if (w.find(part) != std::string::npos) return true;
        }
        return false;
    }
    std::vector<std::string> warnings;
};

/// A car at 12 m/s from t = 0: straight, turns both ways, a hill, (a stop of 20 s,) and on.
sim::Motion car(bool with_stop) {
    std::string p = R"({"type":"segment","kind":"start","lat_deg":47.4,"lon_deg":8.5,"h_m":400,"yaw_deg":10,"speed_mps":12}
{"type":"segment","kind":"hold","duration_s":20}
{"type":"segment","kind":"turn","yaw_rate_dps":10,"turn_deg":90}
{"type":"segment","kind":"hold","duration_s":15}
{"type":"segment","kind":"turn","yaw_rate_dps":-12,"turn_deg":-120}
{"type":"segment","kind":"climb","vd_mps":-0.8,"duration_s":15}
{"type":"segment","kind":"turn","yaw_rate_dps":8,"turn_deg":60}
{"type":"segment","kind":"hold","duration_s":10}
)";
    if (with_stop) {
        p += R"({"type":"segment","kind":"hover","duration_s":20,"transition_s":5}
{"type":"segment","kind":"speed","speed_mps":12,"transition_s":5,"duration_s":5}
)";
    }
    p += R"({"type":"segment","kind":"turn","yaw_rate_dps":-10,"turn_deg":-90}
{"type":"segment","kind":"hold","duration_s":30}
)";
    sim::MotionOptions mo;
    mo.attitude = sim::Attitude::ground;
    std::istringstream in(p);
    return kftest::load_motion(in, mo);
}

kf::GnssInput gnss_of(const kf::GpsFix& f, bool velocity) {
    kf::GnssInput g;
    g.t_s = f.t_s;
    g.llh = f.llh;
    g.pos_std_n = f.pos_std_n;
    if (velocity && f.v_ea_n) {
        g.v_ne = f.v_ea_n->head<2>();
        g.vd_mps = f.v_ea_n->z();
        g.vel_std_mps = f.vel_std_mps;
    }
    return g;
}

/// Runs the engine over simulated data, fixes merged by time; returns the last solution.
kf::Solution run(kf::Engine& e, const kftest::Data& d, bool velocity, std::vector<kf::Solution>* out = nullptr) {
    kf::Solution last;
    e.on_nav = [&](const kf::Solution& s) {
        last = s;
        if (out) out->push_back(s);
    };
    std::size_t g = 0;
    for (const ins::ImuSample& s : d.imu) {
        while (g < d.gps.size() && d.gps[g].t_s <= s.t_s + 1e-9) e.gnss(gnss_of(d.gps[g++], velocity));
        e.imu(s);
    }
    e.finish();
    return last;
}

kftest::SensorModel industrial() {
    kftest::SensorModel sm;
    sm.arw_radpss = core::dpsh2radpss(0.3);
    sm.vrw_mpsss = core::mpssh2mpsss(0.05);
    sm.bg_b = Vector3d(10, -8, 6) * core::dph2radps(1.0);
    sm.ba_b = Vector3d(1, -1, 0.5) * core::mg2mps2(1.0);
    sm.gps_h_std_m = 1.0;
    sm.gps_v_std_m = 2.0;
    sm.gps_vel_std_mps = 0.1;
    return sm;
}

/// The car (car()) simulated with the industrial IMU mounted off the body by C_s_b: it reads
/// w_s = C_s_b^T w_b, f_s = C_s_b^T f_b.
kftest::Data mounted_car(bool with_stop, const Eigen::Matrix3d& C_s_b) {
    kftest::Data d = kftest::simulate(car(with_stop), 100.0, industrial());
    for (ins::ImuSample& s : d.imu) {
        s.w_ib_b = C_s_b.transpose() * s.w_ib_b;
        s.f_ib_b = C_s_b.transpose() * s.f_ib_b;
    }
    return d;
}

kf::EngineOptions options_from_truth(const kftest::Truth& t0, const Eigen::Matrix3d& C_s_b) {
    kf::EngineOptions o;
    o.noise.gyro_arw_radpss = core::dpsh2radpss(0.3);
    o.noise.accel_vrw_mpsss = core::mpssh2mpsss(0.05);
    o.noise.init_gyro_bias_std_radps = core::dph2radps(20.0);
    o.noise.init_accel_bias_std_mps2 = core::mg2mps2(2.0);
    // The filter navigates the sensor axes: start at their attitude, C_s_n = C_b_n C_s_b.
    const math::Euler e = math::dcm_to_euler(math::quat_to_dcm(t0.q_b_n) * C_s_b);
    o.init.llh = t0.llh;
    o.init.roll_rad = e.roll_rad;
    o.init.pitch_rad = e.pitch_rad;
    o.init.yaw_rad = e.yaw_rad;
    o.init.v_eb_n = t0.v_eb_n;
    o.init.restart_at_yaw = true;
    return o;
}

}  // namespace

TEST_CASE("so3 left Jacobian: exp((phi + d)^) = exp((J d)^) exp(phi^) to first order", "[kf][engine]") {
    const Vector3d phi(0.05, -0.08, 0.1), d(1e-6, -2e-6, 1.5e-6);
    const Eigen::Matrix3d lhs = math::rotvec_to_dcm(phi + d);
    const Eigen::Matrix3d rhs = math::rotvec_to_dcm(kf::so3_left_jacobian(phi) * d) * math::rotvec_to_dcm(phi);
    CHECK((lhs - rhs).norm() < 1e-11);
    const Eigen::Matrix3d plain = math::rotvec_to_dcm(d) * math::rotvec_to_dcm(phi);
    CHECK((lhs - plain).norm() > 1e-8);  // the Jacobian matters at this size
}

TEST_CASE("engine: --nhc --estimate-mount finds the yaw and pitch of a car's IMU mounted 2-4 deg off", "[kf][engine]") {
    // The IMU mounted off the body: C_s_b = C(2, -3, 4 deg).
    const Eigen::Matrix3d C_s_b = math::euler_to_dcm({deg2rad(2.0), deg2rad(-3.0), deg2rad(4.0)});
    const kftest::Data d = mounted_car(false, C_s_b);
    const Vector3d truth = math::dcm_to_rotvec(C_s_b);
    for (bool velocity : {true, false}) {
        Collect rep;
        kf::EngineOptions o = options_from_truth(d.truth[0], C_s_b);
        o.aids.nhc = true;
        o.aids.estimate_mount = true;
        kf::Engine e(o, rep);
        std::vector<kf::Solution> sols;
        run(e, d, velocity, &sols);
        const auto est = e.mount_estimate();
        REQUIRE(est);
        const Vector3d err = est->first - truth;
        INFO("gnss velocity " << velocity << ": mounting error " << err.transpose() * 57.2958 << " deg, std "
                              << est->second.transpose() * 57.2958 << " deg");
        CHECK(std::abs(err.y()) < deg2rad(0.3));
        CHECK(std::abs(err.z()) < deg2rad(0.3));
        CHECK(std::abs(err.y()) < 3.5 * est->second.y());
        CHECK(std::abs(err.z()) < 3.5 * est->second.z());
        CHECK(est->second.x() > deg2rad(1.0));  // the roll about the body x axis stays unobservable
        // The output attitude is the body's: its yaw within a few tenths of a degree of the truth.
        const kf::Solution& s = sols.back();
        const double yaw_err = math::wrap_pi(math::quat_to_euler(s.nav.q_b_n).yaw_rad -
                                             math::quat_to_euler(d.truth.back().q_b_n).yaw_rad);
        CHECK(std::abs(yaw_err) < deg2rad(0.5));
        CHECK_FALSE(rep.said("health"));
        CHECK_FALSE(rep.said("--nhc"));
    }
}

TEST_CASE("engine: --level-stops gives the mounting's roll at a stop, and a stop that is not level is rejected", "[kf][engine]") {
    // The car is level throughout: the stop's body roll is 0.
    const Eigen::Matrix3d C_s_b = math::euler_to_dcm({deg2rad(3.0), deg2rad(-3.0), deg2rad(4.0)});
    const kftest::Data d = mounted_car(true, C_s_b);
    const Vector3d truth = math::dcm_to_rotvec(C_s_b);
    {
        Collect rep;
        kf::EngineOptions o = options_from_truth(d.truth[0], Eigen::Matrix3d::Identity());  // coarse: the body's
        o.aids.nhc = true;
        o.aids.estimate_mount = true;
        o.aids.level_stops_std_rad = deg2rad(0.5);
        kf::Engine e(o, rep);
        run(e, d, true);
        const auto est = e.mount_estimate();
        REQUIRE(est);
        const Vector3d err = est->first - truth;
        INFO("mounting error " << err.transpose() * 57.2958 << " deg, std " << est->second.transpose() * 57.2958 << " deg");
        CHECK(std::abs(err.x()) < deg2rad(0.5));  // 3 deg without (the prior's 5 deg std)
        CHECK(est->second.x() < deg2rad(0.6));
        CHECK(std::abs(err.x()) < 3.5 * est->second.x());
        CHECK_FALSE(rep.said("is not level"));
        CHECK(rep.said("--level-stops: levelled on 1 stop(s), 0 rejected"));  // the one stop, once
    }
    {
        // The mounting's roll said to be known to 0.2 deg, and 0: the stop reads 3 deg of roll.
        Collect rep;
        kf::EngineOptions o = options_from_truth(d.truth[0], Eigen::Matrix3d::Identity());
        o.aids.nhc = true;
        o.aids.estimate_mount = true;
        o.aids.mount_std_rad = deg2rad(0.2);
        o.aids.level_stops_std_rad = deg2rad(0.5);
        kf::Engine e(o, rep);
        run(e, mounted_car(true, math::euler_to_dcm({deg2rad(3.0), 0.0, 0.0})), true);
        CHECK(rep.said("--level-stops: the stop at t = "));
        CHECK(rep.said("is not level"));
        CHECK(rep.said("--level-stops: levelled on 0 stop(s), 1 rejected"));
    }
}

TEST_CASE("engine: the smoother runs with extra states (the mounting) and beats the forward filter", "[kf][engine]") {
    // The dynamic-size filter (extra states) once left the smoother's correction vector empty: a
    // crash or garbage (kf-fuse case smoother-with-extra-states; this one runs under the sanitizers).
    const Eigen::Matrix3d C_s_b = math::euler_to_dcm({deg2rad(2.0), deg2rad(-3.0), deg2rad(4.0)});
    kftest::Data d = mounted_car(true, C_s_b);
    // Position-only fixes and a 30 s gap.
    d.gps.erase(std::remove_if(d.gps.begin(), d.gps.end(), [](const kf::GpsFix& f) { return f.t_s > 60 && f.t_s < 90; }),
                d.gps.end());
    double rms[2] = {0.0, 0.0};
    for (int smooth = 0; smooth < 2; ++smooth) {
        Collect rep;
        kf::EngineOptions o = options_from_truth(d.truth[0], C_s_b);
        o.aids.nhc = true;
        o.aids.estimate_mount = true;
        o.aids.level_stops_std_rad = deg2rad(0.5);
        o.init.restart_at_yaw = false;
        o.filter.smoother = smooth == 1;
        kf::Engine e(o, rep);
        std::vector<kf::Solution> sols;
        run(e, d, false, &sols);
        if (smooth == 1) {
            REQUIRE(sols.empty());  // nothing until smooth()
            e.on_nav = [&](const kf::Solution& x) { sols.push_back(x); };  // run()'s captured its locals
            e.smooth();
        }
        REQUIRE(sols.size() > 100);
        // Horizontal error against the truth at the output epochs (truth at 100 Hz: nearest sample).
        double sum = 0.0;
        for (const kf::Solution& s : sols) {
            const auto it = std::lower_bound(d.truth.begin(), d.truth.end(), s.nav.t_s - 1e-6,
                                             [](const kftest::Truth& t, double x) { return t.t_s < x; });
            REQUIRE(it != d.truth.end());
            const Vector3d dn = kftest::ned_error(s.nav.llh, it->llh);
            REQUIRE(dn.allFinite());
            sum += dn.head<2>().squaredNorm();
        }
        rms[smooth] = std::sqrt(sum / static_cast<double>(sols.size()));
    }
    INFO("horizontal RMS forward " << rms[0] << " m, smoothed " << rms[1] << " m");
    CHECK(rms[1] < 0.8 * rms[0]);
}

TEST_CASE("engine: ZUPT with position-only fixes fires at the stop only, never on the cruise", "[kf][engine]") {
    for (bool stop : {false, true}) {
        const sim::Motion m = car(stop);
        kftest::SensorModel sm = industrial();
        const kftest::Data d = kftest::simulate(m, 100.0, sm);
        Collect rep;
        kf::EngineOptions o = options_from_truth(d.truth[0], Eigen::Matrix3d::Identity());
        o.aids.zupt = true;
        kf::Engine e(o, rep);
        kf::Engine none(options_from_truth(d.truth[0], Eigen::Matrix3d::Identity()), rep);
        const kf::Solution s = run(e, d, false);
        const kf::Solution s0 = run(none, d, false);
        INFO("stop " << stop << ": " << e.counts().zupts << " zupt");
        // The straight legs at 12 m/s look still to an IMU; the speed of the positions says not.
        if (!stop) CHECK(e.counts().zupts == 0);
        if (stop) CHECK(e.counts().zupts > 50);  // 20 s stopped, one update per 0.2 s
        const double err = kftest::ned_error(s.nav.llh, d.truth.back().llh).head<2>().norm();
        const double err0 = kftest::ned_error(s0.nav.llh, d.truth.back().llh).head<2>().norm();
        CHECK(err < 3.0);
        CHECK(err < err0 + 1.0);
        CHECK(e.recoveries() == 0);
    }
}

TEST_CASE("engine: health monitor warns once and re-initialises a filter given a yaw 60 deg off", "[kf][engine]") {
    const sim::Motion m = car(false);
    kftest::SensorModel sm = industrial();
    const kftest::Data d = kftest::simulate(m, 100.0, sm);
    kf::EngineOptions o = options_from_truth(d.truth[0], Eigen::Matrix3d::Identity());
    *o.init.yaw_rad += deg2rad(60.0);  // a wrong yaw the filter believes to 5 deg
    Collect rep;
    kf::Engine e(o, rep);
    const kf::Solution s = run(e, d, true);
    CHECK(e.recoveries() >= 1);
    CHECK(rep.said("health: at t = "));
    CHECK(rep.said("the filter disagrees with the gnss"));
    // Warned once per cause: at most the two causes, and the count at the end.
    int health = 0;
    for (const std::string& w : rep.warnings) health += w.rfind("health: at", 0) == 0;
    CHECK(health <= 2);
    // Recovered: the end within a few metres and degrees of the truth.
    CHECK(kftest::ned_error(s.nav.llh, d.truth.back().llh).head<2>().norm() < 3.0);
    const double yaw_err = math::wrap_pi(math::quat_to_euler(s.nav.q_b_n).yaw_rad -
                                         math::quat_to_euler(d.truth.back().q_b_n).yaw_rad);
    CHECK(std::abs(yaw_err) < deg2rad(2.0));
}

TEST_CASE("engine: no ZUPT on the samples the still-window finder saw move (a slow start under vibration)", "[kf][engine]") {
    // 100 Hz, level, heading north: still with a 25 Hz vibration (1 deg/s, 0.5 m/s^2 per axis) for
    // 20 s, then pulling away at up to 1.2 m/s^2 (a smoothstep over 3 s). The finder sees the
    // motion at 22.2 s (window 0-21.2 s); the aids' per-block stillness test, on the vibration,
    // took the samples after the window for still and fired a ZUPT at 21.8 s before the fix. No
    // GNSS: the filter's own speed, still 0 from the alignment, says slow.
    Collect rep;
    kf::EngineOptions o;
    o.noise.gyro_arw_radpss = core::dpsh2radpss(0.3);
    o.noise.accel_vrw_mpsss = core::mpssh2mpsss(0.05);
    o.init.llh = geo::Llh{deg2rad(47.0), deg2rad(8.0), 400.0};
    o.init.yaw_rad = 0.0;
    o.aids.zupt = true;
    kf::Engine e(o, rep);
    std::vector<double> zupt_t;
    e.on_update = [&](const kf::UpdateInfo& i) {
        if (i.kind == kf::Measurement::zupt) zupt_t.push_back(i.t_s);
    };
    const double dt = 0.01, pi = 3.141592653589793;
    const double g = geo::normal_gravity_mps2(deg2rad(47.0), 400.0);
    for (int k = 0; k < 100 * 30; ++k) {
        const double t = (k + 1) * dt;
        ins::ImuSample s;
        s.t_s = t;
        s.dt_s = dt;
        s.f_ib_b = Vector3d(0, 0, -g);
        s.w_ib_b = Vector3d::Zero();
        for (int i = 0; i < 3; ++i) {
            s.w_ib_b[i] += deg2rad(1.0) * std::sin(2 * pi * 25 * t + i);
            s.f_ib_b[i] += 0.5 * std::sin(2 * pi * 25 * t + 2 * i);
        }
        if (t > 20.0) {
            const double x = std::min((t - 20.0) / 3.0, 1.0);
            s.f_ib_b.x() += 1.2 * x * x * x * (10 - 15 * x + 6 * x * x);
        }
        e.imu(s);
    }
    e.finish();
    for (const std::string& m : rep.warnings) UNSCOPED_INFO(m);
    REQUIRE(rep.said("motion at t = "));
    const auto it = std::find_if(rep.warnings.begin(), rep.warnings.end(),
                                 [](const std::string& m) { return m.find("motion at t = ") != std::string::npos; });
    REQUIRE(it != rep.warnings.end());
    const std::string& w = *it;
    const double motion_t = std::stod(w.substr(w.find("motion at t = ") + 14));
    INFO(w);
    INFO("first zupt at " << (zupt_t.empty() ? -1.0 : zupt_t.front()) << " s");
    CHECK(motion_t > 20.0);
    for (double t : zupt_t) CHECK_FALSE((t > 20.0 && t < motion_t + 0.5 - 1e-9));
}

TEST_CASE("still window: found after a handled start, ended before a smooth motion, vibration measured", "[ins][engine]") {
    // 200 Hz: handled (rotating at 5 deg/s) for 2 s, then still with white noise and a 25 Hz
    // vibration for 12 s, then a smooth turn-on of a rotation.
    ins::StillFinder::Options fo;
    fo.max_s = 30.0;
    ins::StillFinder f(fo);
    sim::Rng rng(3);
    const double dt = 0.005, pi = 3.141592653589793;
    const Vector3d g(0, 0, -9.80665);
    ins::StillFinder::State st = ins::StillFinder::State::searching;
    int k = 0;
    for (; k < 200 * 20 && st != ins::StillFinder::State::done; ++k) {
        const double t = (k + 1) * dt;
        ins::ImuSample s;
        s.t_s = t;
        s.dt_s = dt;
        s.f_ib_b = g;
        for (int i = 0; i < 3; ++i) {
            s.w_ib_b[i] = rng.normal(deg2rad(0.05)) + deg2rad(1.0) * std::sin(2 * pi * 25 * t + i);
            s.f_ib_b[i] += rng.normal(0.01) + 0.3 * std::sin(2 * pi * 25 * t + 2 * i);
        }
        if (t < 2.0) s.w_ib_b.z() += deg2rad(5.0);
        if (t > 14.0) {
            const double x = std::min((t - 14.0) / 2.0, 1.0);
            s.w_ib_b.z() += deg2rad(20.0) * x * x * x * (10 - 15 * x + 6 * x * x);
        }
        st = f.add(s);
    }
    REQUIRE(st == ins::StillFinder::State::done);
    CHECK(f.start_s() >= 2.0);
    CHECK(f.start_s() < 2.3);
    // The turn starts smoothly: seen within 0.5 s of its start, by when it has turned 0.2 deg
    // (against a rate noise of 1.2 deg/s per sample).
    CHECK(f.end_s() <= 14.5 + 1e-9);
    CHECK(f.end_s() > 13.5);
    CHECK(f.ended_by().find("motion at t") == 0);
    // The rest noise: the vibration's rms (amplitudes 1 deg/s and 0.3 m/s^2 per axis) with the white noise.
    CHECK(f.noise().w_std_radps.x() == Approx(deg2rad(std::hypot(0.7071, 0.05))).epsilon(0.1));
    CHECK(f.noise().f_std_mps2.y() == Approx(std::hypot(0.2121, 0.01)).epsilon(0.1));
    // The levelling means: gravity, within the noise.
    CHECK((f.window().mean_f_ib_b() - g).norm() < 0.01);
}
