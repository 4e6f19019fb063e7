#!/usr/bin/env python3
# ctest: RUN_SERIAL (the image on the real-time clock: a shared CPU makes it miss ticks)
"""A flood at 100x the nominal input rate cannot hurt the loop. Nominal input is the 100 Hz
surface stream plus the 10 Hz host heartbeat, 110 frames/s; each flood is 11,000 lines/s of one
kind for 3 s onto the image's pty (unpinned, as a user runs it): junk bytes, over-long lines,
valid frames with unknown ids, frames with bad lengths, SDO requests (over-long lines fill the
line faster than the device reads it at its budget: the writer keeps it full). The image renders
a wall the finger rests in (2 mm deep, 1000 N/m) ACTIVE throughout; against the worse of two runs
without a flood (same length, same scene, one before and one after), each flood run may miss at
most max(100, 5 % of the ticks) more ticks [this shared 2-core machine's scheduling noise; the
harm this guards against was thousands], must keep the supervisor ACTIVE with nothing latched,
and the coil force must stay within what the scene commands: every undamped sample's command is
the wall's law at the logged finger state, the coil's current follows its command tick by tick
(the image's coil current mismatch detector stays silent: over_scene below), and below 8 N in the
100 Hz telemetry log (the finger rests 2 mm deep in a 1000 N/m wall: 2 N; unflooded runs on this loaded machine
peak at 2-6 N when the image is stalled for up to 100 ms by other processes and the plant runs
on), short of the coil's 9.4 N clamp the harm guarded against drove it to; an unstable loop also
latches PSD out of range or the passivity guard, which the ACTIVE check catches. So does a long
scheduling stall of the image (this machine's load; the image runs with --stall-ms 1000, where
the rig's 5 ms bound would latch "controller stall" first): the plant runs on with the outputs
held, the finger drifts off the stalled yoke (the held coil force is one tick's, its damping term
included) and the wall pushes it back when the image resumes; in process, 100 ms stalls leave the
PSD 3.6 mm off (its range 5.7 mm) and repeated 20-100 ms stalls latch PSD out of range. Each run
prints its latest tick, to tell such a run from a flood's harm."""
import csv, json, os, random, subprocess, sys, tempfile, threading, time

sys.path.insert(0, os.path.join(os.environ["EXO_ROOT"], "tests", "support"))
from integ import check, finish, hapticctl, start_image_on_pty, stop_image  # noqa: E402

root = os.environ["EXO_ROOT"]
image = os.path.join(os.environ["EXO_BUILD"], "exohaptics")
ctl = os.path.join(os.environ["EXO_HOST_BUILD"], "hapticctl")
tmp = tempfile.mkdtemp(prefix="link_flood_")
RATE, SECONDS = 11000, 3.0
rng = random.Random(1)
scene = os.path.join(tmp, "rest.toml")
POS_M, K_NPM, B_NSPM = -0.002, 1000.0, 2.0
open(scene, "w").write('name = "rest"\n[[primitive]]\nname = "floor"\nkind = "wall"\npos_m = %r\n'
                       'side = "above"\nk_npm = %r\nb_nspm = %r\n' % (POS_M, K_NPM, B_NSPM))


def junk():
    return bytes(rng.choice(b"0123456789ABCDEFtTrRxyz ") for _ in range(20)) + b"\r"


KINDS = {
    "junk": junk,
    "over-long lines": lambda: b"A" * 300 + b"\r",
    "unknown ids": lambda: b"t3018" + b"00" * 8 + b"\r",          # RPDO2 of node 1: not used
    "bad lengths": lambda: b"t20150102030405\r",                 # RPDO1 with 5 bytes
    "SDO requests": lambda: b"t6018" + b"4000100000000000" + b"\r",  # upload 0x1000
}


def flood(path, make_line, stop):
    fd = os.open(path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    import tty
    tty.setraw(fd)
    os.write(fd, b"O\r")
    per_slice = RATE // 100  # every 10 ms
    sent, t_next = 0, time.monotonic()
    while not stop.is_set():
        chunk = b"".join(make_line() for _ in range(per_slice))
        try:
            os.write(fd, chunk)
            sent += per_slice
        except BlockingIOError:
            pass  # the line is full: the device reads at its budget
        try:
            while os.read(fd, 65536):
                pass
        except (BlockingIOError, OSError):
            pass
        t_next += 0.01
        time.sleep(max(0.0, t_next - time.monotonic()))
    os.write(fd, b"C\r")
    os.close(fd)
    return sent


def run(kind):
    stats, log = os.path.join(tmp, "stats_%s.json" % kind[:4]), os.path.join(tmp, "log_%s.csv" % kind[:4])
    img, link = start_image_on_pty(image, "--duration", "0", "--stats-json", stats, "--log", log)
    try:
        rc, out = hapticctl(ctl, link, "push", scene)
        rc2, out2 = hapticctl(ctl, link, "nmt", "start")
        ok = rc == 0 and rc2 == 0
        sent = 0
        if kind == "none":
            time.sleep(SECONDS)
        else:
            stop = threading.Event()
            res = {}
            th = threading.Thread(target=lambda: res.update(n=flood(link.split(":", 1)[1], KINDS[kind], stop)))
            th.start()
            time.sleep(SECONDS)
            stop.set()
            th.join()
            sent = res.get("n", 0)
        p = subprocess.run([ctl, "--link", link, "--json", "status"], capture_output=True, text=True, timeout=20)
        st = json.loads(p.stdout) if p.returncode == 0 else {}
    finally:
        img.terminate()
        stop_image(img)
    s = json.load(open(stats)) if os.path.exists(stats) else {}
    rows = [r for r in csv.DictReader(open(log))] if os.path.exists(log) else []
    fa = max((abs(float(r["force_act_n"])) for r in rows), default=0.0)
    fc = max((abs(float(r["force_cmd_n"])) for r in rows), default=0.0)
    return dict(ok=ok, sent=sent, st=st, ticks=s.get("ticks_run", 0), missed=s.get("missed_ticks", -1), fa=fa, fc=fc,
                late_ms=s.get("max_late_us", 0.0) / 1000.0,
                **over_scene(rows))


def over_scene(rows):
    """The scene's command, from the telemetry log (one tick in ten). Where the passivity guard adds
    no damping, the rendered command is the wall's law at the logged finger state, exactly:
    f = -max(0, K (x - pos) + B v) inside the wall (samples in ACTIVE whose tick rendered: the one
    before was ACTIVE too; the guard's damping uses the raw velocity, which the log does not carry).
    The coil's current against its command is checked tick by tick by the image itself: the
    safety monitor's coil current mismatch (fault 13, 0.3 A + 5 % for 10 ticks, docs/safety.md),
    which the "nothing latched" check holds silent; the log only shows the coil's peak beside the
    logged commands' (printed: the coil carries the previous tick's command, and a stall's or the
    guard's one-tick command may not be logged). Returns the worst deviation from the law and the
    coil's peak over the logged commands' peak."""
    law_dev, was_active = 0.0, False
    for r in rows:
        active = r["supervisor_state"] == "2"
        if active and was_active and float(r["passivity_damping_nspm"]) == 0.0:
            x, v = float(r["finger_pos_m"]), float(r["finger_vel_mps"])
            law = -max(0.0, K_NPM * (x - POS_M) + B_NSPM * v) if x > POS_M else 0.0
            law_dev = max(law_dev, abs(float(r["force_cmd_n"]) - law))
        was_active = active
    cmd = max((abs(float(r["force_cmd_n"])) for r in rows), default=0.0)
    act = max((abs(float(r["force_act_n"])) for r in rows), default=0.0)
    return dict(law_dev=law_dev, act_over=act - cmd)


def baseline(when):
    b = run("none")
    print("without a flood (%s): %d ticks, %d missed, the latest tick %.1f ms late, max |force| act %.3f N cmd %.3f N; "
          "off the wall's law %.1e N, coil over the commands %.3f N"
          % (when, b["ticks"], b["missed"], b["late_ms"], b["fa"], b["fc"], b["law_dev"], b["act_over"]))
    check("the unflooded run (%s): scene pushed, ACTIVE, a force rendered (below 8 N), ticks counted" % when,
          b["ok"] and b["st"].get("state") == "ACTIVE" and 0.5 < b["fc"] < 8.0 and b["fa"] < 8.0 and b["ticks"] > 0
          and b["missed"] >= 0 and b["law_dev"] < 1e-6, b["st"])
    return b


base = baseline("before")
results = {kind: run(kind) for kind in KINDS}
after = baseline("after")
base = dict(base, missed=max(base["missed"], after["missed"]), f=max(base["fc"], after["fc"], base["fa"], after["fa"]))
for kind, r in results.items():
    allow = max(100, int(0.05 * base["ticks"]))
    print("%-16s %6d lines: %d ticks, %d missed (allowance %d over %d), the latest tick %.1f ms late, max |force| act %.3f cmd %.3f N, link: %s"
          % (kind, r["sent"], r["ticks"], r["missed"], allow, base["missed"], r["late_ms"], r["fa"], r["fc"],
             {k: r["st"].get("counters", {}).get(k) for k in ("malformed_lines", "unknown_ids", "bad_lengths", "budget_exhausted", "time_budget_exhausted", "sdo_aborts", "answers_suppressed")}))
    want = 0.8 * RATE * SECONDS if kind != "over-long lines" else 0.2 * RATE * SECONDS
    check("%s: flooded at up to %d lines/s (%d sent)" % (kind, RATE, r["sent"]), r["sent"] >= want)
    check("%s: no more missed ticks than without it (%d vs %d + %d)" % (kind, r["missed"], base["missed"], allow),
          0 <= r["missed"] <= base["missed"] + allow)
    check("%s: still ACTIVE, nothing latched" % kind, r["st"].get("state") == "ACTIVE" and r["st"].get("faults") == 0, r["st"])
    check("%s: the coil force within the scene's command (act %.3f, cmd %.3f N < 8 N; unflooded %.3f N)"
          % (kind, r["fa"], r["fc"], base["f"]), max(r["fa"], r["fc"]) < 8.0)
    check("%s: the command is the wall's law (off by %.1e N where undamped; the coil's peak %.3f N over the logged "
          "commands', its current held to the command by fault 13's silence)" % (kind, r["law_dev"], r["act_over"]),
          r["law_dev"] < 1e-6)
finish()
