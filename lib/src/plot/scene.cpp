// Scene: records collected per layer (decimated), and the auto panel choice.
#include "scene_impl.hpp"

#include <algorithm>
#include <cmath>

#include "ohby/core/error.hpp"
#include "ohby/geo/wgs84.hpp"

namespace ohby::plot {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
double opt(const std::optional<double>& v) { return v ? *v : nan; }

}  // namespace

void Track::add(double t_s, double lat_rad, double lon_rad, double h_m, double min_step_m) {
    bool moved = true;
    if (have_prev) {
        // Along-track distance: the horizontal step in the local NED frame of the previous point,
        // dN = dlat (R_N + h), dE = dlon (R_E + h) cos lat (Groves (2013) eq. 2.111 integrated
        // over one short step).
        const double dlat = lat_rad - prev_lat_rad;
        double dlon = lon_rad - prev_lon_rad;
        if (dlon > geo_pi) dlon -= 2 * geo_pi;
        if (dlon < -geo_pi) dlon += 2 * geo_pi;
        const double dn = dlat * (geo::meridian_radius_m(lat_rad) + h_m);
        const double de = dlon * (geo::transverse_radius_m(lat_rad) + h_m) * std::cos(lat_rad);
        const double step_m = std::hypot(dn, de);
        moved = step_m >= min_step_m;
        if (moved) dist_m += step_m;
    }
    have_prev = true;
    if (moved) {
        prev_lat_rad = lat_rad;
        prev_lon_rad = lon_rad;
    }
    h_min_m = std::min(h_min_m, h_m);
    h_max_m = std::max(h_max_m, h_m);
    pts.add({lat_rad, lon_rad, h_m, t_s, dist_m});
}

Scene::Scene(std::size_t max_points_per_layer) : impl_(std::make_unique<Impl>()) {
    impl_->max_points = max_points_per_layer;
}
Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

void Scene::begin_input(const std::string& label) {
    ++impl_->input_no;
    impl_->input_label = label;
}

std::vector<std::string> Scene::sources() const {
    std::vector<std::string> out;
    for (const auto& t : impl_->tracks) {
        if (std::find(out.begin(), out.end(), t.source) == out.end()) out.push_back(t.source);
    }
    return out;
}

std::string nav_layer(std::string_view source) {
    std::string id = "nav-";
    for (char c : source) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
        id += ok ? c : (c >= 'A' && c <= 'Z') ? char(c - 'A' + 'a') : '_';
    }
    return id;
}

MissionData& Scene::Impl::mission_for_waypoint(std::int64_t seq) {
    const bool restart = !missions.empty() && seq == 0 && !missions.back().wps.empty();
    if (missions.empty() || missions.back().input_no != input_no || restart) {
        missions.emplace_back();
        missions.back().input_no = input_no;
    }
    return missions.back();
}

bool Scene::add(const rec::Record& r) {
    Impl& m = *impl_;
    if (const auto* n = std::get_if<rec::Nav>(&r)) {
        auto it = std::find_if(m.tracks.begin(), m.tracks.end(), [&](const Track& t) { return t.source == n->source; });
        // Pipeline stages pass truth (and GPS fixes) through: a source already drawn from an
        // earlier input is not drawn again.
        if (it != m.tracks.end() && it->input_no != m.input_no) return false;
        if (it == m.tracks.end()) {
            m.tracks.emplace_back(n->source, m.max_points);
            m.tracks.back().input_no = m.input_no;
            it = m.tracks.end() - 1;
        }
        it->add(n->t_s, n->lat_rad, n->lon_rad, n->h_m);
        const bool bias = n->bg_x_radps || n->bg_y_radps || n->bg_z_radps || n->ba_x_mps2 || n->ba_y_mps2 || n->ba_z_mps2;
        if (bias) {
            if (!it->bias) it->bias.emplace(7, m.max_points);
            it->bias->add({n->t_s, opt(n->bg_x_radps), opt(n->bg_y_radps), opt(n->bg_z_radps), opt(n->ba_x_mps2),
                           opt(n->ba_y_mps2), opt(n->ba_z_mps2)});
        }
        return true;
    }
    if (const auto* g = std::get_if<rec::Gps>(&r)) {
        if (!m.gps) {
            m.gps.emplace("gps", m.max_points);
            m.gps->input_no = m.input_no;
        }
        if (m.gps->input_no != m.input_no) return false;  // as for nav sources: the first input's fixes
        // A step counts towards the along-track distance when it exceeds 3 horizontal sigma of
        // the fix (3 m when the fix gives none).
        const double sigma_m = g->pos_n_std_m && g->pos_e_std_m ? std::max(*g->pos_n_std_m, *g->pos_e_std_m) : 1.0;
        m.gps->add(g->t_s, g->lat_rad, g->lon_rad, g->h_m, 3.0 * sigma_m);
        return true;
    }
    if (const auto* e = std::get_if<rec::NavError>(&r)) {
        if (m.errors.empty() || m.errors.back().input_no != m.input_no) {
            m.errors.emplace_back(m.input_label, m.input_no, m.max_points);
        }
        m.errors.back().d.add({e->t_s, e->dn_m, e->de_m, e->dd_m, opt(e->pos_n_std_m), opt(e->pos_e_std_m),
                               opt(e->pos_d_std_m)});
        return true;
    }
    if (const auto* mi = std::get_if<rec::Mission>(&r)) {
        m.missions.emplace_back();
        m.missions.back().input_no = m.input_no;
        m.missions.back().mission = *mi;
        return true;
    }
    if (const auto* w = std::get_if<rec::Waypoint>(&r)) {
        MissionData& md = m.mission_for_waypoint(w->seq);
        md.wps.push_back(*w);
        if (w->inserted.value_or(false)) md.planned = true;
        return true;
    }
    if (std::get_if<rec::Plan>(&r)) {
        if (m.missions.empty() || m.missions.back().input_no != m.input_no) {
            m.missions.emplace_back();
            m.missions.back().input_no = m.input_no;
        }
        m.missions.back().planned = true;
        return false;
    }
    if (const auto* o = std::get_if<rec::Obstacle>(&r)) {
        m.obstacles.push_back(*o);
        return true;
    }
    if (const auto* z = std::get_if<rec::Nofly>(&r)) {
        m.nofly.push_back(*z);
        return true;
    }
    return false;
}

bool Scene::Impl::has_position() const {
    if (gps || !obstacles.empty() || !nofly.empty()) return true;
    for (const auto& t : tracks) {
        if (t.pts.seen()) return true;
    }
    for (const auto& md : missions) {
        if (!md.wps.empty()) return true;
    }
    return false;
}

bool Scene::Impl::height_varies() const {
    constexpr double threshold_m = 2.0;
    constexpr double inf = std::numeric_limits<double>::infinity();
    for (const auto& t : tracks) {
        if (t.h_max_m - t.h_min_m > threshold_m) return true;
    }
    for (const auto& md : missions) {
        double lo = inf, hi = -inf;
        for (std::size_t i = 0; i < md.wps.size(); ++i) {
            const double h = above_home_m(md.wps, i);
            lo = std::min(lo, h);
            hi = std::max(hi, h);
        }
        if (hi - lo > threshold_m) return true;
    }
    return false;
}

Panels Scene::auto_panels() const {
    Panels p;
    p.top = impl_->has_position();
    p.side = impl_->height_varies();
    p.errors = !impl_->errors.empty();
    for (const auto& t : impl_->tracks) p.biases = p.biases || t.bias.has_value();
    return p;
}

std::optional<Panels> parse_panels(std::string_view list) {
    if (list == "auto") return std::nullopt;
    Panels p;
    std::size_t start = 0;
    while (start <= list.size()) {
        std::size_t comma = list.find(',', start);
        if (comma == std::string_view::npos) comma = list.size();
        const std::string_view name = list.substr(start, comma - start);
        if (name == "top") {
            p.top = true;
        } else if (name == "side") {
            p.side = true;
        } else if (name == "errors") {
            p.errors = true;
        } else if (name == "biases") {
            p.biases = true;
        } else {
            throw core::UsageError("--panels", "unknown panel \"" + std::string(name) +
                                                   "\" (expected auto, or a list of top, side, errors, biases)");
        }
        start = comma + 1;
    }
    return p;
}

}  // namespace ohby::plot
