// libFuzzer target: device-profile parser (capture::parse_device_profile); a profile that parses
// then decodes the bytes after the first NUL, so a profile the parser accepts cannot make the
// frame decoder read outside a frame.
#include <cstring>

#include "fuzz_common.hpp"
#include "ohby/capture/bytes.hpp"
#include "ohby/capture/profile.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace ohby;
    const char* b = reinterpret_cast<const char*>(data);
    const void* nul = std::memchr(b, 0, size);
    const std::size_t json_n = nul ? static_cast<std::size_t>(static_cast<const char*>(nul) - b) : size;
    const std::string json(b, json_n);
    const std::string frames = nul ? std::string(b + json_n + 1, size - json_n - 1) : std::string();
    fuzz::expect_typed_errors([&] {
        const capture::DeviceProfile p = capture::parse_device_profile(json, "fuzz.json");
        capture::MemorySource src(frames, "fuzz", 7);
        capture::ByteReader in(src, 4096);
        fuzz::CountingSink sink;
        capture::decode_profile(in, sink, p);
    });
    return 0;
}
