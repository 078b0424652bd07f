// libFuzzer target: device-profile frame decoder (capture::decode_profile) with four fixed
// profiles (binary CRC-16 little-endian, binary xor8 big-endian, binary sum8, ASCII NMEA-checked).
#include <vector>

#include "fuzz_capture.hpp"
#include "ohby/capture/profile.hpp"

namespace {

std::vector<ohby::capture::DeviceProfile> make_profiles() {
    using ohby::capture::parse_device_profile;
    std::vector<ohby::capture::DeviceProfile> p;
    // examples/devices/example-binary-imu.json, inline so the target needs no file.
    p.push_back(parse_device_profile(R"({"name": "bin-crc", "frame": "binary", "sync": "AA 55", "length": 24,
        "byte_order": "little", "checksum": {"kind": "crc16-ccitt", "from": 2, "to": 22, "at": 22},
        "time_base": "boot", "fields": [
          {"at": 2, "type": "u32", "as": "t_us", "wrap": 4294967296},
          {"at": 6, "type": "i16", "as": "wx_dps", "scale": 0.01}, {"at": 8, "type": "i16", "as": "wy_dps", "scale": 0.01},
          {"at": 10, "type": "i16", "as": "wz_dps", "scale": 0.01}, {"at": 12, "type": "i16", "as": "fx_g", "scale": 0.0005},
          {"at": 14, "type": "i16", "as": "fy_g", "scale": 0.0005}, {"at": 16, "type": "i16", "as": "fz_g", "scale": 0.0005},
          {"at": 18, "type": "i16", "as": "-"}, {"at": 20, "type": "u16", "as": "-"}], "axes": "none"})",
                                     "bin-crc"));
    p.push_back(parse_device_profile(R"({"name": "bin-xor", "frame": "binary", "sync": "7E", "length": 30,
        "byte_order": "big", "checksum": {"kind": "xor8", "from": 1, "to": 29, "at": 29}, "fields": [
          {"at": 1, "type": "f32", "as": "t_s"}, {"at": 5, "type": "f32", "as": "dt_s"},
          {"at": 9, "type": "i32", "as": "wx_radps", "scale": 1e-6}, {"at": 13, "type": "i16", "as": "wy_radps", "scale": 1e-4},
          {"at": 15, "type": "i16", "as": "wz_radps", "scale": 1e-4}, {"at": 17, "type": "u32", "as": "fx_mg"},
          {"at": 21, "type": "i16", "as": "fy_mg"}, {"at": 23, "type": "i16", "as": "fz_mg"},
          {"at": 25, "type": "u16", "as": "-"}, {"at": 27, "type": "i8", "as": "-"}, {"at": 28, "type": "u8", "as": "-"}],
        "axes": "onavi-binary"})",
                                     "bin-xor"));
    p.push_back(parse_device_profile(R"({"name": "bin-sum", "frame": "binary", "sync": "B5 62 01", "length": 60,
        "checksum": {"kind": "sum8", "from": 3, "to": 59, "at": 59}, "fields": [
          {"at": 3, "type": "f64", "as": "t_ns"}, {"at": 11, "type": "f64", "as": "dthx_rad"},
          {"at": 19, "type": "f64", "as": "dthy_rad"}, {"at": 27, "type": "f64", "as": "dthz_rad"},
          {"at": 35, "type": "f32", "as": "dvx_mps"}, {"at": 39, "type": "f32", "as": "dvy_mps"},
          {"at": 43, "type": "f32", "as": "dvz_mps"}, {"at": 47, "type": "u32", "as": "-"}], "axes": "-x,-y,-z"})",
                                     "bin-sum"));
    p.push_back(parse_device_profile(R"({"name": "ascii-inc", "frame": "ascii", "start": "$INC",
        "checksum": {"kind": "nmea"}, "fields": [
          {"column": 1, "as": "t_ms", "wrap": 65536}, {"column": 2, "as": "dt_ms"},
          {"column": 3, "as": "dthx_deg", "scale": 0.001}, {"column": 4, "as": "dthy_deg", "scale": 0.001},
          {"column": 5, "as": "dthz_deg", "scale": 0.001},
          {"column": 6, "as": "dvx_mps"}, {"column": 7, "as": "dvy_mps"}, {"column": 8, "as": "dvz_mps"}],
        "axes": "onavi-ascii"})",
                                     "ascii-inc"));
    return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace ohby;
    static const std::vector<capture::DeviceProfile> profiles = make_profiles();
    fuzz::CaptureInput in(data, size, true);
    const auto& p = profiles[(in.control >> 5) % profiles.size()];
    fuzz::CountingSink sink;
    fuzz::expect_typed_errors([&] {
        const auto st = capture::decode_profile(in.reader, sink, p);
        if (st.imu != sink.records()) fuzz::fail("profile: stats.imu differs from the records delivered");
    });
    return 0;
}
