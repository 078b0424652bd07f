// ULog decoder on hostile logs: the info, parameter, format and subscription lists it holds are
// bounded (counted skip, or a clear error), so memory does not grow with such a log.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>

#include <fmt/format.h>

#include "ohby/capture/ulog.hpp"
#include "ohby/core/error.hpp"
#include "ulog_bytes.hpp"

using namespace ohby;
using namespace ohby::capture;

namespace {

std::string header() { return std::string(ulog_magic, 7) + '\x01' + std::string(8, '\0'); }

/// An 'I' message: key "char[n] name", value the n bytes.
std::string info(const std::string& name, const std::string& value) {
    std::string key = fmt::format("char[{}] {}", value.size(), name);
    return ulogtest::ulog_msg('I', std::string(1, static_cast<char>(key.size())) + key + value);
}

std::string param(const std::string& name, float v) {
    std::string key = "float " + name;
    std::string val(4, '\0');
    std::memcpy(&val[0], &v, 4);
    return ulogtest::ulog_msg('P', std::string(1, static_cast<char>(key.size())) + key + val);
}

struct Warnings : Sink {
    std::vector<std::string> all;
    void warn(const std::string& m) override { all.push_back(m); }
};

UlogStats decode(const std::string& bytes, Warnings& w) {
    MemorySource src(bytes, "hostile.ulg", 65536);
    ByteReader in(src);
    return decode_ulog(in, w);
}

}  // namespace

TEST_CASE("ulog bounds: info keys beyond 1024 are counted and skipped, one warning") {
    std::string log = header();
    for (int i = 0; i < 3000; ++i) log += info(fmt::format("key{}", i), "v");
    log += info("key7", "changed");  // an existing key is still updated
    Warnings w;
    UlogStats st = decode(log, w);
    CHECK(st.info.size() == 1024);
    CHECK(st.info_dropped == 3000 - 1024);
    CHECK(st.info_value("key7") == "changed");
    CHECK(st.info_value("key2999").empty());
    REQUIRE(w.all.size() == 1);
    CHECK_THAT(w.all[0], Catch::Contains("more than 1024 info keys"));
}

TEST_CASE("ulog bounds: info bytes beyond 16 MiB are counted and skipped") {
    std::string log = header();
    const std::string big(60000, 'x');
    for (int i = 0; i < 400; ++i) log += info(fmt::format("k{}", i), big);  // 400 x 60 kB = 24 MB
    Warnings w;
    UlogStats st = decode(log, w);
    std::size_t held = 0;
    for (const auto& [k, v] : st.info) held += k.size() + v.size();
    CHECK(held <= (std::size_t{16} << 20));
    CHECK(st.info.size() + st.info_dropped == 400);
    CHECK(st.info_dropped > 100);
}

TEST_CASE("ulog bounds: parameters beyond 100000 are counted and skipped, lookups stay fast") {
    std::string log = header();
    for (int i = 0; i < 150000; ++i) log += param(fmt::format("P{}", i), static_cast<float>(i));
    log += param("P5", -1.0f);
    Warnings w;
    UlogStats st = decode(log, w);
    CHECK(st.params.size() == 100000);
    CHECK(st.params_dropped == 50000);
    CHECK(st.params[5].first == "P5");
    CHECK(st.params[5].second == -1.0);
    REQUIRE(w.all.size() == 1);
    CHECK_THAT(w.all[0], Catch::Contains("more than 100000 parameters"));
}

TEST_CASE("ulog bounds: more than 65536 formats or subscriptions is a clear error") {
    std::string log = header();
    for (int i = 0; i < 65537; ++i) log += ulogtest::ulog_msg('F', fmt::format("t{}:uint64_t timestamp;", i));
    Warnings w;
    CHECK_THROWS_WITH(decode(log, w), Catch::Contains("more than 65536 format definitions"));

    std::string subs = header() + ulogtest::ulog_msg('F', "t:uint64_t timestamp;");
    for (int i = 0; i < 65537; ++i) {
        std::string p(3, '\0');
        p[1] = static_cast<char>(i & 0xFF);
        p[2] = static_cast<char>((i >> 8) & 0xFF);
        subs += ulogtest::ulog_msg('A', p + "t");
    }
    CHECK_THROWS_WITH(decode(subs, w), Catch::Contains("more than 65536 subscriptions"));
}
