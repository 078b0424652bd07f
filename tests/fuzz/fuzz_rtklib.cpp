// libFuzzer target: RTKLIB .pos decoder (capture::decode_rtklib) over chunked bytes, strict and keep-going.
#include "fuzz_capture.hpp"
#include "ohby/capture/rtklib.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace ohby;
    fuzz::CaptureInput in(data, size, true);
    fuzz::CountingSink sink;
    fuzz::expect_typed_errors([&] {
        const auto st = capture::decode_rtklib(in.reader, sink, in.flag(0));
        if (st.gps != sink.records()) fuzz::fail("rtklib: stats.gps differs from the records delivered");
    });
    return 0;
}
