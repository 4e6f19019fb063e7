// hapticctl sdo, eds and od-table: everything from the one object table (firmware/link/od_table.hpp).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "firmware/link/od_table.hpp"
#include "host_tools/hapticctl/cli_globals.hpp"
#include "host_tools/hapticctl/link_client.hpp"
#include "host_tools/hapticctl/scene_check.hpp"

namespace hapticctl {

using namespace exo::link;

namespace {

// INDEX[:SUB]: the index in hex (0x optional, as CANopen tools write it), the sub-index decimal
// or 0x-hex.
bool parse_address(const char* s, std::uint16_t& index, std::uint8_t& sub) {
  char* end = nullptr;
  const unsigned long i = std::strtoul(s, &end, 16);
  if (end == s || i > 0xFFFF) return false;
  index = static_cast<std::uint16_t>(i);
  sub = 0;
  if (*end == '\0') return true;
  if (*end != ':') return false;
  const char* p = end + 1;
  const unsigned long k = std::strtoul(p, &end, 0);
  if (end == p || *end != '\0' || k > 0xFF) return false;
  sub = static_cast<std::uint8_t>(k);
  return true;
}

std::string label(std::uint16_t index, std::uint8_t sub) {
  char b[160], n[96] = "?";
  if (const od::Entry* e = od::find(index, sub)) od::element_name(*e, sub, n, sizeof n);
  std::snprintf(b, sizeof b, "0x%04X:%u %s", index, sub, n);
  return b;
}

int sdo_read(LinkClient& link, std::uint16_t index, std::uint8_t sub) {
  const od::Entry* e = od::find(index, sub);
  std::string text;
  std::uint32_t value = 0;
  SdoResult r;
  if (e && e->type == od::Type::kString) r = link.sdo_upload_string(index, sub, text);
  else r = link.sdo_read(index, sub), value = r.value;
  if (!r.ok()) {
    std::fprintf(stderr, "hapticctl sdo: %s: %s\n", label(index, sub).c_str(), describe_abort(r.abort).c_str());
    return 1;
  }
  const bool is_text = e && e->type == od::Type::kString;
  if (globals().json) {
    if (is_text) std::printf("{\"index\": %u, \"sub\": %u, \"value\": \"%s\"}\n", index, sub, json_escape(text).c_str());
    else std::printf("{\"index\": %u, \"sub\": %u, \"value\": %u}\n", index, sub, value);
  } else if (is_text) {
    std::printf("%s = \"%s\"\n", label(index, sub).c_str(), text.c_str());
  } else {
    std::printf("%s = %u (0x%X)%s%s\n", label(index, sub).c_str(), value, value, e && e->unit[0] ? " " : "",
                e ? e->unit : "");
  }
  return 0;
}

int sdo_write(LinkClient& link, std::uint16_t index, std::uint8_t sub, const char* text) {
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text, &end, 0);
  if (end == text || *end != '\0' || v > 0xFFFFFFFFull) {
    std::fprintf(stderr, "hapticctl sdo: VALUE '%s' is not a number (decimal or 0x-hex, 32 bits)\n", text);
    return 2;
  }
  const od::Entry* e = od::find(index, sub);
  // The table's size; an object the table does not know is written as 4 bytes.
  const std::uint8_t size = e && od::size_of(e->type) ? od::size_of(e->type) : 4;
  const SdoResult r = link.sdo_write(index, sub, static_cast<std::uint32_t>(v), size);
  if (!r.ok()) {
    std::fprintf(stderr, "hapticctl sdo: %s: %s\n", label(index, sub).c_str(), describe_abort(r.abort).c_str());
    return 1;
  }
  if (globals().json) std::printf("{\"index\": %u, \"sub\": %u, \"written\": %llu}\n", index, sub, v);
  else std::printf("%s := %llu\n", label(index, sub).c_str(), v);
  return 0;
}

}  // namespace

int cmd_sdo(int argc, char** argv) {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  const bool rd = argc == 3 && !std::strcmp(argv[1], "read");
  const bool wr = argc == 4 && !std::strcmp(argv[1], "write");
  if ((!rd && !wr) || !parse_address(argv[2], index, sub)) {
    std::fprintf(stderr, "usage: hapticctl sdo read INDEX[:SUB] | write INDEX[:SUB] VALUE   (INDEX hex, e.g. 1017 or 0x1018:2)\n");
    return 2;
  }
  LinkClient link(require_link());
  return rd ? sdo_read(link, index, sub) : sdo_write(link, index, sub, argv[3]);
}

// ------------------------------------------------------------------------------- EDS (CiA 306)

namespace {

// The EDS's fixed dates: a generated file must not change with the day it was generated.
constexpr const char* kEdsDate = "12-16-2026";
constexpr const char* kEdsTime = "12:00PM";

std::string default_text(const od::Entry& e, const char* board) {
  char b[64];
  if (e.type == od::Type::kDomain) return "";
  if (e.type == od::Type::kString) return e.var == od::Var::kName ? std::string("exohaptics ") + board : "";
  if (e.var == od::Var::kProductCode) std::snprintf(b, sizeof b, "0x%08X", od::product_code(board));
  else if (e.node_relative) std::snprintf(b, sizeof b, "$NODEID+0x%X", e.def);
  else std::snprintf(b, sizeof b, "0x%0*X", od::size_of(e.type) * 2, e.def);
  return b;
}

void print_sub(std::FILE* out, const od::Entry& e, std::uint8_t sub, const char* section, const char* board) {
  char name[96];
  std::fprintf(out, "[%s]\nParameterName=%s\nObjectType=0x7\nDataType=0x%04X\nAccessType=%s\nDefaultValue=%s\nPDOMapping=%d\n",
               section, od::element_name(e, sub, name, sizeof name), static_cast<unsigned>(e.type), od::to_string(e.access),
               default_text(e, board).c_str(), e.pdo ? 1 : 0);
  if (od::writable(e.access) && e.type != od::Type::kDomain && e.max > e.min)
    std::fprintf(out, "LowLimit=0x%X\nHighLimit=0x%X\n", e.zero_off ? 0u : e.min, e.max);
  std::fprintf(out, "\n");
}

unsigned highest_sub(const od::Object& o) {
  unsigned hi = 0;
  for (const od::Entry& e : od::kEntries)
    if (e.index == o.index && e.sub_last > hi) hi = e.sub_last;
  return hi;
}

void print_object(std::FILE* out, const od::Object& o, const char* board) {
  char sec[32];
  if (o.kind == od::Kind::kVar) {
    std::snprintf(sec, sizeof sec, "%04X", o.index);
    print_sub(out, *od::find(o.index, 0), 0, sec, board);
    return;
  }
  std::fprintf(out, "[%04X]\nParameterName=%s\nObjectType=0x%X\nSubNumber=%u\n\n", o.index, o.name,
               static_cast<unsigned>(o.kind), highest_sub(o) + 1);
  for (const od::Entry& e : od::kEntries) {
    if (e.index != o.index) continue;
    for (unsigned s = e.sub; s <= e.sub_last; ++s) {
      std::snprintf(sec, sizeof sec, "%04Xsub%X", o.index, s);
      print_sub(out, e, static_cast<std::uint8_t>(s), sec, board);
    }
  }
}

enum class Group { kMandatory, kOptional, kManufacturer };
Group group_of(std::uint16_t index) {
  if (index == 0x1000 || index == 0x1001 || index == 0x1018) return Group::kMandatory;
  return index >= 0x2000 && index < 0x6000 ? Group::kManufacturer : Group::kOptional;
}

void print_group(std::FILE* out, Group g, const char* title, const char* board) {
  unsigned n = 0;
  for (const od::Object& o : od::kObjects) n += group_of(o.index) == g;
  std::fprintf(out, "[%s]\nSupportedObjects=%u\n", title, n);
  unsigned k = 0;
  for (const od::Object& o : od::kObjects)
    if (group_of(o.index) == g) std::fprintf(out, "%u=0x%04X\n", ++k, o.index);
  std::fprintf(out, "\n");
  for (const od::Object& o : od::kObjects)
    if (group_of(o.index) == g) print_object(out, o, board);
}

void print_header(std::FILE* out, const char* board) {
  std::fprintf(out,
               "; exohaptics object dictionary (CiA 306 EDS), generated by `hapticctl eds --board %s` from\n"
               "; firmware/link/od_table.hpp. Do not edit: `make eds` regenerates it.\n"
               "[FileInfo]\nFileName=exohaptics.eds\nFileVersion=1\nFileRevision=0\nEDSVersion=4.0\n"
               "Description=exohaptics force-reflecting haptic rig, board %s\nCreationTime=%s\nCreationDate=%s\n"
               "CreatedBy=hapticctl eds\nModificationTime=%s\nModificationDate=%s\nModifiedBy=hapticctl eds\n\n",
               board, board, kEdsTime, kEdsDate, kEdsTime, kEdsDate);
  std::fprintf(out,
               "[DeviceInfo]\nVendorName=exohaptics\nVendorNumber=0x%08X\nProductName=exohaptics %s\n"
               "ProductNumber=0x%08X\nRevisionNumber=0x%08X\nOrderCode=exohaptics-%s\n"
               "BaudRate_10=0\nBaudRate_20=0\nBaudRate_50=0\nBaudRate_125=1\nBaudRate_250=1\nBaudRate_500=1\n"
               "BaudRate_800=0\nBaudRate_1000=1\nSimpleBootUpMaster=0\nSimpleBootUpSlave=1\nGranularity=0\n"
               "DynamicChannelsSupported=0\nGroupMessaging=0\nNrOfRXPDO=1\nNrOfTXPDO=5\nLSS_Supported=0\n\n",
               od::kVendorId, board, od::product_code(board), od::kRevision, board);
  std::fprintf(out, "[DummyUsage]\nDummy0001=0\nDummy0002=0\nDummy0003=0\nDummy0004=0\nDummy0005=0\nDummy0006=0\nDummy0007=0\n\n");
}

}  // namespace

int cmd_eds(int argc, char** argv) {
  const char* board = "isu_haptic";
  if (argc == 3 && !std::strcmp(argv[1], "--board")) board = argv[2];
  else if (argc != 1) {
    std::fprintf(stderr, "usage: hapticctl eds [--board isu_haptic|sim]\n");
    return 2;
  }
  print_header(stdout, board);
  print_group(stdout, Group::kMandatory, "MandatoryObjects", board);
  print_group(stdout, Group::kOptional, "OptionalObjects", board);
  print_group(stdout, Group::kManufacturer, "ManufacturerObjects", board);
  return 0;
}

// ------------------------------------------------------------------------- docs/link.md's table

int cmd_od_table(int argc, char**) {
  if (argc != 1) {
    std::fprintf(stderr, "usage: hapticctl od-table\n");
    return 2;
  }
  std::printf("| index | sub | name | type | access | default | range | unit | content |\n"
              "|---|---|---|---|---|---|---|---|---|\n");
  for (const od::Entry& e : od::kEntries) {
    char sub[16], range[48] = "", def[48];
    if (e.sub_last > e.sub) std::snprintf(sub, sizeof sub, "%u..%u", e.sub, e.sub_last);
    else std::snprintf(sub, sizeof sub, "%u", e.sub);
    if (od::writable(e.access) && e.type != od::Type::kDomain)
      std::snprintf(range, sizeof range, "%s%u..%u", e.zero_off ? "0, " : "", e.min, e.max);
    std::snprintf(def, sizeof def, "%s", default_text(e, "`<board>`").c_str());
    if (e.type == od::Type::kString && e.var == od::Var::kName) std::snprintf(def, sizeof def, "`exohaptics <board>`");
    if (e.var == od::Var::kProductCode) std::snprintf(def, sizeof def, "per board");
    std::printf("| 0x%04X | %s | %s | %s | %s | %s | %s | %s | %s |\n", e.index, sub, e.name, od::to_string(e.type),
                od::to_string(e.access), def, range, e.unit, e.doc);
  }
  return 0;
}

}  // namespace hapticctl
