// libFuzzer target: NMEA 0183 decoder (capture::decode_nmea) over chunked bytes, after detection.
#include "fuzz_capture.hpp"
#include "ohby/capture/detect.hpp"
#include "ohby/capture/nmea.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace ohby;
    fuzz::CaptureInput in(data, size, true);
    fuzz::CountingSink sink;
    fuzz::expect_typed_errors([&] { capture::detect_format(in.reader); });
    fuzz::expect_typed_errors([&] {
        const auto st = capture::decode_nmea(in.reader, sink);
        if (st.gps != sink.records()) fuzz::fail("nmea: stats.gps differs from the records delivered");
    });
    return 0;
}
