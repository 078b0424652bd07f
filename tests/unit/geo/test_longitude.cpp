// Unit tests for ohby::geo longitude arithmetic across the antimeridian (geo/longitude.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "ohby/core/units.hpp"
#include "ohby/geo/longitude.hpp"
#include "ohby/geo/wgs84.hpp"

using namespace ohby::geo;
using ohby::core::deg2rad;
using ohby::core::pi;
using ohby::core::rad2deg;

namespace {
LonInterval deg_bounds(double west_deg, double east_deg) {
    return LonInterval::from_bounds(deg2rad(west_deg), deg2rad(east_deg));
}
}  // namespace

TEST_CASE("lon_diff_rad takes the short way round", "[geo][longitude]") {
    CHECK(rad2deg(lon_diff_rad(deg2rad(-179.995), deg2rad(179.995))) == Approx(0.01).epsilon(1e-9));
    CHECK(rad2deg(lon_diff_rad(deg2rad(179.995), deg2rad(-179.995))) == Approx(-0.01).epsilon(1e-9));
    CHECK(rad2deg(lon_diff_rad(deg2rad(10.0), deg2rad(-20.0))) == Approx(30.0));
    CHECK(lon_diff_rad(deg2rad(170.0), deg2rad(-170.0)) == Approx(deg2rad(-20.0)));
    CHECK(wrap_lon_rad(deg2rad(180.007)) == Approx(deg2rad(-179.993)));
    CHECK(wrap_lon_rad(-pi) == pi);  // (-pi, pi]
}

TEST_CASE("unwrap_lon_rad: within pi of the reference, unchanged to the bit when already so", "[geo][longitude]") {
    CHECK(rad2deg(unwrap_lon_rad(deg2rad(-179.995), deg2rad(179.998))) == Approx(180.005).epsilon(1e-12));
    CHECK(rad2deg(unwrap_lon_rad(deg2rad(179.995), deg2rad(-179.998))) == Approx(-180.005).epsilon(1e-12));
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-pi, pi);
    for (int k = 0; k < 1000; ++k) {
        const double ref = u(rng), lon = u(rng);
        const double un = unwrap_lon_rad(lon, ref);
        CHECK(std::abs(un - ref) <= pi + 1e-15);
        CHECK(std::abs(std::remainder(un - lon, 2 * pi)) < 1e-14);
        if (std::abs(lon - ref) <= pi) CHECK(un == lon);
    }
}

TEST_CASE("LonInterval: an ordinary interval compares as before, to the bit", "[geo][longitude]") {
    const LonInterval i = deg_bounds(8.5, 8.6);
    CHECK(i.west_rad() == deg2rad(8.5));
    CHECK(i.east_rad() == deg2rad(8.6));
    CHECK(i.width_rad() == Approx(deg2rad(0.1)));
    CHECK(i.centre_rad() == Approx(deg2rad(8.55)));
    CHECK(i.contains(deg2rad(8.5)));
    CHECK(i.contains(deg2rad(8.6)));
    CHECK(i.contains(deg2rad(8.55)));
    CHECK_FALSE(i.contains(std::nextafter(deg2rad(8.5), 0.0)));
    CHECK_FALSE(i.contains(std::nextafter(deg2rad(8.6), 1.0)));
    CHECK_FALSE(i.contains(deg2rad(8.55 - 360.0 + 1.0)));
    CHECK(i.contains(deg2rad(8.55 + 360.0)));  // any turn
    CHECK_FALSE(i.contains(std::nan("")));
}

TEST_CASE("LonInterval across 180 deg: lon_min > lon_max, or lon_max past 180, is the same box", "[geo][longitude]") {
    // The envelope mission-edit new writes 1 km either side of 179.998 E at 16.5 S.
    const LonInterval a = deg_bounds(179.98863356055926, -179.99263356055925);
    const LonInterval b = deg_bounds(179.98863356055926, 180.00736643944075);
    const LonInterval c = deg_bounds(-180.01136643944074, -179.99263356055925);
    for (const LonInterval* i : {&a, &b, &c}) {
        CHECK(rad2deg(i->width_rad()) == Approx(0.0187328788815).epsilon(1e-9));
        CHECK(rad2deg(i->centre_rad()) == Approx(179.998).epsilon(1e-12));
        CHECK(rad2deg(i->west_wrapped_rad()) == Approx(179.98863356055926).epsilon(1e-13));
        CHECK(rad2deg(i->east_wrapped_rad()) == Approx(-179.99263356055925).epsilon(1e-13));
        for (double lon : {179.998, 179.995, -179.995, 180.0, -180.0, 179.98863356055926})
            CHECK(i->contains(deg2rad(lon)));
        for (double lon : {179.98, -179.99, 0.0, 90.0, -90.0, 179.0}) CHECK_FALSE(i->contains(deg2rad(lon)));
        CHECK(rad2deg(i->unwrap(deg2rad(-179.995)) - i->west_rad()) == Approx(180.005 - 179.98863356055926).epsilon(1e-9));
    }
    // Its east bound, as written, is contained exactly.
    CHECK(a.contains(deg2rad(-179.99263356055925)));
    CHECK(b.contains(deg2rad(180.00736643944075)));
}

TEST_CASE("LonInterval: width in [0, 2 pi], full and empty intervals", "[geo][longitude]") {
    CHECK(deg_bounds(-180.0, 180.0).width_rad() == Approx(2 * pi));
    CHECK(deg_bounds(-180.0, 180.0).contains(deg2rad(-37.0)));
    CHECK(deg_bounds(10.0, 10.0).width_rad() == 0.0);
    CHECK(deg_bounds(10.0, 10.0).contains(deg2rad(10.0)));
    CHECK_FALSE(deg_bounds(10.0, 10.0).contains(deg2rad(10.001)));
    CHECK(rad2deg(deg_bounds(170.0, -170.0).width_rad()) == Approx(20.0));
    CHECK(rad2deg(deg_bounds(-170.0, 170.0).width_rad()) == Approx(340.0));
    CHECK(rad2deg(deg_bounds(10.0, 20.0 + 720.0).width_rad()) == Approx(10.0));
}

TEST_CASE("LonExtent: the narrower of the two readings (track-plot's framing)", "[geo][longitude]") {
    LonExtent e;
    CHECK(e.empty());
    for (double lon : {179.995, -179.995, 179.998, -179.99}) e.add(deg2rad(lon));
    CHECK_FALSE(e.empty());
    const LonInterval i = e.interval();
    CHECK(rad2deg(i.width_rad()) == Approx(0.015).epsilon(1e-9));
    CHECK(rad2deg(i.west_wrapped_rad()) == Approx(179.995).epsilon(1e-12));
    CHECK(rad2deg(i.east_wrapped_rad()) == Approx(-179.99).epsilon(1e-12));
    CHECK(rad2deg(i.centre_rad()) == Approx(-179.9975).epsilon(1e-12));

    // One-signed data: the plain extent, bounds the very minimum and maximum.
    LonExtent w;
    for (double lon : {-122.1, -122.3, -122.2}) w.add(deg2rad(lon));
    CHECK(w.interval().west_rad() == deg2rad(-122.3));
    CHECK(w.interval().east_rad() == deg2rad(-122.1));
    // Across Greenwich it stays the plain extent.
    LonExtent g;
    for (double lon : {-0.1, 0.2}) g.add(deg2rad(lon));
    CHECK(g.interval().west_rad() == deg2rad(-0.1));
    CHECK(g.interval().east_rad() == deg2rad(0.2));
    // An interval across 180 deg added to an extent.
    LonExtent x;
    x.add(deg_bounds(179.9, -179.9));
    x.add(deg2rad(-179.8));
    CHECK(rad2deg(x.interval().width_rad()) == Approx(0.3));
}

TEST_CASE("LatLonBox and LocalNed: a box across 180 deg is as big as its twin at 178 deg", "[geo][longitude]") {
    const LatLonBox a{deg2rad(-16.51), deg2rad(-16.49), deg_bounds(179.99, -179.99)};
    const LatLonBox b{deg2rad(-16.51), deg2rad(-16.49), deg_bounds(177.99, 178.01)};
    CHECK(a.contains(deg2rad(-16.5), deg2rad(-179.995)));
    CHECK_FALSE(a.contains(deg2rad(-16.52), deg2rad(-179.995)));
    CHECK_FALSE(a.contains(deg2rad(-16.5), deg2rad(178.0)));
    CHECK(b.contains(deg2rad(-16.5), deg2rad(178.005)));
    // A leg from 179.995 to -179.995 in the tangent plane at the box centre: about 1.07 km east,
    // as from 177.995 to 178.005.
    const LocalNed fa({deg2rad(-16.5), a.lon.centre_rad(), 0.0});
    const LocalNed fb({deg2rad(-16.5), b.lon.centre_rad(), 0.0});
    const Eigen::Vector3d la = fa.llh_to_ned({deg2rad(-16.5), deg2rad(-179.995), 0}) -
                               fa.llh_to_ned({deg2rad(-16.5), deg2rad(179.995), 0});
    const Eigen::Vector3d lb = fb.llh_to_ned({deg2rad(-16.5), deg2rad(178.005), 0}) -
                               fb.llh_to_ned({deg2rad(-16.5), deg2rad(177.995), 0});
    CHECK(la.norm() == Approx(lb.norm()).epsilon(1e-9));
    CHECK(la.y() == Approx(1067.).epsilon(2e-3));
}
