// Benchmark harness over Moving AI scenarios: judging files, share solved, length ratio, time per query.
#include "ohby/plan/bench.hpp"
#include "ohby/core/text.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <queue>
#include <string>

namespace ohby::plan {

namespace {

std::string cell_str(Cell c, int dims) {
    std::string s = "(" + std::to_string(c.x) + "," + std::to_string(c.y);
    if (dims == 3) s += "," + std::to_string(c.z);
    return s + ")";
}

/// Shortest round-trip decimal of a length, for messages.
std::string num(double v) {
    char buf[32];
    for (int p = 6; p <= 17; ++p) {
        std::snprintf(buf, sizeof buf, "%.*g", p, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

double tolerance(const Scenario& s, double tol_rel) { return std::max(tol_rel * s.optimal_m, 0.5 * s.resolution_m); }

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    const std::size_t mid = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(mid), v.end());
    double m = v[mid];
    if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + std::ptrdiff_t(mid)));
    return m;
}

}  // namespace

const char* to_string(ScenarioFault f) noexcept {
    switch (f) {
        case ScenarioFault::none: return "none";
        case ScenarioFault::other_map: return "other_map";
        case ScenarioFault::bad_endpoint: return "bad_endpoint";
        case ScenarioFault::zero_optimum: return "zero_optimum";
        case ScenarioFault::unreachable: return "unreachable";
        case ScenarioFault::rounded: return "rounded";
        case ScenarioFault::wrong_optimum: return "wrong_optimum";
    }
    return "?";
}

ScenarioFault precheck_scenario(const Grid& grid, const Scenario& s, const std::string& map_name, std::string& why) {
    if (!s.map.empty() && core::base_name(s.map) != core::base_name(map_name)) {
        why = "scenario is for map \"" + s.map + "\", not " + core::base_name(map_name);
        return ScenarioFault::other_map;
    }
    for (const Cell& c : {s.start, s.goal}) {
        if (!grid.contains(c) || grid.blocked(c)) {
            why = "cell " + cell_str(c, grid.dims()) + (grid.contains(c) ? " is blocked" : " is outside the map");
            return ScenarioFault::bad_endpoint;
        }
    }
    if (s.optimal_m == 0.0 && s.start != s.goal) {
        why = "optimum 0 although start " + cell_str(s.start, grid.dims()) + " and goal " + cell_str(s.goal, grid.dims()) +
              " differ";
        return ScenarioFault::zero_optimum;
    }
    return ScenarioFault::none;
}

double reference_length_m(const Grid& grid, Cell start, Cell goal) {
    const double inf = std::numeric_limits<double>::infinity();
    if (grid.dims() == 0 || grid.blocked(start) || grid.blocked(goal)) return inf;
    const Grid::Index s = grid.index(start), t = grid.index(goal);
    std::vector<double> dist(grid.index_count(), inf);
    using Item = std::pair<double, Grid::Index>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    dist[s] = 0.0;
    open.push({0.0, s});
    while (!open.empty()) {
        const auto [d, i] = open.top();
        open.pop();
        if (d > dist[i]) continue;
        if (i == t) return d;
        std::uint32_t mask = grid.moves_from(i);
        while (mask) {
            const int m = __builtin_ctz(mask);
            mask &= mask - 1;
            const Move& mv = grid.move(m);
            const Grid::Index j = Grid::Index(std::ptrdiff_t(i) + mv.offset);
            const double nd = d + mv.cost;
            if (nd < dist[j]) {
                dist[j] = nd;
                open.push({nd, j});
            }
        }
    }
    return inf;
}

bool matches_optimum(const Scenario& s, double length_m, double tol_rel) {
    return std::fabs(length_m - s.optimal_m) <= tolerance(s, tol_rel);
}

ScenarioFault judge_optimum(const Scenario& s, double reference_m, double tol_rel, std::string& why) {
    if (!std::isfinite(reference_m)) {
        why = "no path exists (reference Dijkstra), yet the file gives optimum " + num(s.optimal_m);
        return ScenarioFault::unreachable;
    }
    if (matches_optimum(s, reference_m, tol_rel)) return ScenarioFault::none;
    const double diff = std::fabs(reference_m - s.optimal_m);
    if (diff < s.resolution_m * (1.0 + 1e-9)) {
        why = "optimum " + num(s.optimal_m) + " is inconsistent with its own precision: the shortest length is " +
              num(reference_m) + " (reference Dijkstra), which rounds to another last digit";
        return ScenarioFault::rounded;
    }
    why = "optimum " + num(s.optimal_m) + " differs from the shortest length " + num(reference_m) + " (reference Dijkstra)";
    return ScenarioFault::wrong_optimum;
}

PlannerRun run_planner(const Grid& grid, const std::vector<Scenario>& scenarios, Algorithm algorithm, const PlanOptions& opt,
                       bool keep_turns, const std::function<void(std::size_t, std::size_t)>& progress) {
    PlannerRun run;
    run.algorithm = run.ran = algorithm;
    auto planner = make_planner(algorithm);
    run.setup = planner->prepare(grid, opt);
    run.queries.reserve(scenarios.size());
    for (std::size_t k = 0; k < scenarios.size(); ++k) {
        const Scenario& s = scenarios[k];
        PlanResult r = planner->plan(grid, s.start, s.goal, opt);
        QueryResult q;
        q.status = r.status;
        q.length_m = r.length_m;
        q.time_s = r.time_s;
        q.expanded = r.expanded;
        if (keep_turns) q.turns = std::move(r.turns);
        if (k == 0) run.ran = r.algorithm;
        run.queries.push_back(std::move(q));
        if (progress) progress(k + 1, scenarios.size());
    }
    return run;
}

BenchResult summarize(const PlannerRun& run, const std::vector<Scenario>& scenarios, const std::vector<bool>& judged,
                      double tol_rel) {
    BenchResult b;
    b.algorithm = run.algorithm;
    b.setup_s = run.setup.time_s;
    b.status_count.assign(std::size_t(PlanStatus::invalid_endpoint) + 1, 0);
    std::vector<double> times;
    double sum_ratio = 0.0, sum_time = 0.0, sum_expanded = 0.0;
    b.min_ratio = 1e300;
    for (std::size_t k = 0; k < scenarios.size() && k < run.queries.size(); ++k) {
        if (!judged.empty() && !judged[k]) continue;
        const Scenario& s = scenarios[k];
        const QueryResult& r = run.queries[k];
        ++b.scenarios;
        times.push_back(r.time_s);
        sum_time += r.time_s;
        sum_expanded += double(r.expanded);
        ++b.status_count[std::size_t(r.status)];
        if (r.status != PlanStatus::ok) {
            b.failures.push_back(k);
            continue;
        }
        ++b.solved;
        const double ratio = s.optimal_m > 0.0 ? r.length_m / s.optimal_m : (r.length_m == 0.0 ? 1.0 : 1e300);
        sum_ratio += ratio;
        b.max_ratio = std::max(b.max_ratio, ratio);
        b.min_ratio = std::min(b.min_ratio, ratio);
        if (!matches_optimum(s, r.length_m, tol_rel)) b.mismatches.push_back(k);
    }
    if (b.solved == 0) b.min_ratio = 0.0;
    if (b.scenarios > 0) {
        b.share_solved = double(b.solved) / double(b.scenarios);
        b.mean_time_s = sum_time / double(b.scenarios);
        b.mean_expanded = sum_expanded / double(b.scenarios);
        b.median_time_s = median(std::move(times));
    }
    if (b.solved > 0) b.mean_ratio = sum_ratio / double(b.solved);
    return b;
}

BenchResult run_benchmark(const Grid& grid, const std::vector<Scenario>& scenarios, Algorithm algorithm,
                          const PlanOptions& opt, double tol_rel) {
    return summarize(run_planner(grid, scenarios, algorithm, opt), scenarios, {}, tol_rel);
}

double baseline_flood_s(const Grid& grid, const std::vector<Cell>& starts) {
    if (grid.dims() == 0 || starts.empty()) return 0.0;
    std::vector<std::uint32_t> seen(grid.index_count(), 0);
    std::vector<Grid::Index> queue;
    queue.reserve(grid.free_count());
    std::ptrdiff_t off[26];
    for (int d = 0; d < grid.move_count(); ++d) off[d] = grid.move(d).offset;
    std::vector<double> times;
    std::uint32_t r = 0;
    for (const Cell& start : starts) {
        if (grid.blocked(start)) continue;
        ++r;
        const auto t0 = std::chrono::steady_clock::now();
        queue.clear();
        const Grid::Index s = grid.index(start);
        seen[s] = r;
        queue.push_back(s);
        for (std::size_t head = 0; head < queue.size(); ++head) {
            const Grid::Index i = queue[head];
            std::uint32_t mask = grid.moves_from(i);
            while (mask) {
                const int d = __builtin_ctz(mask);
                mask &= mask - 1;
                const Grid::Index n = Grid::Index(std::ptrdiff_t(i) + off[d]);
                if (seen[n] != r) {
                    seen[n] = r;
                    queue.push_back(n);
                }
            }
        }
        times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return median(std::move(times));
}

double baseline_flood_s(const Grid& grid, Cell start, int repeats) {
    return baseline_flood_s(grid, std::vector<Cell>(std::size_t(std::max(repeats, 0)), start));
}

}  // namespace ohby::plan
