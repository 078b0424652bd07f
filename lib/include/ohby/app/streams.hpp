// Opening a tool's record input and output from the common options (shared by every app).
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "ohby/cli/common.hpp"
#include "ohby/core/report.hpp"
#include "ohby/io/records.hpp"

namespace ohby::app {

/// A record input: the file (or stdin) and its reader.
struct Input {
    std::unique_ptr<io::LineReader> lines;
    std::unique_ptr<io::RecordReader> reader;
};

/// Opens `path` ("-" stdin) with the format and keep-going choice of `common`; skipped records
/// are reported through `report`. `header_starts_stream`: see io::ReaderOptions (rec-cat).
Input open_input(const std::string& path, const cli::Common& common, core::Reporter& report,
                 bool header_starts_stream = false);

/// A record output: the file (or stdout) and its writer.
struct Output {
    std::unique_ptr<io::Output> out;
    std::unique_ptr<io::RecordWriter> writer;
};

/// Opens common.output with format by --out-format, else by extension, else JSONL. The header
/// names `schema_type` and the producer "<tool> <version>".
Output open_output(const cli::Common& common, std::string_view tool, std::string_view schema_type,
                   bool flush_each = false);

/// 1 when any input skipped records, else 0 (the exit status of a finished run).
int finish_status(std::size_t skipped);

/// The mounting a tool applied to the imu records it forwards in body axes (ins-run), carried in
/// its output header as metadata: imu_axes (the --axes map) and imu_mount_rpy_deg ([roll, pitch,
/// yaw], --mount-rpy-deg), so that a tool downstream (kf-fuse) can state a mounting from the raw
/// sensor axes.
struct UpstreamMount {
    std::string axes;             ///< "" when none was given
    std::vector<double> rpy_deg;  ///< roll, pitch, yaw; empty when none was given [deg]
};
void put_mount_meta(rec::Header& h, const std::string& axes, const std::vector<double>& rpy_deg);
/// What put_mount_meta wrote (nothing for other headers); throws core::DataError when malformed.
UpstreamMount mount_meta(const rec::Header& h);

}  // namespace ohby::app
