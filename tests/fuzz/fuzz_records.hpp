// The record reader targets (JSONL and CSV): the input as a file descriptor stream through
// io::LineReader and io::RecordReader, and the write-read round trip of every record read.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "ohby/io/records.hpp"
#include "ohby/io/stream.hpp"

namespace ohby::fuzz {

/// An in-memory file holding `bytes`, positioned at its start (closed on destruction).
class MemFile {
public:
    explicit MemFile(std::string_view bytes) : fd_(::memfd_create("fuzz", 0)) {
        if (fd_ < 0) fail("memfd_create failed");
        std::size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
            if (n <= 0) fail("write to memfd failed");
            done += static_cast<std::size_t>(n);
        }
        ::lseek(fd_, 0, SEEK_SET);
    }
    ~MemFile() { ::close(fd_); }
    MemFile(const MemFile&) = delete;
    MemFile& operator=(const MemFile&) = delete;
    int fd() const { return fd_; }

private:
    int fd_;
};

/// First byte: bit 0 keep_going, bit 1 no time check, bit 2 a 64-byte line limit (so long lines
/// are met often) instead of the 1 MiB default. The rest is the stream. Every record read must
/// encode to JSON that reads back to the same JSON (the pass-through promise of the writers).
inline int run_record_reader(const std::uint8_t* data, std::size_t size, io::Format format) {
    Cursor c(data, size);
    const std::uint8_t control = c.byte();
    MemFile file(c.rest_view());
    io::LineReader lines(file.fd(), "fuzz", (control & 4) ? 64 : std::size_t{1} << 20);
    io::ReaderOptions o;
    o.format = format;
    o.keep_going = control & 1;
    o.check_time = !(control & 2);
    std::size_t skipped = 0;
    o.on_skip = [&](const core::Error& e) { skipped += e.where().size() > 0; };
    io::RecordReader reader(lines, o);
    rec::Record r;
    expect_typed_errors([&] {
        while (true) {
            if (!reader.next(r)) break;
            std::string json;
            try {
                json = io::to_json(r);
            } catch (const core::Error& e) {
                fail(std::string("to_json of a record read refused it: ") + e.what());
            }
            rec::Record back;
            try {
                back = io::from_json(json, "round-trip");
            } catch (const core::Error& e) {
                fail(std::string("a record read does not read back: ") + e.what() + "\n  line: " +
                     std::string(reader.line()) + "\n  json: " + json);
            }
            if (io::to_json(back) != json) {
                fail("a record read changes on a second pass\n  line: " + std::string(reader.line()) +
                     "\n  json: " + json + "\n  back: " + io::to_json(back));
            }
        }
    });
    return 0;
}

}  // namespace ohby::fuzz
