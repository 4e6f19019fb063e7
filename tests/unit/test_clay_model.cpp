// The clay in a host-only closed loop: a finger-and-hand mass pushed toward a scripted intent, a
// 1 kHz wall around the streamed surface (a plain spring-damper, or the firmware's own clay law),
// and the clay source at its rate. Below the yield force the surface springs back; above it the
// dent is as deep as the finger went minus F_y / K, and it stays. Also: the source's rate, the
// [clay] file format, and the picture.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "firmware/control/environments.hpp"
#include "host_tools/clay/clay_config.hpp"
#include "host_tools/clay/clay_source.hpp"
#include "host_tools/clay/render.hpp"

namespace {

using clay::ClayParams;
using clay::ClaySource;

constexpr double kPi = 3.14159265358979323846;

struct Sample {
  double t, x, force, surface;
  bool plastic;
};

struct Loop {
  bool firmware_law = false;
  double stream_hz = 100.0;
  double m_kg = 0.05, kh = 600.0, bh = 6.0;  // finger + hand: mass, hand stiffness and damping
  double b_wall = 2.0;

  // One press per depth: the intent dips from 1 cm above the rest surface to `depth` below it and
  // back, a raised cosine over 1.5 s.
  std::vector<Sample> run(ClaySource& src, const std::vector<double>& depths) const {
    const ClayParams& p = src.model().params();
    const double s0 = src.model().surface_m(), k = p.stiffness_n_per_m, dt = 1e-3;
    exo::control::ClayParams fw;
    fw.pos_m = s0;
    fw.k_npm = k;
    fw.b_nspm = b_wall;
    fw.yield_force_n = p.yield_force_n;
    exo::control::Clay<double> law(fw);
    double x = s0 + 0.01, v = 0.0, wall = s0, wall_v = 0.0, f = 0.0;
    std::vector<Sample> log;
    const long n = static_cast<long>((0.5 + 1.5 * static_cast<double>(depths.size())) / dt);
    const long every = std::lround(1.0 / (stream_hz * dt));
    for (long i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) * dt;
      double intent = s0 + 0.01;
      const double tp = t - 0.25;
      const long kp = static_cast<long>(std::floor(tp / 1.5));
      if (tp >= 0 && kp < static_cast<long>(depths.size()))
        intent -= (0.01 + depths[static_cast<size_t>(kp)]) * 0.5 * (1 - std::cos(2 * kPi * (tp - 1.5 * kp) / 1.5));
      if (i % every == 0) {
        src.next(t, {t, x, v, f, true}, wall, wall_v);
        law.set_surface(wall);
      }
      if (firmware_law) {
        f = law.force(x, v, dt);
      } else {
        const double pen = wall - x;
        f = pen > 0 ? std::max(0.0, k * pen + b_wall * (wall_v - v)) : 0.0;
      }
      v += (kh * (intent - x) - bh * v + f) / m_kg * dt;
      x += v * dt;
      log.push_back({t, x, f, wall, src.model().last().plastic});
    }
    return log;
  }
};

double min_finger(const std::vector<Sample>& log) {
  double m = 1e9;
  for (const auto& s : log) m = std::min(m, s.x);
  return m;
}

ClayParams params(double rate_hz, double lead) {
  ClayParams p;
  p.rate_hz = rate_hz;
  p.lead_periods = lead;
  return p;
}

TEST(ClayModel, BelowYieldTheSurfaceSpringsBack) {
  ClaySource src(params(50, 0.5));
  const double rest = src.model().surface_m();
  const auto log = Loop{}.run(src, {0.003});
  double fmax = 0.0;
  for (const auto& s : log) fmax = std::max(fmax, s.force);
  EXPECT_GT(fmax, 0.3 * src.model().params().yield_force_n);  // it was really pressed
  EXPECT_LT(fmax, src.model().params().yield_force_n);
  EXPECT_LT(min_finger(log), rest - 0.0005);  // the finger went 0.5 mm into the elastic wall
  EXPECT_EQ(src.model().n_plastic(), 0);
  EXPECT_EQ(src.model().surface_m(), rest);  // exactly: nothing deformed
}

TEST(ClayModel, AboveYieldAPermanentDentOfTheExpectedDepth) {
  // Plain spring-damper wall (all the plasticity is the host's), 100 Hz, lead of half a period.
  ClaySource src(params(100, 0.5));
  const ClayParams& p = src.model().params();
  const double rest = src.model().surface_m();
  const auto log = Loop{}.run(src, {0.012});
  const double dent = rest - src.model().surface_m();
  const double expected = (rest - min_finger(log)) - p.yield_force_n / p.stiffness_n_per_m;
  EXPECT_GT(dent, 0.004);
  EXPECT_NEAR(dent, expected, 1e-4);  // 0.1 mm
  EXPECT_GT(src.model().n_plastic(), 10);
  // While it deforms (between the first and the last plastic update) the force stays near F_y.
  size_t first = log.size(), last = 0;
  for (size_t i = 0; i < log.size(); ++i)
    if (log[i].plastic) first = std::min(first, i), last = i;
  ASSERT_LT(first, last);
  double sum = 0.0;
  for (size_t i = first; i <= last; ++i) sum += log[i].force;
  EXPECT_NEAR(sum / static_cast<double>(last - first + 1), p.yield_force_n, 0.1 * p.yield_force_n);
  // After release the surface stays where the last plastic update left it.
  EXPECT_EQ(log.back().surface, log[last].surface);
  EXPECT_GT(log.back().x, rest);  // the finger is off the clay again
}

TEST(ClayModel, WithTheFirmwareClayLawTheForceIsTheYieldForceWhileDeforming) {
  // The firmware's clay wall yields locally between stream updates (and clamps at F_y); the host
  // makes the dent permanent. 50 Hz, no lead.
  Loop loop;
  loop.firmware_law = true;
  ClaySource src(params(50, 0.0));
  const ClayParams& p = src.model().params();
  const double rest = src.model().surface_m();
  const auto log = loop.run(src, {0.003, 0.012});
  const double dent = rest - src.model().surface_m();
  const double expected = (rest - min_finger(log)) - p.yield_force_n / p.stiffness_n_per_m;
  EXPECT_NEAR(dent, expected, 5e-5);
  EXPECT_GT(dent, 0.004);
  size_t first = log.size(), last = 0;
  double fmax = 0.0;
  for (size_t i = 0; i < log.size(); ++i) {
    fmax = std::max(fmax, log[i].force);
    if (log[i].plastic) first = std::min(first, i), last = i;
  }
  EXPECT_LE(fmax, p.yield_force_n + 1e-12);
  double sum = 0.0;
  for (size_t i = first; i <= last; ++i) sum += log[i].force;
  EXPECT_GT(sum / static_cast<double>(last - first + 1), 0.95 * p.yield_force_n);
  // The first, gentle press left no mark: the first plastic update comes in the second press.
  EXPECT_GT(log[first].t, 1.75);
}

TEST(ClayModel, PressingTheDentAgainBelowYieldChangesNothing) {
  ClaySource src(params(100, 0.5));
  Loop{}.run(src, {0.012});
  const double dented = src.model().surface_m();
  const long plastic = src.model().n_plastic();
  // A shallow press relative to the dented surface (run() starts from the current surface).
  const auto log = Loop{}.run(src, {0.003});
  EXPECT_LT(min_finger(log), dented - 0.0005);
  EXPECT_EQ(src.model().n_plastic(), plastic);
  EXPECT_EQ(src.model().surface_m(), dented);
}

TEST(ClayModel, SlowUpdatesOvershootTheYieldForceMore) {
  // Section 5.3.3: slow updates feel "chunky": without a lead, the plain wall's force rises above
  // F_y by about K v / rate between updates.
  double peak[2];
  const double rates[2] = {30.0, 100.0};
  for (int i = 0; i < 2; ++i) {
    ClaySource src(params(rates[i], 0.0));
    const auto log = Loop{}.run(src, {0.012});
    peak[i] = 0.0;
    for (const auto& s : log) peak[i] = std::max(peak[i], s.force);
  }
  EXPECT_GT(peak[0], peak[1] + 0.3);
  EXPECT_GT(peak[1], 3.0);
}

TEST(ClayModel, TheSourceRunsTheModelAtItsOwnRate) {
  ClaySource src(params(50, 0.0));
  double pos = 0, vel = 0;
  for (int i = 0; i < 1000; ++i) src.next(i * 1e-3, {}, pos, vel);  // a 1 kHz streamer for 1 s
  EXPECT_EQ(src.model().n_updates(), 50);
  EXPECT_EQ(pos, src.model().surface_m());
  ClayParams p = params(40, 0.0);
  p.duration_s = 0.5;
  ClaySource timed(p);
  EXPECT_TRUE(timed.next(10.0, {}, pos, vel));
  EXPECT_TRUE(timed.next(10.5, {}, pos, vel));
  EXPECT_FALSE(timed.next(10.51, {}, pos, vel));
}

TEST(ClayModel, NoTelemetryNoDeformation) {
  ClaySource src(params(50, 0.0));
  double pos = 0, vel = 0;
  hapticctl::FingerFeedback fb;
  fb.finger_pos_m = -0.12;
  fb.force_n = 9.0;
  fb.valid = false;
  for (int i = 0; i < 20; ++i) src.next(i * 0.02, fb, pos, vel);
  EXPECT_EQ(src.model().n_plastic(), 0);
  EXPECT_EQ(pos, src.model().rest_surface_m());
  EXPECT_NEAR(pos, -0.10, 1e-15);
  EXPECT_TRUE(src.model().trace().empty());  // nothing to plot either
  EXPECT_EQ(src.model().n_updates(), 20);
}

// ------------------------------------------------------------------------------------ the file

TEST(ClayConfig, ParsesTheClayTableAndReportsErrorsWithLineAndField) {
  const ClayParams d = clay::parse_clay_params("name = \"x\"\n", "a.toml");
  EXPECT_EQ(d.rate_hz, ClayParams{}.rate_hz);
  const ClayParams p = clay::parse_clay_params("[clay]\nrate_hz = 80\nyield_force_n = 2\ncontrol_points = [8, 3, 8]\n", "b.toml");
  EXPECT_EQ(p.rate_hz, 80.0);
  EXPECT_EQ(p.yield_force_n, 2.0);
  EXPECT_EQ(p.n_ctrl[1], 3);
  const auto error_of = [](const std::string& text) {
    try {
      clay::parse_clay_params(text, "c.toml");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of("[clay]\nrate_hz = 80\nratehz = 3\n"), "c.toml:3: clay.ratehz: unknown key");
  EXPECT_EQ(error_of("[clay]\n\nrate_hz = 120\n"), "c.toml:3: clay.rate_hz: between 30 and 100 Hz");
  EXPECT_EQ(error_of("[clay]\ndegree = [3, 2]\n"), "c.toml:2: clay.degree: expected an array of 3");
  EXPECT_EQ(error_of("[clay]\nnodes = 1.5\n"), "c.toml:2: clay.nodes: expected an integer");
  EXPECT_EQ(error_of("[clay]\nfinger_xz_m = [0.2, 0]\n"), "c.toml:2: clay.finger_xz_m: x must lie over the block");
  EXPECT_NE(error_of("[clay\n").find("c.toml:1:"), std::string::npos);
}

TEST(ClayConfig, TheShippedFileTakesTheWallFromItsScene) {
  const ClayParams p = clay::load_clay_params("scenes/clay_dent.toml");
  EXPECT_EQ(p.stiffness_n_per_m, 2000.0);  // scenes/clay.toml's clay primitive
  EXPECT_EQ(p.yield_force_n, 3.0);
  // The clay sits above its surface at +0.010 m (side "above"): the model works mirrored, its top
  // at world y = -0.010 m, and streams +0.010 m.
  EXPECT_NEAR(p.origin_m.y() + p.size_m.y(), -0.010, 1e-15);
  EXPECT_EQ(p.axis_sign, -1.0);
  EXPECT_EQ(p.force_sign, -1.0);
  EXPECT_EQ(p.png_path, "clay_dent.png");  // relative to where hapticctl runs
  // A source from a file (here one that writes no picture into the working directory).
  const std::filesystem::path f = std::filesystem::temp_directory_path() / "exo_clay_config_test.toml";
  std::ofstream(f) << "[clay]\nscene = \"" << std::filesystem::absolute("scenes/clay.toml").string()
                   << "\"\nrate_hz = 60\n";
  const auto src = clay::make_clay_source("clay:" + f.string());
  ASSERT_TRUE(src);
  EXPECT_EQ(dynamic_cast<const ClaySource&>(*src).model().params().rate_hz, 60.0);
  double pos = 0, vel = 0;
  src->next(0.0, {}, pos, vel);
  EXPECT_NEAR(pos, 0.010, 1e-15);  // the scene's surface, in the firmware's axis
  std::filesystem::remove(f);
  EXPECT_NO_THROW(clay::make_clay_source("clay"));
  EXPECT_THROW(clay::make_clay_source("clay:scenes/no_such_file.toml"), std::runtime_error);
  EXPECT_TRUE(clay::is_clay_spec("clay:x"));
  EXPECT_FALSE(clay::is_clay_spec("sine:1"));
}

// --------------------------------------------------------------------------------- the picture

TEST(ClayRender, ThePictureShowsTheDent) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "exo_clay_render_test";
  std::filesystem::remove_all(dir);
  ClayParams p = params(100, 0.5);
  p.png_path = (dir / "final.png").string();
  p.png_sequence_dir = (dir / "frames").string();
  p.png_every = 25;
  std::filesystem::create_directories(dir);
  Eigen::Vector3d contact;
  {
    ClaySource src(p);
    Loop{}.run(src, {0.012});
    contact = src.model().last().where.point;
    src.finish();
  }
  ASSERT_TRUE(std::filesystem::exists(p.png_path));
  const clay::Image after = clay::Image::read_png(p.png_path);
  EXPECT_EQ(after.width(), clay::RenderOptions{}.width);
  // The same view of the undeformed block, without overlays: compare the 3D view around the dent.
  const clay::NurbsVolume flat = clay::make_box_volume(p.degree, p.n_ctrl, p.origin_m, p.size_m);
  clay::RenderOptions opt;
  const clay::Camera cam = clay::camera_for(flat, opt);
  clay::RenderInput in;
  in.volume = &flat;
  in.rest_surface_m = -0.10;
  in.camera = &cam;
  const clay::Image before = clay::render_clay(in, opt);
  // Pixels of the top face 1.5 cm beside the finger (on the dent's flank): shaded differently.
  int changed = 0, total = 0;
  for (const double dx : {-0.015, 0.015})
    for (const double dz : {-0.015, 0.015}) {
      const Eigen::Vector3d s = cam.project({dx, -0.10, dz});
      for (int oy = -2; oy <= 2; ++oy)
        for (int ox = -2; ox <= 2; ++ox) {
          ++total;
          const int x = static_cast<int>(s.x()) + ox, y = static_cast<int>(s.y()) + oy;
          if (!(after.at(x, y) == before.at(x, y))) ++changed;
        }
    }
  EXPECT_GT(changed, total * 3 / 4);
  // Far from the dent (a corner region of the top face) the two pictures agree.
  const Eigen::Vector3d far = cam.project({-0.045, -0.10, 0.045});
  EXPECT_TRUE(after.at(static_cast<int>(far.x()), static_cast<int>(far.y())) ==
              before.at(static_cast<int>(far.x()), static_cast<int>(far.y())));
  // The sequence: one frame at the start and one per 25 updates of the 2 s run at 100 Hz.
  size_t frames = 0;
  for (const auto& e : std::filesystem::directory_iterator(p.png_sequence_dir)) frames += e.path().extension() == ".png";
  EXPECT_EQ(frames, 1u + 200u / 25u);
  std::filesystem::remove_all(dir);
}

}  // namespace
