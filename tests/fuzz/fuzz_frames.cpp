// libFuzzer: every payload decoder of the protocol and the scene blob decoder.
// Invariants: decoders never read past the frame; a scene that decodes re-encodes to the same bytes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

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
  SceneCodecError err;
  if (deserialize_scene(data, size, scene, err)) {
    static std::uint8_t again[kSceneMaxBytes];
    const std::size_t n = serialize_scene(scene, again, sizeof again);
    // NaN payloads may differ bit-wise only if the encoder canonicalised them; ours copies bits.
    if (n != size || std::memcmp(again, data, size) != 0) std::abort();
  }
  return 0;
}
