// The bar of issue 3: the error-free IMU of the 600 s dynamic UAV profile through ins::Strapdown
// drifts < 0.1 m horizontally and < 0.001 deg in attitude.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "ohby/core/units.hpp"
#include "profile_util.hpp"

using namespace ohby;

TEST_CASE("the 600 s example profile is dynamic: climb, +-30 deg banks, speed changes, hover, pirouette", "[sim]") {
    const sim::Motion m = sim::Motion::from_segments(simtest::load_profile(OHBY_SCHEMA_DIR "/../examples/profiles/uav-600s.jsonl"));
    CHECK(m.t_end_s() - m.t0_s() == Approx(600.0).margin(1e-9));
    double roll_max = 0, roll_min = 0, h_max = -1e9, h_min = 1e9, u_max = 0, yaw_rate_max = 0, hover_s = 0;
    for (double t = m.t0_s(); t <= m.t_end_s(); t += 0.05) {
        const sim::Kinematics k = m.at(t);
        roll_max = std::max(roll_max, k.euler.roll_rad);
        roll_min = std::min(roll_min, k.euler.roll_rad);
        h_max = std::max(h_max, m.height_m(t));
        h_min = std::min(h_min, m.height_m(t));
        const double u = k.v_eb_n.head<2>().norm();
        u_max = std::max(u_max, u);
        if (u == 0.0 && std::abs(k.euler_rate.z()) > 0.5) hover_s += 0.05;  // pirouetting
        yaw_rate_max = std::max(yaw_rate_max, std::abs(k.euler_rate.z()));
    }
    CHECK(core::rad2deg(roll_max) == Approx(30.0).margin(0.01));
    CHECK(core::rad2deg(roll_min) == Approx(-30.0).margin(0.01));
    CHECK(h_max - h_min > 50.0);
    CHECK(u_max == Approx(25.0));
    CHECK(hover_s > 5.0);
    CHECK(core::rad2deg(yaw_rate_max) == Approx(45.0).margin(1e-6));
}

TEST_CASE("free INS over the error-free 600 s profile: < 0.1 m horizontal, < 0.001 deg attitude", "[sim]") {
    const sim::Motion m = sim::Motion::from_segments(simtest::load_profile(OHBY_SCHEMA_DIR "/../examples/profiles/uav-600s.jsonl"));
    for (double rate_hz : {100.0, 200.0}) {
        const simtest::Drift d = simtest::free_ins(m, rate_hz);
        CAPTURE(rate_hz, d.horiz_m, d.vert_m, d.vel_mps, core::rad2deg(d.att_rad));
        CHECK(d.horiz_m < 0.1);
        CHECK(core::rad2deg(d.att_rad) < 0.001);
        CHECK(d.vert_m < 0.1);
        WARN("600 s profile at " << rate_hz << " Hz through ins::Strapdown: max horizontal " << d.horiz_m
                                 << " m, vertical " << d.vert_m << " m, velocity " << d.vel_mps << " m/s, attitude "
                                 << core::rad2deg(d.att_rad) << " deg");
    }
}

namespace {

/// A fixed-wing profile: 20 m/s cruise, a 100 m climb at 4 m/s, a 60 deg banked turn, a descent
/// while turning, a speed change.
std::vector<sim::Segment> fixed_wing_profile() {
    auto seg = [](const std::string& kind) {
        sim::Segment s;
        s.kind = kind;
        s.where = "profile:" + kind;
        return s;
    };
    std::vector<sim::Segment> v;
    sim::Segment s = seg("start");
    s.lat_rad = core::deg2rad(-37.9);
    s.lon_rad = core::deg2rad(145.1);
    s.h_m = 100;
    s.speed_mps = 20;
    v.push_back(s);
    s = seg("hold");
    s.duration_s = 10;
    v.push_back(s);
    s = seg("climb");
    s.to_h_m = 200;
    s.vd_mps = 4;
    s.transition_s = 5;
    v.push_back(s);
    s = seg("turn");
    s.roll_rad = core::deg2rad(30);
    s.turn_rad = core::deg2rad(120);
    v.push_back(s);
    s = seg("climb");
    s.vd_mps = 2;
    s.duration_s = 20;
    s.transition_s = 4;
    v.push_back(s);
    s = seg("speed");
    s.speed_mps = 30;
    s.duration_s = 10;
    v.push_back(s);
    s = seg("hold");
    s.duration_s = 20;
    v.push_back(s);
    return v;
}

}  // namespace

TEST_CASE("fixed-wing attitude: pitch is the flight-path angle, and the IMU is consistent with it", "[sim]") {
    sim::MotionOptions o;
    o.attitude = sim::Attitude::fixed_wing;
    const sim::Motion m = sim::Motion::from_segments(fixed_wing_profile(), o);
    const sim::Motion mr = sim::Motion::from_segments(fixed_wing_profile());  // multirotor
    double pitch_max = 0, err_max = 0;
    for (double t = m.t0_s(); t <= m.t_end_s(); t += 0.05) {
        const sim::Kinematics k = m.at(t);
        const double u = k.v_eb_n.head<2>().norm();
        err_max = std::max(err_max, std::abs(k.euler.pitch_rad - std::atan2(-k.v_eb_n.z(), u)));
        // Numerical derivative of the pitch against its analytic rate.
        const double h = 1e-4;
        const double dp = (m.at(t + h).euler.pitch_rad - m.at(t - h).euler.pitch_rad) / (2 * h);
        if (t > m.t0_s() + h && t < m.t_end_s() - h) CHECK(k.euler_rate.y() == Approx(dp).margin(1e-6));
        pitch_max = std::max(pitch_max, k.euler.pitch_rad);
    }
    CHECK(err_max < 1e-12);
    CHECK(core::rad2deg(pitch_max) == Approx(core::rad2deg(std::atan(4.0 / 20.0))).margin(1e-6));  // 11.3 deg
    // In the steady climb (t = 20 s) the fixed wing points up the path; the multirotor is level.
    CHECK(core::rad2deg(m.at(20.0).euler.pitch_rad) == Approx(11.309932474).margin(1e-6));
    CHECK(mr.at(20.0).euler.pitch_rad == 0.0);
    const simtest::Drift d = simtest::free_ins(m, 200.0);
    CAPTURE(d.horiz_m, d.vert_m, core::rad2deg(d.att_rad));
    CHECK(d.horiz_m < 0.01);
    CHECK(core::rad2deg(d.att_rad) < 1e-4);
}

TEST_CASE("a fixed-wing profile that slows below 1 m/s is refused, naming the segment", "[sim]") {
    auto v = fixed_wing_profile();
    sim::Segment s;
    s.kind = "hover";
    s.where = "profile:9";
    v.push_back(s);
    sim::MotionOptions o;
    o.attitude = sim::Attitude::fixed_wing;
    try {
        (void)sim::Motion::from_segments(v, o);
        FAIL("no error");
    } catch (const core::DataError& e) {
        CHECK_THAT(e.what(), Catch::Contains("profile:9") && Catch::Contains("fixed-wing") &&
                                 Catch::Contains("ends at 0 m/s"));
    }
    CHECK_NOTHROW(sim::Motion::from_segments(v));  // a multirotor may hover
}
