// libFuzzer target: PX4 ULog decoder (capture::decode_ulog), every output on, strict and keep-going.
#include "fuzz_capture.hpp"
#include "ohby/capture/ulog.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace ohby;
    fuzz::CaptureInput in(data, size, false);
    fuzz::CountingSink sink;
    capture::UlogOptions o;
    o.keep_going = in.flag(0);
    if (!in.flag(1)) {
        o.nav_topics = {"vehicle_attitude", "vehicle_global_position", "vehicle_attitude_groundtruth",
                        "vehicle_global_position_groundtruth"};
    }
    fuzz::expect_typed_errors([&] {
        const auto st = capture::decode_ulog(in.reader, sink, o);
        if (st.imu + st.gps + st.nav != sink.records()) fuzz::fail("ulog: stats differ from the records delivered");
        for (const auto& t : st.topics) {
            if (st.topic(t.name, t.multi_id) == nullptr) fuzz::fail("ulog: a listed topic is not found");
        }
    });
    return 0;
}
