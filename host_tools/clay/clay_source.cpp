#include "host_tools/clay/clay_source.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "host_tools/clay/clay_config.hpp"
#include "host_tools/clay/render.hpp"

namespace clay {

namespace {
constexpr size_t kMaxFrames = 2000;  // bounds the memory of a long recording (about 12 kB each)
}  // namespace

const int kClaySourceLinked = 1;

bool is_clay_spec(const std::string& spec) { return spec == "clay" || spec.rfind("clay:", 0) == 0; }

std::unique_ptr<hapticctl::SurfaceSource> make_clay_source(const std::string& spec) {
  if (!is_clay_spec(spec)) throw std::runtime_error("not a clay source: '" + spec + "'");
  const ClayParams p = spec == "clay" ? ClayParams{} : load_clay_params(spec.substr(5));
  return std::make_unique<ClaySource>(p);
}

ClaySource::ClaySource(const ClayParams& p) : model_(p) {
  pos_m_ = p.axis_sign * model_.surface_m();
  if (!p.png_sequence_dir.empty()) snapshot();
}

ClaySource::~ClaySource() {
  try {
    finish();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "clay: %s\n", e.what());
  }
}

void ClaySource::snapshot() {
  if (frames_.size() >= kMaxFrames) return;
  frames_.push_back({model_.volume().points(), model_.trace().size(), model_.last().where.point,
                     model_.last().where.normal});
}

bool ClaySource::next(double t_s, const hapticctl::FingerFeedback& fb, double& pos_m, double& vel_mps) {
  const ClayParams& p = model_.params();
  if (!t_first_) t_first_ = t_s;
  if (p.duration_s > 0.0 && t_s - *t_first_ > p.duration_s) return false;
  const double period = 1.0 / p.rate_hz;
  if (!t_next_ || t_s >= *t_next_ - 1e-9) {
    const ClayModel::Step s =
        model_.step(t_s, p.axis_sign * fb.finger_pos_m, p.axis_sign * fb.finger_vel_mps, p.force_sign * fb.force_n, fb.valid);
    pos_m_ = p.axis_sign * s.surface_m;
    vel_mps_ = p.axis_sign * s.surface_vel_mps;
    t_next_ = (t_next_ && *t_next_ + period > t_s) ? *t_next_ + period : t_s + period;
    if (!p.png_sequence_dir.empty() && model_.n_updates() % p.png_every == 0) snapshot();
  }
  pos_m = pos_m_;
  vel_mps = vel_mps_;
  return true;
}

void ClaySource::finish() {
  if (finished_) return;
  finished_ = true;
  const ClayParams& p = model_.params();
  if (p.png_path.empty() && p.png_sequence_dir.empty()) return;
  RenderOptions opt;
  RenderInput in;
  in.face = model_.face();
  in.rest_surface_m = model_.rest_surface_m();
  in.finger_x_m = p.finger_x_m;
  in.finger_z_m = p.finger_z_m;
  in.yield_force_n = p.yield_force_n;
  in.full_trace = model_.trace();
  // One camera for every frame, fitted to the undeformed block.
  const Camera cam = camera_for(make_box_volume(p.degree, p.n_ctrl, p.origin_m, p.size_m), opt);
  in.camera = &cam;
  if (!p.png_sequence_dir.empty()) {
    std::filesystem::create_directories(p.png_sequence_dir);
    NurbsVolume vol = model_.volume();
    for (size_t f = 0; f < frames_.size(); ++f) {
      for (int i = 0; i < vol.n_points(); ++i) vol.set_point(i, frames_[f].points[static_cast<size_t>(i)]);
      in.volume = &vol;
      in.trace = std::span<const TracePoint>(model_.trace().data(), frames_[f].trace_len);
      in.contact_point = frames_[f].contact_point;
      in.contact_normal = frames_[f].contact_normal;
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05zu.png", f);
      render_clay(in, opt).write_png((std::filesystem::path(p.png_sequence_dir) / name).string());
    }
  }
  if (!p.png_path.empty()) {
    in.volume = &model_.volume();
    in.trace = model_.trace();
    in.contact_point = model_.last().where.point;
    in.contact_normal = model_.last().where.normal;
    render_clay(in, opt).write_png(p.png_path);
  }
}

}  // namespace clay
