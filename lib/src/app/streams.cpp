// Opening record inputs and outputs from the common options.
#include "ohby/app/streams.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ohby/core/error.hpp"
#include "ohby/ins/align.hpp"

namespace ohby::app {

Input open_input(const std::string& path, const cli::Common& common, core::Reporter& report,
                 bool header_starts_stream) {
    Input in;
    in.lines = std::make_unique<io::LineReader>(path);
    io::ReaderOptions ro;
    ro.format = io::format_for_path(path, io::parse_format(common.in_format));
    ro.keep_going = common.keep_going;
    ro.header_starts_stream = header_starts_stream;
    ro.on_skip = [&report](const core::Error& e) { report.warn(fmt::format("{} (skipped)", e.what())); };
    in.reader = std::make_unique<io::RecordReader>(*in.lines, std::move(ro));
    return in;
}

Output open_output(const cli::Common& common, std::string_view tool, std::string_view schema_type,
                   bool flush_each) {
    Output o;
    io::WriterOptions wo;
    wo.format = io::format_for_path(common.output, io::parse_format(common.out_format));
    wo.flush_each = flush_each;
    o.out = std::make_unique<io::Output>(common.output);
    rec::Header h;
    h.schema = fmt::format("ohby/{}/1", schema_type);
    h.producer = fmt::format("{} {}", tool, OHBY_VERSION);
    o.writer = std::make_unique<io::RecordWriter>(*o.out, std::move(h), wo);
    return o;
}

int finish_status(std::size_t skipped) { return skipped > 0 ? 1 : 0; }

void put_mount_meta(rec::Header& h, const std::string& axes, const std::vector<double>& rpy_deg) {
    if (!axes.empty()) h.meta.emplace_back("imu_axes", nlohmann::json(axes).dump());
    if (rpy_deg.size() == 3) h.meta.emplace_back("imu_mount_rpy_deg", nlohmann::json(rpy_deg).dump());
}

UpstreamMount mount_meta(const rec::Header& h) {
    UpstreamMount m;
    for (const auto& [key, raw] : h.meta) {
        const nlohmann::json j = nlohmann::json::parse(raw, nullptr, false);
        if (key == "imu_axes") {
            if (!j.is_string()) throw core::DataError("field \"imu_axes\": expected a string such as \"-x,-y,-z\"");
            m.axes = j.get<std::string>();
            try {
                ins::parse_axis_map(m.axes);
            } catch (const core::UsageError& e) {
                throw core::DataError("field \"imu_axes\": " + e.message());
            }
        } else if (key == "imu_mount_rpy_deg") {
            if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number()) {
                throw core::DataError("field \"imu_mount_rpy_deg\": expected [roll, pitch, yaw] in degrees");
            }
            m.rpy_deg = {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
        }
    }
    return m;
}

}  // namespace ohby::app
