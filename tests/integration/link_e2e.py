#!/usr/bin/env python3
# ctest: RUN_SERIAL (the image on the real-time clock: a shared CPU makes it miss ticks)
"""End to end over the link: the sim-board image in real time on a pty; hapticctl pushes the
wall scene, starts it, streams a moving surface at 100 Hz for 2 s and logs telemetry; the log
shows the surface following the stream; an invalid scene pushed next is refused with its reason
while the first keeps running. Then bad bytes on the line: answered BEL, counted, and the link
keeps its per-tick budget."""
import csv, json, math, os, re, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.join(os.environ["EXO_ROOT"], "tests", "support"))
from integ import check, failures, finish, hapticctl, start_image_on_pty, stop_image  # noqa: E402

root = os.environ["EXO_ROOT"]
image = os.path.join(os.environ["EXO_BUILD"], "exohaptics")
ctl = os.path.join(os.environ["EXO_HOST_BUILD"], "hapticctl")
tmp = tempfile.mkdtemp(prefix="link_e2e_")


def hctl(*args, timeout=20):
    return hapticctl(ctl, link, *args, timeout=timeout)


img, link = start_image_on_pty(image, "--duration", "25", "--stats-json", os.path.join(tmp, "stats.json"))
pty_path = link.split(":", 1)[1]
print("image link:", link)
try:
    rc, out = hctl("push", os.path.join(root, "scenes", "wall_streamed.toml"))  # a wall the stream moves
    check("push wall_streamed.toml admitted", rc == 0 and "admitted" in out, out)
    rc, out = hctl("nmt", "start")
    check("nmt start -> operational, ACTIVE", rc == 0 and "ACTIVE" in out, out)

    # A ramp the wall can follow: -0.10 m to -0.08 m over 2 s, 100 Hz.
    log = os.path.join(tmp, "stream.csv")
    rc, out = hctl("stream", "ramp:-0.10:-0.08:2", "--rate", "100", "--duration", "2", "--csv", log)
    check("stream 2 s at 100 Hz", rc == 0, out)
    sent = int(re.search(r"(\d+) samples", out).group(1)) if re.search(r"(\d+) samples", out) else 0
    check("about 200 surface samples sent (got %d)" % sent, 180 <= sent <= 202, out)
    rows = list(csv.DictReader(open(log)))
    check("telemetry logged during the stream (%d rows)" % len(rows), len(rows) >= 50)
    check("CSV header carries units", rows and "surface_pos_m" in rows[0] and "force_cmd_n" in rows[0])
    # Sample seq s was streamed at host time s/100 s: its position is the ramp there.
    expected = lambda s: -0.10 + 0.02 * min(s / 100.0, 2.0) / 2.0
    moving = [r for r in rows if int(r["surface_seq"]) > 0]
    check("telemetry carries the stream's sequence numbers", len(moving) >= 40)
    haptics_glue = os.path.exists(os.path.join(root, "firmware", "app", "haptics.hpp"))
    if haptics_glue:
        err = max((abs(float(r["surface_pos_m"]) - expected(int(r["surface_seq"]))) for r in moving), default=1)
        span = (max(float(r["surface_pos_m"]) for r in moving) - min(float(r["surface_pos_m"]) for r in moving)) if moving else 0
        check("the surface in telemetry follows the stream (max error %.2e m)" % err, err < 2e-5)
        check("and moved by the ramp's 2 cm (%.4f m)" % span, span > 0.015)
    else:
        print("SKIP the surface-position check: the haptics glue (firmware/app/haptics.hpp) is not merged yet")
    seqs = [int(r["surface_seq"]) for r in moving]
    check("sequence numbers in telemetry never go back", all(b >= a for a, b in zip(seqs, seqs[1:])))

    # An invalid scene: one flipped bit after the CRC was computed.
    rc, out = hctl("push", os.path.join(root, "scenes", "wall.toml"), "--inject-crc-error")
    check("corrupted scene refused (non-zero exit)", rc == 1, out)
    check("refusal names the CRC", "0x05040004" in out and "CRC" in out, out)
    if haptics_glue:
        unstable = os.path.join(tmp, "unstable.toml")
        open(unstable, "w").write('name = "hard"\n[[primitive]]\nname = "floor"\nkind = "wall"\npos_m = -0.1\n'
                                  'side = "below"\nk_npm = 19000.0\nb_nspm = 0.0\n')
        rc, out = hctl("push", unstable, "--no-check")
        check("a wall above K_max refused by the firmware's admission", rc == 1 and "REFUSED" in out, out)
        check("with its reason (field k_npm)", "k_npm" in out, out)
    p = subprocess.run([ctl, "--link", link, "--json", "status"], capture_output=True, text=True, timeout=20)
    st = json.loads(p.stdout) if p.returncode == 0 else {}
    check("status answers", p.returncode == 0, p.stdout + p.stderr)
    check("the first scene keeps running (generation 1, ACTIVE)",
          st.get("scene_generation") == 1 and st.get("state") == "ACTIVE", p.stdout)
    check("the refusals are counted", st.get("scenes_refused", 0) >= 1 and st["counters"]["crc_errors"] == 1, p.stdout)
    app = st.get("app_counters", {})
    check("the application counters come with the status (%d of them)" % len(app),
          len(app) == 26 and app.get("scenes_installed") == 1 and app.get("scenes_refused", 0) >= 1
          and app.get("surface_updates", 0) > 0, p.stdout)

    # hapticctl sdo on any object, names and sizes from the object table.
    rc, out = hctl("sdo", "read", "1018:2")
    check("sdo read 1018:2: the product code with its name", rc == 0 and "Product code = 2" in out, out)
    rc, out = hctl("sdo", "write", "1017", "50")
    rc2, out2 = hctl("sdo", "read", "0x1017")
    check("sdo write 1017 50, read back (ms)", rc == 0 and rc2 == 0 and "= 50 (0x32) ms" in out2, out + out2)
    rc, out = hctl("sdo", "write", "1017", "5")
    check("sdo write 1017 5: refused, value too low", rc == 1 and "0x06090032" in out, out)
    rc, out = hctl("sdo", "write", "1000", "1")
    check("sdo write 1000: read-only", rc == 1 and "0x06010002" in out, out)
    rc, out = hctl("sdo", "read", "1234")
    check("sdo read 1234: no object", rc == 1 and "0x06020000" in out, out)
    rc, out = hctl("sdo", "read", "1008")
    check("sdo read 1008: the device name", rc == 0 and '"exohaptics sim"' in out, out)
    hctl("sdo", "write", "1017", "100")
    rc, out = hctl("status")
    check("status names the current NMT state", rc == 0 and "NMT operational, supervisor ACTIVE" in out, out)

    # Bad bytes straight onto the line (no other client is connected now).
    fd = os.open(pty_path, os.O_RDWR | os.O_NOCTTY)
    import termios, tty
    tty.setraw(fd)
    junk = bytes((i * 37 + 11) % 256 for i in range(4000)).replace(b"\r", b"x") + b"\r" + b"A" * 300 + b"\r"
    junk += b"t3018" + b"00" * 8 + b"\r"      # RPDO2: unknown id for this node
    junk += b"t20150102030405\r"               # RPDO1 with 5 bytes: wrong DLC
    os.write(fd, b"O\r" + junk)
    time.sleep(0.5)
    got = b""
    os.set_blocking(fd, False)
    try:
        while True:
            chunk = os.read(fd, 65536)
            if not chunk:
                break
            got += chunk
    except BlockingIOError:
        pass
    os.write(fd, b"C\r")
    os.close(fd)
    check("bad lines answered with BEL", got.count(b"\a") >= 2, repr(got[:80]))
    p = subprocess.run([ctl, "--link", link, "--json", "status"], capture_output=True, text=True, timeout=20)
    st = json.loads(p.stdout) if p.returncode == 0 else {"counters": {}, "timing": {}}
    c = st["counters"]
    check("malformed lines counted (%s)" % c.get("malformed_lines"), c.get("malformed_lines", 0) >= 2)
    check("unknown id counted", c.get("unknown_ids", 0) >= 1, p.stdout)
    check("wrong DLC counted", c.get("bad_lengths", 0) >= 1, p.stdout)
    check("the link kept its per-tick budget (max %s frames)" % st["timing"].get("link_max_frames_per_tick"),
          0 < st["timing"].get("link_max_frames_per_tick", 99) <= 16)
    check("still ACTIVE with the first scene", st.get("state") == "ACTIVE" and st.get("scene_generation") == 1, p.stdout)
    rc, out = hctl("log", "--duration", "0.5")
    check("telemetry still flowing after the flood", rc == 0, out)
finally:
    img.terminate()
    out, err = stop_image(img)
stats = json.load(open(os.path.join(tmp, "stats.json"))) if os.path.exists(os.path.join(tmp, "stats.json")) else {}
check("image exited cleanly with its stats", img.returncode == 0 and "ticks_run" in stats, err[-500:])
print("image:", (out.strip().splitlines() or [""])[-1])
finish()
