// libFuzzer target: column-mapped IMU CSV decoder (capture::decode_csv_imu), two column maps.
#include "fuzz_capture.hpp"
#include "ohby/capture/csv_imu.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace ohby;
    // One map with times only (dt from successive rows), one with a dt column and increments.
    static const capture::CsvColumns by_time =
        capture::parse_csv_columns("t_s,fx_g,fy_g,fz_g,wx_dps,wy_dps,wz_dps");
    static const capture::CsvColumns with_dt =
        capture::parse_csv_columns("t_gps1970_s,dt_s,dthx_rad,dthy_rad,dthz_rad,dvx_mps,dvy_mps,dvz_mps");
    fuzz::CaptureInput in(data, size, true);
    fuzz::CountingSink sink;
    fuzz::expect_typed_errors([&] {
        const auto st = capture::decode_csv_imu(in.reader, sink, in.flag(1) ? with_dt : by_time, in.flag(0));
        if (st.imu != sink.records()) fuzz::fail("csv imu: stats.imu differs from the records delivered");
    });
    return 0;
}
