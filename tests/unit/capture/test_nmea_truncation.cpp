// NMEA truncation sweep: a real receiver log cut at every byte offset and decoded, as the ULog
// and DataFlash sweeps of tests/faults/truncation.cpp do. Never a crash or an unexpected
// exception; a cut creates no bad sentence (the cut line is a counted partial line); every record
// before the last equals the whole decode's, and the last is the same epoch (a cut inside an
// epoch leaves it with fewer of its sentences).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "ohby/capture/nmea.hpp"
#include "ohby/core/error.hpp"
#include "ohby/io/records.hpp"

using namespace ohby;
using namespace ohby::capture;

namespace {

struct Records : Sink {
    std::vector<rec::Gps> gps_;
    std::vector<std::string> json;
    void gps(const rec::Gps& g) override {
        gps_.push_back(g);
        json.push_back(io::to_json(g));
    }
};

NmeaStats decode(const std::string& bytes, Records& r, std::size_t chunk) {
    MemorySource src(bytes, "cut.nmea", chunk);
    ByteReader in(src, 4096);
    return decode_nmea(in, r);
}

}  // namespace

namespace {

void sweep(const std::string& path, std::size_t stride) {
    INFO(path);
    std::ifstream f(path, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    const std::string log = ss.str();
    REQUIRE(log.size() > 1000);
    Records full;
    const NmeaStats whole = decode(log, full, 0);
    REQUIRE(full.json.size() == whole.gps);
    REQUIRE(whole.gps > 0);
    std::size_t refused = 0, decoded = 0, other = 0, mismatched = 0, more_bad = 0, partial_seen = 0;
    std::string first_problem;
    for (std::size_t cut = 0; cut <= log.size(); cut += stride) {
        Records got;
        NmeaStats st;
        try {
            // Chunks of 61 bytes: the cut and the reader's refills fall anywhere in a line.
            st = decode(log.substr(0, cut), got, 61);
            ++decoded;
        } catch (const core::DataError& e) {
            // Only a cut holding no sentence at all ("nothing in the input is NMEA") is refused.
            ++refused;
            if (got.json.size() != 0 && other++ == 0) first_problem = fmt::format("cut {}: refused after records: {}", cut, e.what());
            continue;
        } catch (const std::exception& e) {
            if (other++ == 0) first_problem = fmt::format("cut {}: unexpected {}", cut, e.what());
            continue;
        }
        if (st.bad() > whole.bad() && more_bad++ == 0)
            first_problem = fmt::format("cut {}: {} bad sentences, the whole log has {}", cut, st.bad(), whole.bad());
        if (st.partial_lines > whole.partial_lines) ++partial_seen;
        bool same = got.json.size() <= full.json.size();
        for (std::size_t i = 0; same && i + 1 < got.json.size(); ++i) same = got.json[i] == full.json[i];
        if (same && !got.json.empty()) same = got.gps_.back().t_s == full.gps_[got.json.size() - 1].t_s;
        if (!same && mismatched++ == 0)
            first_problem = fmt::format("cut {}: {} records, not a prefix of the {} of the whole log", cut, got.json.size(),
                                        full.json.size());
    }
    INFO(first_problem);
    CHECK(other == 0);
    CHECK(mismatched == 0);
    CHECK(more_bad == 0);
    CHECK(decoded + refused == log.size() / stride + 1);
    // The first cuts hold no complete sentence; after that every cut decodes.
    CHECK(refused < 200);
    // Most cuts fall inside a line, which is then ignored as a partial line.
    CHECK(partial_seen > log.size() / stride / 2);
    WARN(fmt::format("{} ({} bytes, every {} offset): {} cuts decoded, {} refused (no sentence yet), {} records in the whole log",
                     std::filesystem::path(path).filename().string(), log.size(), stride == 1 ? "byte" : fmt::format("{}rd byte", stride),
                     decoded, refused, full.json.size()));
}

}  // namespace

TEST_CASE("nmea: a real log cut at every byte offset never crashes and keeps what came before", "[nmea][truncation]") {
    sweep(std::string(OHBY_TEST_DATA) + "/capture/neo-m8n.log", 1);
}

TEST_CASE("nmea: every shared NMEA log cut at every third byte offset", "[nmea][truncation]") {
    const std::string dir = std::string(OHBY_SHARED_DATA) + "/nmea/";
    if (!std::filesystem::exists(dir + "hemi.log")) {
        WARN("shared NMEA logs not found: sweep over them skipped");
        return;
    }
    // bu303-moving.log is SiRF binary: refused whole, not a truncation case.
    for (const char* name : {"hemi.log", "sirfstarv-nmea.log", "bu353s4.log", "mtk-3329.log"}) sweep(dir + name, 3);
}
