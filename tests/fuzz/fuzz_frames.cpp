// libFuzzer: every payload decoder of the protocol and the scene blob decoder, the latter twice: on
// the input as it is (a damaged blob is refused at its CRC) and on the input sealed as an uploader
// would (magic, version, length and CRC made right), so that every mutation reaches the field
// decoder. Invariants: decoders never read past the frame; a scene that decodes re-encodes to the
// same bytes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "firmware/link/crc32.hpp"
#include "firmware/link/protocol.hpp"
#include "firmware/link/scene_codec.hpp"

using namespace exo::link;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size >= 3) {
    CanFrame f;
    f.id = (static_cast<std::uint32_t>(data[0]) << 8 | data[1]) & 0x7FF;
    f.len = static_cast<std::uint8_t>(data[2] % 9);
    f.remote = data[2] & 0x80;
    for (std::size_t i = 0; i < 8 && 3 + i < size; ++i) f.data[i] = data[3 + i];
    Heartbeat h;
    (void)decode(f, h);
    Emcy e;
    (void)decode(f, e);
    SurfaceSample s;
    if (decode(f, s) && !(s.pos_m == s.pos_m)) std::abort();
    TelemetryFrames t;
    (void)decode_telemetry(f, node_of(f.id), t);
  }
  static exo::control::Scene scene;
  static std::uint8_t again[kSceneMaxBytes];
  auto round_trip = [](const std::uint8_t* p, std::size_t n) {
    SceneCodecError err;
    if (!deserialize_scene(p, n, scene, err)) return;
    // NaN payloads may differ bit-wise only if the encoder canonicalised them; ours copies bits.
    if (serialize_scene(scene, again, sizeof again) != n || std::memcmp(again, p, n) != 0) std::abort();
  };
  round_trip(data, size);
  if (size >= kSceneHeaderBytes + 4 && size <= kSceneMaxBytes) {
    static std::uint8_t sealed[kSceneMaxBytes];
    std::memcpy(sealed, data, size);
    const auto put = [](std::uint8_t* p, std::uint32_t v, int bytes) {
      for (int i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
    };
    put(sealed, kSceneMagic, 4);
    put(sealed + 4, kSceneVersion, 2);
    put(sealed + 6, static_cast<std::uint32_t>(size - kSceneHeaderBytes - 4), 2);
    put(sealed + size - 4, crc32(sealed, size - 4), 4);
    round_trip(sealed, size);
  }
  return 0;
}
