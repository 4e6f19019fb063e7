// The clay model as a surface source for `hapticctl stream clay[:FILE]` (dissertation section 5.3).
// The streamer calls next() at its rate with the latest telemetry; the source updates the NURBS clay
// at its own configured rate (30-100 Hz) and holds the surface in between.
#pragma once

#include <memory>
#include <string>

#include "host_tools/surface/surface_source.hpp"

namespace clay {

// spec is "clay" (built-in defaults) or "clay:FILE" (a scene TOML file with a [clay] table, see
// docs/clay.md). Throws std::runtime_error with the file, line and field when the file is invalid.
std::unique_ptr<hapticctl::SurfaceSource> make_clay_source(const std::string& spec);

// True when spec names the clay source ("clay" or "clay:..."), for the streamer's factory.
bool is_clay_spec(const std::string& spec);

// A streamer may reference the factory weakly (so it links without host_tools/clay); a weak
// reference does not pull clay_source.o out of the host library. This emitted reference from every
// file that includes this header does, so the factory is present whenever it is included.
extern const int kClaySourceLinked;
[[gnu::used]] inline const int* const kClaySourceLinkRef = &kClaySourceLinked;

}  // namespace clay

// ------------------------------------------------------------------------------------------------
// The source itself (exposed for tests, benchmarks and the offline driver).
#include "host_tools/clay/clay_model.hpp"

namespace clay {

class ClaySource : public hapticctl::SurfaceSource {
 public:
  explicit ClaySource(const ClayParams& p);
  ~ClaySource() override;  // writes the configured PNGs (errors reported on stderr)

  // Updates the model when a model period has passed since the last update (so the model runs at
  // its own rate whatever the streamer's), else repeats the held surface. Positions in the
  // firmware's axis convention (axis_sign).
  bool next(double t_s, const hapticctl::FingerFeedback& fb, double& pos_m, double& vel_mps) override;

  // Renders the final PNG and the sequence now (idempotent); throws on a file error.
  void finish();

  const ClayModel& model() const { return model_; }

 private:
  struct Snapshot {
    std::vector<Eigen::Vector3d> points;
    size_t trace_len;
    Eigen::Vector3d contact_point, contact_normal;
  };
  void snapshot();

  ClayModel model_;
  std::optional<double> t_first_, t_next_;
  double pos_m_ = 0.0, vel_mps_ = 0.0;
  std::vector<Snapshot> frames_;
  bool finished_ = false;
};

}  // namespace clay
