// libFuzzer target: MAVLink streaming frame parser (link::Parser) in fuzz-chosen chunking, with
// the message decoders, signature check and re-encoding of every frame it delivers.
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "ohby/link/frame.hpp"
#include "ohby/link/messages.hpp"
#include "ohby/link/signing.hpp"

namespace {

using namespace ohby;

/// Decodes `f` as each message type; a frame the parser called known must decode as its type.
template <class... M>
void decode_all(const link::Frame& f) {
    auto one = [&](auto tag) {
        using T = decltype(tag);
        if (f.msgid != T::id) return;
        try {
            (void)link::decode<T>(f);
        } catch (const core::Error& e) {
            if (f.known) fuzz::fail(std::string("a frame the parser accepted does not decode: ") + e.what());
        }
    };
    (one(M{}), ...);
}

void check_frame(const link::Frame& f, link::Signing& signing, const link::SigningKey& key) {
    const std::size_t hlen = f.version == 2 ? link::header_len_v2 : link::header_len_v1;
    const std::size_t want = hlen + f.payload.size() + link::checksum_len + (f.is_signed() ? link::signature_len : 0);
    if (f.raw.size() != want) fuzz::fail("frame raw size disagrees with its header");
    decode_all<link::Heartbeat, link::GlobalPositionInt, link::MissionRequest, link::MissionSetCurrent,
               link::MissionCurrent, link::MissionRequestList, link::MissionCount, link::MissionClearAll,
               link::MissionItemReached, link::MissionAck, link::MissionRequestInt, link::MissionItemInt,
               link::CommandLong, link::CommandAck, link::StatusText>(f);
    if (const link::MessageInfo* info = link::find_message_info(f.msgid)) {
        if (f.payload_extended(info->max_len).size() != info->max_len) fuzz::fail("payload_extended length");
        // A canonical frame (v2 truncated and unsigned, or v1) encodes back to the same bytes.
        link::Header h{f.seq, f.sysid, f.compid, f.compat_flags};
        if (f.version == 2 && f.incompat_flags == 0 &&
            link::truncated_length(f.payload.data(), f.payload.size()) == f.payload.size()) {
            if (link::encode_frame(h, f.msgid, info->crc_extra, f.payload.data(), f.payload.size()) != f.raw)
                fuzz::fail("a v2 frame does not re-encode to its bytes");
        }
        if (f.version == 1 && f.payload.size() == info->min_len) {
            if (link::encode_frame_v1(h, static_cast<std::uint8_t>(f.msgid), info->crc_extra, f.payload.data(),
                                      f.payload.size()) != f.raw)
                fuzz::fail("a v1 frame does not re-encode to its bytes");
        }
    }
    const bool matches = link::signature_matches(f, key);
    const link::Verdict v = signing.verify(f);
    if (v == link::Verdict::accepted && !matches) fuzz::fail("verify accepted a frame whose signature does not match");
    if (!f.is_signed() && v != link::Verdict::unsigned_frame) fuzz::fail("an unsigned frame not reported as such");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const link::SigningKey key = link::signing_key_from_passphrase("fuzz");
    fuzz::Cursor c(data, size);
    const std::uint8_t control = c.byte();
    const std::string bytes = c.rest();
    const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data());
    link::Signing signing(key, 0, 0);
    link::Parser parser;
    std::size_t in_frames = 0;
    const std::size_t period = (control & 0x3F) + 1;
    std::size_t done = 0;
    for (std::size_t i = 0; done < bytes.size(); ++i) {
        // control 0: one feed; else chunks cycling through 1..period bytes.
        const std::size_t n = control == 0 ? bytes.size() : std::min(bytes.size() - done, (i * 7 + control) % period + 1);
        for (const link::Frame& f : parser.feed(p + done, n)) {
            in_frames += f.raw.size();
            check_frame(f, signing, key);
        }
        done += n;
        if ((control & 0x80) && i == 3) {
            parser.reset();
            if (parser.buffered() != 0) fuzz::fail("reset left bytes buffered");
        }
    }
    const link::ParserStats& st = parser.stats();
    if (in_frames + st.bytes_skipped + parser.buffered() != bytes.size())
        fuzz::fail("parser byte accounting: framed + skipped + buffered != fed");
    return 0;
}
