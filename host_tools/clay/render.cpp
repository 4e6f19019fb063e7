#include "host_tools/clay/render.hpp"

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace clay {

namespace {

constexpr double kPi = 3.14159265358979323846;

// 5x7 glyphs, one byte per row (bit 4 = leftmost column); characters not listed draw as blanks.
struct Glyph {
  char c;
  std::array<std::uint8_t, 7> rows;
};
constexpr Glyph kFont[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}}, {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}}, {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
    {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}}, {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}}, {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
    {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}}, {'a', {0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F}},
    {'b', {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1E}}, {'c', {0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E}},
    {'d', {0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F}}, {'e', {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E}},
    {'f', {0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08}}, {'g', {0x00, 0x0F, 0x11, 0x11, 0x0F, 0x01, 0x0E}},
    {'h', {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11}}, {'i', {0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E}},
    {'k', {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12}}, {'l', {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'m', {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11}}, {'n', {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11}},
    {'o', {0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E}}, {'p', {0x00, 0x00, 0x1E, 0x11, 0x1E, 0x10, 0x10}},
    {'r', {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10}}, {'s', {0x00, 0x00, 0x0E, 0x10, 0x0E, 0x01, 0x1E}},
    {'t', {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06}}, {'u', {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D}},
    {'v', {0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04}}, {'w', {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A}},
    {'x', {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11}}, {'y', {0x00, 0x00, 0x11, 0x11, 0x0F, 0x01, 0x0E}},
    {'z', {0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F}}, {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
};

const Glyph* glyph(char c) {
  for (const auto& g : kFont)
    if (g.c == c) return &g;
  return nullptr;
}

Rgb mix(Rgb a, Rgb b, double t) {
  t = std::clamp(t, 0.0, 1.0);
  const auto m = [t](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround(x + (y - x) * t));
  };
  return {m(a.r, b.r), m(a.g, b.g), m(a.b, b.b)};
}

Rgb scale_rgb(Rgb a, double s) {
  const auto m = [s](std::uint8_t x) { return static_cast<std::uint8_t>(std::clamp(std::lround(x * s), 0L, 255L)); };
  return {m(a.r), m(a.g), m(a.b)};
}

constexpr Rgb kClay{205, 122, 82};
constexpr Rgb kClayDeep{95, 42, 28};
constexpr Rgb kFinger{30, 80, 200};
constexpr Rgb kSurface{230, 120, 20};
constexpr Rgb kForce{200, 20, 30};
constexpr Rgb kAxis{40, 40, 40};
constexpr Rgb kGrid{215, 215, 215};
constexpr Rgb kPlasticBand{252, 226, 226};

struct Vtx {
  double x, y, z;  // pixels and depth
  Rgb c;
};

class Raster {
 public:
  Raster(Image& img, int x0, int y0, int w, int h)
      : img_(img), x0_(x0), y0_(y0), w_(w), h_(h),
        z_(static_cast<size_t>(w * h), std::numeric_limits<double>::infinity()) {}

  void triangle(const Vtx& a, const Vtx& b, const Vtx& c) {
    const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (std::abs(area) < 1e-12) return;
    const int xmin = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
    const int xmax = std::min(w_ - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
    const int ymin = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
    const int ymax = std::min(h_ - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
    for (int y = ymin; y <= ymax; ++y)
      for (int x = xmin; x <= xmax; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double l0 = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) / area;
        const double l1 = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) / area;
        const double l2 = 1.0 - l0 - l1;
        if (l0 < 0 || l1 < 0 || l2 < 0) continue;
        const double z = l0 * a.z + l1 * b.z + l2 * c.z;
        double& zb = z_[static_cast<size_t>(y * w_ + x)];
        if (z >= zb) continue;
        zb = z;
        const auto ch = [&](std::uint8_t ca, std::uint8_t cb, std::uint8_t cc) {
          return static_cast<std::uint8_t>(std::clamp(std::lround(l0 * ca + l1 * cb + l2 * cc), 0L, 255L));
        };
        img_.set(x0_ + x, y0_ + y, {ch(a.c.r, b.c.r, c.c.r), ch(a.c.g, b.c.g, c.c.g), ch(a.c.b, b.c.b, c.c.b)});
      }
  }

 private:
  Image& img_;
  int x0_, y0_, w_, h_;
  std::vector<double> z_;
};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// One time plot: series of (t, value) drawn into a box, with the value range and the time range.
struct PlotBox {
  int x0, y0, w, h;
  double t0, t1, v0, v1;
  double px(double t) const { return x0 + (t - t0) / (t1 - t0) * w; }
  double py(double v) const { return y0 + h - (v - v0) / (v1 - v0) * h; }
};

void draw_frame(Image& img, const PlotBox& b, const std::string& title, const std::string& unit) {
  for (int k = 1; k < 4; ++k) {
    const double y = b.y0 + b.h * k / 4.0;
    img.line(b.x0, y, b.x0 + b.w, y, kGrid);
  }
  img.line(b.x0, b.y0, b.x0, b.y0 + b.h, kAxis);
  img.line(b.x0, b.y0 + b.h, b.x0 + b.w, b.y0 + b.h, kAxis);
  img.line(b.x0, b.y0, b.x0 + b.w, b.y0, kAxis);
  img.line(b.x0 + b.w, b.y0, b.x0 + b.w, b.y0 + b.h, kAxis);
  img.text(b.x0, b.y0 - 20, title, kAxis, 2);
  img.text(b.x0 - 70, b.y0 - 4, fmt("%.1f", b.v1), kAxis, 1);
  img.text(b.x0 - 70, b.y0 + b.h - 4, fmt("%.1f", b.v0), kAxis, 1);
  img.text(b.x0 - 70, b.y0 + b.h / 2 - 4, unit, kAxis, 1);
  img.text(b.x0 - 4, b.y0 + b.h + 8, fmt("%.1f", b.t0), kAxis, 1);
  img.text(b.x0 + b.w - 30, b.y0 + b.h + 8, fmt("%.1f s", b.t1), kAxis, 1);
}

template <class F>
void draw_series(Image& img, const PlotBox& b, std::span<const TracePoint> tr, F value, Rgb c) {
  for (size_t i = 1; i < tr.size(); ++i)
    img.line(b.px(tr[i - 1].t_s), b.py(value(tr[i - 1])), b.px(tr[i].t_s), b.py(value(tr[i])), c, 2);
}

void dashed(Image& img, double x0, double y, double x1, Rgb c) {
  for (double x = x0; x < x1; x += 12) img.line(x, y, std::min(x + 6, x1), y, c, 1);
}

}  // namespace

// ---------------------------------------------------------------------------------------- Image

Image::Image(int w, int h, Rgb fill) : w_(w), h_(h), px_(static_cast<size_t>(w * h), fill) {
  if (w <= 0 || h <= 0 || w > 8192 || h > 8192) throw std::invalid_argument("image size outside 1..8192");
}

void Image::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
  px_[static_cast<size_t>(y * w_ + x)] = c;
}

void Image::line(double x0, double y0, double x1, double y1, Rgb c, int thickness) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int n = std::max(1, static_cast<int>(std::ceil(len * 2)));
  const int r0 = -(thickness - 1) / 2, r1 = thickness / 2;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const int x = static_cast<int>(std::lround(x0 + (x1 - x0) * t));
    const int y = static_cast<int>(std::lround(y0 + (y1 - y0) * t));
    for (int dy = r0; dy <= r1; ++dy)
      for (int dx = r0; dx <= r1; ++dx) set(x + dx, y + dy, c);
  }
}

void Image::text(int x, int y, const std::string& s, Rgb c, int scale) {
  for (const char ch : s) {
    if (const Glyph* g = glyph(ch)) {
      for (int row = 0; row < 7; ++row)
        for (int col = 0; col < 5; ++col)
          if (g->rows[static_cast<size_t>(row)] & (0x10 >> col))
            for (int sy = 0; sy < scale; ++sy)
              for (int sx = 0; sx < scale; ++sx) set(x + col * scale + sx, y + row * scale + sy, c);
    }
    x += 6 * scale;
  }
}

void Image::write_png(const std::string& path) const {
  png_image im{};
  im.version = PNG_IMAGE_VERSION;
  im.width = static_cast<png_uint_32>(w_);
  im.height = static_cast<png_uint_32>(h_);
  im.format = PNG_FORMAT_RGB;
  static_assert(sizeof(Rgb) == 3, "pixels are packed RGB");
  if (!png_image_write_to_file(&im, path.c_str(), 0, px_.data(), 0, nullptr)) {
    const std::string why = im.message;
    png_image_free(&im);
    throw std::runtime_error("cannot write PNG '" + path + "': " + why);
  }
}

Image Image::read_png(const std::string& path) {
  png_image im{};
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, path.c_str()))
    throw std::runtime_error("cannot read PNG '" + path + "': " + im.message);
  im.format = PNG_FORMAT_RGB;
  Image out(static_cast<int>(im.width), static_cast<int>(im.height));
  if (!png_image_finish_read(&im, nullptr, out.px_.data(), 0, nullptr)) {
    const std::string why = im.message;
    png_image_free(&im);
    throw std::runtime_error("cannot decode PNG '" + path + "': " + why);
  }
  return out;
}

// --------------------------------------------------------------------------------------- Camera

Eigen::Vector3d Camera::project(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - center;
  return {cx_px + scale_px_per_m * d.dot(right), cy_px - scale_px_per_m * d.dot(up), d.dot(forward)};
}

Camera Camera::fit(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int w_px, int h_px, double azimuth_deg,
                   double elevation_deg) {
  Camera c;
  const double az = azimuth_deg * kPi / 180.0, el = elevation_deg * kPi / 180.0;
  const Eigen::Vector3d to_eye(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  c.right = Eigen::Vector3d::UnitY().cross(to_eye).normalized();
  c.up = to_eye.cross(c.right);
  c.forward = -to_eye;
  c.center = 0.5 * (lo + hi);
  double ex = 0.0, ey = 0.0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d p((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
    ex = std::max(ex, std::abs((p - c.center).dot(c.right)));
    ey = std::max(ey, std::abs((p - c.center).dot(c.up)));
  }
  c.scale_px_per_m = 0.45 * std::min(w_px / std::max(ex, 1e-9), h_px / std::max(ey, 1e-9));
  c.cx_px = 0.5 * w_px;
  c.cy_px = 0.5 * h_px;
  return c;
}

Camera camera_for(const NurbsVolume& vol, const RenderOptions& opt) {
  Eigen::Vector3d lo = vol.point(0), hi = vol.point(0);
  for (const auto& p : vol.points()) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Room above the block for the finger's path and the force arrow.
  hi.y() += 0.6 * (hi - lo).maxCoeff();
  return Camera::fit(lo, hi, opt.height, opt.height, opt.azimuth_deg, opt.elevation_deg);
}

// --------------------------------------------------------------------------------------- render

Image render_clay(const RenderInput& in, const RenderOptions& opt) {
  if (!in.volume) throw std::invalid_argument("render_clay: no volume");
  const NurbsVolume& vol = *in.volume;
  Image img(opt.width, opt.height);
  const int view = opt.plots ? std::min(opt.height, opt.width) : opt.width;
  const Camera cam = in.camera ? *in.camera : camera_for(vol, opt);
  Raster raster(img, 0, 0, view, opt.height);
  const Eigen::Vector3d light = Eigen::Vector3d(-0.45, 1.0, 0.7).normalized();
  const int n = std::max(2, opt.tessellation);

  // Depth tint scale: the deepest point of the top face (at least 2 mm so a flat block stays plain).
  double max_depth = 0.002;
  for (const auto& tp : in.full_trace.empty() ? in.trace : in.full_trace)
    max_depth = std::max(max_depth, in.rest_surface_m - tp.surface_m);

  std::vector<Vtx> grid(static_cast<size_t>((n + 1) * (n + 1)));
  for (int fd = 0; fd < 3; ++fd)
    for (int side = 0; side < 2; ++side) {
      std::array<int, 2> dirs{};
      for (int d = 0, k = 0; d < 3; ++d)
        if (d != fd) dirs[static_cast<size_t>(k++)] = d;
      const bool top = fd == in.face.face_dir && (side == 1) == in.face.at_max;
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          Eigen::Vector3d uvw;
          uvw[fd] = side ? vol.hi(fd) : vol.lo(fd);
          uvw[dirs[0]] = vol.lo(dirs[0]) + (vol.hi(dirs[0]) - vol.lo(dirs[0])) * i / n;
          uvw[dirs[1]] = vol.lo(dirs[1]) + (vol.hi(dirs[1]) - vol.lo(dirs[1])) * j / n;
          const NurbsVolume::Jet jt = vol.jet(uvw);
          const auto part = [&jt](int d) -> const Eigen::Vector3d& { return d == 0 ? jt.Su : d == 1 ? jt.Sv : jt.Sw; };
          Eigen::Vector3d nrm = part(dirs[0]).cross(part(dirs[1]));
          if (nrm.dot((side ? 1.0 : -1.0) * part(fd)) < 0) nrm = -nrm;
          nrm.normalize();
          Rgb base = kClay;
          if (top) base = mix(kClay, kClayDeep, (in.rest_surface_m - jt.S.y()) / max_depth);
          const double shade = 0.3 + 0.7 * std::max(0.0, nrm.dot(light));
          const Eigen::Vector3d s = cam.project(jt.S);
          grid[static_cast<size_t>(i * (n + 1) + j)] = {s.x(), s.y(), s.z(), scale_rgb(base, shade)};
        }
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const auto& a = grid[static_cast<size_t>(i * (n + 1) + j)];
          const auto& b = grid[static_cast<size_t>((i + 1) * (n + 1) + j)];
          const auto& c = grid[static_cast<size_t>((i + 1) * (n + 1) + j + 1)];
          const auto& d = grid[static_cast<size_t>(i * (n + 1) + j + 1)];
          raster.triangle(a, b, c);
          raster.triangle(a, c, d);
        }
    }

  // Finger path (its height over time at the fixed lateral position), the fingertip, the force.
  const auto p2 = [&cam](const Eigen::Vector3d& p) { return cam.project(p); };
  for (size_t i = 1; i < in.trace.size(); ++i) {
    const auto a = p2({in.finger_x_m, in.trace[i - 1].finger_m, in.finger_z_m});
    const auto b = p2({in.finger_x_m, in.trace[i].finger_m, in.finger_z_m});
    img.line(a.x(), a.y(), b.x(), b.y(), kFinger, 2);
  }
  double force_now = 0.0, t_now = 0.0;
  if (!in.trace.empty()) {
    const TracePoint& now = in.trace.back();
    force_now = now.force_n;
    t_now = now.t_s;
    const auto f = p2({in.finger_x_m, now.finger_m, in.finger_z_m});
    for (int dy = -7; dy <= 7; ++dy)
      for (int dx = -7; dx <= 7; ++dx)
        if (dx * dx + dy * dy <= 49) img.set(static_cast<int>(f.x()) + dx, static_cast<int>(f.y()) + dy, kFinger);
    if (force_now > 0.0 && in.yield_force_n > 0.0) {
      const double len_m = 0.02 * force_now / in.yield_force_n;  // 2 cm per yield force
      const auto a = p2(in.contact_point);
      const auto b = p2(in.contact_point + len_m * in.contact_normal);
      img.line(a.x(), a.y(), b.x(), b.y(), kForce, 3);
      const Eigen::Vector2d dir = Eigen::Vector2d(b.x() - a.x(), b.y() - a.y()).normalized();
      const Eigen::Vector2d side(-dir.y(), dir.x());
      for (const double s : {1.0, -1.0}) {
        const Eigen::Vector2d h = Eigen::Vector2d(b.x(), b.y()) - 12.0 * dir + s * 7.0 * side;
        img.line(b.x(), b.y(), h.x(), h.y(), kForce, 3);
      }
    }
  }
  img.text(12, 12, fmt("t = %.2f s", t_now) + fmt("   F = %.2f N", force_now) +
                       fmt("   dent = %.1f mm", 1e3 * std::max(0.0, in.rest_surface_m -
                                                                (in.trace.empty() ? in.rest_surface_m : in.trace.back().surface_m))),
           kAxis, 2);

  if (!opt.plots || opt.width - view < 200) return img;
  // Fig. 5-16: heights (finger, surface) and the contact force against time.
  const auto all = in.full_trace.empty() ? in.trace : in.full_trace;
  if (all.size() < 2) return img;
  double t0 = all.front().t_s, t1 = all.back().t_s;
  if (t1 <= t0) t1 = t0 + 1.0;
  double hmin = in.rest_surface_m, hmax = in.rest_surface_m, fmax = in.yield_force_n;
  for (const auto& tp : all) {
    hmin = std::min({hmin, tp.finger_m, tp.surface_m});
    hmax = std::max({hmax, tp.finger_m, tp.surface_m});
    fmax = std::max(fmax, tp.force_n);
  }
  const double pad = 0.05 * (hmax - hmin) + 1e-4;
  const int px0 = view + 90, pw = opt.width - px0 - 30;
  const int ph = (opt.height - 150) / 2;
  const PlotBox hb{px0, 60, pw, ph, t0, t1, 1e3 * (hmin - pad), 1e3 * (hmax + pad)};
  const PlotBox fb{px0, 60 + ph + 70, pw, ph, t0, t1, 0.0, 1.15 * fmax};
  for (const auto& tp : in.trace)  // plastic intervals shaded
    if (tp.plastic) {
      const double x = fb.px(tp.t_s);
      img.line(x, fb.y0 + 1, x, fb.y0 + fb.h - 1, kPlasticBand, 3);
    }
  draw_frame(img, hb, "height (finger blue, surface orange)", "mm");
  draw_frame(img, fb, "contact force (yield dashed)", "N");
  dashed(img, hb.x0, hb.py(1e3 * in.rest_surface_m), hb.x0 + hb.w, kAxis);
  dashed(img, fb.x0, fb.py(in.yield_force_n), fb.x0 + fb.w, kForce);
  draw_series(img, hb, in.trace, [](const TracePoint& t) { return 1e3 * t.surface_m; }, kSurface);
  draw_series(img, hb, in.trace, [](const TracePoint& t) { return 1e3 * t.finger_m; }, kFinger);
  draw_series(img, fb, in.trace, [](const TracePoint& t) { return std::max(0.0, t.force_n); }, kForce);
  return img;
}

}  // namespace clay
