#include "firmware/link/od_access.hpp"

namespace exo::link {

namespace ab = sdo::abort_code;

std::uint32_t range_check(const od::Entry& e, std::uint32_t v) {
  if (e.zero_off && v == 0) return 0;
  if (v > e.max) return ab::kValueTooHigh;
  if (v < e.min) return ab::kValueTooLow;
  return 0;
}

std::uint32_t TableDictionary::lookup(std::uint16_t index, std::uint8_t sub, const od::Entry*& e) const {
  e = od::find(index, sub);
  if (e) return 0;
  return od::object_of(index) ? ab::kNoSubIndex : ab::kNoObject;
}

std::uint32_t TableDictionary::read(std::uint16_t index, std::uint8_t sub, std::uint32_t& v, std::uint8_t& size) {
  const od::Entry* e = nullptr;
  if (const std::uint32_t code = lookup(index, sub, e)) return code;
  if (!od::readable(e->access)) return ab::kWriteOnly;
  size = od::size_of(e->type);
  if (size == 0) return ab::kLength;  // a string read as a value: only read_string() serves it
  v = e->var == od::Var::kConst ? od::default_for(*e, node_) : store_.get(e->var, static_cast<std::uint8_t>(sub - e->sub));
  return 0;
}

std::uint32_t TableDictionary::write(std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t size) {
  const od::Entry* e = nullptr;
  if (const std::uint32_t code = lookup(index, sub, e)) return code;
  if (!od::writable(e->access)) return ab::kReadOnly;
  const std::uint8_t want = od::size_of(e->type);
  // size 0: the client did not indicate it (CiA 301 allows that); the object's size is taken.
  if (want == 0 || (size != 0 && size != want)) return ab::kLength;
  if (want < 4) v &= (1u << (8 * want)) - 1u;
  if (const std::uint32_t code = range_check(*e, v)) return code;
  return store_.set(e->var, static_cast<std::uint8_t>(sub - e->sub), v);
}

const char* TableDictionary::read_string(std::uint16_t index, std::uint8_t sub) {
  const od::Entry* e = od::find(index, sub);
  if (!e || e->type != od::Type::kString) return nullptr;
  return store_.get_string(e->var);
}

bool TableDictionary::is_domain(std::uint16_t index, std::uint8_t sub) {
  const od::Entry* e = od::find(index, sub);
  return e && e->type == od::Type::kDomain && od::writable(e->access);
}

std::uint32_t TableDictionary::write_domain(std::uint16_t index, std::uint8_t sub, const std::uint8_t* data, std::size_t n) {
  if (!is_domain(index, sub)) return ab::kNoObject;
  return store_.write_domain(od::find(index, sub)->var, data, n);
}

}  // namespace exo::link
