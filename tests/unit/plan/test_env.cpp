// Planning environment: tangent-plane mapping, conservative rasterisation, shapes into the grid, GeoJSON.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <sstream>

#include "ohby/core/error.hpp"
#include "ohby/core/units.hpp"
#include "ohby/geo/wgs84.hpp"
#include "ohby/plan/env.hpp"
#include "ohby/plan/geojson.hpp"

using namespace ohby;
using namespace ohby::plan;
using core::deg2rad;

namespace {

EnvSpec box_spec(double lat_deg, double lon_deg, double dlat_deg, double dlon_deg, double cell_m = 5.0) {
    EnvSpec s;
    s.lat_min_rad = deg2rad(lat_deg);
    s.lat_max_rad = deg2rad(lat_deg + dlat_deg);
    s.lon_min_rad = deg2rad(lon_deg);
    s.lon_max_rad = deg2rad(lon_deg + dlon_deg);
    s.cell_m = cell_m;
    return s;
}

std::size_t count(const std::vector<std::uint8_t>& m) {
    std::size_t n = 0;
    for (auto v : m) n += v;
    return n;
}

bool inside(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
    bool in = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
        const auto& a = poly[i];
        const auto& b = poly[j];
        if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y()))
            in = !in;
    }
    return in;
}

}  // namespace

TEST_CASE("tangent plane: metres along the meridian and the parallel at the centre, exact round trip") {
    const GeoGrid g(box_spec(47.0, 8.0, 0.1, 0.1));
    const double lat_c = deg2rad(47.05), lon_c = deg2rad(8.05);
    const Eigen::Vector2d c = g.to_ne_m({lat_c, lon_c});
    CHECK(c.norm() < 1e-9);
    // 1 km north: R_N dlat (Groves (2013) eq. 2.105), 1 km east: R_E cos(lat) dlon (eq. 2.106);
    // the plane departs from the arc by O(d^3 / R^2), far below a millimetre.
    const double dlat = 1000.0 / geo::meridian_radius_m(lat_c);
    const double dlon = 1000.0 / (geo::transverse_radius_m(lat_c) * std::cos(lat_c));
    const Eigen::Vector2d n = g.to_ne_m({lat_c + dlat, lon_c});
    const Eigen::Vector2d e = g.to_ne_m({lat_c, lon_c + dlon});
    CHECK(n.x() == Approx(1000.0).margin(1e-3));
    CHECK(std::fabs(n.y()) < 1e-6);
    CHECK(e.y() == Approx(1000.0).margin(1e-3));
    // The parallel curves towards the pole: north = d^2 tan(lat) / (2 R_E) off the east axis.
    CHECK(e.x() == Approx(1e6 * std::tan(lat_c) / (2.0 * geo::transverse_radius_m(lat_c))).margin(1e-4));
    for (double fn : {-0.5, -0.1, 0.3, 0.5})
        for (double fe : {-0.5, 0.2, 0.5}) {
            const GeoPoint p{lat_c + deg2rad(0.1 * fn), lon_c + deg2rad(0.1 * fe)};
            const GeoPoint q = g.from_ne_m(g.to_ne_m(p));
            CHECK(std::fabs(q.lat_rad - p.lat_rad) * 6.4e6 < 1e-8);
            CHECK(std::fabs(q.lon_rad - p.lon_rad) * 6.4e6 < 1e-8);
        }
}

TEST_CASE("grid covers the envelope; cell centres map back to their cells") {
    const GeoGrid g(box_spec(45.0, 10.0, 0.01, 0.01, 5.0));
    // 0.01 deg of latitude at 45 deg is 1111.5 m; of longitude 787.6 m (plus the bowing).
    CHECK(g.height() == 223);
    CHECK(g.width() == 158);
    CHECK(g.depth() == 1);
    for (Cell c : {Cell{0, 0, 0}, Cell{157, 222, 0}, Cell{80, 100, 0}}) {
        const GeoPoint p = g.centre_of(c);
        const auto back = g.cell_of(p, 0.0);
        REQUIRE(back);
        CHECK(*back == c);
    }
    // Envelope corners lie in the grid; points well outside do not.
    CHECK(g.cell_of({deg2rad(45.0), deg2rad(10.0)}, 0.0));
    CHECK(g.cell_of({deg2rad(45.01), deg2rad(10.01)}, 0.0));
    CHECK_FALSE(g.cell_of({deg2rad(45.02), deg2rad(10.005)}, 0.0));
}

TEST_CASE("3D layers: altitude to layer and back") {
    EnvSpec s = box_spec(45.0, 10.0, 0.001, 0.001);
    s.dims = 3;
    s.layer_m = 10.0;
    s.floor_m = 20.0;
    s.ceiling_m = 100.0;
    const GeoGrid g(s);
    CHECK(g.depth() == 8);
    const GeoPoint p{deg2rad(45.0005), deg2rad(10.0005)};
    CHECK(g.cell_of(p, 20.0)->z == 0);
    CHECK(g.cell_of(p, 35.0)->z == 1);
    CHECK(g.cell_of(p, 100.0)->z == 7);
    CHECK_FALSE(g.cell_of(p, 19.0));
    CHECK_FALSE(g.cell_of(p, 101.0));
    CHECK(g.altitude_of(1) == Approx(35.0));
}

TEST_CASE("grids above the cell limit are refused before allocating") {
    EnvSpec s = box_spec(45.0, 10.0, 1.0, 1.0, 0.01);  // ~1e14 cells: allocating would fail
    try {
        GeoGrid g(s);
        FAIL("no error");
    } catch (const core::UsageError& e) {
        CHECK_THAT(e.what(), Catch::Contains("exceeds the limit of 50000000"));
    }
    s.cell_m = 100.0;
    s.max_cells = 100;
    CHECK_THROWS_AS(GeoGrid(s), core::UsageError);
    s.max_cells = 50'000'000;
    CHECK_NOTHROW(GeoGrid(s));
}

TEST_CASE("rasterise: squares, boundaries touching, discs with clearance") {
    std::vector<std::uint8_t> m(100, 0);
    rasterise_polygon({{2.5, 2.5}, {5.5, 2.5}, {5.5, 5.5}, {2.5, 5.5}}, 0.0, 10, 10, m);
    CHECK(count(m) == 16);  // cells 2..5 in x and y
    CHECK(m[2 + 10 * 2]);
    CHECK_FALSE(m[6 + 10 * 5]);
    // Edges on cell boundaries touch the neighbours: conservative, cells 1..5.
    std::fill(m.begin(), m.end(), 0);
    rasterise_polygon({{2, 2}, {5, 2}, {5, 5}, {2, 5}}, 0.0, 10, 10, m);
    CHECK(count(m) == 25);
    // A polygon inside one cell blocks that cell.
    std::fill(m.begin(), m.end(), 0);
    rasterise_polygon({{3.2, 3.2}, {3.4, 3.2}, {3.3, 3.4}}, 0.0, 10, 10, m);
    CHECK(count(m) == 1);
    CHECK(m[3 + 10 * 3]);
    // Clearance of 0.6 cells around the 3x3 square [2.5, 5.5]: one more ring, corners excluded
    // (corner cell (1,1) is hypot(0.5, 0.5) = 0.71 away).
    std::fill(m.begin(), m.end(), 0);
    rasterise_polygon({{2.5, 2.5}, {5.5, 2.5}, {5.5, 5.5}, {2.5, 5.5}}, 0.6, 10, 10, m);
    CHECK(count(m) == 36 - 4);
    std::fill(m.begin(), m.end(), 0);
    rasterise_disc({5.5, 5.5}, 1.0, 10, 10, m);
    CHECK(count(m) == 9);
    std::fill(m.begin(), m.end(), 0);
    rasterise_disc({5.5, 5.5}, 1.5, 10, 10, m);
    CHECK(count(m) == 13);  // the four at exactly 1.5 touch
    // Clipped at the raster edge without writing outside.
    std::fill(m.begin(), m.end(), 0);
    rasterise_polygon({{-5, -5}, {3, -5}, {3, 0.5}, {-5, 0.5}}, 0.0, 10, 10, m);
    CHECK(count(m) == 4);
}

TEST_CASE("rasterise random polygons: every cell meeting the polygon, and only those") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(1.0, 19.0);
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<Eigen::Vector2d> poly;
        const int n = 3 + trial % 5;
        for (int k = 0; k < n; ++k) poly.emplace_back(U(rng), U(rng));
        std::vector<std::uint8_t> m(400, 0);
        rasterise_polygon(poly, 0.0, 20, 20, m);
        for (int y = 0; y < 20; ++y)
            for (int x = 0; x < 20; ++x) {
                // hit: a sample inside the cell is in the polygon; near: a sample within 0.025 of
                // the cell is, or a vertex lies in the cell (a spike thinner than the samples).
                bool hit = false, near = false;
                for (const auto& v : poly)
                    if (v.x() >= x && v.x() <= x + 1 && v.y() >= y && v.y() <= y + 1) near = true;
                for (int i = -1; i <= 41 && !near; ++i)
                    for (int j = -1; j <= 41 && !near; ++j) {
                        const Eigen::Vector2d p(x + i / 40.0, y + j / 40.0);
                        if (!inside(poly, p)) continue;
                        near = true;
                        if (i >= 1 && i <= 39 && j >= 1 && j <= 39) hit = true;
                    }
                for (int i = 1; i < 40 && !hit; i += 2)
                    for (int j = 1; j < 40 && !hit; j += 2) hit = inside(poly, {x + i / 40.0, y + j / 40.0});
                INFO("trial " << trial << " cell " << x << "," << y);
                if (hit) CHECK(m[x + 20 * y]);
                if (m[x + 20 * y]) CHECK(near);
            }
    }
}

TEST_CASE("build_environment: obstacles by layer, clearance, no-fly threat, band, altitude limits") {
    EnvSpec s = box_spec(45.0, 10.0, 0.001, 0.001, 5.0);  // 111 m x 79 m
    s.dims = 3;
    s.layer_m = 5.0;
    s.floor_m = 0.0;
    s.ceiling_m = 60.0;
    const GeoGrid g0(s);
    auto around = [&](Cell c, double half_m) {
        const Eigen::Vector2d ne = g0.to_ne_m(g0.centre_of(c));
        std::vector<GeoPoint> ring;
        for (auto [dn, de] : {std::pair{-1, -1}, {-1, 1}, {1, 1}, {1, -1}})
            ring.push_back(g0.from_ne_m({ne.x() + dn * half_m, ne.y() + de * half_m}));
        return ring;
    };
    Shape tower;
    tower.where = "tower";
    tower.polygons.push_back(around({5, 5, 0}, 2.0));  // inside cell (5,5)
    tower.bottom_m = 0.0;
    tower.top_m = 30.0;
    Shape zone;
    zone.kind = Shape::Kind::nofly;
    zone.where = "zone";
    zone.strict = false;
    zone.threat = 7.0;
    zone.polygons.push_back(around({12, 12, 0}, 2.0));
    Environment env = build_environment(s, {tower, zone});
    CHECK(env.grid.dims() == 3);
    CHECK(env.grid.depth() == 12);
    for (int z = 0; z < 6; ++z) CHECK(env.grid.blocked({5, 5, z}));
    CHECK_FALSE(env.grid.blocked({5, 5, 6}));  // the roof at 30 m leaves layer [30, 35] free
    CHECK_FALSE(env.grid.blocked({6, 5, 0}));
    CHECK(env.obstacle_cells == 6);
    CHECK(env.grid.threat({12, 12, 3}) == Approx(7.0));
    CHECK_FALSE(env.grid.blocked({12, 12, 3}));
    CHECK(env.threat_cells == 12);

    // Each shape's mask is cleared before the next: in the other order the zone stays a threat.
    env = build_environment(s, {zone, tower});
    CHECK_FALSE(env.grid.blocked({12, 12, 3}));
    CHECK(env.grid.threat({12, 12, 3}) == Approx(7.0));
    CHECK(env.grid.threat({5, 4, 3}) == 0.0);
    CHECK(env.obstacle_cells == 6);

    s.clearance_m = 5.0;  // one cell around, and one layer up
    env = build_environment(s, {tower});
    CHECK(env.grid.blocked({6, 5, 0}));
    CHECK(env.grid.blocked({4, 6, 2}));  // corner cell: 2.5 m diagonal gap < 5 m
    CHECK_FALSE(env.grid.blocked({7, 5, 0}));
    CHECK(env.grid.blocked({5, 5, 6}));
    CHECK_FALSE(env.grid.blocked({5, 5, 7}));

    s.clearance_m = 0.0;
    s.alt_max_m = 50.0;
    s.alt_min_m = 10.0;
    env = build_environment(s, {});
    CHECK(env.grid.blocked({0, 0, 0}));
    CHECK(env.grid.blocked({0, 0, 1}));
    CHECK_FALSE(env.grid.blocked({0, 0, 2}));
    CHECK_FALSE(env.grid.blocked({0, 0, 9}));
    CHECK(env.grid.blocked({0, 0, 10}));
    // A take-off or landing column: open below alt_min, not above alt_max; an obstacle still blocks.
    s.ground_columns = {env.geo.centre_of({3, 2, 0}), env.geo.centre_of({5, 5, 0})};
    env = build_environment(s, {tower});
    CHECK_FALSE(env.grid.blocked({3, 2, 0}));
    CHECK_FALSE(env.grid.blocked({3, 2, 1}));
    CHECK(env.grid.blocked({3, 2, 10}));
    CHECK(env.grid.blocked({4, 2, 0}));  // the next column is not open
    CHECK(env.grid.blocked({5, 5, 0}));  // the tower's column stays blocked
    s.ground_columns.clear();

    // 2D: a shape above the band does not count; a strict zone blocks.
    EnvSpec s2 = box_spec(45.0, 10.0, 0.001, 0.001, 5.0);
    Shape high = tower;
    high.bottom_m = 150.0;
    high.top_m = 200.0;
    zone.strict = true;
    env = build_environment(s2, {high, zone});
    CHECK_FALSE(env.grid.blocked({5, 5, 0}));
    CHECK(env.grid.blocked({12, 12, 0}));
    CHECK_FALSE(env.grid.has_threat());

    Shape bad = tower;
    bad.bottom_m = 40.0;
    CHECK_THROWS_AS(build_environment(s2, {bad}), core::DataError);
}

TEST_CASE("geojson: polygons, multipolygons, discs, no-fly properties") {
    std::istringstream in(R"({"type":"FeatureCollection","features":[
      {"type":"Feature","id":"hall","properties":{"top_m":25},
       "geometry":{"type":"Polygon","coordinates":[[[10,45],[10.001,45],[10.001,45.001],[10,45]]]}},
      {"type":"Feature","properties":{"name":"mast","radius_m":3,"bottom_m":0,"top_m":40},
       "geometry":{"type":"Point","coordinates":[10.0005,45.0005]}},
      {"type":"Feature","properties":{"nofly":true,"strict":false,"threat":50},
       "geometry":{"type":"MultiPolygon","coordinates":[[[[10,45],[10.1,45],[10.1,45.1]]],[[[11,46],[11.1,46],[11.1,46.1]]]]}}]})");
    const auto shapes = read_geojson(in, "t.geojson");
    REQUIRE(shapes.size() == 3);
    CHECK(shapes[0].polygons.at(0).size() == 3);  // closing vertex dropped
    CHECK(shapes[0].top_m == 25.0);
    CHECK(std::isinf(shapes[0].bottom_m));
    CHECK(shapes[0].where == "t.geojson: features[0] (\"hall\")");
    CHECK(shapes[0].polygons[0][1].lon_rad == Approx(deg2rad(10.001)));
    CHECK(shapes[1].centre);
    CHECK(shapes[1].radius_m == 3.0);
    CHECK(shapes[1].where == "t.geojson: features[1] (\"mast\")");
    CHECK(shapes[2].kind == Shape::Kind::nofly);
    CHECK_FALSE(shapes[2].strict);
    CHECK(shapes[2].threat == 50.0);
    CHECK(shapes[2].polygons.size() == 2);
}

TEST_CASE("geojson: errors name the file and the feature") {
    auto error_of = [](const std::string& text) {
        std::istringstream in(text);
        try {
            read_geojson(in, "bad.geojson");
        } catch (const core::DataError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    CHECK_THAT(error_of("{\"type\":"), Catch::StartsWith("bad.geojson: invalid JSON: parse error at line 1"));
    CHECK(error_of("[1,2]") == "bad.geojson: not a GeoJSON object (no \"type\")");
    // fuzz_geojson (tests/fuzz/regressions/geojson/number-overflow): a number beyond double was
    // nlohmann's out_of_range, not a parse_error, and escaped as an untyped exception
    CHECK_THAT(error_of(R"({"type":"Point","coordinates":[4797.3e8201,1]})"),
               Catch::StartsWith("bad.geojson: invalid JSON: number overflow parsing '4797.3e8201'"));
    const std::string point = R"({"type":"FeatureCollection","features":[{"type":"Feature","id":"ok","properties":{"radius_m":1},
        "geometry":{"type":"Point","coordinates":[1,2]}},{"type":"Feature","id":"mast","properties":{},
        "geometry":{"type":"Point","coordinates":[1,2]}}]})";
    CHECK(error_of(point) == "bad.geojson: features[1] (\"mast\"): Point needs a \"radius_m\" property");
    CHECK(error_of(R"({"type":"Feature","geometry":{"type":"LineString","coordinates":[[1,2],[3,4]]}})") ==
          "bad.geojson: feature: geometry type \"LineString\" is not supported (Polygon, MultiPolygon, Point with radius_m)");
    CHECK(error_of(R"({"type":"Polygon","coordinates":[[[1,2],[3,4],[1,2]]]})") ==
          "bad.geojson: geometry: coordinates[0]: ring with 2 distinct vertices (need 3 or more)");
    CHECK(error_of(R"({"type":"Polygon","coordinates":[[[1,95],[3,4],[5,6]]]})") ==
          "bad.geojson: geometry: coordinates[0][0]: latitude 95 outside [-90, 90]");
    CHECK(error_of(R"({"type":"Feature","properties":{"top_m":"high"},"geometry":{"type":"Polygon","coordinates":[[[1,2],[3,4],[5,6]]]}})") ==
          "bad.geojson: feature: property \"top_m\": \"high\" is not a number");
    CHECK(error_of(R"({"type":"Feature","properties":{"nofly":true,"strict":false},"geometry":{"type":"Polygon","coordinates":[[[1,2],[3,4],[5,6]]]}})") ==
          "bad.geojson: feature: a no-fly zone with strict false needs a \"threat\"");
    CHECK_THROWS_AS(load_geojson("/nonexistent/x.geojson"), core::NoInputError);
}
