#!/usr/bin/env python3
"""One admission on both sides of the link. The sim image on a pty renders a wall ACTIVE; a sweep
of walls around the admission limit (0.99 .. 1.01 of the allowed K at five dampings, and
2650 N/m at 2 N s/m, where the exact K_max admits and the table refuses) goes through
`hapticctl check` and `hapticctl push --no-check` (the firmware's verdict): the two agree on every
scene. Every refused push leaves the running scene intact and the supervisor ACTIVE (docs/scenes.md:
a refused replacement is reported, not a fault); every admitted one installs. A scene asking for
admission_override is refused by check and over the link (abort 0x0A02FFF4), counted as
overrides_refused. hapticctl check and push refuse /dev/zero by its size."""
import json, os, subprocess, sys, tempfile

sys.path.insert(0, os.path.join(os.environ["EXO_ROOT"], "tests", "support"))
from integ import check, finish, hapticctl, start_image_on_pty, stop_image  # noqa: E402

root = os.environ["EXO_ROOT"]
image = os.path.join(os.environ["EXO_BUILD"], "exohaptics")
ctl = os.path.join(os.environ["EXO_HOST_BUILD"], "hapticctl")
tmp = tempfile.mkdtemp(prefix="scene_admission_")


def wall(name, k, b, override=False):
    # 10 cm under the finger: no contact, the sweep renders nothing.
    path = os.path.join(tmp, name + ".toml")
    open(path, "w").write('name = "%s"\n%s[[primitive]]\nname = "w"\nkind = "wall"\npos_m = -0.1\nside = "below"\n'
                          'k_npm = %.17g\nb_nspm = %.17g\n' % (name, "admission_override = true\n" if override else "", k, b))
    return path


def allowed(b):
    p = subprocess.run([ctl, "stability", wall("probe", 1.0, b), "--json"], capture_output=True, text=True, timeout=20)
    return json.loads(p.stdout)["primitives"][0]["k_allowed_npm"]


def status():
    p = subprocess.run([ctl, "--link", link, "--json", "status"], capture_output=True, text=True, timeout=20)
    return json.loads(p.stdout) if p.returncode == 0 else {}


scenes = [wall("issue", 2650.0, 2.0)]
for b in (0.0, 2.0, 10.0, 40.0, 79.0):
    k = allowed(b)
    scenes += [wall("b%g_f%g" % (b, f), k * f, b) for f in (0.99, 0.999, 1.001, 1.01)]
checks = {}
for s in scenes:
    p = subprocess.run([ctl, "check", s], capture_output=True, text=True, timeout=20)
    checks[s] = p.returncode
check("check admits some of the sweep and refuses some (%d of %d admitted)" % (list(checks.values()).count(0), len(scenes)),
      0 < list(checks.values()).count(0) < len(scenes))
check("check refuses 2650 N/m at 2 N s/m (the table's limit, not the exact 2653)", checks[scenes[0]] == 1)

img, link = start_image_on_pty(image, "--duration", "0")
try:
    rc, out = hapticctl(ctl, link, "push", os.path.join(root, "scenes", "wall.toml"))
    rc2, out2 = hapticctl(ctl, link, "nmt", "start")
    check("a first scene pushed and started (ACTIVE)", rc == 0 and rc2 == 0 and "ACTIVE" in out2, out + out2)
    admitted = refused = 0
    for s in scenes:
        rc, out = hapticctl(ctl, link, "push", s, "--no-check")
        check("%s: check says %s, the firmware %s" % (os.path.basename(s), "ok" if checks[s] == 0 else "refused",
                                                     "admitted" if rc == 0 else "refused"), rc == checks[s], out)
        if rc == 0:
            admitted += 1
        else:
            refused += 1
    st = status()
    check("after the sweep: ACTIVE, nothing latched, %d installed over the first, %d refusals counted"
          % (admitted, refused), st.get("state") == "ACTIVE" and st.get("faults") == 0
          and st.get("scene_generation") == 1 + admitted and st.get("scenes_refused") == refused, st)

    over = wall("override", 4000.0, 10.0, override=True)
    p = subprocess.run([ctl, "check", over], capture_output=True, text=True, timeout=20)
    check("check refuses a scene asking for admission_override", p.returncode == 1 and "never over the link" in p.stdout,
          p.stdout)
    ok_over = wall("override_ok", 1000.0, 2.0, override=True)  # admissible, but asks for the override
    for s in (over, ok_over):
        rc, out = hapticctl(ctl, link, "push", s, "--no-check")
        check("%s pushed: refused by the firmware (0x0A02FFF4)" % os.path.basename(s),
              rc == 1 and "0x0A02FFF4" in out and "never over the link" in out, out)
    st2 = status()
    check("both counted as overrides_refused, the running scene kept, still ACTIVE",
          st2.get("counters", {}).get("overrides_refused") == 2 and st2.get("scene_generation") == st.get("scene_generation")
          and st2.get("state") == "ACTIVE" and st2.get("scenes_refused") == refused + 2, st2)
    for cmd in (["check", "/dev/zero"], ["push", "/dev/zero"]):
        rc, out = hapticctl(ctl, link, *cmd)
        check("hapticctl %s /dev/zero: exit 1, refused by its size" % cmd[0], rc == 1 and "over 65536 bytes" in out, out)
finally:
    img.terminate()
    stop_image(img)
finish()
