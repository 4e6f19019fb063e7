// The one translation unit that instantiates toml++ (header-only, no exceptions).
#define TOML_HEADER_ONLY 1
#define TOML_EXCEPTIONS 0
#include <toml++/toml.h>

#include "firmware/control/scene_toml.hpp"

#include <cstdio>
#include <cstring>
#include <string>

namespace exo::control {
namespace {

struct Ctx {
  std::string_view source;
  SceneParseError& err;
};

void fail(Ctx& c, const toml::source_region& where, const char* prim, const char* field, const char* what,
          Status st = Status::kBadArgument, double value = 0.0, double limit = 0.0) {
  c.err.line = where.begin.line;
  c.err.column = where.begin.column;
  if (c.err.scene.ok()) set_error(c.err.scene, st, c.err.scene.index, prim, field, value, limit, what);
  const std::string src(c.source);
  if (prim && prim[0]) {
    std::snprintf(c.err.message.data(), c.err.message.size(), "%s:%u:%u: %s.%s: %s", src.c_str(),
                  static_cast<unsigned>(c.err.line), static_cast<unsigned>(c.err.column), prim, field, what);
  } else {
    std::snprintf(c.err.message.data(), c.err.message.size(), "%s:%u:%u: %s: %s", src.c_str(),
                  static_cast<unsigned>(c.err.line), static_cast<unsigned>(c.err.column), field, what);
  }
}

// One settable field of a primitive.
struct FieldRef {
  const char* key;
  double* num = nullptr;
  Side* side = nullptr;
  bool required = false;
  bool* flag = nullptr;
  MassMode* mode = nullptr;
};

constexpr std::size_t kMaxFields = 16;
struct FieldList {
  std::array<FieldRef, kMaxFields> f{};
  std::size_t n = 0;
  void num(const char* k, double& d, bool req = false) { f[n++] = FieldRef{k, &d, nullptr, req, nullptr}; }
  void side(const char* k, Side& s) { f[n++] = FieldRef{k, nullptr, &s, false, nullptr}; }
  void flag(const char* k, bool& b) { f[n++] = FieldRef{k, nullptr, nullptr, false, &b}; }
  void mode(const char* k, MassMode& m) { f[n++] = FieldRef{k, nullptr, nullptr, false, nullptr, &m}; }
};

FieldList fields_of(Primitive& p) {
  FieldList l;
  switch (p.kind) {
    case PrimitiveKind::kWall:
      l.num("pos_m", p.wall.pos_m, true);
      l.side("side", p.wall.side);
      l.num("k_npm", p.wall.k_npm, true);
      l.num("b_nspm", p.wall.b_nspm);
      l.flag("streamed", p.wall.streamed);
      break;
    case PrimitiveKind::kButton:
      l.num("pos_m", p.button.pos_m, true);
      l.side("side", p.button.side);
      l.num("f_init_n", p.button.f_init_n);
      l.num("f_detent_n", p.button.f_detent_n);
      l.num("f_drop_n", p.button.f_drop_n);
      l.num("x2_m", p.button.x2_m);
      l.num("x3_m", p.button.x3_m);
      l.num("x4_m", p.button.x4_m);
      l.num("k_stiff_npm", p.button.k_stiff_npm);
      l.num("b_nspm", p.button.b_nspm);
      break;
    case PrimitiveKind::kYoyo:
      l.num("mass_kg", p.yoyo.mass_kg, true);
      l.num("k_npm", p.yoyo.k_npm, true);
      l.num("b_nspm", p.yoyo.b_nspm);
      l.num("rest_offset_m", p.yoyo.rest_offset_m);
      l.num("gravity_mps2", p.yoyo.gravity_mps2);
      break;
    case PrimitiveKind::kMass:
      l.num("mass_kg", p.mass.mass_kg, true);
      l.num("b_nspm", p.mass.b_nspm);
      l.num("gravity_mps2", p.mass.gravity_mps2);
      l.num("max_speed_mps", p.mass.max_speed_mps);
      l.num("wall_nx", p.mass.wall_nx);
      l.num("wall_ny", p.mass.wall_ny);
      l.num("wall_nz", p.mass.wall_nz);
      l.num("wall_offset_m", p.mass.wall_offset_m);
      l.num("wall_k_npm", p.mass.wall_k_npm);
      l.num("inertia_kgm2", p.mass.inertia_kgm2);
      l.num("angular_b_nms", p.mass.angular_b_nms);
      l.num("max_angular_speed_radps", p.mass.max_angular_speed_radps);
      l.mode("mode", p.mass.mode);
      l.num("rate_b_nspm", p.mass.rate_b_nspm);
      l.num("k_npm", p.mass.k_npm);
      l.num("force_divider", p.mass.force_divider);
      break;
    case PrimitiveKind::kClay:
      l.num("pos_m", p.clay.pos_m, true);
      l.side("side", p.clay.side);
      l.num("k_npm", p.clay.k_npm, true);
      l.num("b_nspm", p.clay.b_nspm);
      l.num("yield_force_n", p.clay.yield_force_n);
      l.num("stale_hold_s", p.clay.stale_hold_s);
      l.num("stale_fade_s", p.clay.stale_fade_s);
      break;
    case PrimitiveKind::kCount: break;
  }
  return l;
}

bool kind_from(std::string_view s, PrimitiveKind& k) {
  for (std::uint8_t i = 0; i < static_cast<std::uint8_t>(PrimitiveKind::kCount); ++i) {
    if (s == to_string(static_cast<PrimitiveKind>(i))) {
      k = static_cast<PrimitiveKind>(i);
      return true;
    }
  }
  return false;
}

bool parse_primitive(Ctx& c, const toml::table& t, std::uint8_t index, Primitive& p) {
  c.err.scene.index = index;
  const toml::node* name = t.get("name");
  if (!name || !name->is_string()) {
    fail(c, name ? name->source() : t.source(), "", "name", "each [[primitive]] needs a string 'name'");
    return false;
  }
  const std::string& nm = name->as_string()->get();
  if (nm.empty() || nm.size() >= kNameLen) {
    fail(c, name->source(), "", "name", "name must have 1..23 characters");
    return false;
  }
  set_name(p.name, nm.c_str());
  const toml::node* kind = t.get("kind");
  if (!kind || !kind->is_string() || !kind_from(kind->as_string()->get(), p.kind)) {
    fail(c, kind ? kind->source() : t.source(), p.name.data(), "kind",
         "needs kind = \"wall\" | \"button\" | \"yoyo\" | \"mass\" | \"clay\"");
    return false;
  }
  FieldList l = fields_of(p);
  for (auto&& [key, node] : t) {
    const std::string_view k = key.str();
    if (k == "name" || k == "kind") continue;
    const FieldRef* f = nullptr;
    for (std::size_t i = 0; i < l.n; ++i)
      if (k == l.f[i].key) f = &l.f[i];
    if (!f) {
      const std::string ks(k);
      char what[96];
      std::snprintf(what, sizeof what, "unknown field for a %s", to_string(p.kind));
      fail(c, key.source(), p.name.data(), ks.c_str(), what);
      return false;
    }
    if (f->num) {
      const auto v = node.value<double>();
      if (!node.is_number() || !v) {
        fail(c, node.source(), p.name.data(), f->key, "must be a number");
        return false;
      }
      *f->num = *v;
    } else if (f->flag) {
      if (!node.is_boolean()) {
        fail(c, node.source(), p.name.data(), f->key, "must be true or false");
        return false;
      }
      *f->flag = node.as_boolean()->get();
    } else if (f->mode) {
      const auto* s = node.as_string();
      std::uint8_t m = 0;
      while (s && m < static_cast<std::uint8_t>(MassMode::kCount) && s->get() != to_string(static_cast<MassMode>(m))) ++m;
      if (!s || m == static_cast<std::uint8_t>(MassMode::kCount)) {
        fail(c, node.source(), p.name.data(), f->key, "must be \"acceleration\", \"velocity\", \"position\" or \"dual_loop\"");
        return false;
      }
      *f->mode = static_cast<MassMode>(m);
    } else {
      const auto* s = node.as_string();
      if (!s || (s->get() != "below" && s->get() != "above")) {
        fail(c, node.source(), p.name.data(), f->key, "must be \"below\" or \"above\"");
        return false;
      }
      *f->side = s->get() == "below" ? Side::kBelow : Side::kAbove;
    }
  }
  for (std::size_t i = 0; i < l.n; ++i) {
    if (l.f[i].required && !t.contains(l.f[i].key)) {
      fail(c, t.source(), p.name.data(), l.f[i].key, "required field missing");
      return false;
    }
  }
  return true;
}

// Inputs toml++ 3.3 does not survive, found by tests/fuzz/fuzz_scene_toml: a table header whose
// key starts with neither a bare-key character nor a quote ("[[=") trips the assertion in
// parse_key (fixed upstream after 3.3, marzer/tomlplusplus PR 301), deeply nested brackets the
// one in parse_value, and a non-ASCII character where the parser looks for whitespace reaches
// TOML_UNREACHABLE in is_non_ascii_horizontal_whitespace: an abort, or with NDEBUG undefined
// behaviour. A scene has only scalar fields, so the file is first checked, line by line, to be
// the subset docs/scenes.md describes: blank lines, comments, table headers of keys, and
// `key = value` with a one-line string, a number or a boolean, ASCII outside comments. Anything
// else is refused here with its line and column, before toml++ sees it.
bool bare_key_char(char k) {
  return (k >= 'A' && k <= 'Z') || (k >= 'a' && k <= 'z') || (k >= '0' && k <= '9') || k == '_' || k == '-';
}
struct Hazard {
  std::uint32_t line = 0, column = 0;  // line 0: none
  const char* what = "";
};
class SubsetCheck {
 public:
  explicit SubsetCheck(std::string_view t) : t_(t) {}
  Hazard run() {
    while (i_ < t_.size() && !h_.line) {
      line_start_ = i_;
      check_line();
      while (i_ < t_.size() && t_[i_] != '\n') ++i_;  // after a refusal: stop at the line's end
      ++i_;
      ++line_;
    }
    return h_;
  }

 private:
  char at() const { return i_ < t_.size() ? t_[i_] : '\n'; }
  bool fail(const char* what) {
    if (!h_.line) h_ = {line_, static_cast<std::uint32_t>(i_ - line_start_ + 1), what};
    return false;
  }
  void blank() {
    while (at() == ' ' || at() == '\t') ++i_;
  }
  // The end of a line: blank, an optional comment (ASCII or not), CR LF or LF.
  bool end() {
    blank();
    if (at() == '#') {
      while (at() != '\n') ++i_;
      return true;
    }
    if (at() == '\r' && i_ + 1 < t_.size() && t_[i_ + 1] == '\n') ++i_;
    return at() == '\n' || fail("unexpected text after the value (one `key = value` per line)");
  }
  // A one-line basic ("...", escapes) or literal ('...') string.
  bool string() {
    const char q = at();
    if (i_ + 2 < t_.size() && t_[i_ + 1] == q && t_[i_ + 2] == q) return fail("multi-line strings are not used in scene files");
    ++i_;
    for (;;) {
      const char c = at();
      if (c == '\n') return fail("unterminated string");
      if (static_cast<unsigned char>(c) >= 0x80) return fail("scene files are ASCII outside comments");
      ++i_;
      if (c == q) return true;
      if (q == '"' && c == '\\') {
        if (at() == '\n') return fail("unterminated string");
        ++i_;
      }
    }
  }
  bool key() {
    if (at() == '"' || at() == '\'') return string();
    if (!bare_key_char(at())) return fail("a key must start with a letter, digit, '_', '-' or a quote");
    while (bare_key_char(at())) ++i_;
    return true;
  }
  bool dotted_key() {
    for (;;) {
      blank();
      if (!key()) return false;
      blank();
      if (at() != '.') return true;
      ++i_;
    }
  }
  void check_line() {
    blank();
    const char c = at();
    if (c == '\n' || c == '#' || c == '\r') {
      end();
      return;
    }
    if (c == '[') {
      ++i_;
      const bool array = at() == '[';
      if (array) ++i_;
      if (!dotted_key()) return;
      if (at() != ']' || (array && (i_ + 1 >= t_.size() || t_[i_ + 1] != ']'))) {
        fail(array ? "expected ]] closing the table header" : "expected ] closing the table header");
        return;
      }
      i_ += array ? 2 : 1;
      end();
      return;
    }
    if (!dotted_key()) return;
    if (at() != '=') {
      fail("expected = after the key");
      return;
    }
    ++i_;
    blank();
    const char v = at();
    if (v == '"' || v == '\'') {
      if (!string()) return;
    } else if (v == '[' || v == '{') {
      fail("scene fields are numbers, strings or booleans (no arrays or inline tables)");
      return;
    } else {  // a number or a boolean: toml++ reads the token
      const std::size_t from = i_;
      while (bare_key_char(at()) || at() == '.' || at() == '+' || at() == ':') ++i_;
      if (i_ == from) {
        fail("expected a number, a string or true/false");
        return;
      }
    }
    end();
  }

  std::string_view t_;
  std::size_t i_ = 0, line_start_ = 0;
  std::uint32_t line_ = 1;
  Hazard h_{};
};

}  // namespace

bool parse_scene_toml(std::string_view text, std::string_view source_name, Scene& out, SceneParseError& err) {
  err = SceneParseError{};
  out = Scene{};
  Ctx c{source_name, err};
  if (const Hazard h = SubsetCheck(text).run(); h.line != 0) {
    toml::source_region where{};
    where.begin = {h.line, h.column};
    fail(c, where, "", "syntax", h.what);
    return false;
  }
  toml::parse_result r = toml::parse(text, source_name);
  if (!r) {
    const toml::parse_error& pe = r.error();
    fail(c, pe.source(), "", "syntax", std::string(pe.description()).c_str(), Status::kBadArgument);
    return false;
  }
  const toml::table& root = r.table();
  for (auto&& [key, node] : root) {
    const std::string_view k = key.str();
    if (k == "name") {
      if (!node.is_string() || node.as_string()->get().size() >= kNameLen) {
        fail(c, node.source(), "", "name", "scene name must be a string of at most 23 characters");
        return false;
      }
      set_name(out.name, node.as_string()->get().c_str());
    } else if (k == "admission_override") {
      if (!node.is_boolean()) {
        fail(c, node.source(), "", "admission_override", "must be true or false");
        return false;
      }
      out.admission_override = node.as_boolean()->get();
    } else if (k == "primitive") {
      const toml::array* arr = node.as_array();
      if (!arr || !arr->is_array_of_tables()) {
        fail(c, node.source(), "", "primitive", "must be an array of tables ([[primitive]])");
        return false;
      }
      if (arr->size() > kMaxPrimitives) {
        fail(c, (*arr)[kMaxPrimitives].source(), "", "primitive", "too many primitives (at most 8)",
             Status::kOutOfRange, static_cast<double>(arr->size()), static_cast<double>(kMaxPrimitives));
        return false;
      }
      for (std::size_t i = 0; i < arr->size(); ++i) {
        if (!parse_primitive(c, *(*arr)[i].as_table(), static_cast<std::uint8_t>(i), out.prims[i])) return false;
        out.count = static_cast<std::uint8_t>(i + 1);
      }
    } else {
      const std::string ks(k);
      fail(c, key.source(), "", ks.c_str(), "unknown top-level key (name, admission_override, [[primitive]])");
      return false;
    }
  }
  if (out.name[0] == '\0') {
    fail(c, root.source(), "", "name", "the scene needs a name");
    return false;
  }
  const SceneError ve = validate(out);
  if (!ve.ok()) {
    // Point at the offending key's line.
    toml::source_region where = root.source();
    const toml::array* arr = root.get_as<toml::array>("primitive");
    if (arr && ve.index < arr->size()) {
      const toml::table* t = (*arr)[ve.index].as_table();
      where = t->source();
      if (const toml::node* n = t->get(ve.field.data())) where = n->source();
    }
    err.scene = ve;
    char what[160];
    std::snprintf(what, sizeof what, "%s (value %g, limit %g)", ve.reason.data(), ve.value, ve.limit);
    fail(c, where, ve.primitive.data(), ve.field.data(), what, ve.status, ve.value, ve.limit);
    return false;
  }
  return true;
}

}  // namespace exo::control
