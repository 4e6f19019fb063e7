#!/usr/bin/env python3
# ctest: RUN_SERIAL (the image on the real-time clock: a shared CPU makes it miss ticks)
"""Ctrl-C and SIGTERM on every hapticctl command that produces the host heartbeat (status, nmt,
sdo, push, log, stream) leave the rig in the state it was in: the command says goodbye (host
heartbeat "stopped"), so the firmware stops watching instead of latching "heartbeat lost" 500 ms
later. The short commands are caught mid-wait by addressing a node that does not answer (node 9:
they wait for its heartbeat or SDO answer while producing the host heartbeat)."""
import json, os, signal, subprocess, sys, time

sys.path.insert(0, os.path.join(os.environ["EXO_ROOT"], "tests", "support"))
from integ import check, finish, hapticctl, start_image_on_pty, stop_image  # noqa: E402

root = os.environ["EXO_ROOT"]
image = os.path.join(os.environ["EXO_BUILD"], "exohaptics")
ctl = os.path.join(os.environ["EXO_HOST_BUILD"], "hapticctl")
img, link = start_image_on_pty(image, "--duration", "60")
quiet = link + ",node=9"  # nobody answers: the command waits, producing the host heartbeat
wall = os.path.join(root, "scenes", "wall.toml")
cases = [("status", quiet, ["status"], signal.SIGINT),
         ("nmt start", quiet, ["nmt", "start"], signal.SIGTERM),
         ("sdo read", quiet, ["sdo", "read", "1017"], signal.SIGINT),
         ("push", quiet, ["push", wall, "--no-check"], signal.SIGTERM),
         ("log", link, ["log", "--duration", "20"], signal.SIGINT),
         ("stream", link, ["stream", "sine:0.001:1", "--duration", "20"], signal.SIGTERM)]


def status():
    p = subprocess.run([ctl, "--link", link, "--json", "status"], capture_output=True, text=True, timeout=20)
    return json.loads(p.stdout) if p.returncode == 0 else {}


try:
    rc, out = hapticctl(ctl, link, "nmt", "start")
    check("nmt start: ACTIVE", rc == 0 and "ACTIVE" in out, out)
    for name, spec, args, sig in cases:
        p = subprocess.Popen([ctl, "--link", spec, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(0.5)  # the command is waiting and its heartbeat is being watched
        p.send_signal(sig)
        out, err = p.communicate(timeout=10)
        short = spec is quiet
        check("%s: %s ends it%s (exit %d)" % (name, sig.name, " with 130, 'interrupted'" if short else "", p.returncode),
              (p.returncode == 130 and "interrupted" in err) if short else p.returncode in (0, 1), out + err)
        time.sleep(0.8)  # beyond the 500 ms host-heartbeat timeout
        st = status()
        check("%s: the rig is still ACTIVE, nothing latched, no heartbeat loss" % name,
              st.get("state") == "ACTIVE" and st.get("faults") == 0 and st.get("counters", {}).get("heartbeat_lost") == 0, st)
finally:
    img.terminate()
    out, err = stop_image(img)
check("image exited cleanly", img.returncode == 0, err[-300:])
finish()
