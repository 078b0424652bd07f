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
