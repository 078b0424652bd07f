// Inputs found by the fuzzers (tests/fuzz) that broke the record readers; the same inputs are in
// tests/fuzz/regressions/<target>/ for the fuzz targets' replay.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <variant>
#include <vector>

#include "ohby/core/error.hpp"
#include "ohby/io/records.hpp"
#include "ohby/io/stream.hpp"

using namespace ohby;

namespace {

/// The records of `text` read from a file with `o`, and the number skipped.
std::vector<rec::Record> read_text(const std::string& text, io::ReaderOptions o, std::size_t* skipped = nullptr) {
    char tmpl[] = "/tmp/ohby-fuzzreg-XXXXXX";
    const int fd = mkstemp(tmpl);
    REQUIRE(fd >= 0);
    REQUIRE(write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()));
    close(fd);
    std::vector<rec::Record> out;
    struct Remove {
        const char* p;
        ~Remove() { std::remove(p); }
    } remove{tmpl};
    io::LineReader lines(tmpl);
    io::RecordReader reader(lines, o);
    rec::Record r;
    while (reader.next(r)) out.push_back(r);
    if (skipped) *skipped = reader.skipped();
    return out;
}

}  // namespace

TEST_CASE("fuzz: a refused CSV column row does not stay the column row", "[records][csv]") {
    // fuzz_csv: with keep_going, "type,type" was refused but its columns stayed in place, so the
    // rows that followed were read against a duplicate "type" column (an Other record with two
    // "type" members, which changed on a second pass).
    const std::string text = "type,type\n"
                             "type,t_s,dt_s,wx_radps,wy_radps,wz_radps,fx_mps2,fy_mps2,fz_mps2\n"
                             "imu,1,0.01,0,0,0,0,0,-9.8\n";
    io::ReaderOptions strict;
    strict.format = io::Format::csv;
    CHECK_THROWS_AS(read_text(text, strict), core::DataError);
    CHECK_THROWS_WITH(read_text(text, strict), Catch::Contains(":1: column \"type\" appears twice"));
    io::ReaderOptions keep = strict;
    keep.keep_going = true;
    std::size_t skipped = 0;
    const auto recs = read_text(text, keep, &skipped);
    CHECK(skipped == 1);
    REQUIRE(recs.size() == 1);
    REQUIRE(std::holds_alternative<rec::Imu>(recs[0]));
    CHECK(std::get<rec::Imu>(recs[0]).fz_mps2 == -9.8);
}

TEST_CASE("fuzz: a JSON record with two \"type\" members is refused", "[records][jsonl]") {
    // fuzz_jsonl: the reader took the first "type" and passed the second through as a field of
    // an unknown record; written out and read again, the second one was taken as the type.
    const std::string line = R"({"type":"headerde 2","tIme":"gps_sow","type":"Clayton"})";
    io::ReaderOptions strict;
    strict.format = io::Format::jsonl;
    CHECK_THROWS_AS(read_text(line + "\n", strict), core::DataError);
    CHECK_THROWS_WITH(read_text(line + "\n", strict), Catch::Contains(":1: field \"type\": appears twice"));
    CHECK_THROWS_WITH(io::from_json(line, "x"), Catch::Contains("field \"type\": appears twice"));
    CHECK_THROWS_WITH(io::from_json(R"({"type":"imu","type":"imu","t_s":1})", "x"), Catch::Contains("appears twice"));
    io::ReaderOptions keep = strict;
    keep.keep_going = true;
    std::size_t skipped = 0;
    const auto recs = read_text(line + "\n" + R"({"type":"note","text":"kept"})" + "\n", keep, &skipped);
    CHECK(skipped == 1);
    REQUIRE(recs.size() == 1);
    CHECK(std::get<rec::Other>(recs[0]).type == "note");
}

TEST_CASE("fuzz: a CSV row of type header is refused", "[records][csv]") {
    // fuzz_csv: the row was passed through as an unknown record named "header", which the JSONL
    // writer then wrote as a header line without a schema, unreadable by the next stage.
    io::ReaderOptions strict;
    strict.format = io::Format::csv;
    const std::string text = "type,t_s,lat_deg\nheader,1,2\nnote,3,4\n";
    CHECK_THROWS_AS(read_text(text, strict), core::DataError);
    CHECK_THROWS_WITH(read_text(text, strict), Catch::Contains(":2: field \"type\": a csv row cannot be a header record"));
    io::ReaderOptions keep = strict;
    keep.keep_going = true;
    std::size_t skipped = 0;
    const auto recs = read_text(text, keep, &skipped);
    CHECK(skipped == 1);
    REQUIRE(recs.size() == 1);
    CHECK(std::get<rec::Other>(recs[0]).type == "note");
    CHECK(io::from_json(io::to_json(recs[0])).index() == recs[0].index());
}
