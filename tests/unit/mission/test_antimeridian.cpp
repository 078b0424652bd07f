// Missions across the antimeridian: the same mission at 179.998 E (across 180 deg) and at 177.998 E
// validates, translates, surveys and round-trips through the interchange formats the same.
#include <catch2/catch.hpp>

#include <cmath>

#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/geo/longitude.hpp"
#include "ohby/geo/wgs84.hpp"
#include "ohby/mission/formats.hpp"
#include "ohby/mission/mission.hpp"

using namespace ohby;
using core::deg2rad;
using core::rad2deg;

namespace {

constexpr double lat0_deg = -16.5;

/// A position `n`, `e` metres from the home at longitude `lon0_deg`.
rec::LatLon ll_ne(double lon0_deg, double n, double e) {
    const geo::Llh p = geo::LocalNed({deg2rad(lat0_deg), deg2rad(lon0_deg), 0.0}).ned_to_llh({n, e, 0.0});
    return {p.lat_rad, p.lon_rad};
}

rec::Waypoint wp(double lon0_deg, double n, double e, double alt) {
    const auto p = ll_ne(lon0_deg, n, e);
    rec::Waypoint w;
    w.lat_rad = p.lat_rad;
    w.lon_rad = p.lon_rad;
    w.alt_m = alt;
    return w;
}

/// Bounds as the record stream holds them (degree doubles), so format round trips are exact.
double canon(double rad) { return mission::deg_to_rad(mission::rad_to_deg(rad)); }

/// Home at lon0; legs east and west across lon0 + 0.003 deg (180 deg, 320 m east of home, for
/// lon0 = 179.997); a tower on leg 1-2 and a no-fly box on leg 3-4, both straddling that
/// meridian; a way-point outside the envelope (1200 m east) when `outside`.
mission::Document doc(double lon0_deg, bool outside = false) {
    mission::Document d = mission::make_new("am", wp(lon0_deg, 0, 0, 0));
    for (auto* b : {&d.mission->lat_min_rad, &d.mission->lat_max_rad, &d.mission->lon_min_rad, &d.mission->lon_max_rad})
        **b = canon(**b);
    mission::add(d, wp(lon0_deg, 0, -300, 50));
    mission::add(d, wp(lon0_deg, -400, 600, 50));
    mission::add(d, wp(lon0_deg, 300, 600, 40));
    mission::add(d, wp(lon0_deg, 300, -300, 40));
    if (outside) mission::add(d, wp(lon0_deg, 0, 1200, 40));
    rec::Obstacle tower;
    tower.id = "tower";
    for (auto [n, e] : {std::pair{-320.0, 280.0}, {-320.0, 360.0}, {-220.0, 360.0}, {-220.0, 280.0}})
        tower.polygon.push_back(ll_ne(lon0_deg, n, e));
    d.obstacles.push_back(tower);
    rec::Nofly z;
    z.id = "range";
    const auto sw = ll_ne(lon0_deg, 250, 250), ne = ll_ne(lon0_deg, 350, 400);
    z.lat_min_rad = canon(sw.lat_rad);
    z.lat_max_rad = canon(ne.lat_rad);
    z.lon_min_rad = canon(sw.lon_rad);
    z.lon_max_rad = canon(ne.lon_rad);
    d.noflies.push_back(z);
    return d;
}

bool has(const std::string& where, const std::string& part, const mission::Validation& v) {
    for (const auto& f : v.findings)
        if (f.where == where && f.what.find(part) != std::string::npos) return true;
    return false;
}

std::string findings(const mission::Validation& v) {
    std::string s;
    for (const auto& f : v.findings) s += f.where + ": " + f.what + "\n";
    return s;
}

}  // namespace

TEST_CASE("antimeridian: the envelope across 180 deg has lon_min > lon_max and holds its mission") {
    const mission::Document d = doc(179.997);
    REQUIRE(*d.mission->lon_min_rad > *d.mission->lon_max_rad);  // crosses 180 deg
    const auto box = mission::envelope_box(*d.mission);
    REQUIRE(box);
    CHECK(rad2deg(box->lon.centre_rad()) == Approx(179.997).epsilon(1e-12));
    CHECK(box->contains(d.waypoints[2].lat_rad, d.waypoints[2].lon_rad));
    CHECK(d.waypoints[2].lon_rad < 0);  // the way-point lies west of 180 deg... in the east
    CHECK(*d.noflies[0].lon_min_rad > *d.noflies[0].lon_max_rad);
}

TEST_CASE("antimeridian: validate finds the same across 180 deg as at 178 deg") {
    for (bool outside : {false, true}) {
        const auto a = mission::validate(doc(179.997, outside));
        const auto b = mission::validate(doc(177.997, outside));
        INFO(findings(a));
        CHECK(a.distance_m == Approx(b.distance_m).epsilon(1e-9));
        CHECK(a.distance_m > 2500.0);
        CHECK(a.distance_m < 6000.0);  // not round the Earth
        REQUIRE(a.findings.size() == b.findings.size());
        for (std::size_t i = 0; i < a.findings.size(); ++i) {
            CHECK(a.findings[i].where == b.findings[i].where);
            // "outside the flight envelope at LAT, LON" names the longitude; compare the start.
            CHECK(a.findings[i].what.substr(0, 20) == b.findings[i].what.substr(0, 20));
        }
        CHECK(a.findings.size() == (outside ? 3u : 2u));  // legs 1-2 and 3-4 cross (+ outside)
        CHECK(has("leg 1-2", "tower", a));
        CHECK(has("leg 3-4", "range", a));
        CHECK(has("waypoint 5", "outside the flight envelope", a) == outside);
    }
}

TEST_CASE("antimeridian: leg lengths across 180 deg are local") {
    const mission::Document d = doc(179.997);
    const mission::Document e = doc(177.997);
    CHECK(mission::leg_length_m(d.waypoints[1], d.waypoints[2]) ==
          Approx(mission::leg_length_m(e.waypoints[1], e.waypoints[2])).epsilon(1e-9));
    CHECK(mission::leg_length_m(d.waypoints[1], d.waypoints[2]) == Approx(std::hypot(400.0, 900.0)).epsilon(1e-4));
}

TEST_CASE("antimeridian: translate moves an envelope across 180 deg and back") {
    mission::Document d = doc(177.990);
    const rec::Mission before = *d.mission;
    mission::translate(d, 0, 1500);
    mission::translate(d, 0, 212882);  // 1.994 + 0.014 deg (106.76 km/deg at 16.5 S): centre 179.998
    const auto box = mission::envelope_box(*d.mission);
    REQUIRE(box);
    CHECK(*d.mission->lon_min_rad > *d.mission->lon_max_rad);
    CHECK(std::abs(*d.mission->lon_min_rad) <= core::pi);
    CHECK(std::abs(*d.mission->lon_max_rad) <= core::pi);
    CHECK(box->lon.width_rad() ==
          Approx(mission::envelope_box(before)->lon.width_rad()).epsilon(1e-6));
    CHECK(rad2deg(box->lon.centre_rad()) == Approx(179.998).margin(1e-4));
    mission::translate(d, 0, -212882);
    mission::translate(d, 0, -1500);
    CHECK(*d.mission->lon_min_rad == Approx(*before.lon_min_rad).margin(1e-12));
    CHECK(*d.mission->lon_max_rad == Approx(*before.lon_max_rad).margin(1e-12));
}

TEST_CASE("antimeridian: a search area across 180 deg is surveyed where it is") {
    auto area = [](double lon0) {
        return std::vector<rec::LatLon>{ll_ne(lon0, 100, -200), ll_ne(lon0, 100, 200), ll_ne(lon0, 300, 200),
                                        ll_ne(lon0, 300, -200)};
    };
    const auto a = mission::lawnmower(area(180.0), 50, deg2rad(0), 30);
    const auto b = mission::lawnmower(area(178.0), 50, deg2rad(0), 30);
    REQUIRE(a.size() == b.size());
    REQUIRE(a.size() == 16u);
    for (std::size_t i = 0; i < a.size(); ++i) {
        CHECK(a[i].lat_rad == Approx(b[i].lat_rad).margin(1e-13));
        CHECK(geo::lon_diff_rad(a[i].lon_rad, b[i].lon_rad) == Approx(deg2rad(2.0)).margin(1e-13));
    }
}

TEST_CASE("antimeridian: plan and geojson keep an envelope and a box across 180 deg exactly") {
    const mission::Document d = doc(179.997);
    for (auto f : {mission::Interchange::plan, mission::Interchange::geojson}) {
        const auto im = mission::import_mission(mission::export_mission(d, f), f, "t");
        INFO(mission::interchange_name(f));
        CHECK(im.warnings.empty());
        REQUIRE(im.doc.mission);
        CHECK(*im.doc.mission->lon_min_rad == *d.mission->lon_min_rad);
        CHECK(*im.doc.mission->lon_max_rad == *d.mission->lon_max_rad);
        REQUIRE(im.doc.noflies.size() == 1u);
        CHECK(*im.doc.noflies[0].lon_min_rad == *d.noflies[0].lon_min_rad);
        CHECK(*im.doc.noflies[0].lon_max_rad == *d.noflies[0].lon_max_rad);
        CHECK(findings(mission::validate(im.doc)) == findings(mission::validate(d)));
    }
}

TEST_CASE("antimeridian: the thesis file takes an envelope across 180 deg, not one wider than 180 deg") {
    const auto im = mission::import_mission("-16.49 -179.99 -16.51 179.99\n0 -16.5 180 0 none\n",
                                            mission::Interchange::thesis, "t");
    CHECK(rad2deg(*im.doc.mission->lon_min_rad) == Approx(179.99));
    CHECK(rad2deg(*im.doc.mission->lon_max_rad) == Approx(-179.99));
    CHECK(mission::validate(im.doc).findings.empty());
    CHECK_THROWS_AS(mission::import_mission("-16.49 -10 -16.51 10\n0 -16.5 0 0 none\n", mission::Interchange::thesis, "t"),
                    core::DataError);
}

TEST_CASE("antimeridian: MAVLink items carry longitudes in [-180, 180] whatever the record holds") {
    rec::Waypoint home, w;
    home.lat_rad = w.lat_rad = deg2rad(lat0_deg);
    home.lon_rad = deg2rad(179.998);
    w.lon_rad = deg2rad(180.002);  // east of 180 written the long way (records allow up to 360)
    w.alt_m = 30;
    const auto items = mission::mission_items({home, w});
    REQUIRE(items.size() == 1);
    CHECK(items[0].lon_deg == Approx(-179.998).margin(1e-12));
    CHECK(mission::home_item(home).lon_deg == Approx(179.998).margin(1e-12));
}

TEST_CASE("antimeridian: a box wider than 180 deg or without width is a problem, one across 180 deg is not") {
    auto box = [](double lat0, double lon_w, double lat1, double lon_e) {
        return geo::LatLonBox{deg2rad(lat0), deg2rad(lat1), geo::LonInterval::from_bounds(deg2rad(lon_w), deg2rad(lon_e))};
    };
    CHECK(mission::box_problem(box(47, 8.5, 47.1, 8.6)).empty());
    CHECK(mission::box_problem(box(-16.6, 179.99, -16.4, -179.99)).empty());  // 0.02 deg across 180
    CHECK_THAT(mission::box_problem(box(47, 8.6, 47.1, 8.5)), Catch::Contains("corners swapped"));  // 359.9 deg
    CHECK_THAT(mission::box_problem(box(47, -180, 47.1, 180)), Catch::Contains("more than 180"));
    CHECK_THAT(mission::box_problem(box(47, 8.5, 47.1, 8.5)), Catch::Contains("no width"));
    CHECK_THAT(mission::box_problem(box(47.1, 8.5, 47, 8.6)), Catch::Contains("not below its north bound"));
}
