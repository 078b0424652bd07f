// Min/max-preserving bucket decimation (see decimate.hpp).
#include "ohby/plot/decimate.hpp"

#include <algorithm>
#include <cmath>

namespace ohby::plot {

namespace {

/// b replaces a as a minimum: b is a number and a is absent or larger.
bool lower(double a, double b) { return !std::isnan(b) && (std::isnan(a) || b < a); }
bool higher(double a, double b) { return !std::isnan(b) && (std::isnan(a) || b > a); }

}  // namespace

Decimator::Decimator(std::size_t dims, std::size_t max_points)
    : dims_(dims), max_(std::max<std::size_t>(max_points, 4 * (2 + 2 * dims))),
      slots_(2 + 2 * dims), slot_pts_((2 + 2 * dims) * dims) {}

void Decimator::open_bucket(const double* p, std::size_t index) {
    open_ = true;
    open_bucket_ = index / stride_;
    for (std::size_t s = 0; s < slots_.size(); ++s) {
        slots_[s] = {index, true};
        std::copy(p, p + dims_, slot_pts_.begin() + static_cast<std::ptrdiff_t>(s * dims_));
    }
}

void Decimator::update_open(const double* p, std::size_t index) {
    auto set = [&](std::size_t s) {
        slots_[s] = {index, true};
        std::copy(p, p + dims_, slot_pts_.begin() + static_cast<std::ptrdiff_t>(s * dims_));
    };
    set(1);  // last
    for (std::size_t d = 0; d < dims_; ++d) {
        if (lower(slot_pts_[(2 + 2 * d) * dims_ + d], p[d])) set(2 + 2 * d);
        if (higher(slot_pts_[(3 + 2 * d) * dims_ + d], p[d])) set(3 + 2 * d);
    }
}

void Decimator::open_points(std::vector<std::size_t>& idx, std::vector<double>& pts) const {
    std::vector<std::size_t> order(slots_.size());
    for (std::size_t s = 0; s < order.size(); ++s) order[s] = s;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return slots_[a].index < slots_[b].index; });
    bool any = false;
    std::size_t prev = 0;
    for (std::size_t s : order) {
        if (any && slots_[s].index == prev) continue;
        any = true;
        prev = slots_[s].index;
        idx.push_back(prev);
        pts.insert(pts.end(), slot_pts_.begin() + static_cast<std::ptrdiff_t>(s * dims_),
                   slot_pts_.begin() + static_cast<std::ptrdiff_t>((s + 1) * dims_));
    }
}

void Decimator::close_bucket(std::size_t next_index) {
    if (!open_) return;
    open_points(kept_idx_, kept_);
    open_ = false;
    if (kept_idx_.size() > max_) compact(next_index);
}

void Decimator::compact(std::size_t next_index) {
    // Double the stride until the kept points fit in half the limit, so compaction is rare
    // (amortised O(1) per point). Re-bucketing the kept points keeps every bucket's extremes.
    while (kept_idx_.size() > max_ / 2) {
        if (open_) open_points(kept_idx_, kept_);
        stride_ *= 2;
        std::vector<double> pts;
        std::vector<std::size_t> idx;
        pts.reserve(kept_.size());
        idx.reserve(kept_idx_.size());
        std::swap(pts, kept_);
        std::swap(idx, kept_idx_);
        open_ = false;
        for (std::size_t i = 0; i < idx.size(); ++i) {
            const double* p = pts.data() + i * dims_;
            if (open_ && idx[i] / stride_ == open_bucket_) {
                update_open(p, idx[i]);
            } else {
                if (open_) open_points(kept_idx_, kept_);
                open_bucket(p, idx[i]);
            }
        }
        // The last bucket stays open when the next point falls into it under the new stride.
        if (open_ && next_index / stride_ != open_bucket_) {
            open_points(kept_idx_, kept_);
            open_ = false;
        }
    }
}

void Decimator::add(const double* p) {
    const std::size_t index = seen_++;
    if (open_ && index / stride_ == open_bucket_) {
        update_open(p, index);
        return;
    }
    close_bucket(index);
    if (open_ && index / stride_ == open_bucket_) {  // compaction reopened the current bucket
        update_open(p, index);
        return;
    }
    open_bucket(p, index);
}

std::size_t Decimator::size() const {
    std::vector<std::size_t> idx;
    std::vector<double> pts;
    if (open_) open_points(idx, pts);
    return kept_idx_.size() + idx.size();
}

std::vector<double> Decimator::points() const {
    std::vector<double> pts = kept_;
    std::vector<std::size_t> idx;
    if (open_) open_points(idx, pts);
    return pts;
}

std::vector<std::size_t> Decimator::indices() const {
    std::vector<std::size_t> idx = kept_idx_;
    std::vector<double> pts;
    if (open_) open_points(idx, pts);
    return idx;
}

}  // namespace ohby::plot
