#include "lgl/guidance/measure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace lgl::guidance {

namespace {

struct Line {
  double c;  ///< value at u = 0 [m]
  double m;  ///< slope [m/s]
  double at(double u) const { return c + m * u; }
};

// Breakpoints in (0, width) of the lower envelope min_i lines[i](u), appended to `out`.
// Walks the envelope from u = 0: each step moves to a line of strictly smaller slope, so it ends.
void lower_envelope_breakpoints(const std::vector<Line>& lines, double width, std::vector<double>& out) {
  std::size_t cur = 0;
  for (std::size_t j = 1; j < lines.size(); ++j)
    if (lines[j].c < lines[cur].c || (lines[j].c == lines[cur].c && lines[j].m < lines[cur].m)) cur = j;
  double x = 0.0;
  for (;;) {
    double best_x = width;
    std::size_t best = lines.size();
    for (std::size_t j = 0; j < lines.size(); ++j) {
      if (!(lines[j].m < lines[cur].m)) continue;
      const double xj = (lines[j].c - lines[cur].c) / (lines[cur].m - lines[j].m);
      if (xj > x && (xj < best_x || (xj == best_x && best < lines.size() && lines[j].m < lines[best].m))) {
        best_x = xj;
        best = j;
      }
    }
    if (best == lines.size()) return;
    out.push_back(best_x);
    cur = best;
    x = best_x;
  }
}

// ∫_0^h max(0, linear from w0 to w1).
double positive_part_integral(double w0, double w1, double h) {
  if (w0 >= 0.0 && w1 >= 0.0) return 0.5 * (w0 + w1) * h;
  if (w0 <= 0.0 && w1 <= 0.0) return 0.0;
  const double pos = std::max(w0, w1);
  return 0.5 * pos * pos / std::abs(w1 - w0) * h;
}

}  // namespace

double measure(const GuidanceArea& a, const GuidanceArea& b) {
  const double l_overlap = std::min(a.l_max(), b.l_max()) - std::max(a.l_min(), b.l_min());
  if (!(l_overlap > 0.0)) return 0.0;
  const GuidanceParams& pa = a.params();
  const GuidanceParams& pb = b.params();
  const double t_start = std::max(a.origin_time() + pa.t_min, b.origin_time() + pb.t_min);
  const double t_end = std::min(a.origin_time() + pa.t_max, b.origin_time() + pb.t_max);
  const double v_lo = std::max(pa.v_min, pb.v_min);
  const double v_hi = std::min(pa.v_max, pb.v_max);
  if (!(t_end > t_start) || !(v_hi > v_lo)) return 0.0;
  const double width = t_end - t_start;

  std::vector<Line> upper, lower, neg_lower;
  std::vector<double> points;
  upper.reserve(a.bounds().size() + b.bounds().size());
  lower.reserve(upper.capacity());
  neg_lower.reserve(upper.capacity());
  double total = 0.0;
  for_each_speed_node(v_lo, v_hi, std::min(pa.measure_dv, pb.measure_dv), [&](double v, double weight) {
    upper.clear();
    lower.clear();
    // Put both areas on the common clock u = T - t_start: tau_area = u + (t_start - origin).
    for (const GuidanceArea* area : {&a, &b}) {
      const double shift = t_start - area->origin_time();
      for (const SBound& bound : area->bounds()) {
        const Line line{bound.at(shift, v, area->rss_params()), bound.speed};
        (bound.side == SBound::Side::kUpper ? upper : lower).push_back(line);
      }
    }
    points.assign({0.0, width});
    if (!upper.empty() && !lower.empty()) {
      lower_envelope_breakpoints(upper, width, points);
      neg_lower.clear();
      for (const Line& l : lower) neg_lower.push_back({-l.c, -l.m});
      lower_envelope_breakpoints(neg_lower, width, points);
    }
    std::sort(points.begin(), points.end());
    auto overlap = [&](double u) {
      double hi = std::numeric_limits<double>::infinity();
      double lo = -hi;
      for (const Line& l : upper) hi = std::min(hi, l.at(u));
      for (const Line& l : lower) lo = std::max(lo, l.at(u));
      return hi - lo;
    };
    double integral = 0.0;
    double w_prev = overlap(points[0]);
    for (std::size_t i = 1; i < points.size(); ++i) {
      const double h = points[i] - points[i - 1];
      if (!(h > 0.0)) continue;
      const double w = overlap(points[i]);
      integral += positive_part_integral(w_prev, w, h);
      w_prev = w;
    }
    total += weight * integral;
  });
  return l_overlap * total;
}

double measure(const GuidanceArea& a) { return measure(a, a); }

}  // namespace lgl::guidance
