// Shared helpers of the libFuzzer targets: the input cursor, typed-error catching, sinks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "ohby/capture/sink.hpp"
#include "ohby/core/error.hpp"

namespace ohby::fuzz {

/// Takes control bytes off the front of the input (chunk sizes, options) and leaves the rest as
/// the document; an empty input gives zeros, so every input is valid.
class Cursor {
public:
    Cursor(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {}
    std::uint8_t byte() {
        if (n_ == 0) return 0;
        --n_;
        return *p_++;
    }
    std::string rest() const { return std::string(reinterpret_cast<const char*>(p_), n_); }
    std::string_view rest_view() const { return std::string_view(reinterpret_cast<const char*>(p_), n_); }

private:
    const std::uint8_t* p_;
    std::size_t n_;
};

/// Runs `f`; an ohby::core::Error (a typed rejection of bad input) is an expected outcome. Any
/// other exception escapes, and libFuzzer reports it as a crash.
template <class F>
void expect_typed_errors(F&& f) {
    try {
        f();
    } catch (const core::Error&) {
    }
}

/// Stops the run with a message: an invariant of the parser did not hold.
[[noreturn]] inline void fail(const std::string& what) {
    std::fprintf(stderr, "fuzz invariant violated: %s\n", what.c_str());
    std::abort();
}

/// A sink that touches every record (so ASan sees every byte the decoder hands out) and counts.
class CountingSink : public capture::Sink {
public:
    void time_base(const std::string& b) override { bytes_ += b.size(); }
    void imu(const rec::Imu& r) override { ++records_; sum_ += r.t_s; }
    void gps(const rec::Gps& r) override { ++records_; sum_ += r.t_s; }
    void nav(const rec::Nav& r) override { ++records_; sum_ += r.t_s; }
    void log_text(double t_s, const std::string& level, const std::string& text) override {
        sum_ += t_s;
        bytes_ += level.size() + text.size();
    }
    void warn(const std::string& message) override { bytes_ += message.size(); }
    std::size_t records() const { return records_; }

private:
    std::size_t records_ = 0;
    std::size_t bytes_ = 0;
    double sum_ = 0;
};

}  // namespace ohby::fuzz
