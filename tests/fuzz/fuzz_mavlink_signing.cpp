// libFuzzer target: MAVLink 2 signing. Signed frames built from the input (message, payload,
// timestamps, link id) are parsed and verified intact, then with fuzz-chosen byte flips; the
// rest of the input is tried as a hex key.
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "ohby/link/frame.hpp"
#include "ohby/link/signing.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace ohby;
    static const link::SigningKey key = link::signing_key_from_passphrase("fuzz");
    static const link::SigningKey other = link::signing_key_from_passphrase("not the key");
    static const std::uint32_t ids[] = {0, 33, 40, 41, 42, 43, 44, 45, 46, 47, 51, 73, 76, 77, 253};
    fuzz::Cursor c(data, size);
    std::uint64_t t0 = 0;
    for (int i = 0; i < 6; ++i) t0 |= std::uint64_t{c.byte()} << (8 * i);
    link::Signing sender(key, c.byte(), t0);
    link::Signing receiver(key, 0, t0);
    link::Signing stranger(other, 0, t0);
    const int frames = c.byte() % 8;
    std::vector<std::uint8_t> stream;
    for (int k = 0; k < frames; ++k) {
        const std::uint8_t sel = c.byte();
        const link::MessageInfo* info = link::find_message_info(ids[sel % (sizeof ids / sizeof ids[0])]);
        if (!info) continue;
        std::vector<std::uint8_t> payload(info->max_len);
        for (auto& b : payload) b = c.byte();
        link::Header h{c.byte(), c.byte(), c.byte(), 0};
        sender.advance_to(sender.timestamp() + c.byte());
        const auto frame = link::encode_frame(h, info->id, info->crc_extra, payload.data(), payload.size(), &sender);
        // Intact, alone: exactly this frame, signed, with a matching signature, never a forgery.
        link::Parser alone;
        const auto got = alone.feed(frame);
        if (got.size() != 1 || got[0].raw != frame) fuzz::fail("a signed frame does not parse back alone");
        if (!got[0].is_signed() || !link::signature_matches(got[0], key)) fuzz::fail("own signature does not match");
        if (link::signature_matches(got[0], other)) fuzz::fail("signature matches another key");
        const link::Verdict v = receiver.verify(got[0]);
        if (v == link::Verdict::bad_signature || v == link::Verdict::unsigned_frame)
            fuzz::fail(std::string("an intact signed frame verified as ") + std::string(link::to_string(v)));
        if (stranger.verify(got[0]) == link::Verdict::accepted) fuzz::fail("accepted under another key");
        stream.insert(stream.end(), frame.begin(), frame.end());
    }
    // The same frames, with byte flips, through one parser and one verifier (replays included).
    const int flips = c.byte() % 4;
    for (int k = 0; k < flips && !stream.empty(); ++k) {
        const std::size_t at = (std::size_t{c.byte()} << 8 | c.byte()) % stream.size();
        stream[at] ^= c.byte() | 1;
    }
    link::Signing again(key, 0, t0);
    link::Parser parser;
    for (const link::Frame& f : parser.feed(stream)) {
        const bool matches = link::signature_matches(f, key);
        if (again.verify(f) == link::Verdict::accepted && !matches) fuzz::fail("accepted without a matching signature");
    }
    fuzz::expect_typed_errors([&] { (void)link::signing_key_from_hex(c.rest_view()); });
    return 0;
}
