// libFuzzer target: CSV record reader (io::RecordReader over io::LineReader).
#include "fuzz_records.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return ohby::fuzz::run_record_reader(data, size, ohby::io::Format::csv);
}
