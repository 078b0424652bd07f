// Benchmark harness over Moving AI scenarios: share solved, length ratio, time per query.
#include "ohby/plan/bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>

namespace ohby::plan {

double baseline_flood_s(const Grid& grid, Cell start, int repeats) {
    if (grid.dims() == 0 || grid.blocked(start) || repeats < 1) return 0.0;
    std::vector<std::uint32_t> seen(grid.index_count(), 0);
    std::vector<Grid::Index> queue;
    queue.reserve(grid.free_count());
    std::ptrdiff_t off[26];
    for (int d = 0; d < grid.move_count(); ++d) off[d] = grid.move(d).offset;
    std::vector<double> times;
    for (int r = 1; r <= repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        queue.clear();
        const Grid::Index s = grid.index(start);
        seen[s] = std::uint32_t(r);
        queue.push_back(s);
        for (std::size_t head = 0; head < queue.size(); ++head) {
            const Grid::Index i = queue[head];
            std::uint32_t mask = grid.moves_from(i);
            while (mask) {
                const int d = __builtin_ctz(mask);
                mask &= mask - 1;
                const Grid::Index n = Grid::Index(std::ptrdiff_t(i) + off[d]);
                if (seen[n] != std::uint32_t(r)) {
                    seen[n] = std::uint32_t(r);
                    queue.push_back(n);
                }
            }
        }
        times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(times.begin(), times.end());
    return times[times.size() / 2];
}

BenchResult run_benchmark(const Grid& grid, const std::vector<Scenario>& scenarios, Algorithm algorithm,
                          const PlanOptions& opt, double tol_rel) {
    BenchResult b;
    b.algorithm = algorithm;
    b.scenarios = scenarios.size();
    b.status_count.assign(std::size_t(PlanStatus::invalid_endpoint) + 1, 0);
    auto planner = make_planner(algorithm);
    std::vector<double> times;
    times.reserve(scenarios.size());
    double sum_ratio = 0.0, sum_time = 0.0, sum_expanded = 0.0;
    b.min_ratio = scenarios.empty() ? 0.0 : 1e300;
    for (std::size_t k = 0; k < scenarios.size(); ++k) {
        const Scenario& s = scenarios[k];
        const PlanResult r = planner->plan(grid, s.start, s.goal, opt);
        times.push_back(r.time_s);
        sum_time += r.time_s;
        sum_expanded += double(r.expanded);
        ++b.status_count[std::size_t(r.status)];
        if (!r.ok()) continue;
        ++b.solved;
        const double ratio = s.optimal_m > 0.0 ? r.length_m / s.optimal_m : (r.length_m == 0.0 ? 1.0 : 1e300);
        sum_ratio += ratio;
        b.max_ratio = std::max(b.max_ratio, ratio);
        b.min_ratio = std::min(b.min_ratio, ratio);
        const double tol = std::max(tol_rel * s.optimal_m, 0.5 * s.resolution_m);
        if (std::fabs(r.length_m - s.optimal_m) > tol) b.mismatches.push_back(k);
    }
    if (b.solved == 0) b.min_ratio = 0.0;
    if (!scenarios.empty()) {
        b.share_solved = double(b.solved) / double(b.scenarios);
        b.mean_time_s = sum_time / double(b.scenarios);
        b.mean_expanded = sum_expanded / double(b.scenarios);
        const std::size_t mid = times.size() / 2;
        std::nth_element(times.begin(), times.begin() + std::ptrdiff_t(mid), times.end());
        b.median_time_s = times[mid];
        if (times.size() % 2 == 0) {
            const double lo = *std::max_element(times.begin(), times.begin() + std::ptrdiff_t(mid));
            b.median_time_s = 0.5 * (lo + times[mid]);
        }
    }
    if (b.solved > 0) b.mean_ratio = sum_ratio / double(b.solved);
    return b;
}

}  // namespace ohby::plan
