// Planner interface: A*, jump point search, Theta*, ELOS (thesis) and complete ELOS on a Grid.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "ohby/plan/grid.hpp"

namespace ohby::plan {

/// Planning algorithms.
///
/// ELOS as implemented (interpretation of thesis 3.2, 5.2, 6.2; the thesis text was not
/// available, so this follows the summary; details in lib/src/plan/elos.cpp):
/// - each step moves to the legal neighbour (8 in 2D, 26 in 3D, no corner cutting) with the
///   least equilibrium distance E(n) = w d(start,n) + d(n,target) + threat(n), Euclidean d
///   between cell centres, w = 0.5 (eqs. 6.1/6.2) or 1 (eq. 5.1); the step is taken even when E
///   rises; ties keep the current heading;
/// - memoryless: a revisited cell means an endless loop and ends the walk with
///   PlanStatus::cycle; no legal move is PlanStatus::dead_end; steps are bounded;
/// - run start->target and target->start, keep the shorter; equal lengths go to the smaller
///   path time (one per step, one more per turn).
/// elos-complete: the same walks; when both fail, an A* (uniform 2D: JPS) repair seeded with
/// every cell of the forward walk (g = its prefix length) finds the best "prefix, then optimal
/// rest", so it is complete and keeps the greedy prefix where it worked.
enum class Algorithm {
    astar,          ///< A*, 8/26-connected, octile heuristic, threat cost: optimal
    jps,            ///< jump point search (2D and 3D, no corner cutting); uniform cost only: optimal
    theta,          ///< Lazy Theta* any-angle (2D and 3D); uniform cost only
    elos,           ///< the thesis's greedy ELOS, faithful and memoryless: may fail
    elos_complete,  ///< ELOS greedy steps with an A* repair when stuck: complete
};

/// Outcome of one query.
enum class PlanStatus {
    ok,                ///< path found
    no_path,           ///< no path exists (complete planners) or the search space was exhausted
    cycle,             ///< ELOS revisited a cell: the greedy walk would loop forever
    dead_end,          ///< ELOS reached a cell with no legal move
    step_limit,        ///< ELOS took PlanOptions::max_steps steps without arriving
    invalid_endpoint,  ///< start or goal outside the grid or blocked
};

const char* to_string(Algorithm a) noexcept;
const char* to_string(PlanStatus s) noexcept;
/// The status as plan records name it (schemas/plan.schema.json): to_string, but "blocked_end"
/// for invalid_endpoint.
inline const char* wire_status(PlanStatus s) noexcept {
    return s == PlanStatus::invalid_endpoint ? "blocked_end" : to_string(s);
}
/// "astar", "jps", "theta", "elos", "elos-complete" (throws core::UsageError naming the value).
Algorithm parse_algorithm(std::string_view name);

/// Query options (defaults follow the thesis and the Moving AI conventions).
struct PlanOptions {
    /// Weight of the start term of the equilibrium distance E(n) = w d(start,n) + d(n,target):
    /// 0.5 per thesis eqs. 6.1/6.2; 1.0 is the original eq. 5.1 (fails on Figure 18).
    double elos_weight = 0.5;
    /// ELOS: also run target->start and keep the shorter (ties: path-time calculator).
    bool elos_both_directions = true;
    /// ELOS: bound on greedy steps per direction; 0 means the grid's free-cell count.
    std::size_t max_steps = 0;
    /// Line-of-sight smoothing of the turn points (PlanResult::turns).
    bool smooth = false;
    /// Memory cap of a planner's jump tables (3D JPS, 2D Theta*) [MiB]: on a grid whose tables
    /// would need more, the jumps of the move orders that do not fit scan cell by cell instead,
    /// and PrepareReport::limit says so.
    std::size_t jump_table_mib = 256;
};

/// Result of one query. Lengths are geometric, in metres of the grid (cells when cell size 1).
struct PlanResult {
    PlanStatus status = PlanStatus::no_path;  ///< outcome
    Algorithm algorithm = Algorithm::astar;   ///< the algorithm that actually ran (see fall-backs)
    /// Start..goal. Grid planners: consecutive cells are neighbours. Theta*: any-angle vertices.
    std::vector<Cell> cells;
    /// Start, every turn point, goal: collinear runs collapsed (thesis 6.2.1); LOS-smoothed when
    /// PlanOptions::smooth.
    std::vector<Cell> turns;
    double length_m = 0.0;      ///< geometric length of `cells` [m]
    double cost = 0.0;          ///< length plus the threat of every entered cell (thesis 5.2.3)
    std::size_t expanded = 0;   ///< nodes expanded (ELOS: greedy steps taken, both directions)
    std::size_t path_time = 0;  ///< thesis path-time calculator: one per step, one more per turn
    bool reversed = false;      ///< ELOS: the target->start walk was kept
    bool repaired = false;      ///< elos-complete: the A* repair ran
    double time_s = 0.0;        ///< wall-clock time of the query [s]
    bool ok() const noexcept { return status == PlanStatus::ok; }
};

/// What Planner::prepare did for one grid.
struct PrepareReport {
    double time_s = 0.0;        ///< wall-clock time of the set-up [s]
    std::size_t bytes = 0;      ///< memory of the per-grid tables kept [bytes]
    /// Empty, or how a memory cap changed the algorithm on this grid (JPS: which jumps scan cell
    /// by cell because their tables would exceed the cap).
    std::string limit;
};

/// A planner. Objects own their search memory (g values, parents, open list) and reuse it across
/// queries: after the first query on a grid of a given size, a query allocates only its result.
/// Not thread-safe: use one planner per thread (the Grid may be shared read-only).
class Planner {
public:
    virtual ~Planner() = default;
    /// Plan from start to goal. Never loops: every planner terminates with a PlanStatus.
    virtual PlanResult plan(const Grid& grid, Cell start, Cell goal, const PlanOptions& opt = {}) = 0;
    /// The algorithm this planner implements.
    virtual Algorithm algorithm() const noexcept = 0;
    /// Per-grid set-up (the jump tables of 3D JPS and of Theta*'s jumps), so that it can be timed
    /// apart from the queries; plan() does it itself on a grid (or grid revision) it has not seen.
    /// The default has nothing to set up.
    virtual PrepareReport prepare(const Grid& grid, const PlanOptions& opt = {}) {
        (void)grid;
        (void)opt;
        return {};
    }
};

/// A new planner for `a`.
///
/// Fall-backs (reported in PlanResult::algorithm): jps and theta need uniform cost and run A*
/// on a grid with threat; jps on a 3D grid whose layer height differs from its cell size runs A*
/// (the 3D pruning rules of jps3d.cpp assume the move costs 1, sqrt 2, sqrt 3).
std::unique_ptr<Planner> make_planner(Algorithm a);

/// Plan every consecutive pair of way-points (thesis 6.2.1, test 1) with one reused planner:
/// result k is the leg waypoints[k] -> waypoints[k+1]. Legs are independent; a failed leg does
/// not stop the others.
std::vector<PlanResult> plan_legs(Planner& planner, const Grid& grid, const std::vector<Cell>& waypoints,
                                  const PlanOptions& opt = {});

/// One-shot convenience: make a planner and plan (allocates; prefer a reused Planner).
PlanResult plan(const Grid& grid, Cell start, Cell goal, Algorithm a, const PlanOptions& opt = {});

}  // namespace ohby::plan
