// libFuzzer target: ArduPilot DataFlash decoder (capture::decode_dataflash); every field of every
// message is decoded through dataflash_value, as a dump does.
#include <variant>

#include "fuzz_capture.hpp"
#include "ohby/capture/dataflash.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace ohby;
    fuzz::CaptureInput in(data, size, false);
    fuzz::CountingSink sink;
    capture::DataflashOptions o;
    o.keep_going = in.flag(0);
    o.nav_message = in.flag(1) ? "XKF1" : "NKF1";
    o.imu_instance = in.flag(2) ? 1 : 0;
    o.on_message = [&](const capture::DfFormat& f, const std::uint8_t* payload) {
        if (f.offsets.size() != f.format.size()) fuzz::fail("dataflash: offsets and format characters differ");
        for (std::size_t i = 0; i < f.format.size(); ++i) {
            const auto v = capture::dataflash_value(f, i, payload);
            if (!std::holds_alternative<std::string>(v) && !std::holds_alternative<std::vector<std::int16_t>>(v)) {
                fuzz::expect_typed_errors([&] { capture::dataflash_number(f, i, payload); });
            }
        }
    };
    fuzz::expect_typed_errors([&] {
        const auto st = capture::decode_dataflash(in.reader, sink, o);
        if (st.imu + st.gps + st.nav != sink.records()) fuzz::fail("dataflash: stats differ from the records delivered");
    });
    return 0;
}
