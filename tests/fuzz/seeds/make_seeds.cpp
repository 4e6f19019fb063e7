// The fuzzers' seed corpora, made by the codecs themselves (never hand-typed bytes): every scene
// file under scenes/ parsed (scene_toml) and encoded (scene_codec: magic, version, CRC right), so
// the fuzzers start inside the scene field decoder instead of at its CRC check; SDO requests of
// every object in the table and a segmented download; SLCAN sessions (open, NMT, heartbeats, a
// scene download segment by segment, surface samples, reads) as the host would send them.
//   make_seeds <scenes dir> <out dir>   writes <out>/<fuzz target>/<name> files
#include <dirent.h>
#include <sys/stat.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/control/scene_toml.hpp"
#include "firmware/link/od_table.hpp"
#include "firmware/link/protocol.hpp"
#include "firmware/link/scene_codec.hpp"
#include "firmware/link/slcan.hpp"

using namespace exo;
using namespace exo::link;
using Bytes = std::vector<std::uint8_t>;

namespace {

std::string g_out;
unsigned g_files = 0;

void put(const char* target, const std::string& name, const Bytes& b) {
  const std::string dir = g_out + "/" + target;
  ::mkdir(dir.c_str(), 0755);
  std::ofstream(dir + "/" + name, std::ios::binary).write(reinterpret_cast<const char*>(b.data()),
                                                          static_cast<std::streamsize>(b.size()));
  ++g_files;
}

constexpr std::uint8_t kNode = 1;
constexpr std::uint32_t kSdoRx = 0x600 + kNode;

// fuzz_frames' layout: u16 id (big-endian), a byte whose low part % 9 is the DLC, then the data.
Bytes frames_input(const CanFrame& f) {
  Bytes b{static_cast<std::uint8_t>(f.id >> 8), static_cast<std::uint8_t>(f.id & 0xFF), f.len};
  b.insert(b.end(), f.data.begin(), f.data.begin() + f.len);
  return b;
}

// fuzz_sdo's layout: 9 bytes per request, the first one's low part % 9 the DLC and its high
// nibble non-zero (no timeout between requests); the first byte's bit 0 picks the real table.
void sdo_record(Bytes& b, const CanFrame& f) {
  static_assert(0x11 % 9 == 8 && (0x11 & 0xF0) != 0 && (0x11 & 1) != 0, "DLC 8, in time, the real table");
  b.push_back(0x11);
  b.insert(b.end(), f.data.begin(), f.data.end());
}

// The segmented download of `blob` to index:sub, as an SDO client sends it (CiA 301 toggles).
std::vector<CanFrame> download(std::uint16_t index, std::uint8_t sub, const Bytes& blob) {
  std::vector<CanFrame> out{sdo::encode_sdo(kSdoRx, 0x21, index, sub, static_cast<std::uint32_t>(blob.size()))};
  std::uint8_t t = 0;
  for (std::size_t off = 0; off < blob.size(); t ^= 0x10) {
    const std::size_t n = blob.size() - off < 7 ? blob.size() - off : 7;
    const bool last = off + n == blob.size();
    const auto cmd = static_cast<std::uint8_t>(t | ((7 - n) << 1) | (last ? 1 : 0));
    out.push_back(sdo::encode_segment(kSdoRx, cmd, blob.data() + off, n));
    off += n;
  }
  return out;
}

// An SLCAN session: lines as the host writes them.
struct Session {
  std::string text;
  void line(const char* cmd) { text += std::string(cmd) + "\r"; }
  void frame(const CanFrame& f) {
    char buf[slcan::kMaxLine + 1];
    text.append(buf, slcan::format_frame(f, buf, sizeof buf));
  }
  Bytes bytes() const { return Bytes(text.begin(), text.end()); }
};

CanFrame nmt(NmtCommand c) {
  CanFrame f = make_frame(0, 2);
  f.data[0] = static_cast<std::uint8_t>(c);
  f.data[1] = kNode;
  return f;
}
CanFrame host_heartbeat(NmtState s) { return encode(Heartbeat{s}, 127); }

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_seeds <scenes dir> <out dir>\n");
    return 2;
  }
  const std::string scenes = argv[1];
  g_out = argv[2];
  ::mkdir(g_out.c_str(), 0755);

  // Scenes: the TOML text, its blob, and an SLCAN session that downloads it.
  std::vector<std::string> names;
  if (DIR* d = ::opendir(scenes.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string n = e->d_name;
      if (n.size() > 5 && n.compare(n.size() - 5, 5, ".toml") == 0) names.push_back(n);
    }
    ::closedir(d);
  }
  unsigned blobs = 0;
  for (const std::string& n : names) {
    const std::string text = slurp(scenes + "/" + n);
    put("fuzz_scene_toml", n, Bytes(text.begin(), text.end()));
    static control::Scene s;
    control::SceneParseError err;
    if (!control::parse_scene_toml(text, n, s, err)) continue;  // not a scene file (clay_dent: a dent script)
    Bytes blob(kSceneMaxBytes);
    blob.resize(serialize_scene(s, blob.data(), blob.size()));
    static control::Scene back;
    SceneCodecError cerr;
    if (blob.empty() || !deserialize_scene(blob.data(), blob.size(), back, cerr)) {
      std::fprintf(stderr, "make_seeds: %s does not round-trip through the codec\n", n.c_str());
      return 1;
    }
    const std::string stem = n.substr(0, n.size() - 5);
    put("fuzz_frames", stem + ".blob", blob);
    ++blobs;

    Session sess;
    sess.line("S8");
    sess.line("O");
    sess.frame(nmt(NmtCommand::kPreOperational));
    for (const CanFrame& f : download(od::kSceneData, 1, blob)) sess.frame(f);
    sess.frame(sdo::encode_sdo(kSdoRx, 0x40, 0x2201, 3, 0));  // the scene generation
    sess.frame(nmt(NmtCommand::kStart));
    sess.frame(host_heartbeat(NmtState::kOperational));
    for (int i = 0; i < 8; ++i) sess.frame(encode(SurfaceSample{0.01 - 0.001 * i, -0.1, static_cast<std::uint16_t>(i)}, kNode));
    sess.frame(host_heartbeat(NmtState::kStopped));
    sess.line("C");
    put("fuzz_link_rx", stem + ".slcan", sess.bytes());
    put("fuzz_slcan", stem + ".slcan", sess.bytes());
  }

  // Every frame kind the decoders know, through fuzz_frames' header.
  put("fuzz_frames", "heartbeat", frames_input(encode(Heartbeat{NmtState::kOperational}, kNode)));
  put("fuzz_frames", "status", frames_input(encode(NodeStatus{2, 5, 0x0009, 3, 7, 12}, kNode)));
  Emcy e;
  e.code = 0x2310;
  e.error_register = 0x03;
  e.kind = 3;
  put("fuzz_frames", "emcy", frames_input(encode(e, kNode)));
  put("fuzz_frames", "surface", frames_input(encode(SurfaceSample{0.0123, -0.05, 42}, kNode)));
  TelemetryFrames tf{};
  CanFrame tel[kTelemetryFrameCount];
  encode(tf, kNode, tel);
  for (unsigned i = 0; i < kTelemetryFrameCount; ++i) put("fuzz_frames", "telemetry" + std::to_string(i), frames_input(tel[i]));

  // SDO: a read of every object the table has, a write of each writable one at its default, and a
  // segmented download the server's 64-byte buffer holds.
  Bytes reads, writes;
  for (const od::Entry& en : od::kEntries) {
    sdo_record(reads, sdo::encode_sdo(kSdoRx, 0x40, en.index, en.sub, 0));
    if ((en.access == od::Access::kRw || en.access == od::Access::kWo) && en.type != od::Type::kDomain && en.type != od::Type::kString)
      sdo_record(writes, sdo::encode_sdo(kSdoRx, 0x23, en.index, en.sub, en.def));
  }
  put("fuzz_sdo", "read_every_object", reads);
  put("fuzz_sdo", "write_every_writable", writes);
  Bytes seg;
  const Bytes payload(40, 0x5A);
  for (const CanFrame& f : download(0x2200, 1, payload)) sdo_record(seg, f);
  put("fuzz_sdo", "segmented_download", seg);

  // SLCAN device commands as python-can and slcand open a channel, then every object read.
  Session cmds;
  for (const char* c : {"C", "S6", "V", "v", "N", "F", "Z0", "O"}) cmds.line(c);
  for (const od::Entry& en : od::kEntries) cmds.frame(sdo::encode_sdo(kSdoRx, 0x40, en.index, en.sub, 0));
  cmds.frame(nmt(NmtCommand::kResetNode));
  cmds.line("C");
  put("fuzz_slcan", "commands_and_reads", cmds.bytes());
  put("fuzz_link_rx", "commands_and_reads", cmds.bytes());

  std::printf("make_seeds: %u files (%u valid scene blobs) under %s\n", g_files, blobs, g_out.c_str());
  return blobs > 0 ? 0 : 1;
}
