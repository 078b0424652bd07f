// The mission interchange targets: import in one format (strict, or skipping what no record
// expresses), then export to every format; a format's own export must import again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "ohby/mission/formats.hpp"

namespace ohby::fuzz {

/// First byte: bit 0 skip_unsupported. The rest is the file's text.
inline int run_mission_import(const std::uint8_t* data, std::size_t size, mission::Interchange f) {
    Cursor c(data, size);
    mission::ImportOptions o;
    o.skip_unsupported = c.byte() & 1;
    const std::string text = c.rest();
    (void)mission::detect_interchange(text);
    mission::Imported im;
    try {
        im = mission::import_mission(text, f, "fuzz", o);
    } catch (const core::Error&) {
        return 0;
    }
    for (auto to : {mission::Interchange::thesis, mission::Interchange::plan, mission::Interchange::wpl,
                    mission::Interchange::geojson}) {
        std::string out;
        try {
            out = mission::export_mission(im.doc, to);
        } catch (const core::Error&) {
            continue;  // the format cannot express this mission: a typed refusal
        }
        try {
            (void)mission::import_mission(out, to, "export", o);
        } catch (const core::Error& e) {
            fail(std::string("an exported mission does not import again (") + mission::interchange_name(to) +
                 "): " + e.what() + "\n" + out);
        }
    }
    return 0;
}

}  // namespace ohby::fuzz
