// Test helpers: ULog messages built byte by byte (ULog file format: uint16 size, uint8 type,
// payload; little-endian integers).
#pragma once

#include <cstdint>
#include <string>

namespace ulogtest {

/// A ULog message: uint16 payload size, uint8 type, payload.
inline std::string ulog_msg(char type, const std::string& payload) {
    std::string m;
    m += static_cast<char>(payload.size() & 0xFF);
    m += static_cast<char>(payload.size() >> 8);
    m += type;
    return m + payload;
}

/// `v` as `n` little-endian bytes.
inline std::string le(std::uint64_t v, int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += static_cast<char>((v >> (8 * i)) & 0xFF);
    return s;
}

}  // namespace ulogtest
