"""hapticctl dynamics: the JSON is consistent (tau = H qdd + C qd + G for the full model), the
abbreviated and fixed-point torques are close to the full one, and bad input is a usage error."""
import json
import os
import subprocess
import sys

tool = os.path.join(os.environ.get("EXO_HOST_BUILD", "build/host"), "hapticctl")
q, qd, qdd = [0.1, -0.4, 0.7, 0.2, -0.9, 1.1], [0.3, -0.2, 0.5, 1.0, -0.7, 0.4], [1.0, -2.0, 0.5, 3.0, 1.5, -1.0]
fmt = lambda v: ",".join(repr(x) for x in v)
out = subprocess.run([tool, "dynamics", "--q", fmt(q), "--qd", fmt(qd), "--qdd", fmt(qdd), "--json"],
                     check=True, capture_output=True, text=True).stdout
d = json.loads(out)
full = d["full"]
fail = []
for i in range(6):
    s = sum(full["H"][i][j] * qdd[j] for j in range(6)) + full["Cqd"][i] + full["G"][i]
    if abs(s - full["tau"][i]) > 1e-6:
        fail.append(f"joint {i + 1}: H qdd + C qd + G = {s} != tau {full['tau'][i]}")
    if abs(d["abbrev"]["tau"][i] - full["tau"][i]) > 1.0:
        fail.append(f"joint {i + 1}: abbrev {d['abbrev']['tau'][i]} far from full {full['tau'][i]}")
    if abs(d["abbrev_q16_16"]["tau"][i] - d["abbrev"]["tau"][i]) > 0.01:
        fail.append(f"joint {i + 1}: q16_16 {d['abbrev_q16_16']['tau'][i]} far from double {d['abbrev']['tau'][i]}")
# the full model's joint 2 carries gravity: tens of N m
if abs(full["G"][1]) < 10:
    fail.append(f"G2 = {full['G'][1]} implausibly small")
# --bare-arm: the same arm without the 1.3 kg exoskeleton. At q2 = q3 = 0 with q5 = 0 the payload
# sits on z6 at x = a2 + d4-ish reach: its joint-2 gravity torque is m g times the horizontal
# distance from joint 2's axis to the payload's centre of mass (computed from the geometry here).
import math
qs = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
loaded = json.loads(subprocess.run([tool, "dynamics", "--q", fmt(qs), "--json"], check=True, capture_output=True,
                                   text=True).stdout)
bare = json.loads(subprocess.run([tool, "dynamics", "--q", fmt(qs), "--bare-arm", "--json"], check=True,
                                 capture_output=True, text=True).stdout)
if bare.get("payload") is not False or loaded.get("payload") is not True or "abbrev" in bare:
    fail.append("--bare-arm: payload flags or abbreviated model wrong")
# At q = 0 frame 6's z axis is base z (up) and the wrist centre is a2 = 0.4318 m out along base x
# from joint 2's axis (a3 = -0.0203 m moves it back): the payload's centre (on z6) is at
# horizontal distance 0.4318 - 0.0203 from joint 2's axis; joint 2's axis is horizontal (y), so
# the torque difference is m g x up to sign.
want = 1.3 * 9.81 * (0.4318 - 0.0203)
got = loaded["full"]["G"][1] - bare["full"]["G"][1]
if abs(abs(got) - want) > 1e-6:
    fail.append(f"payload's joint-2 gravity torque {got} N m, want |{want}|")
text = subprocess.run([tool, "dynamics", "--q", fmt(q)], check=True, capture_output=True, text=True).stdout
if "tau full RNE" not in text:
    fail.append("text output lacks the full RNE line")
bad = subprocess.run([tool, "dynamics", "--q", "1,2,3"], capture_output=True, text=True)
if bad.returncode != 2:
    fail.append(f"short --q: exit {bad.returncode}, want 2")
bad = subprocess.run([tool, "dynamics", "--q", "1,2,3,4,5,nan"], capture_output=True, text=True)
if bad.returncode != 2:
    fail.append(f"nan in --q: exit {bad.returncode}, want 2")
for f in fail:
    print("FAIL:", f)
print("hapticctl dynamics:", "ok" if not fail else f"{len(fail)} failures")
sys.exit(1 if fail else 0)
