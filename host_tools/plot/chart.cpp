#include "host_tools/plot/chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace plot {

namespace {

constexpr int kLeft = 90, kRight = 30, kTitleRow = 28, kBelow = 34, kTop = 34;

int decimals_for(double step) {
  if (!(step > 0)) return 0;
  return std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 9);
}

std::string tick_label(double v, double step) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals_for(step), std::fabs(v) < 1e-12 * step ? 0.0 : v);
  return buf;
}

}  // namespace

std::string format(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return out;
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0) * mag;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) out.push_back(v);
  return out;
}

void y_range(const Panel& p, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (const Series& s : p.series)
    for (double v : s.y)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  for (double v : p.levels)
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (p.zero_based) lo = std::min(lo, 0.0), hi = std::max(hi, 0.0);
  if (!std::isfinite(lo)) lo = -1.0, hi = 1.0;  // nothing to show
  if (hi - lo < 1e-12 * std::max(1.0, std::fabs(hi))) {
    const double d = std::fabs(hi) > 0 ? 0.1 * std::fabs(hi) : 1.0;
    lo -= d;
    hi += d;
  }
  const double pad = 0.05 * (hi - lo);
  if (!(p.zero_based && lo == 0.0)) lo -= pad;
  hi += pad;
}

void draw_frame(Image& img, const Box& b, const std::string& title, const std::string& unit,
                const std::string& x_unit) {
  const std::vector<double> yt = nice_ticks(b.y_lo, b.y_hi);
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : b.y_hi - b.y_lo;
  for (double v : yt) {
    const double y = b.py(v);
    img.line(b.x0, y, b.x0 + b.w, y, kGrid);
    const std::string s = tick_label(v, ystep);
    img.text(b.x0 - 8 - Image::text_width(s), static_cast<int>(std::lround(y)) - 3, s, kAxis);
  }
  const std::vector<double> xt = nice_ticks(b.x_lo, b.x_hi, 8);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : b.x_hi - b.x_lo;
  for (double v : xt) {
    const double x = b.px(v);
    img.line(x, b.y0, x, b.y0 + b.h, kGrid);
    const std::string s = tick_label(v, xstep);
    img.text(static_cast<int>(std::lround(x)) - Image::text_width(s) / 2, b.y0 + b.h + 8, s, kAxis);
  }
  img.line(b.x0, b.y0, b.x0, b.y0 + b.h, kAxis);
  img.line(b.x0, b.y0 + b.h, b.x0 + b.w, b.y0 + b.h, kAxis);
  img.line(b.x0, b.y0, b.x0 + b.w, b.y0, kAxis);
  img.line(b.x0 + b.w, b.y0, b.x0 + b.w, b.y0 + b.h, kAxis);
  // The units go where no tick label is: the y unit in the title ("coil force [N]"), the x unit
  // centred under the tick labels' row.
  img.text(b.x0, b.y0 - 22, unit.empty() ? title : title + " [" + unit + "]", kAxis, 2);
  const std::string xl = x_unit.empty() ? std::string() : "[" + x_unit + "]";
  img.text(b.x0 + (b.w - Image::text_width(xl)) / 2, b.y0 + b.h + 20, xl, kAxis);
}

void draw_polyline(Image& img, const Box& b, std::span<const double> x, std::span<const double> y, Rgb c,
                   int thickness) {
  const std::size_t n = std::min(x.size(), y.size());
  for (std::size_t i = 1; i < n; ++i) {
    if (!std::isfinite(x[i - 1]) || !std::isfinite(y[i - 1]) || !std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    img.line(b.px(x[i - 1]), b.py(y[i - 1]), b.px(x[i]), b.py(y[i]), c, thickness);
  }
}

void dashed_hline(Image& img, double x0, double y, double x1, Rgb c) {
  for (double x = x0; x < x1; x += 12) img.line(x, y, std::min(x + 6, x1), y, c, 1);
}

Chart render_chart(const std::vector<Panel>& panels, const ChartOptions& opt) {
  if (panels.empty()) throw std::invalid_argument("render_chart: no panels");
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  for (const Panel& p : panels)
    for (const Series& s : p.series) {
      if (s.x.size() != s.y.size()) throw std::invalid_argument("render_chart: series '" + s.name + "': x and y differ in length");
      for (double v : s.x)
        if (std::isfinite(v)) x_lo = std::min(x_lo, v), x_hi = std::max(x_hi, v);
    }
  if (!std::isfinite(x_lo)) x_lo = 0.0, x_hi = 1.0;
  if (!(x_hi > x_lo)) x_hi = x_lo + 1.0;
  const int top = opt.title.empty() ? 10 : kTop;
  const int per = kTitleRow + opt.panel_height + kBelow;
  Chart c{Image(opt.width, top + static_cast<int>(panels.size()) * per + 6), {}};
  Image& img = c.image;
  if (!opt.title.empty()) img.text(12, 10, opt.title, kAxis, 2);
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const Panel& p = panels[i];
    Box b;
    b.x0 = kLeft;
    b.y0 = top + static_cast<int>(i) * per + kTitleRow;
    b.w = opt.width - kLeft - kRight;
    b.h = opt.panel_height;
    b.x_lo = x_lo;
    b.x_hi = x_hi;
    y_range(p, b.y_lo, b.y_hi);
    for (const Band& band : p.bands) {
      const double a = std::clamp(b.px(band.x0), double(b.x0), double(b.x0 + b.w));
      const double e = std::clamp(b.px(band.x1), double(b.x0), double(b.x0 + b.w));
      for (int x = static_cast<int>(std::lround(a)); x <= static_cast<int>(std::lround(e)); ++x)
        img.line(x, b.y0 + 1, x, b.y0 + b.h - 1, band.color);
    }
    draw_frame(img, b, p.title, p.unit, opt.x_unit);
    for (double v : p.levels) dashed_hline(img, b.x0, b.py(v), b.x0 + b.w, kAxis);
    // Legend in the title row, right-aligned: a swatch and the name of each series.
    int lx = b.x0 + b.w;
    for (auto it = p.series.rbegin(); it != p.series.rend(); ++it) {
      lx -= Image::text_width(it->name) + 26;
      for (int dy = 0; dy < 8; ++dy) img.line(lx, b.y0 - 14 + dy, lx + 12, b.y0 - 14 + dy, it->color);
      img.text(lx + 16, b.y0 - 14, it->name, kAxis);
    }
    for (const Series& s : p.series) draw_polyline(img, b, s.x, s.y, s.color);
    c.boxes.push_back(b);
  }
  return c;
}

}  // namespace plot
