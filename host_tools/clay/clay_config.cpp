#define TOML_HEADER_ONLY 1
#define TOML_EXCEPTIONS 0
#include "host_tools/clay/clay_config.hpp"

#include "firmware/control/scene_toml.hpp"

#include <toml++/toml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace clay {

namespace {

[[noreturn]] void fail(const std::string& src, const toml::node& n, const std::string& field, const std::string& why) {
  throw std::runtime_error(src + ":" + std::to_string(n.source().begin.line) + ": clay." + field + ": " + why);
}

double number(const std::string& src, const toml::node& n, const std::string& field) {
  if (const auto v = n.value<double>()) return *v;  // integers are accepted as numbers
  fail(src, n, field, "expected a number");
}

int integer(const std::string& src, const toml::node& n, const std::string& field) {
  if (const auto v = n.value_exact<int64_t>(); v && *v >= -1'000'000 && *v <= 1'000'000) return static_cast<int>(*v);
  fail(src, n, field, "expected an integer");
}

template <size_t N, class T, class F>
std::array<T, N> array_of(const std::string& src, const toml::node& n, const std::string& field, F elem) {
  const toml::array* a = n.as_array();
  if (!a || a->size() != N) fail(src, n, field, "expected an array of " + std::to_string(N));
  std::array<T, N> out{};
  for (size_t i = 0; i < N; ++i) out[i] = elem(src, *a->get(i), field);
  return out;
}

std::string text(const std::string& src, const toml::node& n, const std::string& field) {
  if (const auto v = n.value<std::string>()) return *v;
  fail(src, n, field, "expected a string");
}

}  // namespace

ClayParams parse_clay_params(std::string_view toml_text, const std::string& src) {
  toml::parse_result res = toml::parse(toml_text, src);
  if (!res) {
    const auto& e = res.error();
    throw std::runtime_error(src + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  ClayParams p;
  const toml::node* clay_node = res.table().get("clay");
  if (!clay_node) return p;
  const toml::table* t = clay_node->as_table();
  if (!t) fail(src, *clay_node, "", "[clay] must be a table");
  std::map<std::string, int> line_of;
  for (auto&& [key, node] : *t) {
    const std::string k(key.str());
    if (k == "degree") {
      p.degree = array_of<3, int>(src, node, k, integer);
    } else if (k == "control_points") {
      p.n_ctrl = array_of<3, int>(src, node, k, integer);
    } else if (k == "origin_m") {
      const auto a = array_of<3, double>(src, node, k, number);
      p.origin_m = {a[0], a[1], a[2]};
    } else if (k == "size_m") {
      const auto a = array_of<3, double>(src, node, k, number);
      p.size_m = {a[0], a[1], a[2]};
    } else if (k == "finger_xz_m") {
      const auto a = array_of<2, double>(src, node, k, number);
      p.finger_x_m = a[0];
      p.finger_z_m = a[1];
    } else if (k == "stiffness_n_per_m") {
      p.stiffness_n_per_m = number(src, node, k);
    } else if (k == "yield_force_n") {
      p.yield_force_n = number(src, node, k);
    } else if (k == "max_flow_mps") {
      p.max_flow_mps = number(src, node, k);
    } else if (k == "rate_hz") {
      p.rate_hz = number(src, node, k);
    } else if (k == "lead_periods") {
      p.lead_periods = number(src, node, k);
    } else if (k == "start_fraction") {
      p.start_fraction = number(src, node, k);
    } else if (k == "hold_fraction") {
      p.hold_fraction = number(src, node, k);
    } else if (k == "nodes") {
      p.nodes = integer(src, node, k);
    } else if (k == "newton_steps") {
      p.newton_steps = integer(src, node, k);
    } else if (k == "axis_sign") {
      p.axis_sign = number(src, node, k);
    } else if (k == "force_sign") {
      p.force_sign = number(src, node, k);
    } else if (k == "scene") {
      p.scene_path = text(src, node, k);
    } else if (k == "png") {
      p.png_path = text(src, node, k);
    } else if (k == "png_sequence_dir") {
      p.png_sequence_dir = text(src, node, k);
    } else if (k == "png_every") {
      p.png_every = integer(src, node, k);
    } else if (k == "duration_s") {
      p.duration_s = number(src, node, k);
    } else {
      fail(src, node, k, "unknown key");
    }
    line_of[k] = static_cast<int>(node.source().begin.line);
  }
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    // "clay.FIELD: why": report the line of FIELD when the file set it, else the table's.
    const std::string msg = e.what();
    const std::string field = msg.substr(5, msg.find(':') - 5);
    const auto it = line_of.find(field);
    const int line = it != line_of.end() ? it->second : static_cast<int>(clay_node->source().begin.line);
    throw std::runtime_error(src + ":" + std::to_string(line) + ": " + msg);
  }
  return p;
}

std::string slurp(const std::string& path, const char* what) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(std::string("cannot open ") + what + " '" + path + "'");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void apply_scene(ClayParams& p, const exo::control::Scene& scene, const std::string& scene_name) {
  for (std::uint8_t i = 0; i < scene.count; ++i) {
    const exo::control::Primitive& pr = scene.prims[i];
    // The firmware's clay law, or the dissertation's dynamic wall (Fig. 5-13): a streamed
    // spring-damper wall, whose yield force is the clay file's own (the wall does not yield).
    const bool clay = pr.kind == exo::control::PrimitiveKind::kClay;
    const bool dynamic_wall = pr.kind == exo::control::PrimitiveKind::kWall && pr.wall.streamed;
    if (!clay && !dynamic_wall) continue;
    const exo::control::Side side = clay ? pr.clay.side : pr.wall.side;
    // The firmware's wall pushes out of the clay along +axis (side below) or -axis (above); the
    // clay model always has its clay below, so an "above" scene is mirrored.
    p.axis_sign = side == exo::control::Side::kBelow ? 1.0 : -1.0;
    p.force_sign = p.axis_sign;
    p.stiffness_n_per_m = clay ? pr.clay.k_npm : pr.wall.k_npm;
    if (clay) p.yield_force_n = pr.clay.yield_force_n;
    // The block's top is the scene's surface.
    p.origin_m.y() = p.axis_sign * (clay ? pr.clay.pos_m : pr.wall.pos_m) - p.size_m.y();
    return;
  }
  throw std::runtime_error(scene_name + ": the scene has no clay primitive and no streamed wall");
}

ClayParams load_clay_params(const std::string& path) {
  const std::string text = slurp(path, "clay file");
  ClayParams p = parse_clay_params(text, path);
  if (!p.scene_path.empty()) {
    // Relative to the clay file, so a scenes/ pair works from any directory.
    const std::filesystem::path sp = std::filesystem::path(path).parent_path() / p.scene_path;
    exo::control::Scene scene{};
    exo::control::SceneParseError err{};
    if (!exo::control::parse_scene_toml(slurp(sp.string(), "scene file"), sp.string(), scene, err))
      throw std::runtime_error(std::string(err.message.data()));
    apply_scene(p, scene, sp.string());
    try {
      p.validate();
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(path + " with " + sp.string() + ": " + e.what());
    }
  }
  return p;
}

}  // namespace clay
