// SVG text helpers (see svg.hpp).
#include "ohby/plot/svg.hpp"

#include <cmath>

#include <fmt/format.h>

namespace ohby::plot {

std::string xml_escape(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&apos;"; break;
            default:
                // Control characters other than tab/newline are not allowed in XML 1.0.
                if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') {
                    out += ' ';
                } else {
                    out += c;
                }
        }
    }
    return out;
}

std::string px(double v) {
    const double r = std::round(v * 10.0) / 10.0;
    if (r == 0.0 || !std::isfinite(r)) return "0";
    std::string s = fmt::format("{:.1f}", r);
    if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
    return s;
}

double nice_step(double span, int count) {
    if (!(span > 0) || !std::isfinite(span) || count < 1) return 1.0;
    const double raw = span / count;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double f = raw / mag;
    const double m = f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0;
    return m * mag;
}

std::vector<double> ticks(double lo, double hi, double step) {
    std::vector<double> out;
    if (!(step > 0) || !(hi >= lo)) return out;
    const double first = std::ceil(lo / step - 1e-9);
    for (double k = first; k * step <= hi + step * 1e-9 && out.size() < 1000; k += 1.0) {
        double v = k * step;
        if (std::abs(v) < step * 1e-9) v = 0.0;
        out.push_back(v);
    }
    return out;
}

std::string tick_label(double v, double step) {
    int decimals = 0;
    if (step < 1.0) decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
    // A step of 2.5 x 10^k or similar would need one more; nice_step gives 1, 2, 5 only.
    if (std::abs(v) < step * 1e-9) v = 0.0;
    return fmt::format("{:.{}f}", v, decimals);
}

}  // namespace ohby::plot
