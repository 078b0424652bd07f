// libFuzzer target: GeoJSON obstacles and no-fly zones (plan::read_geojson).
#include <sstream>

#include "fuzz_common.hpp"
#include "ohby/plan/geojson.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace ohby;
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    fuzz::expect_typed_errors([&] { (void)plan::read_geojson(in, "fuzz.geojson"); });
    return 0;
}
