// claysim: the clay in a host-only closed loop, without hapticctl or the image: the firmware's clay
// wall law (exo::control::Clay, section 5.3.3) or a plain spring-damper at 1 kHz around the
// streamed surface, a finger-and-hand model driven toward a scripted press, and the clay source
// updating at its rate.
// Writes the trace as CSV and the PNGs the clay file asks for.
//
//   claysim [--clay FILE] [--press DEPTH_M[,DEPTH_M...]] [--rate HZ] [--plain-wall] [--csv FILE] [--ticks-csv FILE]
//           [--png FILE] [--frames DIR]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware/control/environments.hpp"
#include "host_tools/clay/clay_config.hpp"
#include "host_tools/clay/clay_source.hpp"

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: claysim [--clay FILE] [--press DEPTH_M[,DEPTH_M...]] [--rate HZ] [--plain-wall]\n"
               "               [--csv FILE] [--ticks-csv FILE] [--png FILE] [--frames DIR]\n"
               "  --csv: the clay's trace at its update rate; --ticks-csv: the 1 kHz loop, every tick\n"
               "  each press takes the hand's intent DEPTH_M below the clay surface and back (1.5 s);\n"
               "  the wall is the firmware's clay law (local yielding) unless --plain-wall\n");
  return 2;
}

// The surface the wall renders this tick: the streamed one, or the firmware law's (which yields
// locally between updates).
double law_surface(bool plain_wall, double streamed, const exo::control::Clay<double>& law) {
  return plain_wall ? streamed : law.surface();
}

}  // namespace

int main(int argc, char** argv) {
  std::string clay_file, csv, ticks_csv, png, frames;
  double rate_hz = 0.0;
  bool plain_wall = false;
  std::vector<double> presses{0.003, 0.012};
  for (int i = 1; i < argc; ++i) {
    const auto arg = [&](const char* name) { return !std::strcmp(argv[i], name) && i + 1 < argc; };
    if (arg("--clay")) {
      clay_file = argv[++i];
    } else if (arg("--press")) {
      presses.clear();
      for (char* s = argv[++i]; *s;) {
        char* end = nullptr;
        presses.push_back(std::strtod(s, &end));
        if (end == s) return usage();
        s = *end == ',' ? end + 1 : end;
      }
    } else if (arg("--rate")) {
      rate_hz = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--plain-wall")) {
      plain_wall = true;
    } else if (arg("--csv")) {
      csv = argv[++i];
    } else if (arg("--ticks-csv")) {
      ticks_csv = argv[++i];
    } else if (arg("--png")) {
      png = argv[++i];
    } else if (arg("--frames")) {
      frames = argv[++i];
    } else {
      return usage();
    }
  }
  try {
    clay::ClayParams p = clay_file.empty() ? clay::ClayParams{} : clay::load_clay_params(clay_file);
    if (!png.empty()) p.png_path = png;
    if (rate_hz > 0.0) p.rate_hz = rate_hz;
    if (plain_wall) p.lead_periods = 0.5;  // no local yielding in the plant: lead the finger
    if (!frames.empty()) p.png_sequence_dir = frames;
    clay::ClaySource src(p);
    const double surface0 = src.model().rest_surface_m();
    // The plant: finger + hand as one mass pulled toward the intent through the hand's impedance;
    // the wall pushes it out of the clay (unilateral spring-damper, stiffness from the clay file).
    const double m_kg = 0.05, kh = 600.0, bh = 6.0, tick_s = 1e-3, stream_hz = 100.0;
    const double kw = p.stiffness_n_per_m, bw = 2.0;
    double x = surface0 + 0.01, v = 0.0, wall = surface0, wall_v = 0.0, force = 0.0;
    const double t_press = 1.5, t_end = 0.5 + t_press * static_cast<double>(presses.size());
    exo::control::ClayParams fw;
    fw.pos_m = surface0;
    fw.k_npm = kw;
    fw.b_nspm = bw;
    fw.yield_force_n = p.yield_force_n;
    exo::control::Clay<double> law(fw);
    long ticks = 0;
    struct TickRow {
      double t, x, wall, force;
    };
    std::vector<TickRow> tick_rows;
    for (double t = 0.0; t < t_end; t = static_cast<double>(++ticks) * tick_s) {
      // Intent: a raised-cosine dip per press, from 1 cm above the surface to its depth and back.
      double intent = surface0 + 0.01;
      const double tp = t - 0.25;
      const int k = static_cast<int>(tp / t_press);
      if (tp >= 0 && k < static_cast<int>(presses.size())) {
        const double ph = (tp - k * t_press) / t_press;
        intent -= (0.01 + presses[static_cast<size_t>(k)]) * 0.5 * (1.0 - std::cos(2.0 * 3.14159265358979 * ph));
      }
      if (ticks % static_cast<long>(1.0 / (stream_hz * tick_s)) == 0) {
        // The source speaks the firmware's axis (mirrored when the clay is above its surface);
        // this loop works in the clay's own frame, clay below.
        const double g = p.axis_sign;
        hapticctl::FingerFeedback fb{t, g * x, g * v, p.force_sign * force, true};
        double pos = 0.0, vel = 0.0;
        if (!src.next(t, fb, pos, vel)) break;
        wall = g * pos;
        wall_v = g * vel;
        law.set_surface(wall);
      }
      if (plain_wall) {
        const double pen = wall - x;
        force = pen > 0.0 ? std::max(0.0, kw * pen + bw * (wall_v - v)) : 0.0;
      } else {
        force = law.force(x, v, tick_s);
      }
      if (!ticks_csv.empty()) tick_rows.push_back({t, x, law_surface(plain_wall, wall, law), force});
      const double a = (kh * (intent - x) - bh * v + force) / m_kg;
      v += a * tick_s;  // semi-implicit Euler: stable for this stiff contact at 1 kHz
      x += v * tick_s;
    }
    if (!csv.empty()) {
      std::FILE* f = std::fopen(csv.c_str(), "w");
      if (!f) throw std::runtime_error("cannot write '" + csv + "'");
      std::fprintf(f, "t_s,finger_m,surface_m,force_n,contact,plastic\n");
      for (const auto& tp : src.model().trace())
        std::fprintf(f, "%.4f,%.6f,%.6f,%.4f,%d,%d\n", tp.t_s, tp.finger_m, tp.surface_m, tp.force_n, tp.contact,
                     tp.plastic);
      std::fclose(f);
    }
    if (!ticks_csv.empty()) {
      std::FILE* f = std::fopen(ticks_csv.c_str(), "w");
      if (!f) throw std::runtime_error("cannot write '" + ticks_csv + "'");
      std::fprintf(f, "time_s,finger_m,wall_m,force_n\n");
      for (const TickRow& r : tick_rows) std::fprintf(f, "%.4f,%.7f,%.7f,%.5f\n", r.t, r.x, r.wall, r.force);
      std::fclose(f);
    }
    src.finish();
    std::printf("claysim (clay frame, clay below): rest surface %.4f m, final %.4f m, dent %.2f mm, %ld updates, %ld plastic\n", surface0,
                src.model().surface_m(), 1e3 * (surface0 - src.model().surface_m()), src.model().n_updates(),
                src.model().n_plastic());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "claysim: %s\n", e.what());
    return 1;
  }
}
