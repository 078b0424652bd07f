// The planning environment across the antimeridian: the same envelope and shapes across 180 deg
// and 2 deg west of it give the same grid, cells and blocked cells.
#include <catch2/catch.hpp>

#include "ohby/core/units.hpp"
#include "ohby/geo/longitude.hpp"
#include "ohby/plan/env.hpp"

using namespace ohby;
using namespace ohby::plan;
using core::deg2rad;

namespace {

EnvSpec spec(double west_deg, double east_deg) {
    EnvSpec s;
    s.lat_min_rad = deg2rad(-16.51);
    s.lat_max_rad = deg2rad(-16.49);
    s.lon_min_rad = deg2rad(west_deg);
    s.lon_max_rad = deg2rad(east_deg);
    s.cell_m = 10.0;
    return s;
}

Shape tower(double lon0_deg) {
    Shape s;
    s.where = "tower";
    s.polygons.resize(1);
    for (auto [lat, dlon] : {std::pair{-16.502, -0.0005}, {-16.502, 0.0005}, {-16.501, 0.0005}, {-16.501, -0.0005}})
        s.polygons[0].push_back({deg2rad(lat), geo::wrap_lon_rad(deg2rad(lon0_deg + dlon))});
    return s;
}

}  // namespace

TEST_CASE("antimeridian: an envelope across 180 deg is a grid like its twin at 178 deg") {
    const GeoGrid a(spec(179.99, -179.99));   // lon_min > lon_max
    const GeoGrid c(spec(179.99, 180.01));    // lon_max past 180
    const GeoGrid b(spec(177.99, 178.01));
    CHECK(a.width() == b.width());
    CHECK(a.height() == b.height());
    CHECK(c.width() == b.width());
    CHECK(a.width() > 200);
    CHECK(a.width() < 220);  // 0.02 deg at 16.5 S: 2.13 km in 10 m cells
    CHECK(a.e0_m() == Approx(b.e0_m()).epsilon(1e-9));
    for (double dlon : {-0.009, -0.001, 0.0, 0.004, 0.0099}) {
        const auto ca = a.cell_of({deg2rad(-16.5), geo::wrap_lon_rad(deg2rad(180.0 + dlon))}, 0);
        const auto cb = b.cell_of({deg2rad(-16.5), deg2rad(178.0 + dlon)}, 0);
        REQUIRE(ca);
        REQUIRE(cb);
        CHECK(ca->x == cb->x);
        CHECK(ca->y == cb->y);
    }
    CHECK_FALSE(a.cell_of({deg2rad(-16.5), deg2rad(179.98)}, 0));
    CHECK_FALSE(a.cell_of({deg2rad(-16.5), deg2rad(0.0)}, 0));
    const GeoPoint back = a.centre_of(Cell{a.width() - 1, 0, 0});
    CHECK(back.lon_rad < 0);  // the east edge is west of 180 deg, in (-pi, pi]
    CHECK(geo::lon_diff_rad(back.lon_rad, b.centre_of(Cell{b.width() - 1, 0, 0}).lon_rad) ==
          Approx(deg2rad(2.0)).margin(1e-12));
}

TEST_CASE("antimeridian: a shape across 180 deg blocks the same cells as at 178 deg") {
    const Environment a = build_environment(spec(179.99, -179.99), {tower(180.0)});
    const Environment b = build_environment(spec(177.99, 178.01), {tower(178.0)});
    CHECK(a.obstacle_cells > 50u);
    CHECK(a.obstacle_cells == b.obstacle_cells);
    for (int y = 0; y < a.geo.height(); ++y)
        for (int x = 0; x < a.geo.width(); ++x) REQUIRE(a.grid.blocked({x, y, 0}) == b.grid.blocked({x, y, 0}));
}
