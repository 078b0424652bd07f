// elos-plan bench: planners over Moving AI scenarios, a Markdown table, the file's own faults apart.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "ohby/app/elos_plan.hpp"
#include "ohby/app/streams.hpp"
#include "ohby/core/error.hpp"
#include "ohby/core/text.hpp"
#include "ohby/io/stream.hpp"
#include "ohby/plan/bench.hpp"
#include "ohby/plan/movingai.hpp"
#include "ohby/plan/planner.hpp"

namespace ohby::app {

namespace {

constexpr double kTolRel = 1e-6;   ///< relative tolerance on an optimum (widened to its printing)
constexpr std::size_t kListed = 20;  ///< scenario lines named per message; --paths has them all

bool is_optimal_planner(plan::Algorithm a) { return a == plan::Algorithm::astar || a == plan::Algorithm::jps; }

/// "lines 3, 7 and 12" or "lines 3, 7, ... (40 in all)".
std::string line_list(const std::vector<int>& lines) {
    std::string s = lines.size() == 1 ? "line " : "lines ";
    for (std::size_t k = 0; k < lines.size() && k < kListed; ++k) s += (k ? ", " : "") + std::to_string(lines[k]);
    if (lines.size() > kListed) s += fmt::format(", ... ({} in all)", lines.size());
    return s;
}

std::string cells_text(const std::vector<plan::Cell>& cells, int dims) {
    std::string s;
    for (const plan::Cell& c : cells) {
        if (!s.empty()) s += ';';
        s += dims == 3 ? fmt::format("{} {} {}", c.x, c.y, c.z) : fmt::format("{} {}", c.x, c.y);
    }
    return s;
}

}  // namespace

int elos_bench(const ElosBenchOptions& opt, const cli::Common& common, core::Reporter& report) {
    if (opt.every < 1) throw core::UsageError("--every: must be at least 1");
    const bool three_d = core::ends_with(opt.map, ".3dmap");
    const auto t0 = std::chrono::steady_clock::now();
    const plan::Grid grid = three_d ? plan::load_movingai_3dmap(opt.map) : plan::load_movingai_map(opt.map);
    const plan::ScenarioSet set = three_d ? plan::load_movingai_3dscen(opt.scen) : plan::load_movingai_scen(opt.scen);
    const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::vector<plan::Algorithm> algos;
    if (opt.algos.empty()) {
        algos = {plan::Algorithm::elos, plan::Algorithm::elos_complete, plan::Algorithm::astar, plan::Algorithm::jps,
                 plan::Algorithm::theta};
    } else {
        for (const std::string& a : opt.algos) algos.push_back(plan::parse_algorithm(a));
    }
    const std::string name = core::base_name(opt.map);
    report.info(fmt::format("{}: map and {} scenarios loaded in {:.2f} s", name, set.scenarios.size(), load_s));

    // Sampling: every k-th line of the file, then at most N of them.
    std::vector<plan::Scenario> picked;
    for (std::size_t k = 0; k < set.scenarios.size(); k += opt.every) {
        if (opt.scenarios > 0 && picked.size() >= opt.scenarios) break;
        picked.push_back(set.scenarios[k]);
    }

    // The file's faults that need no search: those lines are not run.
    std::vector<plan::Scenario> run_set;
    std::map<plan::ScenarioFault, std::vector<int>> skipped;
    for (const plan::Scenario& s : picked) {
        std::string why;
        const plan::ScenarioFault f = plan::precheck_scenario(grid, s, name, why);
        if (f == plan::ScenarioFault::none) {
            run_set.push_back(s);
            continue;
        }
        if (skipped[f].size() < kListed) report.warn(fmt::format("{}:{}: the file's fault, not run: {}", opt.scen, s.line, why));
        skipped[f].push_back(s.line);
    }
    std::size_t n_skipped = 0;
    for (const auto& [f, lines] : skipped) n_skipped += lines.size();

    // Baseline: breadth-first floods from starts spread over the scenarios run.
    std::vector<plan::Cell> flood_starts;
    for (int k = 0; k < opt.flood && !run_set.empty(); ++k)
        flood_starts.push_back(run_set[std::size_t(k) * run_set.size() / std::size_t(opt.flood)].start);
    const double base_s = plan::baseline_flood_s(grid, flood_starts);

    plan::PlanOptions popt;
    popt.elos_weight = opt.weight;
    popt.smooth = opt.smooth;
    popt.jump_table_mib = opt.table_mib;
    std::vector<plan::PlannerRun> runs;
    for (plan::Algorithm a : algos) {
        report.info(fmt::format("running {} on {} ({} scenarios)", plan::to_string(a), name, run_set.size()));
        runs.push_back(plan::run_planner(grid, run_set, a, popt, !opt.paths.empty(), [&](std::size_t done, std::size_t total) {
            report.progress(double(done), double(total), std::string(plan::to_string(a)) + " queries");
        }));
        const plan::PrepareReport& setup = runs.back().setup;
        if (!setup.limit.empty()) report.warn(fmt::format("{}: {} on {}: {}", opt.map, plan::to_string(a), name, setup.limit));
    }

    // Judge the file where an optimal planner disagrees with it: an independent reference search
    // decides whether the file or the planner is at fault.
    std::vector<bool> judged(run_set.size(), true);
    std::vector<plan::ScenarioFault> fault(run_set.size(), plan::ScenarioFault::none);
    std::vector<double> reference(run_set.size(), std::nan(""));
    std::map<plan::ScenarioFault, std::vector<int>> file_faults;
    for (std::size_t k = 0; k < run_set.size(); ++k) {
        const plan::Scenario& s = run_set[k];
        bool disagrees = false;
        for (const plan::PlannerRun& r : runs)
            if (is_optimal_planner(r.algorithm)) {
                const plan::QueryResult& q = r.queries[k];
                disagrees = disagrees || !q.ok() || !plan::matches_optimum(s, q.length_m, kTolRel);
            }
        if (!disagrees) continue;
        reference[k] = plan::reference_length_m(grid, s.start, s.goal);
        std::string why;
        const plan::ScenarioFault f = plan::judge_optimum(s, reference[k], kTolRel, why);
        if (f == plan::ScenarioFault::none) continue;
        fault[k] = f;
        judged[k] = false;
        if (file_faults[f].size() < kListed) report.warn(fmt::format("{}:{}: the file's fault: {}", opt.scen, s.line, why));
        file_faults[f].push_back(s.line);
    }
    std::size_t n_file_faults = 0;
    for (const auto& [f, lines] : file_faults) n_file_faults += lines.size();

    // The table.
    io::Output table(common.output);
    table.write(fmt::format("map {}: {} x {}{}, {} free cells, {} scenarios", name, grid.width(), grid.height(),
                            three_d ? fmt::format(" x {}", grid.depth()) : std::string(), grid.free_count(),
                            set.scenarios.size()));
    if (picked.size() != set.scenarios.size())
        table.write(fmt::format(", {} run (every {}{})", picked.size(), opt.every,
                                opt.scenarios > 0 ? fmt::format(", at most {}", opt.scenarios) : std::string()));
    if (n_skipped + n_file_faults > 0)
        table.write(fmt::format(", {} the file's fault (not judged)", n_skipped + n_file_faults));
    table.write("\n\n");
    table.write("| algo | solved | mean len/opt | max len/opt | not optimal | median ms | mean ms | median / flood | set-up ms |\n"
                "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    if (base_s > 0.0)
        table.write(fmt::format("| baseline: BFS flood (median of {}) | - | - | - | - | {:.4f} | {:.4f} | 1 | - |\n",
                                flood_starts.size(), 1e3 * base_s, 1e3 * base_s));
    int status = 0;
    std::vector<std::string> notes;
    for (const plan::PlannerRun& r : runs) {
        const plan::BenchResult b = plan::summarize(r, run_set, judged, kTolRel);
        std::string label = plan::to_string(r.algorithm);
        if (r.ran != r.algorithm) label += fmt::format(" (runs {})", plan::to_string(r.ran));
        if (!r.setup.limit.empty()) label += " (capped)";
        table.write(fmt::format("| {} | {:.1f}% | {:.4f} | {:.4f} | {} | {:.4f} | {:.4f} | {} | {:.1f} |\n", label,
                                100.0 * b.share_solved, b.mean_ratio, b.max_ratio, b.mismatches.size(), 1e3 * b.median_time_s,
                                1e3 * b.mean_time_s, base_s > 0.0 ? fmt::format("{:.3g}", b.median_time_s / base_s) : "-",
                                1e3 * b.setup_s));
        if (!r.setup.limit.empty()) notes.push_back(fmt::format("{}: {}", plan::to_string(r.algorithm), r.setup.limit));
        // The scenarios each planner did not solve or solved longer/shorter than the optimum.
        std::vector<int> failed, off;
        for (std::size_t k : b.failures) failed.push_back(run_set[k].line);
        for (std::size_t k : b.mismatches) off.push_back(run_set[k].line);
        const bool optimal = is_optimal_planner(r.algorithm);
        // An optimal planner must also match the reference where the file was at fault.
        std::vector<int> off_reference;
        if (optimal)
            for (std::size_t k = 0; k < run_set.size(); ++k) {
                if (judged[k]) continue;
                const plan::QueryResult& q = r.queries[k];
                const bool ok = std::isfinite(reference[k]) ? q.ok() && std::fabs(q.length_m - reference[k]) <= 1e-9 * std::max(1.0, reference[k])
                                                            : q.status == plan::PlanStatus::no_path;
                if (!ok) off_reference.push_back(run_set[k].line);
            }
        const auto say = [&](const std::string& m) { optimal ? report.warn(m) : report.info(m); };
        if (!failed.empty()) say(fmt::format("{}: {}: no path at {}", opt.scen, plan::to_string(r.algorithm), line_list(failed)));
        if (!off.empty())
            say(fmt::format("{}: {}: length differs from the optimum at {}", opt.scen, plan::to_string(r.algorithm), line_list(off)));
        if (!off_reference.empty())
            report.warn(fmt::format("{}: {}: length differs from the reference search at {}", opt.scen, plan::to_string(r.algorithm),
                                    line_list(off_reference)));
        if (optimal && (!failed.empty() || !off.empty() || !off_reference.empty())) {
            report.warn(fmt::format("{}: {} missed {} optimum(s) and failed {} of {} scenario(s) the file states consistently",
                                    name, plan::to_string(r.algorithm), off.size() + off_reference.size(), failed.size(),
                                    run_set.size()));
            status = 1;
        }
    }
    for (const std::string& n : notes) table.write(fmt::format("\n{}\n", n));
    table.close();
    if (n_skipped + n_file_faults > 0) {
        std::string what;
        for (const auto* m : {&skipped, &file_faults})
            for (const auto& [f, lines] : *m) what += fmt::format("{}{} {}", what.empty() ? "" : ", ", lines.size(), plan::to_string(f));
        report.warn(fmt::format("{}: {} scenario(s) are the file's fault ({}), not the planners'", opt.scen,
                                n_skipped + n_file_faults, what));
    }

    // Every path as a record.
    if (!opt.paths.empty()) {
        cli::Common pc = common;
        pc.output = opt.paths;
        pc.out_format = "auto";
        Output out = open_output(pc, "elos-plan", "bench_path");
        for (const plan::PlannerRun& r : runs)
            for (std::size_t k = 0; k < run_set.size(); ++k) {
                const plan::Scenario& s = run_set[k];
                const plan::QueryResult& q = r.queries[k];
                rec::BenchPath p;
                p.map = name;
                p.line = s.line;
                p.algo = plan::to_string(r.algorithm);
                p.status = plan::wire_status(q.status);
                p.start_x = s.start.x;
                p.start_y = s.start.y;
                p.goal_x = s.goal.x;
                p.goal_y = s.goal.y;
                if (three_d) {
                    p.start_z = s.start.z;
                    p.goal_z = s.goal.z;
                }
                p.optimal_m = s.optimal_m;
                if (q.ok()) {
                    p.length_m = q.length_m;
                    if (judged[k]) p.optimal = plan::matches_optimum(s, q.length_m, kTolRel);
                    p.path_cells = cells_text(q.turns, grid.dims());
                }
                if (fault[k] != plan::ScenarioFault::none) p.fault = plan::to_string(fault[k]);
                p.expanded = std::int64_t(q.expanded);
                p.time_s = q.time_s;
                out.writer->write(rec::Record(std::move(p)));
            }
        out.writer->finish();
        out.out->close();
    }
    return status;
}

}  // namespace ohby::app
