// Small string helpers shared by the modules (file names in messages, suffix tests).
#pragma once

#include <string>
#include <string_view>

namespace ohby::core {

/// True when `s` ends with `suffix`.
inline bool ends_with(std::string_view s, std::string_view suffix) noexcept {
    return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

/// The last component of a path ("maps/a.map" -> "a.map"; '/' and '\\' both separate).
inline std::string base_name(const std::string& path) {
    const auto slash = path.find_last_of("/\\");
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace ohby::core
