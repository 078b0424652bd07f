// nav-eval: compare a navigation solution with truth and report the figures users quote.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ohby/cli/common.hpp"
#include "ohby/core/report.hpp"

namespace ohby::app {

struct NavEvalOptions {
    std::string estimate = "-";       ///< estimate stream (nav records)
    std::string truth;                ///< truth stream; empty: truth is in the estimate stream
    std::string truth_source = "truth";  ///< nav source taken as truth in a single stream (or the name of the truth)
    std::string source;               ///< nav source evaluated (empty: the first non-truth one)
    std::string truth_fix = "rtk_fixed";  ///< with gps truth: the fixes used ("any": all)
    double max_interp_gap_s = 1.0;    ///< largest gap between samples interpolated across [s]
    double after_s = 0.0;             ///< skip the first seconds of the estimate [s]
    std::optional<double> for_s;      ///< then compare this long [s]
    std::optional<double> from_s, to_s;  ///< absolute time window [s]
    std::vector<std::pair<double, double>> outages;  ///< given outages [s]
    double outage_min_s = 3.0;        ///< a gap between gps records this long is an outage [s]
    double settle_s = 5.0;            ///< re-convergence: errors from this long after an outage's end [s]
    bool json = false;                ///< eval + outage records instead of the table
    std::string errors;               ///< file for per-epoch nav_error records
    // Gates (exit 1 when exceeded).
    std::optional<double> max_horiz_rms_m, max_vert_rms_m, max_3d_rms_m, max_vel_rms_mps;
    std::optional<double> max_roll_rms_deg, max_pitch_rms_deg, max_yaw_rms_deg, max_outage_drift_m;
    std::optional<double> max_horiz_err_m, max_att_err_deg;  ///< largest errors (drift bars)
    std::optional<double> max_settled_err_m;  ///< largest horizontal error after re-convergence [m]
    std::optional<double> min_within_3sigma;
};

/// Parses "START:END" [s]; throws core::UsageError naming the option.
std::pair<double, double> parse_interval(const std::string& text, const std::string& option);

/// Runs nav-eval; returns the exit status (1 when a gate is exceeded or records were skipped).
int nav_eval(const NavEvalOptions& opt, const cli::Common& common, core::Reporter& report);

}  // namespace ohby::app
