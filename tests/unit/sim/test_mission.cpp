// Flying a way-point mission: stops land on their way-points, fly-by turns cut corners by little.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "ohby/core/units.hpp"
#include "ohby/sim/mission.hpp"
#include "ohby/sim/truth.hpp"

using namespace ohby;

TEST_CASE("mission: take-off, fly-by turns, a hover stop, climbs, stop at the end", "[sim]") {
    const geo::Llh home{core::deg2rad(47.0), core::deg2rad(8.0), 400.0};
    const geo::LocalNed ned(home);
    auto at = [&](double n, double e, double h, double hold = 0.0) {
        sim::MissionPoint p;
        p.llh = ned.ned_to_llh(Eigen::Vector3d(n, e, 0.0));
        p.llh.h_m = h;
        p.hold_s = hold;
        p.where = "test";
        return p;
    };
    const std::vector<sim::MissionPoint> pts{at(0, 0, 400), at(0, 0, 430), at(300, 0, 430), at(300, 400, 450, 5.0),
                                             at(0, 400, 440), at(0, 0, 430)};
    sim::MissionOptions o;
    o.speed_mps = 12.0;
    const sim::Motion m = sim::mission_motion(pts, o);
    sim::TruthGenerator gen(m, 100.0);
    std::vector<double> closest(pts.size(), 1e9);
    double max_roll = 0;
    sim::ImuIncrement inc;
    while (!gen.done()) {
        gen.step(inc);
        const sim::TruthState& s = gen.state();
        for (std::size_t k = 0; k < pts.size(); ++k) {
            Eigen::Vector3d d = ned.llh_to_ned(s.llh) - ned.llh_to_ned(pts[k].llh);
            closest[k] = std::min(closest[k], d.norm());
        }
        max_roll = std::max(max_roll, std::abs(s.euler.roll_rad));
    }
    CAPTURE(closest[1], closest[2], closest[3], closest[4], closest[5]);
    CHECK(closest[1] < 0.01);  // vertical take-off
    CHECK(closest[3] < 0.05);  // hover stop
    CHECK(closest[5] < 0.05);  // final stop
    // Fly-by 90 deg turns at 12 m/s and 20 deg bank (R = 40 m) pass within R (sqrt(2) - 1) + ramps.
    CHECK(closest[2] < 25.0);
    CHECK(closest[4] < 25.0);
    CHECK(core::rad2deg(max_roll) == Approx(20.0).margin(0.01));
    CHECK(gen.state().v_eb_n.norm() < 1e-12);
}

TEST_CASE("mission: a loiter way-point is circled, centred on it, for its turns or its time", "[sim]") {
    const geo::Llh home{core::deg2rad(-37.9), core::deg2rad(145.1), 100.0};
    const geo::LocalNed ned(home);
    auto at = [&](double n, double e) {
        sim::MissionPoint p;
        p.llh = ned.ned_to_llh(Eigen::Vector3d(n, e, 0.0));
        p.llh.h_m = 130.0;
        p.where = "test";
        return p;
    };
    for (bool by_time : {false, true}) {
        std::vector<sim::MissionPoint> pts{at(0, 0), at(400, 0), at(400, 300)};
        pts[0].llh.h_m = 130.0;
        pts[1].loiter_radius_m = 40.0;
        if (by_time) {
            pts[1].loiter_s = 60.0;
        } else {
            pts[1].loiter_turns = 2.0;
        }
        sim::MissionOptions o;
        o.speed_mps = 12.0;  // 20 deg bank on a 40 m circle allows sqrt(40 g tan 20) = 11.9 m/s
        const sim::Motion m = sim::mission_motion(pts, o);
        sim::TruthGenerator gen(m, 50.0);
        sim::ImuIncrement inc;
        const Eigen::Vector3d c = ned.llh_to_ned(pts[1].llh);
        double on_circle_s = 0, r_min = 1e9, r_max = 0, turned = 0, last_yaw = gen.state().euler.yaw_rad;
        double closest_end = 1e9;
        while (!gen.done()) {
            gen.step(inc);
            const sim::TruthState& s = gen.state();
            const Eigen::Vector3d d = ned.llh_to_ned(s.llh) - c;
            const double dyaw = std::remainder(s.euler.yaw_rad - last_yaw, 2 * core::pi);
            const double rate = std::abs(dyaw) / 0.02;
            last_yaw = s.euler.yaw_rad;
            // Steady turning at the loiter rate (u / r = 0.297 rad/s at 11.9 m/s): on the circle.
            if (rate > 0.29 && s.v_eb_n.head<2>().norm() > 11.8) {
                on_circle_s += 0.02;
                r_min = std::min(r_min, d.head<2>().norm());
                r_max = std::max(r_max, d.head<2>().norm());
                turned += dyaw;
            }
            closest_end = std::min(closest_end, (ned.llh_to_ned(s.llh) - ned.llh_to_ned(pts[2].llh)).norm());
        }
        CAPTURE(by_time, on_circle_s, r_min, r_max, turned);
        CHECK(r_min > 39.0);
        CHECK(r_max < 41.0);
        if (by_time) {
            CHECK(on_circle_s == Approx(60.0 - 2.0).margin(1.5));  // the ramp-in and -out take a transition
        } else {
            CHECK(turned / (2 * core::pi) == Approx(2.0).margin(0.1));  // clockwise, less the ramps
        }
        CHECK(closest_end < 0.05);  // and on to the last way-point
    }
}

namespace {

/// The landing tests' home, and a way-point `n`, `e` metres from it at height `h` [m].
const geo::Llh landing_home{core::deg2rad(47.0), core::deg2rad(8.0), 400.0};
sim::MissionPoint point_at(const geo::LocalNed& ned, double n, double e, double h) {
    sim::MissionPoint p;
    p.llh = ned.ned_to_llh(Eigen::Vector3d(n, e, 0.0));
    p.llh.h_m = h;
    p.where = "test";
    return p;
}

}  // namespace

TEST_CASE("mission: a landing is flown at height to above its way-point, then straight down", "[sim]") {
    const geo::LocalNed ned(landing_home);
    auto at = [&](double n, double e, double h) { return point_at(ned, n, e, h); };
    // Take off to 30 m, fly 300 m north, land 200 m east of there on the ground (400 m), rest 5 s.
    std::vector<sim::MissionPoint> pts{at(0, 0, 400), at(0, 0, 430), at(300, 0, 430), at(300, 200, 400)};
    pts[3].land = true;
    pts[3].hold_s = 5.0;
    sim::MissionOptions o;
    o.speed_mps = 10.0;
    const sim::Motion m = sim::mission_motion(pts, o);
    sim::TruthGenerator gen(m, 50.0);
    sim::ImuIncrement inc;
    const Eigen::Vector3d target = ned.llh_to_ned(pts[3].llh);
    double lowest_away_m = 1e9, max_horiz_descending_mps = 0.0, rest_s = 0.0;
    while (!gen.done()) {
        gen.step(inc);
        const sim::TruthState& s = gen.state();
        const Eigen::Vector3d d = ned.llh_to_ned(s.llh) - target;
        // Anywhere more than 1 m from above the landing spot the vehicle is still at 430 m.
        if (d.head<2>().norm() > 1.0 && ned.llh_to_ned(s.llh).head<2>().norm() > 1.0) {
            lowest_away_m = std::min(lowest_away_m, s.llh.h_m);
        }
        if (s.v_eb_n.z() > 0.05) max_horiz_descending_mps = std::max(max_horiz_descending_mps, s.v_eb_n.head<2>().norm());
        if (std::abs(s.llh.h_m - 400.0) < 1e-6 && s.v_eb_n.norm() < 1e-9 && d.head<2>().norm() < 0.05) rest_s += 0.02;
    }
    CAPTURE(lowest_away_m, max_horiz_descending_mps, rest_s);
    CHECK(lowest_away_m == Approx(430.0).margin(1e-3));  // no descent en route
    CHECK(max_horiz_descending_mps < 1e-6);              // the descent is vertical
    CHECK(gen.state().llh.h_m == Approx(400.0).margin(1e-6));
    CHECK((ned.llh_to_ned(gen.state().llh) - target).head<2>().norm() < 0.05);
    CHECK(rest_s == Approx(5.0).margin(0.1));  // on the ground for hold_s at the end
}

TEST_CASE("mission: a landing after a loiter at the same spot lands on the spot, not on the circle", "[sim]") {
    const geo::LocalNed ned(landing_home);
    auto at = [&](double n, double e, double h) { return point_at(ned, n, e, h); };
    std::vector<sim::MissionPoint> pts{at(0, 0, 400), at(0, 0, 430), at(200, 0, 430), at(200, 0, 400)};
    pts[2].loiter_radius_m = 25.0;
    pts[2].loiter_turns = 1.0;
    pts[3].land = true;
    sim::MissionOptions o;
    o.speed_mps = 8.0;
    const sim::Motion m = sim::mission_motion(pts, o);
    sim::TruthGenerator gen(m, 50.0);
    sim::ImuIncrement inc;
    while (!gen.done()) gen.step(inc);
    const Eigen::Vector3d end = ned.llh_to_ned(gen.state().llh) - ned.llh_to_ned(pts[3].llh);
    CAPTURE(end.transpose());
    CHECK(end.head<2>().norm() < 0.05);  // was 29.8 m: the descent started on the circle
    CHECK(gen.state().llh.h_m == Approx(400.0).margin(1e-6));
}
