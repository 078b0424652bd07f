// The byte-stream set-up of the capture decoder targets: chunked memory source, buffered reader.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "ohby/capture/bytes.hpp"

namespace ohby::fuzz {

/// The first input byte picks the read chunking (low 4 bits: each read returns at most that many
/// bytes, 0 = as many as asked) so buffer refills fall everywhere, and whether the reader has a
/// small 4 KiB buffer (bit 4; text decoders only: long lines are cut into pieces) or the tools'
/// default. The rest of the input is the byte stream.
struct CaptureInput {
    CaptureInput(const std::uint8_t* data, std::size_t size, bool allow_small_buffer)
        : cursor(data, size), control(cursor.byte()),
          source(cursor.rest(), "fuzz", control & 0x0F),
          reader(source, (allow_small_buffer && (control & 0x10)) ? 4096 : std::size_t{1} << 18) {}
    Cursor cursor;
    std::uint8_t control;
    capture::MemorySource source;
    capture::ByteReader reader;
    /// Bits 5..7 of the control byte, for the target's own options.
    bool flag(int i) const { return (control >> (5 + i)) & 1; }
};

}  // namespace ohby::fuzz
