// Inputs found by the fuzzers (tests/fuzz) that broke the mission importers, each now a typed
// error; the same inputs are in tests/fuzz/regressions/mission_*/ for the fuzz targets' replay.
#include <catch2/catch.hpp>

#include <string>

#include "ohby/core/error.hpp"
#include "ohby/mission/formats.hpp"

using namespace ohby;
using mission::Interchange;

namespace {

std::string plan_with_command(const std::string& command) {
    return R"({"fileType":"Plan","mission":{"plannedHomePosition":[47,8,0],"items":[{"type":"SimpleItem","command":)" +
           command + R"(,"frame":3,"params":[0,0,0,0,47,8,10]}]}})";
}

}  // namespace

TEST_CASE("fuzz: a .plan item without a command is a data error, not a NaN cast to int") {
    // fuzz_mission_plan: UBSan "nan is outside the range of representable values of type 'int'".
    CHECK_THROWS_MATCHES(mission::import_mission(plan_with_command("null"), Interchange::plan, "p.plan"),
                         core::DataError, Catch::Message("p.plan: mission item 1: field \"command\": missing"));
}

TEST_CASE("fuzz: an out-of-range or fractional MAVLink command is a data error") {
    CHECK_THROWS_WITH(mission::import_mission(plan_with_command("1e300"), Interchange::plan, "p.plan"),
                      Catch::Contains("field \"command\": expected an integer 0..65535, got 1e+300"));
    CHECK_THROWS_WITH(mission::import_mission(plan_with_command("16.5"), Interchange::plan, "p.plan"),
                      Catch::Contains("expected an integer 0..65535, got 16.5"));
    CHECK_THROWS_WITH(mission::import_mission(plan_with_command("-1"), Interchange::plan, "p.plan"),
                      Catch::Contains("expected an integer 0..65535, got -1"));
    CHECK_NOTHROW(mission::import_mission(plan_with_command("16"), Interchange::plan, "p.plan"));
    const std::string wpl = "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47\t8\t0\t1\n"
                            "1\t0\t3\t1e300\t0\t0\t0\t0\t47\t8\t10\t1\n";
    CHECK_THROWS_MATCHES(mission::import_mission(wpl, Interchange::wpl, "w.waypoints"), core::DataError,
                         Catch::Message("w.waypoints:3: field \"command\": expected an integer 0..65535, got 1e+300"));
}

TEST_CASE("fuzz: JSON of the wrong shape is a data error, not a nlohmann exception") {
    // fuzz_mission_plan: json::type_error escaped from j.value("fileType", "") on a number.
    CHECK_THROWS_AS(mission::import_mission(R"({"fileType": 5})", Interchange::plan, "p.plan"), core::DataError);
    CHECK_THROWS_WITH(mission::import_mission(R"({"fileType": 5})", Interchange::plan, "p.plan"),
                      Catch::StartsWith("p.plan: unexpected JSON structure: "));
    CHECK_THROWS_AS(mission::import_mission(R"({"fileType":"Plan","mission":{"plannedHomePosition":[47,8,0],"items":[5]}})",
                                            Interchange::plan, "p.plan"),
                    core::DataError);
    CHECK_THROWS_AS(mission::import_mission(R"({"type":"FeatureCollection","features":[5]})", Interchange::geojson, "g"),
                    core::DataError);
}

TEST_CASE("fuzz: a .plan exclusion circle needs a centre and a positive radius") {
    // fuzz_mission_plan: a circle without "radius" became an obstacle of radius NaN, which the
    // GeoJSON export wrote as null and could not read back.
    const auto plan = [](const std::string& circle) {
        return R"({"fileType":"Plan","geoFence":{"circles":[{"circle":)" + circle +
               R"(,"inclusion":false}]},"mission":{"plannedHomePosition":[47,8,0]}})";
    };
    CHECK_THROWS_MATCHES(mission::import_mission(plan(R"({"center":[47.3981,8.5459]})"), Interchange::plan, "p.plan"),
                         core::DataError,
                         Catch::Message("p.plan: geoFence circle 1: field \"radius\": expected a positive number, got null"));
    CHECK_THROWS_WITH(mission::import_mission(plan(R"({"center":[47.3981,8.5459],"radius":0})"), Interchange::plan, "p.plan"),
                      Catch::Contains("expected a positive number, got 0"));
    CHECK_THROWS_WITH(mission::import_mission(plan(R"({"center":[null,8.5459],"radius":5})"), Interchange::plan, "p.plan"),
                      Catch::Contains("field \"center\": expected [lat, lon] numbers"));
    const auto ok = mission::import_mission(plan(R"({"center":[47.3981,8.5459],"radius":12.5})"), Interchange::plan, "p.plan");
    REQUIRE(ok.doc.obstacles.size() == 1);
    CHECK(*ok.doc.obstacles[0].radius_m == 12.5);
}

TEST_CASE("fuzz: coordinates beyond [-90, 90] / [-360, 360] deg are data errors in every format") {
    // fuzz_mission_thesis (CI smoke, 2026-12-21): an envelope west bound of 1.87e18 deg imported
    // (its width, computed in radians, passed the 180 deg check), but the export wrote the radian
    // value back as another huge degree number, whose width did not: the round trip broke. No
    // longitude that large means anything, and converting it keeps no digit after the point.
    CHECK_THROWS_MATCHES(
        mission::import_mission("10 8.56 0 1874577777777784576\n0 5 8 10 none\n", Interchange::thesis, "t.mission"),
        core::DataError,
        Catch::Message("t.mission:1: field \"lower longitude\": longitude 1874577777777784576 deg outside [-360, 360]"));
    CHECK_THROWS_WITH(mission::import_mission("48 9 47 8\n0 47.5 361 0 none\n", Interchange::thesis, "t"),
                      Catch::Contains("t:2: field \"longitude\": longitude 361 deg outside [-360, 360]"));
    CHECK_THROWS_WITH(mission::import_mission("48 9 47 8\n0 -90.5 8 0 none\n", Interchange::thesis, "t"),
                      Catch::Contains("t:2: field \"latitude\": latitude -90.5 deg outside [-90, 90]"));
    // 180..360 is the western hemisphere and still reads.
    CHECK_NOTHROW(mission::import_mission("48 200 47 199\n0 47.5 199.5 0 none\n", Interchange::thesis, "t"));
    const std::string wpl = "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47\t8\t0\t1\n"
                            "1\t0\t3\t16\t0\t0\t0\t0\t47\t-400\t10\t1\n";
    CHECK_THROWS_WITH(mission::import_mission(wpl, Interchange::wpl, "w"),
                      Catch::Contains("w:3: field \"lon\": longitude -400 deg outside [-360, 360]"));
    CHECK_THROWS_WITH(mission::import_mission(
                          R"({"fileType":"Plan","mission":{"plannedHomePosition":[95,8,0],"items":[]}})", Interchange::plan, "p"),
                      Catch::Contains("p: field \"plannedHomePosition\": latitude 95 deg outside [-90, 90]"));
    CHECK_THROWS_WITH(mission::import_mission(
                          R"({"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":"Point","coordinates":[1e5,47]},"properties":{}}]})",
                          Interchange::geojson, "g"),
                      Catch::Contains("field \"lon\": longitude 1e+05 deg outside [-360, 360]"));
}

TEST_CASE("fuzz: a way-point or home without an altitude is a data error, not a NaN altitude") {
    // fuzz_mission_plan (2026-12-21): "params" [0,0,0,0,0,0,null] imported with altitude NaN,
    // which the WPL export wrote as "nan" and could not read again.
    const std::string item = R"({"type":"SimpleItem","command":16,"frame":3,"params":[0,0,0,0,47,8,null]})";
    CHECK_THROWS_MATCHES(
        mission::import_mission(R"({"fileType":"Plan","mission":{"plannedHomePosition":[47,8,0],"items":[)" + item + "]}}",
                                Interchange::plan, "p.plan"),
        core::DataError, Catch::Message("p.plan: mission item 1: field \"alt\": expected a number, got nan"));
    CHECK_THROWS_WITH(mission::import_mission(R"({"fileType":"Plan","mission":{"plannedHomePosition":[47,8,null],"items":[]}})",
                                              Interchange::plan, "p.plan"),
                      Catch::Contains("p.plan: field \"plannedHomePosition\": altitude: expected a number, got nan"));
    // WPL: "nan" never was a number there (number() refuses it), checked here so it stays refused.
    CHECK_THROWS_WITH(mission::import_mission("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47\t8\t0\t1\n"
                                              "1\t0\t3\t16\t0\t0\t0\t0\t47\t8\tnan\t1\n",
                                              Interchange::wpl, "w"),
                      Catch::Contains("w:3: field \"alt\""));
    // RTL has no position or altitude of its own: null stays allowed there.
    CHECK_NOTHROW(mission::import_mission(
        R"({"fileType":"Plan","mission":{"plannedHomePosition":[47,8,0],"items":[{"type":"SimpleItem","command":20,"frame":2,"params":[0,0,0,0,0,0,null]}]}})",
        Interchange::plan, "p.plan"));
}

TEST_CASE("fuzz: an envelope polygon of fewer than 3 vertices is a data error, not a +-1e9 rad box") {
    // fuzz_mission_plan (2026-12-21): an empty inclusion polygon set the envelope from the
    // bounding-box search's start values; the export wrote latitude 5.7e10 deg.
    CHECK_THROWS_MATCHES(
        mission::import_mission(R"({"fileType":"Plan","geoFence":{"polygons":[{"inclusion":true,"polygon":[]}],"version":2},)"
                                R"("mission":{"plannedHomePosition":[47,8,0],"items":[]}})",
                                Interchange::plan, "p.plan"),
        core::DataError, Catch::Message("p.plan: geoFence polygon 1: envelope polygon with 0 vertices (need 3 or more)"));
    CHECK_THROWS_WITH(
        mission::import_mission(R"({"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":"Polygon",)"
                                R"("coordinates":[[[8,47],[8.1,47]]]},"properties":{"kind":"envelope"}}]})",
                                Interchange::geojson, "g"),
        Catch::Contains("envelope polygon with 2 vertices (need 3 or more)"));
}
