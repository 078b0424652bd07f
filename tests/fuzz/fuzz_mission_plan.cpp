// libFuzzer target: mission import of QGroundControl .plan (mission::import_mission), then export of
// what was read to every interchange format.
#include "fuzz_mission.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return ohby::fuzz::run_mission_import(data, size, ohby::mission::Interchange::plan);
}
