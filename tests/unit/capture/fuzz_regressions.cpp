// Inputs found by the fuzzers (tests/fuzz) that broke the capture decoders; the same inputs are
// in tests/fuzz/regressions/<target>/ (behind the targets' control byte) for the fuzz replay.
#include <catch2/catch.hpp>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "ohby/capture/bytes.hpp"
#include "ohby/capture/dataflash.hpp"
#include "ohby/capture/rtklib.hpp"
#include "ohby/capture/ulog.hpp"
#include "ohby/core/error.hpp"
#include "ulog_bytes.hpp"

using namespace ohby;
using namespace ohby::capture;
using ulogtest::le;
using ulogtest::ulog_msg;

namespace {

struct Keep : Sink {
    std::vector<rec::Imu> imus;
    std::vector<rec::Gps> gpss;
    std::vector<rec::Nav> navs;
    void imu(const rec::Imu& r) override { imus.push_back(r); }
    void gps(const rec::Gps& r) override { gpss.push_back(r); }
    void nav(const rec::Nav& r) override { navs.push_back(r); }
};

/// A committed regression input without its first (control) byte.
std::string regression(const std::string& target, const std::string& name) {
    std::ifstream f(std::string(OHBY_TEST_DATA) + "/../fuzz/regressions/" + target + "/" + name, std::ios::binary);
    REQUIRE(f.good());
    std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    REQUIRE(!s.empty());
    return s.substr(1);
}

}  // namespace

TEST_CASE("fuzz: a ULog timestamp_sample of 2^64 - 1 us is read exactly, not through a double") {
    // fuzz_ulog: UBSan "1.84467e+19 is outside the range of representable values of type
    // 'unsigned long'": the uint64 timestamp_sample went through a double and was cast back
    // (on x86-64 to 0, so the fix was dropped as having no time).
    std::string log = std::string(ulog_magic, 7) + '\x01' + le(1000, 8);
    log += ulog_msg('F', "vehicle_gps_position:uint64_t timestamp;uint64_t timestamp_sample;int32_t lat;"
                         "int32_t lon;int32_t alt;uint8_t fix_type;");
    log += ulog_msg('A', std::string("\0", 1) + le(7, 2) + "vehicle_gps_position");
    const std::uint64_t max = ~std::uint64_t{0};
    // timestamp_sample is used when it is not after timestamp: both near 2^64 here.
    const std::uint64_t sample = max - (std::uint64_t{1} << 20);
    log += ulog_msg('D', le(7, 2) + le(max, 8) + le(sample, 8) + le(473977000, 4) + le(85456000, 4) + le(488000, 4) + '\x03');
    MemorySource src(log, "ts.ulg");
    ByteReader in(src);
    Keep sink;
    const UlogStats st = decode_ulog(in, sink);
    CHECK(st.no_time == 0);
    REQUIRE(sink.gpss.size() == 1);
    CHECK(sink.gpss[0].t_s == static_cast<double>(sample) * 1e-6);
    // The fuzzer's input (a nav trigger topic with such a timestamp_sample) decodes cleanly.
    MemorySource src2(regression("ulog", "timestamp-sample-2p64"), "fuzz.ulg");
    ByteReader in2(src2);
    UlogOptions o;
    o.keep_going = true;
    o.nav_topics = {"vehicle_attitude", "vehicle_global_position", "vehicle_attitude_groundtruth",
                    "vehicle_global_position_groundtruth"};
    CHECK(decode_ulog(in2, sink, o).imu == 1);
}

TEST_CASE("fuzz: a DataFlash IMU whose instance column is a NaN float belongs to no instance") {
    // fuzz_dataflash (input made by hand from reading the decoder, then confirmed by the target
    // under UBSan: "nan is outside the range of representable values of type 'int'"): an FMT that
    // types the IMU's "I" column as float. The cast is only visible to the sanitizer (x86-64 gives
    // INT_MIN); this pins the behaviour: NaN matches no instance, 1.0 is instance 1.
    std::string log = regression("dataflash", "nan-instance");
    MemorySource src(log, "nan.bin");
    ByteReader in(src);
    Keep sink;
    DataflashStats st = decode_dataflash(in, sink);
    CHECK(st.messages == 4);
    CHECK(st.imu == 0);
    CHECK(st.imu_first == 0);
    const std::string nan_le("\x00\x00\xc0\x7f", 4), one_le("\x00\x00\x80\x3f", 4);
    for (std::size_t at = log.find(nan_le); at != std::string::npos; at = log.find(nan_le, at)) log.replace(at, 4, one_le);
    MemorySource src1(log, "one.bin");
    ByteReader in1(src1);
    DataflashOptions o;
    o.imu_instance = 1;
    st = decode_dataflash(in1, sink, o);
    CHECK(st.imu_first == 1);
    CHECK(st.imu == 1);
}

TEST_CASE("fuzz: an RTKLIB quality flag or satellite count beyond int is a damaged line, not a cast") {
    // fuzz_rtklib: UBSan "1.88889e+72 is outside the range of representable values of type 'int'"
    // (Q was cast to int unchecked; ns likewise to int64).
    const std::string head =
        "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)\n";
    const std::string good = "2025/08/28 17:30:39.749   40.096691600 -105.147166500  1601.4350   1  25   0.0099   0.0099   0.0100\n";
    for (const std::string bad : {"2025/08/28 17:30:39.999   40.096691600 -105.147166500  1601.4350   1.8e72  25   0.0099   0.0099   0.0100\n",
                                  "2025/08/28 17:30:39.999   40.096691600 -105.147166500  1601.4350   1  1e300   0.0099   0.0099   0.0100\n",
                                  "2025/08/28 17:30:39.999   40.096691600 -105.147166500  1601.4350   2.5  25   0.0099   0.0099   0.0100\n"}) {
        const std::string text = head + good + bad;
        {
            MemorySource src(text, "q.pos");
            ByteReader in(src);
            Keep k;
            CHECK_THROWS_AS(decode_rtklib(in, k, false), core::DataError);
        }
        MemorySource src(text, "q.pos");
        ByteReader in(src);
        Keep k;
        const RtklibStats st = decode_rtklib(in, k, true);
        CHECK(st.skipped == 1);
        REQUIRE(k.gpss.size() == 1);
        CHECK(k.gpss[0].sats == 25);
    }
    // The input the fuzzer found (strict: a typed error).
    const std::string found = regression("rtklib", "q-huge");
    MemorySource src(found, "found");
    ByteReader in(src);
    Keep k;
    CHECK_THROWS_AS(decode_rtklib(in, k, false), core::DataError);
}
