#include "host_tools/hapticctl/sources.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "host_tools/clay/clay_source.hpp"

namespace hapticctl {
namespace {

std::vector<double> numbers(const std::string& spec, std::size_t skip, std::size_t min_n, std::size_t max_n,
                            const char* usage) {
  std::vector<double> v;
  std::stringstream ss(spec.substr(skip));
  std::string item;
  while (std::getline(ss, item, ':')) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(d)) throw std::runtime_error("bad number '" + item + "' in " + spec + " (" + usage + ")");
    v.push_back(d);
  }
  if (v.size() < min_n || v.size() > max_n) throw std::runtime_error(spec + ": expected " + usage);
  return v;
}

class Sine final : public SurfaceSource {
 public:
  Sine(double a, double f, double o) : a_(a), w_(2 * M_PI * f), o_(o) {}
  bool next(double t, const FingerFeedback&, double& pos, double& vel) override {
    pos = o_ + a_ * std::sin(w_ * t);
    vel = a_ * w_ * std::cos(w_ * t);
    return true;
  }

 private:
  double a_, w_, o_;
};

class Ramp final : public SurfaceSource {
 public:
  Ramp(double from, double to, double dur) : from_(from), to_(to), dur_(dur) {}
  bool next(double t, const FingerFeedback&, double& pos, double& vel) override {
    if (t >= dur_) {
      pos = to_;
      vel = 0;
    } else {
      vel = (to_ - from_) / dur_;
      pos = from_ + vel * t;
    }
    return true;
  }

 private:
  double from_, to_, dur_;
};

class Csv final : public SurfaceSource {
 public:
  explicit Csv(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read " + path);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (line.empty() || line[0] == '#') continue;
      double t = 0, p = 0, v = NAN;
      const int got = std::sscanf(line.c_str(), "%lf,%lf,%lf", &t, &p, &v);
      if (got < 2) {
        if (rows_.empty() && n == 1) continue;  // a header
        throw std::runtime_error(path + ":" + std::to_string(n) + ": expected t_s,pos_m[,vel_mps]");
      }
      if (!rows_.empty() && t <= rows_.back().t) throw std::runtime_error(path + ":" + std::to_string(n) + ": time must increase");
      rows_.push_back({t, p, v});
    }
    if (rows_.empty()) throw std::runtime_error(path + ": no samples");
  }
  bool next(double t, const FingerFeedback&, double& pos, double& vel) override {
    while (i_ + 1 < rows_.size() && rows_[i_ + 1].t <= t) ++i_;
    if (t > rows_.back().t) return false;
    const Row& a = rows_[i_];
    if (i_ + 1 < rows_.size() && t >= a.t) {  // linear interpolation between rows
      const Row& b = rows_[i_ + 1];
      const double s = (t - a.t) / (b.t - a.t);
      pos = a.p + s * (b.p - a.p);
      vel = std::isnan(a.v) ? (b.p - a.p) / (b.t - a.t) : a.v;
    } else {
      pos = a.p;
      vel = std::isnan(a.v) ? 0.0 : a.v;
    }
    return true;
  }

 private:
  struct Row {
    double t, p, v;
  };
  std::vector<Row> rows_;
  std::size_t i_ = 0;
};

}  // namespace

std::unique_ptr<SurfaceSource> make_surface_source(const std::string& spec) {
  if (spec.rfind("csv:", 0) == 0) return std::make_unique<Csv>(spec.substr(4));
  if (spec.rfind("sine:", 0) == 0) {
    const auto v = numbers(spec, 5, 2, 3, "sine:AMP_M:FREQ_HZ[:OFFSET_M]");
    return std::make_unique<Sine>(v[0], v[1], v.size() > 2 ? v[2] : 0.0);
  }
  if (spec.rfind("ramp:", 0) == 0) {
    const auto v = numbers(spec, 5, 3, 3, "ramp:FROM_M:TO_M:DURATION_S");
    if (v[2] <= 0) throw std::runtime_error(spec + ": the duration must be > 0");
    return std::make_unique<Ramp>(v[0], v[1], v[2]);
  }
  // The factory hook: the clay model (host_tools/clay) provides its own source.
  if (clay::is_clay_spec(spec)) return clay::make_clay_source(spec);
  throw std::runtime_error("unknown surface source '" + spec + "' (csv:FILE, sine:A:F[:O], ramp:FROM:TO:S, clay[:FILE])");
}

}  // namespace hapticctl
