#include "firmware/link/od_table.hpp"

#include <cstdio>
#include <cstring>

#include "firmware/link/protocol.hpp"

namespace exo::link::od {

static_assert(kLinkCounterCount == static_cast<unsigned>(LinkCounter::kCount), "0x2001 has one sub per link counter");
static_assert(kAppCounterCount == static_cast<unsigned>(AppCounter::kCount), "0x2003 has one sub per app counter");

namespace {
// Every entry's object is listed, entries of one object are contiguous and in sub order, and a
// writable entry's range is not empty: checked at compile time.
constexpr bool table_is_consistent() {
  for (std::size_t i = 0; i < std::size(kEntries); ++i) {
    const Entry& e = kEntries[i];
    bool listed = false;
    for (const Object& o : kObjects) listed = listed || o.index == e.index;
    if (!listed || e.sub_last < e.sub) return false;
    if (i > 0 && kEntries[i - 1].index == e.index && kEntries[i - 1].sub_last >= e.sub) return false;
    if (i > 0 && kEntries[i - 1].index > e.index) return false;
    if (writable(e.access) && e.type != Type::kDomain && e.min > e.max) return false;
  }
  return true;
}
static_assert(table_is_consistent(), "od_table: an entry's object is missing, or entries are out of order");
}  // namespace

const char* to_string(Type t) {
  switch (t) {
    case Type::kU8: return "UNSIGNED8";
    case Type::kU16: return "UNSIGNED16";
    case Type::kU32: return "UNSIGNED32";
    case Type::kString: return "VISIBLE_STRING";
    case Type::kDomain: return "DOMAIN";
  }
  return "?";
}

const char* to_string(Access a) {
  switch (a) {
    case Access::kRo: return "ro";
    case Access::kWo: return "wo";
    case Access::kRw: return "rw";
    case Access::kConst: return "const";
  }
  return "?";
}

const Entry* find(std::uint16_t index, std::uint8_t sub) {
  for (const Entry& e : kEntries)
    if (e.index == index && sub >= e.sub && sub <= e.sub_last) return &e;
  return nullptr;
}

const Object* object_of(std::uint16_t index) {
  for (const Object& o : kObjects)
    if (o.index == index) return &o;
  return nullptr;
}

const char* element_name(const Entry& e, std::uint8_t sub, char* buf, std::size_t cap) {
  const unsigned i = static_cast<unsigned>(sub - e.sub);
  if (e.var == Var::kLinkCounter && i < kLinkCounterCount)
    std::snprintf(buf, cap, "%s %s", e.name, to_string(static_cast<LinkCounter>(i)));
  else if (e.var == Var::kAppCounter && i < kAppCounterCount)
    std::snprintf(buf, cap, "%s %s", e.name, to_string(static_cast<AppCounter>(i)));
  else if (e.sub_last > e.sub)
    std::snprintf(buf, cap, "%s %u", e.name, i + 1);
  else
    std::snprintf(buf, cap, "%s", e.name);
  return buf;
}

std::uint32_t product_code(const char* board) { return board && !std::strcmp(board, "sim") ? 2u : 1u; }

}  // namespace exo::link::od
