// ULog topic dump (UlogOptions::dump_topics): every field of four topics of a real log against
// an independent reader's samples, and the GPS ellipsoidal-height rules.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ohby/capture/ulog.hpp"
#include "ohby/core/error.hpp"
#include "ulog_bytes.hpp"

using namespace ohby;
using namespace ohby::capture;
using ulogtest::le;
using ulogtest::ulog_msg;

namespace {

const std::string data_dir = std::string(OHBY_TEST_DATA) + "/capture/";

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

struct Dumps : Sink {
    std::vector<std::pair<double, rec::Other>> records;
    std::vector<rec::Gps> gpss;
    std::vector<std::string> warnings;
    void other(double t_s, const rec::Other& r) override { records.emplace_back(t_s, r); }
    void gps(const rec::Gps& g) override { gpss.push_back(g); }
    void warn(const std::string& m) override { warnings.push_back(m); }
};

UlogStats decode(const std::string& bytes, Dumps& d, const UlogOptions& o) {
    MemorySource src(bytes, "log_small", 4096);
    ByteReader in(src);
    return decode_ulog(in, d, o);
}

const std::string* field(const rec::Other& r, const std::string& name) {
    for (const auto& [k, v] : r.fields)
        if (k == name) return &v;
    return nullptr;
}

}  // namespace

// The reference samples were written by tests/data/capture/ulog_topic_reference.py, a reader
// separate from this decoder (struct.unpack over the format definitions, pyulog's naming).
TEST_CASE("ulog --topic dump: every field of four topics matches the reference reader", "[ulog][topic]") {
    const std::string bytes = slurp(data_dir + "pyulog_sample_log_small.ulg");
    REQUIRE(bytes.size() == 921631);
    const std::vector<std::string> topics = {"vehicle_attitude", "vehicle_gps_position", "position_setpoint_triplet",
                                             "telemetry_status"};
    UlogOptions o;
    o.imu = o.gps = false;
    o.dump_topics = topics;
    Dumps d;
    UlogStats st = decode(bytes, d, o);
    CHECK(st.dumped == d.records.size());
    std::map<std::string, std::vector<const std::pair<double, rec::Other>*>> by_topic;
    for (const auto& r : d.records) {
        CHECK(r.second.type == "ulog");
        const std::string* t = field(r.second, "topic");
        REQUIRE(t != nullptr);
        by_topic[nlohmann::json::parse(*t).get<std::string>()].push_back(&r);
    }
    std::size_t values = 0;
    for (const std::string& topic : topics) {
        INFO(topic);
        // Every sample of every instance is dumped (none has timestamp 0 in these topics).
        std::size_t samples = 0;
        for (const UlogTopic& u : st.topics)
            if (u.name == topic) samples += u.samples;
        CHECK(samples > 0);
        CHECK(by_topic[topic].size() == samples);
        std::ifstream ref(data_dir + "ulog_small_" + topic + ".jsonl");
        REQUIRE(ref.good());
        std::size_t n = 0;
        for (std::string line; std::getline(ref, line); ++n) {
            REQUIRE(n < by_topic[topic].size());
            const auto& [t_s, rec] = *by_topic[topic][n];
            nlohmann::json want = nlohmann::json::parse(line);
            CHECK(t_s == Approx(want["timestamp"].get<double>() * 1e-6).epsilon(1e-15));
            CHECK(*field(rec, "multi_id") == std::to_string(want["multi_id"].get<int>()));
            // Same fields, apart from type/topic/multi_id/t_s and the renamed "type" field.
            std::size_t own = 0;
            for (const auto& [k, raw] : rec.fields) {
                if (k == "t_s" || k == "topic" || k == "multi_id") continue;
                ++own;
                const std::string name = k == "_type" ? "type" : k;
                INFO(name << " = " << raw);
                REQUIRE(want.contains(name));
                const nlohmann::json& w = want[name];
                if (w.is_string()) {
                    CHECK(nlohmann::json::parse(raw).get<std::string>() == w.get<std::string>());
                } else if (w.is_number_float()) {
                    const double got = std::stod(raw);
                    // A float32 field: the reference holds it widened to double, the dump as the
                    // shortest decimal of the float: equal as floats. A double field: equal.
                    if (static_cast<double>(static_cast<float>(w.get<double>())) == w.get<double>())
                        CHECK(static_cast<float>(got) == static_cast<float>(w.get<double>()));
                    else
                        CHECK(got == w.get<double>());
                } else {
                    // Integers exactly, as written (uint64 timestamps beyond 2^53 too).
                    CHECK(raw == w.dump());
                }
                ++values;
            }
            CHECK(own == want.size() - 2);  // the reference adds topic and multi_id
        }
        CHECK(n > 0);
    }
    CHECK(values > 1000);
}

TEST_CASE("ulog --topic dump: names, strings and nothing for a missing topic", "[ulog][topic]") {
    const std::string bytes = slurp(data_dir + "pyulog_sample_log_small.ulg");
    UlogOptions o;
    o.imu = o.gps = false;
    o.dump_topics = {"position_setpoint_triplet", "no_such_topic"};
    Dumps d;
    decode(bytes, d, o);
    REQUIRE(d.records.size() == 1);
    const rec::Other& r = d.records[0].second;
    // Nested types dotted, in format order; NaN (lat of an unset setpoint) left out.
    CHECK(field(r, "current.valid") != nullptr);
    CHECK(field(r, "next.type") != nullptr);
    CHECK(field(r, "current.lat") == nullptr);
    CHECK(*field(r, "timestamp") == "1425101");
    CHECK(r.fields[0].first == "t_s");
    CHECK(r.fields[1].first == "topic");
    CHECK(r.fields[2].first == "multi_id");
    CHECK(r.fields[3].first == "timestamp");
}

TEST_CASE("ulog gps: ellipsoidal height, MSL with a warning, or MSL plus a given geoid height", "[ulog][gps]") {
    const std::string bytes = slurp(data_dir + "pyulog_sample_log_small.ulg");
    UlogOptions o;
    o.imu = false;
    o.dump_topics = {"vehicle_gps_position"};
    Dumps d;
    UlogStats st = decode(bytes, d, o);
    REQUIRE(d.gpss.size() == 32);
    REQUIRE(d.records.size() == 32);
    CHECK(st.gps_h_msl == 0);
    // v1.11 int32 layout: h_m is alt_ellipsoid [mm], alt_msl_m is alt [mm], from the same sample.
    for (std::size_t i = 0; i < d.gpss.size(); ++i) {
        const rec::Other& r = d.records[i].second;
        CHECK(d.gpss[i].h_m == Approx(std::stod(*field(r, "alt_ellipsoid")) * 1e-3).margin(1e-9));
        CHECK(*d.gpss[i].alt_msl_m == Approx(std::stod(*field(r, "alt")) * 1e-3).margin(1e-9));
        // Geoid height at Trondheim (63.4 N, 10.4 E) is about 40 m (EGM96).
        CHECK(d.gpss[i].h_m - *d.gpss[i].alt_msl_m == Approx(40.0).margin(2.0));
    }
}

TEST_CASE("ulog gps: a log whose alt_ellipsoid is zero uses MSL, or MSL + --geoid-undulation-m", "[ulog][gps]") {
    // The same log with every alt_ellipsoid set to 0 (as some drivers leave it).
    std::string bytes = slurp(data_dir + "pyulog_sample_log_small.ulg");
    UlogOptions probe;
    probe.imu = false;
    Dumps plain;
    decode(bytes, plain, probe);
    REQUIRE(plain.gpss.size() == 32);
    // Find each sample's alt_ellipsoid by its value next to the MSL alt in the bytes: the int32
    // layout has alt then alt_ellipsoid adjacent (PX4 vehicle_gps_position v1.11).
    std::size_t patched = 0;
    for (const rec::Gps& g : plain.gpss) {
        const std::int32_t alt_mm = static_cast<std::int32_t>(std::lround(*g.alt_msl_m * 1e3));
        const std::int32_t ell_mm = static_cast<std::int32_t>(std::lround(g.h_m * 1e3));
        char pat[8];
        std::memcpy(pat, &alt_mm, 4);
        std::memcpy(pat + 4, &ell_mm, 4);
        std::size_t at = bytes.find(std::string(pat, 8));
        if (at == std::string::npos) continue;
        std::memset(&bytes[at + 4], 0, 4);
        ++patched;
    }
    REQUIRE(patched == 32);
    Dumps msl;
    UlogStats st = decode(bytes, msl, probe);
    REQUIRE(msl.gpss.size() == 32);
    CHECK(st.gps_h_msl == 32);
    CHECK(msl.gpss[0].h_m == *msl.gpss[0].alt_msl_m);
    CHECK(std::count_if(msl.warnings.begin(), msl.warnings.end(),
                        [](const std::string& w) { return w.find("ellipsoidal height") != std::string::npos; }) == 1);
    UlogOptions with_n = probe;
    with_n.geoid_undulation_m = 39.95;
    Dumps corrected;
    st = decode(bytes, corrected, with_n);
    CHECK(st.gps_h_msl == 0);
    CHECK(corrected.gpss[5].h_m == Approx(*corrected.gpss[5].alt_msl_m + 39.95).margin(1e-9));
    CHECK(corrected.gpss[5].h_m == Approx(plain.gpss[5].h_m).margin(0.1));
}

TEST_CASE("ulog gps: timestamp_sample is the time only when set and not after timestamp", "[ulog][gps]") {
    std::string log = std::string(ulog_magic, 7) + '\x01' + le(0, 8);
    log += ulog_msg('F', "vehicle_gps_position:uint64_t timestamp;uint64_t timestamp_sample;int32_t lat;int32_t lon;"
                         "int32_t alt;int32_t alt_ellipsoid;uint8_t fix_type;");
    log += ulog_msg('A', std::string("\0", 1) + le(3, 2) + "vehicle_gps_position");
    auto sample = [&](std::uint64_t ts, std::uint64_t ts_sample) {
        return ulog_msg('D', le(3, 2) + le(ts, 8) + le(ts_sample, 8) + le(473977000, 4) + le(85456000, 4) + le(488000, 4) +
                                 le(536000, 4) + '\x03');
    };
    // Sampled 1 ms before publication; unset; after publication (a UTC time, as the v1.15 SITL log).
    log += sample(5000000, 4999000) + sample(5200000, 0) + sample(5400000, 1710773358000000);
    MemorySource src(log, "ts.ulg");
    ByteReader in(src);
    Dumps d;
    UlogOptions o;
    o.imu = false;
    decode_ulog(in, d, o);
    REQUIRE(d.gpss.size() == 3);
    CHECK(d.gpss[0].t_s == Approx(4.999).epsilon(1e-15));
    CHECK(d.gpss[1].t_s == Approx(5.2).epsilon(1e-15));
    CHECK(d.gpss[2].t_s == Approx(5.4).epsilon(1e-15));
    CHECK(d.gpss[0].h_m == 536.0);
    CHECK(*d.gpss[0].alt_msl_m == 488.0);
}
