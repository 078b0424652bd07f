// RTKLIB time-tag files (.tag): when a logging host received each part of a raw stream, which maps a
// logger's own clock (a CSV's millisecond ticks) to GPS time.
//
// Format (RTKLIB stream.c, openfile_/writefile; the same in RTKLIB 2.4.3 and the demo5 branch):
// a 64-byte header, "TIMETAG RTKLIB <version>" padded with NULs whose last 4 bytes are tick_f, the
// host's millisecond tick when the file was opened (uint32); then the GPS time of that moment as
// uint32 seconds since 1970-01-01 (GPS time scale: no leap seconds) and a double fraction [s];
// then records of (uint32 tick [ms since the file was opened], file position [uint32 or uint64]):
// the bytes of the raw file up to that position had arrived by that tick. Little-endian.
// (RTKLIB 2.4.2 wrote the start time as a 16-byte gtime_t instead: not read here.)
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "ohby/capture/bytes.hpp"

namespace ohby::capture {

/// What a .tag file holds, read in one pass (constant memory).
struct TimeTag {
    std::string source;              ///< where it was read from (error messages name it)
    std::string header;              ///< header text ("TIMETAG RTKLIB EX")
    std::uint32_t tick_f_ms = 0;     ///< host tick when the file was opened [ms]
    std::uint64_t start_s = 0;       ///< GPS seconds since 1970-01-01 of the file start, whole part [s]
    double start_frac_s = 0.0;       ///< ... and its fraction, in [0, 1) [s]
    int position_bytes = 4;          ///< size of each record's file position: 4 or 8
    std::size_t records = 0;         ///< (tick, position) records
    std::uint32_t last_tick_ms = 0;  ///< tick of the last record, since the file start [ms]
    std::uint64_t last_position = 0; ///< file position of the last record [bytes]
};

/// Reads a .tag file. Throws core::DataError (naming the byte) for a file that is not one: a header
/// without "TIMETAG", a start fraction outside [0, 1), a body that is no whole number of records of
/// either size, ticks or positions going backwards.
TimeTag read_time_tag(ByteReader& in);

/// The mapping of a logger's clock to GPS time that RTKLIB users apply to a logger CSV with its
/// .tag (rtklibexplorer GNSS_IMU, convert_imu_file.py): the first row decoded is at the tag's start
/// time, the last at the start plus the last record's tick, and the rows between are spaced by
/// their own clock, scaled so the two ends meet (the logger's clock rate corrected to GPS time).
struct TagTimeMap {
    double logger_first_s = 0.0;  ///< logger time of the first row [s]
    double logger_last_s = 0.0;   ///< logger time of the last row [s]
    double gps_first_sow_s = 0.0; ///< GPS seconds of week of the first row [s]
    double span_s = 0.0;          ///< GPS time from the first row to the last [s]
    double scale = 1.0;           ///< GPS seconds per logger second [1]
    /// GPS seconds of the week of the first row (beyond 604800 s when the log crosses into the next week).
    double gps_sow(double logger_s) const { return gps_first_sow_s + (logger_s - logger_first_s) * scale; }
};

/// The map for a log whose first and last decoded rows have logger times `first_s` and `last_s`.
/// Throws core::DataError when last_s is not after first_s or the tag has no records.
TagTimeMap tag_time_map(const TimeTag& tag, double first_s, double last_s);

}  // namespace ohby::capture
