// Mission model: envelope, edits and renumbering, translation, validation rules, lawnmower survey.
#include <catch2/catch.hpp>

#include <cmath>

#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/geo/wgs84.hpp"
#include "ohby/mission/mission.hpp"

using namespace ohby;
using core::deg2rad;

namespace {

const geo::Llh home_llh{deg2rad(47.3977), deg2rad(8.5456), 0.0};

rec::Waypoint at_ne(double n, double e, double alt) {
    const geo::Llh p = geo::LocalNed(home_llh).ned_to_llh({n, e, 0.0});
    rec::Waypoint w;
    w.lat_rad = p.lat_rad;
    w.lon_rad = p.lon_rad;
    w.alt_m = alt;
    return w;
}

rec::LatLon ll_ne(double n, double e) {
    const auto w = at_ne(n, e, 0);
    return {w.lat_rad, w.lon_rad};
}

mission::Document base() { return mission::make_new("t", at_ne(0, 0, 0)); }

bool has_finding(const mission::Validation& v, const std::string& where, const std::string& part) {
    for (const auto& f : v.findings) {
        if (f.where == where && f.what.find(part) != std::string::npos) return true;
    }
    return false;
}

}  // namespace

TEST_CASE("new: default envelope is 2 km x 2 km centred on home") {
    const auto d = base();
    REQUIRE(d.mission);
    const geo::LocalNed f(home_llh);
    const auto& m = *d.mission;
    CHECK(f.llh_to_ned({*m.lat_max_rad, home_llh.lon_rad, 0}).x() == Approx(1000.0).margin(1e-3));
    CHECK(f.llh_to_ned({*m.lat_min_rad, home_llh.lon_rad, 0}).x() == Approx(-1000.0).margin(1e-3));
    CHECK(f.llh_to_ned({home_llh.lat_rad, *m.lon_max_rad, 0}).y() == Approx(1000.0).margin(1e-3));
    CHECK(f.llh_to_ned({home_llh.lat_rad, *m.lon_min_rad, 0}).y() == Approx(-1000.0).margin(1e-3));
    CHECK(d.waypoints.size() == 1);
    CHECK(d.waypoints[0].seq == 0);
    CHECK_THROWS_AS(mission::make_new("t", at_ne(0, 0, 0), 0.0, 10.0), core::UsageError);
}

TEST_CASE("edits renumber and keep home first") {
    auto d = base();
    mission::add(d, at_ne(100, 0, 10));   // 1
    mission::add(d, at_ne(200, 0, 20));   // 2
    mission::insert(d, 1, at_ne(50, 0, 5));  // before 1
    REQUIRE(d.waypoints.size() == 4);
    for (std::size_t i = 0; i < d.waypoints.size(); ++i) CHECK(d.waypoints[i].seq == static_cast<std::int64_t>(i));
    CHECK(d.waypoints[1].alt_m == 5);
    CHECK(d.waypoints[2].alt_m == 10);
    mission::move(d, 1, 3);
    CHECK(d.waypoints[3].alt_m == 5);
    CHECK(d.waypoints[1].alt_m == 10);
    mission::remove(d, 2);
    CHECK(d.waypoints.size() == 3);
    CHECK(d.waypoints[2].seq == 2);
    CHECK(d.waypoints[2].alt_m == 5);
    mission::WaypointChange c;
    c.alt_m = 42;
    c.task = "hover";
    c.hold_s = 3;
    mission::modify(d, 1, c);
    CHECK(d.waypoints[1].alt_m == 42);
    CHECK(*d.waypoints[1].task == "hover");
    CHECK(d.waypoints[1].lat_rad == at_ne(100, 0, 0).lat_rad);

    CHECK_THROWS_AS(mission::remove(d, 0), core::UsageError);
    CHECK_THROWS_AS(mission::remove(d, 3), core::UsageError);
    CHECK_THROWS_AS(mission::insert(d, 0, at_ne(1, 1, 1)), core::UsageError);
    CHECK_THROWS_AS(mission::insert(d, 4, at_ne(1, 1, 1)), core::UsageError);
    CHECK_THROWS_AS(mission::move(d, 0, 1), core::UsageError);
    CHECK_THROWS_AS(mission::modify(d, 9, c), core::UsageError);
    mission::insert(d, 3, at_ne(1, 1, 1));  // at == count appends
    CHECK(d.waypoints.size() == 4);
}

TEST_CASE("translate moves the envelope 500 m along the meridian and the parallel") {
    auto d = base();
    const auto m0 = *d.mission;
    mission::translate(d, 500, 0);
    const auto m1 = *d.mission;
    CHECK(*m1.lon_min_rad == *m0.lon_min_rad);
    CHECK(*m1.lon_max_rad == *m0.lon_max_rad);
    // The centre moved 500 m north on the ellipsoid: check with the geodetic tangent plane.
    const geo::Llh c0{(*m0.lat_min_rad + *m0.lat_max_rad) / 2, (*m0.lon_min_rad + *m0.lon_max_rad) / 2, 0};
    const geo::Llh c1{(*m1.lat_min_rad + *m1.lat_max_rad) / 2, (*m1.lon_min_rad + *m1.lon_max_rad) / 2, 0};
    const Eigen::Vector3d dn = geo::LocalNed(c0).llh_to_ned(c1);
    CHECK(dn.x() == Approx(500.0).margin(0.01));
    CHECK(std::abs(dn.y()) < 1e-6);
    mission::translate(d, 0, 500);
    const auto m2 = *d.mission;
    CHECK(*m2.lat_min_rad == *m1.lat_min_rad);
    const geo::Llh c2{(*m2.lat_min_rad + *m2.lat_max_rad) / 2, (*m2.lon_min_rad + *m2.lon_max_rad) / 2, 0};
    const Eigen::Vector3d de = geo::LocalNed(c1).llh_to_ned(c2);
    CHECK(de.y() == Approx(500.0).margin(0.01));
    CHECK(std::abs(de.x()) < 0.05);  // a parallel is not a tangent-plane line: 500^2 tan(lat)/2R
    mission::Document none;
    CHECK_THROWS_AS(mission::translate(none, 1, 1), core::DataError);
}

TEST_CASE("validate: a clean mission has no findings and a distance and time") {
    auto d = base();
    mission::add(d, at_ne(300, 0, 0));
    mission::add(d, at_ne(300, 400, 0));
    d.waypoints[2].hold_s = 20;
    mission::ValidateOptions o;
    o.speed_mps = 10;
    const auto v = mission::validate(d, o);
    CHECK(v.findings.empty());
    CHECK(v.distance_m == Approx(700.0).epsilon(1e-4));
    CHECK(v.time_s == Approx(90.0).epsilon(1e-4));
    o.endurance_s = 60;
    CHECK(has_finding(mission::validate(d, o), "mission", "exceeds the endurance"));
}

TEST_CASE("validate: every rule names its record") {
    auto d = mission::make_new("t", at_ne(0, 0, 0), 1000, 1000);
    d.mission->alt_max_m = 100;
    d.mission->alt_min_m = 5;
    mission::add(d, at_ne(100, 0, 30));    // 1
    mission::add(d, at_ne(100, 0, 30));    // 2 duplicate of 1
    mission::add(d, at_ne(150, 0, 150));   // 3 too high
    mission::add(d, at_ne(150, 0, 2));     // 4 too low
    mission::add(d, at_ne(700, 0, 30));    // 5 outside the envelope
    mission::add(d, at_ne(200, 200, 30));  // 6 inside "hangar"
    mission::add(d, at_ne(0, -200, 30));   // 7 inside nofly "range"
    mission::add(d, at_ne(0, 200, 30));    // 8: leg 7-8 crosses "mast"
    mission::add(d, at_ne(0, 210, 0));     // 9: land below the floor is fine
    d.waypoints.back().task = "land";
    rec::Obstacle hangar;
    hangar.id = "hangar";
    hangar.polygon = {ll_ne(180, 180), ll_ne(180, 220), ll_ne(220, 220), ll_ne(220, 180)};
    rec::Obstacle mast;
    mast.id = "mast";
    mast.lat_rad = ll_ne(0, 50).lat_rad;
    mast.lon_rad = ll_ne(0, 50).lon_rad;
    mast.radius_m = 5;
    rec::Obstacle low;  // below the legs: not crossed
    low.id = "wall";
    low.polygon = {ll_ne(120, -10), ll_ne(120, 10), ll_ne(130, 10), ll_ne(130, -10)};
    low.top_m = 1;
    rec::Obstacle far;
    far.id = "far";
    far.lat_rad = ll_ne(900, 0).lat_rad;
    far.lon_rad = ll_ne(900, 0).lon_rad;
    far.radius_m = 1;
    d.obstacles = {hangar, mast, low, far};
    rec::Nofly range;
    range.id = "range";
    range.polygon = {ll_ne(50, -250), ll_ne(50, -150), ll_ne(-50, -150), ll_ne(-50, -250)};
    rec::Nofly town;  // a threat zone does not block
    town.id = "town";
    town.threat = 3;
    town.strict = false;
    town.polygon = {ll_ne(90, -10), ll_ne(90, 10), ll_ne(110, 10), ll_ne(110, -10)};
    d.noflies = {range, town};
    const auto v = mission::validate(d);
    CHECK(has_finding(v, "waypoint 2", "same position as waypoint 1"));
    CHECK(has_finding(v, "waypoint 3", "above the highest allowed"));
    CHECK(has_finding(v, "waypoint 4", "below the lowest allowed"));
    CHECK(has_finding(v, "waypoint 5", "outside the flight envelope"));
    CHECK(has_finding(v, "waypoint 6", "inside obstacle \"hangar\""));
    CHECK(has_finding(v, "waypoint 7", "inside nofly \"range\""));
    CHECK(has_finding(v, "leg 7-8", "crosses obstacle \"mast\""));
    CHECK(has_finding(v, "obstacle \"far\"", "outside the flight envelope"));
    CHECK_FALSE(has_finding(v, "waypoint 1", "nofly \"town\""));
    for (const auto& f : v.findings) {
        CHECK(f.what.find("wall") == std::string::npos);
        CHECK(f.what.find("town") == std::string::npos);
    }
    std::string all;
    for (const auto& x : v.findings) all += x.where + ": " + x.what + "\n";
    INFO(all);
    CHECK(v.findings.size() == 8);
}

TEST_CASE("validate: no mission, no home, out-of-sequence way-points") {
    mission::Document d;
    CHECK(has_finding(mission::validate(d), "mission", "no way-points"));
    auto e = base();
    mission::add(e, at_ne(10, 0, 5));
    e.waypoints[1].seq = 7;
    CHECK(has_finding(mission::validate(e), "waypoint 7", "out of sequence"));
}

TEST_CASE("lawnmower covers a rectangle with alternating tracks") {
    // 100 m north x 60 m east, tracks along north (heading 0) 20 m apart: 3 tracks at 10, 30 and
    // 50 m east, 6 points.
    const std::vector<rec::LatLon> area = {ll_ne(0, 0), ll_ne(0, 60), ll_ne(100, 60), ll_ne(100, 0)};
    const auto w = mission::lawnmower(area, 20, 0, 25);
    REQUIRE(w.size() == 6);
    const geo::LocalNed f(home_llh);
    std::vector<Eigen::Vector3d> p;
    for (const auto& x : w) p.push_back(f.llh_to_ned({x.lat_rad, x.lon_rad, 0}));
    for (std::size_t k = 0; k < 3; ++k) {
        CHECK(p[2 * k].y() == Approx(10.0 + 20.0 * k).margin(0.01));
        CHECK(p[2 * k + 1].y() == Approx(10.0 + 20.0 * k).margin(0.01));
        const double a = p[2 * k].x(), b = p[2 * k + 1].x();
        CHECK(std::abs(a - b) == Approx(100.0).margin(0.01));
        CHECK((k % 2 == 0 ? a < b : a > b));  // alternate directions
    }
    for (const auto& x : w) CHECK(x.alt_m == 25);
    // Heading 90: tracks run east, spaced north.
    const auto v = mission::lawnmower(area, 25, deg2rad(90.0), 25);
    REQUIRE(v.size() == 8);  // 100 m / 25 m = 4 tracks, at 12.5 .. 87.5 m north
    // v (across the tracks) points to the right of the heading: south, so the first track is the
    // northernmost.
    CHECK(f.llh_to_ned({v[0].lat_rad, v[0].lon_rad, 0}).x() == Approx(87.5).margin(0.01));
    CHECK(f.llh_to_ned({v[7].lat_rad, v[7].lon_rad, 0}).x() == Approx(12.5).margin(0.01));
    CHECK_THROWS_AS(mission::lawnmower(area, 0, 0, 25), core::UsageError);
    CHECK_THROWS_AS(mission::lawnmower({area[0], area[1]}, 10, 0, 25), core::UsageError);
}

TEST_CASE("remove obstacle and nofly by id or index") {
    auto d = base();
    rec::Obstacle a, b;
    a.id = "a";
    b.id = "b";
    d.obstacles = {a, b};
    mission::remove_obstacle(d, "b");
    REQUIRE(d.obstacles.size() == 1);
    mission::remove_obstacle(d, "0");
    CHECK(d.obstacles.empty());
    CHECK_THROWS_AS(mission::remove_obstacle(d, "a"), core::UsageError);
    rec::Nofly z;
    d.noflies = {z};
    CHECK_THROWS_AS(mission::remove_nofly(d, "1"), core::UsageError);
    mission::remove_nofly(d, "0");
    CHECK(d.noflies.empty());
}

TEST_CASE("rally points: added in order, removed with renumbering, validated like way-points") {
    auto d = base();
    mission::add(d, at_ne(100, 0, 20));
    auto rally = [](double n, double e, double alt) {
        const auto w = at_ne(n, e, alt);
        rec::Rally r;
        r.lat_rad = w.lat_rad;
        r.lon_rad = w.lon_rad;
        r.alt_m = alt;
        return r;
    };
    mission::add_rally(d, rally(-50, 0, 30));    // clean
    mission::add_rally(d, rally(1500, 0, 30));   // outside the 2 km envelope
    mission::add_rally(d, rally(200, 200, 5));   // inside the hangar, below its top
    mission::add_rally(d, rally(200, 200, 50));  // above the hangar: reachable
    mission::add_rally(d, rally(0, 300, 30));    // inside the strict zone
    mission::add_rally(d, rally(0, -300, 30));   // inside a threat zone: allowed
    REQUIRE(d.rallies.size() == 6);
    for (std::size_t i = 0; i < d.rallies.size(); ++i) CHECK(d.rallies[i].seq == static_cast<std::int64_t>(i));
    rec::Obstacle hangar;
    hangar.id = "hangar";
    hangar.polygon = {ll_ne(180, 180), ll_ne(180, 220), ll_ne(220, 220), ll_ne(220, 180)};
    hangar.top_m = 12;
    rec::Nofly range;
    range.id = "range";
    range.polygon = {ll_ne(50, 250), ll_ne(50, 350), ll_ne(-50, 350), ll_ne(-50, 250)};
    rec::Nofly town = range;
    town.id = "town";
    town.strict = false;
    town.threat = 2;
    town.polygon = {ll_ne(50, -350), ll_ne(50, -250), ll_ne(-50, -250), ll_ne(-50, -350)};
    d.obstacles = {hangar};
    d.noflies = {range, town};
    const auto v = mission::validate(d);
    std::string all;
    for (const auto& x : v.findings) all += x.where + ": " + x.what + "\n";
    INFO(all);
    CHECK(has_finding(v, "rally 1", "outside the flight envelope"));
    CHECK(has_finding(v, "rally 2", "inside obstacle \"hangar\""));
    CHECK(has_finding(v, "rally 4", "inside nofly \"range\""));
    CHECK(v.findings.size() == 3);

    mission::remove_rally(d, 1);
    REQUIRE(d.rallies.size() == 5);
    CHECK(d.rallies[1].seq == 1);
    CHECK(d.rallies[1].alt_m == 5);  // the hangar one moved up
    CHECK_THROWS_AS(mission::remove_rally(d, 5), core::UsageError);
    // Translating the envelope moves neither way-points nor rally points.
    const auto before = d.rallies;
    mission::translate(d, 500, 0);
    CHECK(d.rallies[0].lat_rad == before[0].lat_rad);
    d.rallies[2].seq = 9;
    CHECK(has_finding(mission::validate(d), "rally 9", "out of sequence"));
}

TEST_CASE("altitudes above home: amsl and ellipsoid through home's own altitude, else refused") {
    rec::Waypoint home = at_ne(0, 0, 488);
    home.alt_ref = "amsl";
    CHECK(*mission::home_alt_in_m(std::nullopt, home) == 0.0);
    CHECK(*mission::home_alt_in_m(std::string("home"), home) == 0.0);
    CHECK(*mission::home_alt_in_m(std::string("amsl"), home) == 488.0);
    CHECK_FALSE(mission::home_alt_in_m(std::string("ellipsoid"), home));  // the geoid is not modelled
    CHECK(mission::above_home_m(538, std::string("amsl"), home, "w") == 50.0);
    CHECK(mission::above_home_m(488, home.alt_ref, home, "w") == 0.0);  // home itself
    CHECK(mission::above_home_m(50, std::nullopt, home, "w") == 50.0);
    CHECK_THROWS_MATCHES(mission::above_home_m(540, std::string("ellipsoid"), home, "waypoint 3"), core::DataError,
                         Catch::Message("waypoint 3: alt_ref ellipsoid cannot be related to home: home (waypoint 0) has "
                                        "alt_ref amsl (amsl and ellipsoid heights differ by the geoid, which ohby does not "
                                        "model); give home in ellipsoid (mission-edit modify 0 --alt-m ALT --alt-ref ellipsoid)"));
    rec::Waypoint rel_home = at_ne(0, 0, 0);
    CHECK_THROWS_WITH(mission::above_home_m(538, std::string("amsl"), rel_home, "w"),
                      Catch::Contains("home (waypoint 0) has alt_ref home, so no amsl altitude of its own"));
}

TEST_CASE("validate: limits, obstacle extents and distance compare altitudes above home") {
    // A QGroundControl plan's home is AMSL (plannedHomePosition); its items relative to home.
    rec::Waypoint home = at_ne(0, 0, 488);
    home.alt_ref = "amsl";
    mission::Document d = mission::make_new("t", home);
    d.mission->alt_max_m = 100;
    mission::add(d, at_ne(300, 0, 50));
    rec::Waypoint high = at_ne(300, 400, 538);  // 50 m above home, given AMSL
    high.alt_ref = "amsl";
    mission::add(d, high);
    mission::Validation v = mission::validate(d, {});
    std::string all;
    for (const auto& x : v.findings) all += x.where + ": " + x.what + "\n";
    INFO(all);
    CHECK(v.findings.empty());
    // 50 m up, 300 m north, 400 m east: not 438 m down from 488 and 488 up again.
    CHECK(v.distance_m == Approx(std::hypot(300.0, 50.0) + 400.0).epsilon(1e-6));

    // The mission's limits in its own alt_ref: 520 m AMSL is 32 m above home.
    d.mission->alt_max_m = 520;
    d.mission->alt_ref = "amsl";
    v = mission::validate(d, {});
    CHECK(has_finding(v, "waypoint 1", "altitude 50 m above the highest allowed 32 m"));
    CHECK(has_finding(v, "waypoint 2", "altitude 50 m (538 m amsl) above the highest allowed 32 m"));

    // An obstacle from 40 to 60 m above home blocks the AMSL way-point at 538 m.
    d.mission->alt_max_m.reset();
    rec::Obstacle ob;
    ob.lat_rad = d.waypoints[2].lat_rad;
    ob.lon_rad = d.waypoints[2].lon_rad;
    ob.radius_m = 10;
    ob.bottom_m = 40;
    ob.top_m = 60;
    d.obstacles.push_back(ob);
    v = mission::validate(d, {});
    CHECK(has_finding(v, "waypoint 2", "inside obstacle 0"));
    d.obstacles.clear();

    // Unrelatable: an ellipsoidal height with an AMSL home is a finding, and taken as given.
    d.waypoints[2].alt_ref = "ellipsoid";
    v = mission::validate(d, {});
    CHECK(has_finding(v, "waypoint 2", "alt_ref ellipsoid cannot be related to home"));
}

TEST_CASE("validate: an altitude that cannot be related to home is one finding, and no limit") {
    mission::Document d = mission::make_new("t", at_ne(0, 0, 0));  // home relative to itself
    d.mission->alt_min_m = 400;
    d.mission->alt_max_m = 600;
    d.mission->alt_ref = "amsl";
    mission::add(d, at_ne(100, 0, 30));
    rec::Rally r;
    const auto at = at_ne(50, 50, 0);
    r.lat_rad = at.lat_rad;
    r.lon_rad = at.lon_rad;
    r.alt_m = 520;
    r.alt_ref = "amsl";
    d.rallies.push_back(r);
    for (int k = 0; k < 2; ++k) {  // two obstacles over the rally point
        rec::Obstacle ob;
        ob.id = "o" + std::to_string(k);
        ob.lat_rad = r.lat_rad;
        ob.lon_rad = r.lon_rad;
        ob.radius_m = 5.0 + k;
        d.obstacles.push_back(ob);
    }
    const mission::Validation v = mission::validate(d, {});
    std::string all;
    int mission_n = 0, rally_n = 0;
    for (const auto& x : v.findings) {
        all += x.where + ": " + x.what + "\n";
        if (x.what.find("cannot be related to home") != std::string::npos) (x.where == "mission" ? mission_n : rally_n) += 1;
    }
    INFO(all);
    CHECK(mission_n == 1);  // not once per limit
    CHECK(rally_n == 1);    // not once per obstacle
    CHECK(all.find("waypoint 1: altitude") == std::string::npos);  // an unusable limit is no limit
}
