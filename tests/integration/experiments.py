"""make experiments in the suite (docs/experiments.md): every experiment file through the image in
lockstep and hapticctl, measured only (no pictures, to stay quick); every verdict must hold and
the committed docs/experiments.md must be what the run generates. Then the checks of the
framework itself: a perturbed gain flips a verdict, once for a rendering gain (the wall stiffness
K of eq. 4.23 rendered at 2600 instead of 2333 N/m, +11 %, within admission: Fig. 5-6's slope
leaves its tolerance) and once for a firmware controller gain (the image's `--gain exo.kp1=200`
halves the exoskeleton's PSD tracking gain: the lag e = b v / (kp r) doubles and Fig. 2-10/2-11's
tracking lag leaves its 10 %), each run exiting 1; and a bad experiment file is refused with
file:line:field."""
import os, subprocess, sys, tempfile

sys.path.insert(0, os.path.join(os.environ.get("EXO_ROOT", os.path.join(os.path.dirname(__file__), "../..")), "tests/support"))
from integ import check, finish  # noqa: E402

root = os.environ.get("EXO_ROOT", os.path.join(os.path.dirname(__file__), "../.."))
build = os.environ.get("EXO_BUILD", os.path.join(root, "build/sim"))
host = os.environ.get("EXO_HOST_BUILD", os.path.join(root, "build/host"))
py = os.environ.get("EXO_PYTHON", "/usr/bin/python3")
if os.environ.get("EXO_BOARD", "sim") != "sim" or os.environ.get("EXO_SANITIZE", "0") == "1":
    print("skip: the experiments run the sim image (not sanitized: its numbers are the report's)")
    sys.exit(0)
runner = os.path.join(root, "host_tools/experiments/run.py")


def run(*args, out):
    p = subprocess.run([py, runner, "--image", os.path.join(build, "exohaptics"), "--host-build", host, "--out", out,
                        "--jobs", "2", "--no-plots", *args], cwd=root, capture_output=True, text=True, timeout=900)
    return p.returncode, p.stdout + p.stderr


with tempfile.TemporaryDirectory() as tmp:
    rc, out = run("--check-doc", os.path.join(root, "docs/experiments.md"), out=os.path.join(tmp, "all"))
    print(out)
    check(f"every experiment's verdict holds and docs/experiments.md is fresh (rc={rc})", rc == 0)

    rc, out = run("--only", "fig5_6", "--set", "fig5_6:press:scene.primitive.0.k_npm=2600", out=os.path.join(tmp, "k"))
    print(out)
    check(f"a wall rendered at 2600 N/m fails Fig. 5-6 (rc={rc})", rc == 1 and "FAIL  fig5_6" in out
          and "FAILED: wall stiffness" in out)

    rc, out = run("--only", "fig2_10", "--set", 'fig2_10:ramp:image_args=["--gain","exo.kp1=200"]',
                  out=os.path.join(tmp, "g"))
    print(out)
    check(f"the exoskeleton's tracking gain halved (--gain exo.kp1=200) fails Fig. 2-10's tracking lag (rc={rc})",
          rc == 1 and "FAIL  fig2_10" in out and "FAILED: tracking lag (PSD error) at 0.1 m/s" in out)

    bad = os.path.join(tmp, "bad")
    os.makedirs(bad)
    with open(os.path.join(bad, "badfig.toml"), "w") as f:
        f.write('[experiment]\nid = "badfig"\nfigure = "Fig. 0"\ntitle = "t"\nsource = "s"\n\n'
                '[[run]]\nname = "r"\nscenario = "scenarios/wall_push.toml"\n\n'
                '[[quantity]]\nname = "q"\nrun = "r"\nmeasure = "mean"\nof = "plant.time_s"\nunit = "s"\n'
                'dissertation_text = "d"\nsource = "s"\nwhy = "w"\ntolerance = { rel = 0.1 }\n')
    rc, out = run("--dir", bad, out=os.path.join(tmp, "b"))
    check(f"a rel tolerance without the dissertation's number is refused at file:line:field (rc={rc})",
          rc == 2 and "badfig.toml:11: quantity[0].dissertation: a rel/abs tolerance needs" in out, out)
    with open(os.path.join(bad, "badfig.toml"), "a") as f:
        f.write('dissertation = 1.0\nwindow = [0, 1]\n')
    rc, out = run("--dir", bad, out=os.path.join(tmp, "b"))
    check(f"an unknown field is refused at its line (rc={rc})", rc == 2 and "badfig.toml:22: quantity[0].window: unknown field" in out, out)
    with open(os.path.join(bad, "badfig.toml"), "w") as f:
        f.write('[experiment]\nid = "badfig"\nfigure = "Fig. 0"\n title = = "t"\n')
    rc, out = run("--dir", bad, out=os.path.join(tmp, "b"))
    check(f"a TOML syntax error names its line and column (rc={rc})", rc == 2 and "badfig.toml:4:" in out, out)
finish()
