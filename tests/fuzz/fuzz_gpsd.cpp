// libFuzzer target: gpsd JSON decoder (capture::decode_gpsd) over chunked bytes, strict and keep-going.
#include "fuzz_capture.hpp"
#include "ohby/capture/gpsd.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace ohby;
    fuzz::CaptureInput in(data, size, true);
    fuzz::CountingSink sink;
    fuzz::expect_typed_errors([&] {
        const auto st = capture::decode_gpsd(in.reader, sink, in.flag(0));
        if (st.gps != sink.records()) fuzz::fail("gpsd: stats.gps differs from the records delivered");
    });
    return 0;
}
