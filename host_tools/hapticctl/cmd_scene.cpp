// hapticctl push SCENE [--no-check] and check SCENE.
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "firmware/link/crc32.hpp"
#include "firmware/link/scene_codec.hpp"
#include "host_tools/hapticctl/cli_globals.hpp"
#include "host_tools/hapticctl/link_client.hpp"
#include "host_tools/hapticctl/scene_check.hpp"

namespace hapticctl {

using namespace exo::link;

int cmd_check(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: hapticctl check SCENE.toml\n");
    return 2;
  }
  SceneCheck c = load_scene(argv[1]);
  check_scene_offline(c);
  if (globals().json) {
    std::printf("{\"scene\": \"%s\", \"ok\": %s, \"message\": \"%s\"}\n", json_escape(argv[1]).c_str(),
                c.admitted ? "true" : "false", json_escape(c.message).c_str());
  } else {
    std::printf("%s: %s%s\n", argv[1], c.admitted ? "ok: " : "refused: ", c.message.c_str());
  }
  return c.admitted ? 0 : 1;
}

int cmd_push(int argc, char** argv) {
  const char* path = nullptr;
  bool check = true, corrupt = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--no-check")) check = false;
    else if (!std::strcmp(argv[i], "--inject-crc-error")) corrupt = true;
    else if (!path) path = argv[i];
    else path = nullptr, i = argc;
  }
  if (!path) {
    std::fprintf(stderr, "usage: hapticctl push SCENE.toml [--no-check] [--inject-crc-error]\n"
                 "  --no-check          skip the local checks (the firmware still judges)\n"
                 "  --inject-crc-error  flip one bit after the CRC is computed (tests the firmware's check)\n");
    return 2;
  }
  SceneCheck c = load_scene(path);
  if (!c.parsed) {
    std::fprintf(stderr, "hapticctl: %s\n", c.message.c_str());
    return 1;
  }
  if (check) {
    check_scene_offline(c);
    if (!c.admitted) {
      std::fprintf(stderr, "hapticctl: %s: refused before sending: %s\n", path, c.message.c_str());
      return 1;
    }
  }
  std::vector<std::uint8_t> blob(kSceneMaxBytes);
  const std::size_t n = serialize_scene(c.scene, blob.data(), blob.size());
  if (n == 0) {
    std::fprintf(stderr, "hapticctl: %s: the scene does not fit the upload format\n", path);
    return 1;
  }
  blob.resize(n);
  const std::uint32_t crc = get_u32(blob.data() + n - 4);
  if (corrupt) blob[n / 2] ^= 0x01;  // a test aid: one flipped bit the firmware must catch
  LinkClient link(require_link());
  const bool tty = isatty(2);
  const double t0 = LinkClient::now_s();
  int last_pct = -1;
  const SdoResult r = link.sdo_download(od::kSceneData, 1, blob, [&](std::size_t done, std::size_t total) {
    const int pct = static_cast<int>(100 * done / total);
    if (globals().json || pct == last_pct || (!tty && pct != 100 && pct % 25 != 0)) return;
    last_pct = pct;
    std::fprintf(stderr, "%supload %3d%% (%zu/%zu bytes)%s", tty ? "\r" : "", pct, done, total, tty ? "" : "\n");
  });
  if (tty && !globals().json) std::fprintf(stderr, "\n");
  const double dt = LinkClient::now_s() - t0;
  if (!r.ok()) {
    std::string reason;
    const SdoResult rr = link.sdo_upload_string(od::kSceneStatus, 5, reason);
    if (!rr.ok()) reason = "(reason not readable: " + describe_abort(rr.abort) + ")";
    if (globals().json) {
      std::printf("{\"scene\": \"%s\", \"verdict\": \"refused\", \"abort\": %u, \"abort_text\": \"%s\", \"reason\": \"%s\"}\n",
                  json_escape(path).c_str(), r.abort, json_escape(sdo::abort_text(r.abort)).c_str(),
                  json_escape(reason).c_str());
    } else {
      std::printf("%s: REFUSED by the firmware: %s\n  reason: %s\n  (the running scene is unchanged)\n", path,
                  describe_abort(r.abort).c_str(), reason.c_str());
    }
    return 1;
  }
  const SdoResult gen = link.sdo_read(od::kSceneStatus, 3);
  if (globals().json) {
    std::printf("{\"scene\": \"%s\", \"verdict\": \"admitted\", \"bytes\": %zu, \"crc\": %u, \"generation\": %u, \"upload_s\": %.3f}\n",
                json_escape(path).c_str(), n, crc, gen.value, dt);
  } else {
    std::printf("%s: admitted: scene '%s', %u primitive(s), %zu bytes, CRC-32 0x%08X, generation %u (%.2f s)\n", path,
                c.scene.name.data(), c.scene.count, n, crc, gen.value, dt);
  }
  return 0;
}

}  // namespace hapticctl
