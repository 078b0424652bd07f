// Benchmark harness: run every scenario of a map with one algorithm and summarise.
#pragma once

#include <cstddef>
#include <vector>

#include "ohby/plan/grid.hpp"
#include "ohby/plan/movingai.hpp"
#include "ohby/plan/planner.hpp"

namespace ohby::plan {

/// Summary of one algorithm over one scenario set. Ratios are over solved scenarios only.
struct BenchResult {
    Algorithm algorithm = Algorithm::astar;  ///< algorithm asked for
    std::size_t scenarios = 0;               ///< queries run
    std::size_t solved = 0;                  ///< queries with PlanStatus::ok
    double share_solved = 0.0;               ///< solved / scenarios
    double mean_ratio = 0.0;                 ///< mean of length / optimal
    double max_ratio = 0.0;                  ///< largest length / optimal
    double min_ratio = 0.0;                  ///< smallest length / optimal (< 1 for any-angle)
    double median_time_s = 0.0;              ///< median wall-clock time per query [s]
    double mean_time_s = 0.0;                ///< mean wall-clock time per query [s]
    double mean_expanded = 0.0;              ///< mean PlanResult::expanded
    /// Solved queries whose length differs from the optimum by more than the tolerance (for an
    /// optimal planner this must be empty): indices into the scenario list.
    std::vector<std::size_t> mismatches;
    /// Count of each PlanStatus, indexed by int(PlanStatus).
    std::vector<std::size_t> status_count;
};

/// Baseline for timings on a shared machine: the median wall-clock time [s] of `repeats`
/// breadth-first floods over the legal moves from `start` (every reachable cell once, a queue,
/// no heuristic, no heap). Query times divided by it are less sensitive to the machine's speed
/// and load than the times themselves.
double baseline_flood_s(const Grid& grid, Cell start, int repeats = 5);

/// Run every scenario with one reused planner. `tol_rel` is the relative tolerance for
/// `mismatches`; it is widened to half the file's printed resolution when that is coarser.
BenchResult run_benchmark(const Grid& grid, const std::vector<Scenario>& scenarios, Algorithm algorithm,
                          const PlanOptions& opt = {}, double tol_rel = 1e-6);

}  // namespace ohby::plan
