// track-plot: read every input into a plot::Scene (bounded memory), render the SVG, convert to PNG.
#include "ohby/app/track_plot.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include <fmt/format.h>

#include "ohby/app/streams.hpp"
#include "ohby/core/error.hpp"
#include "ohby/core/text.hpp"
#include "ohby/io/stream.hpp"
#include "ohby/plan/geojson.hpp"
#include "ohby/plot/plot.hpp"

namespace ohby::app {

namespace {

/// The input's name in the plot: its file name, "stdin" for -.
std::string input_name(const std::string& path) { return path == "-" ? std::string("stdin") : core::base_name(path); }

/// Obstacles and zones of a GeoJSON file as records (polygons and discs, heights rel. home).
void add_geojson(plot::Scene& scene, const std::string& path) {
    for (const plan::Shape& sh : plan::load_geojson(path)) {
        auto bottom = std::isfinite(sh.bottom_m) ? std::optional<double>(sh.bottom_m) : std::nullopt;
        auto top = std::isfinite(sh.top_m) ? std::optional<double>(sh.top_m) : std::nullopt;
        if (sh.kind == plan::Shape::Kind::obstacle) {
            for (const auto& ring : sh.polygons) {
                rec::Obstacle o;
                for (const auto& v : ring) o.polygon.push_back({v.lat_rad, v.lon_rad});
                o.bottom_m = bottom;
                o.top_m = top;
                scene.add(rec::Record(o));
            }
            if (sh.centre) {
                rec::Obstacle o;
                o.lat_rad = sh.centre->lat_rad;
                o.lon_rad = sh.centre->lon_rad;
                o.radius_m = sh.radius_m;
                o.bottom_m = bottom;
                o.top_m = top;
                scene.add(rec::Record(o));
            }
        } else {
            for (const auto& ring : sh.polygons) {
                rec::Nofly z;
                for (const auto& v : ring) z.polygon.push_back({v.lat_rad, v.lon_rad});
                z.bottom_m = bottom;
                z.top_m = top;
                z.strict = sh.strict;
                scene.add(rec::Record(z));
            }
        }
    }
}

/// The executable `name` on PATH, or empty.
std::string find_program(const std::string& name) {
    const char* path = std::getenv("PATH");
    std::string dirs = path ? path : "/usr/bin:/bin";
    std::size_t start = 0;
    while (start <= dirs.size()) {
        std::size_t colon = dirs.find(':', start);
        if (colon == std::string::npos) colon = dirs.size();
        std::string dir = dirs.substr(start, colon - start);
        if (dir.empty()) dir = ".";
        const std::string full = dir + "/" + name;
        struct stat st {};
        if (::stat(full.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(full.c_str(), X_OK) == 0) return full;
        start = colon + 1;
    }
    return {};
}

/// Runs argv[0] with its output discarded (shown with -v); returns its exit status.
int run_program(const std::vector<std::string>& argv, bool show_output, double timeout_s) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) throw core::IoError(fmt::format("cannot start {}: fork failed", argv[0]));
    if (pid == 0) {
        if (!show_output) {
            const int null = ::open("/dev/null", O_RDWR);
            if (null >= 0) {
                ::dup2(null, 0);
                ::dup2(null, 1);
                ::dup2(null, 2);
            }
        }
        ::setpgid(0, 0);
        ::execv(args[0], args.data());
        ::_exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int status = 0;
    for (;;) {
        const pid_t r = ::waitpid(pid, &status, WNOHANG);
        if (r == pid) break;
        if (r < 0) throw core::IoError(fmt::format("waiting for {} failed", argv[0]));
        if (std::chrono::steady_clock::now() > deadline) {
            ::kill(-pid, SIGKILL);
            ::waitpid(pid, &status, 0);
            throw core::TimeoutError(fmt::format("{} did not finish within {:g} s", argv[0], timeout_s));
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

std::string file_url(const std::string& path) {
    std::string abs = std::filesystem::absolute(path).lexically_normal().string();
    std::string url = "file://";
    for (unsigned char c : abs) {
        if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~') {
            url += char(c);
        } else {
            url += fmt::format("%{:02X}", c);
        }
    }
    return url;
}

}  // namespace

void svg_to_png(const std::string& svg_path, const std::string& png_path, int width_px, int height_px,
                const std::string& with, core::Reporter& report) {
    std::string rsvg, chromium;
    if (with == "auto" || with == "rsvg-convert") rsvg = find_program("rsvg-convert");
    if (rsvg.empty() && (with == "auto" || with == "chromium")) {
        for (const char* name : {"chromium", "chromium-browser", "google-chrome", "google-chrome-stable"}) {
            chromium = find_program(name);
            if (!chromium.empty()) break;
        }
    }
    if (rsvg.empty() && chromium.empty()) {
        throw core::UnavailableError(
            "--png", with == "rsvg-convert" ? "rsvg-convert is not installed (Debian package librsvg2-bin)"
                     : with == "chromium"   ? "chromium is not installed (Debian package chromium)"
                                            : "neither rsvg-convert (Debian package librsvg2-bin) nor chromium is "
                                              "installed: cannot write a PNG");
    }
    // Start from a fresh file so a failed run cannot leave an old picture behind.
    std::error_code ec;
    std::filesystem::remove(png_path, ec);
    {
        io::Output probe(png_path);  // core::CantCreateError when the PNG cannot be created
        probe.close();
    }
    const bool show = false;
    int status = 0;
    std::string program;
    if (!rsvg.empty()) {
        program = "rsvg-convert";
        report.info(fmt::format("rendering {} with {}", png_path, rsvg));
        status = run_program({rsvg, "--format=png", fmt::format("--width={}", width_px),
                              fmt::format("--height={}", height_px), "--background-color=white",
                              "--output=" + png_path, svg_path},
                             show, 120);
    } else {
        program = "chromium";
        report.info(fmt::format("rendering {} with {}", png_path, chromium));
        char dir_template[] = "/tmp/track-plot-chromium-XXXXXX";
        const char* dir = ::mkdtemp(dir_template);
        if (!dir) throw core::CantCreateError("cannot create a temporary profile directory for chromium");
        const std::string abs_png = std::filesystem::absolute(png_path).string();
        try {
            status = run_program({chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                                  "--no-first-run", "--disable-background-networking", "--disable-component-update",
                                  "--disable-sync", "--hide-scrollbars", std::string("--user-data-dir=") + dir,
                                  "--screenshot=" + abs_png, fmt::format("--window-size={},{}", width_px, height_px),
                                  file_url(svg_path)},
                                 show, 120);
        } catch (...) {
            std::filesystem::remove_all(dir, ec);
            throw;
        }
        std::filesystem::remove_all(dir, ec);
    }
    const auto size = std::filesystem::file_size(png_path, ec);
    if (status != 0 || ec || size == 0) {
        throw core::CantCreateError(png_path, fmt::format("{} failed (exit status {}) and wrote no picture", program, status));
    }
}

int track_plot(const TrackPlotOptions& opt, const cli::Common& common, core::Reporter& report) {
    if (opt.width_px < 400 || opt.width_px > 20000) {
        throw core::UsageError(fmt::format("--width-px {}: expected 400 to 20000", opt.width_px));
    }
    if (opt.height_px != 0 && (opt.height_px < 200 || opt.height_px > 20000)) {
        throw core::UsageError(fmt::format("--height-px {}: expected 0 (auto) or 200 to 20000", opt.height_px));
    }
    if (opt.max_points < 100) throw core::UsageError(fmt::format("--max-points {}: expected at least 100", opt.max_points));
    if (opt.png_with != "auto" && opt.png_with != "rsvg-convert" && opt.png_with != "chromium") {
        throw core::UsageError(fmt::format("--png-with {}: expected auto, rsvg-convert or chromium", opt.png_with));
    }
    if (opt.from_s && opt.to_s && !(*opt.to_s > *opt.from_s)) {
        throw core::UsageError(fmt::format("--to-s {} is not after --from-s {}", *opt.to_s, *opt.from_s));
    }
    plot::PlotOptions po;
    po.panels = plot::parse_panels(opt.panels);
    po.width_px = opt.width_px;
    po.height_px = opt.height_px;

    const std::vector<std::string> inputs = opt.inputs.empty() ? std::vector<std::string>{common.input} : opt.inputs;
    plot::Scene scene(opt.max_points);
    std::size_t skipped = 0, records = 0;
    for (const std::string& f : opt.obstacles) {
        if (core::ends_with(f, ".geojson")) {
            add_geojson(scene, f);
            continue;
        }
        Input in = open_input(f, common, report);
        rec::Record r;
        while (in.reader->next(r)) {
            if (std::holds_alternative<rec::Obstacle>(r) || std::holds_alternative<rec::Nofly>(r)) scene.add(r);
        }
        skipped += in.reader->skipped();
    }
    std::string names;
    for (const std::string& f : inputs) {
        Input in = open_input(f, common, report);
        scene.begin_input(input_name(f));
        rec::Record r;
        while (in.reader->next(r)) {
            if (opt.from_s || opt.to_s) {
                std::optional<double> t = rec::time_of(r);
                if (const auto* e = std::get_if<rec::NavError>(&r)) t = e->t_s;
                if (t && ((opt.from_s && *t < *opt.from_s) || (opt.to_s && *t > *opt.to_s))) continue;
            }
            scene.add(r);
            if ((++records & 0xffff) == 0) report.progress(double(records), 0, "records");
        }
        skipped += in.reader->skipped();
        names += (names.empty() ? "" : ", ") + input_name(f);
    }
    po.title = opt.title ? *opt.title : names;
    const std::string svg = scene.render(po);
    const plot::Panels drawn = po.panels ? *po.panels : scene.auto_panels();
    report.info(fmt::format("{} records read; panels:{}{}{}{}", records, drawn.top ? " top" : "", drawn.side ? " side" : "",
                            drawn.errors ? " errors" : "", drawn.biases ? " biases" : ""));

    {
        io::Output out(opt.svg);
        out.write(svg);
        out.close();
    }
    if (!opt.png.empty()) {
        // The document's size, as written in its <svg> element.
        int w = opt.width_px, h = opt.height_px;
        const std::size_t root = svg.find("<svg");
        auto attribute = [&](const char* name, int& value) {
            const std::size_t end = svg.find('>', root);
            const std::size_t at = svg.find(name, root);
            if (root == std::string::npos || at == std::string::npos || at > end) return;
            value = static_cast<int>(std::lround(std::strtod(svg.c_str() + at + std::strlen(name), nullptr)));
        };
        attribute(" width=\"", w);
        attribute(" height=\"", h);
        std::string svg_path = opt.svg;
        std::string temp;
        if (opt.svg == "-") {
            char tmpl[] = "/tmp/track-plot-XXXXXX.svg";
            const int fd = ::mkstemps(tmpl, 4);
            if (fd < 0) throw core::CantCreateError("cannot create a temporary SVG file for the PNG");
            ::close(fd);
            temp = svg_path = tmpl;
            io::Output out(temp);
            out.write(svg);
            out.close();
        }
        try {
            svg_to_png(svg_path, opt.png, w, h, opt.png_with, report);
        } catch (...) {
            if (!temp.empty()) ::unlink(temp.c_str());
            throw;
        }
        if (!temp.empty()) ::unlink(temp.c_str());
    }
    if (skipped) report.warn(fmt::format("{} record(s) skipped", skipped));
    return finish_status(skipped);
}

}  // namespace ohby::app
