"""Shared by the Python integration scripts (tests/integration/*.py): checks with a summary, the
image started on a pseudo-terminal link, hapticctl over that link."""
import os, re, subprocess, sys

failures = []


def check(what, cond, detail=""):
    print(("ok   " if cond else "FAIL ") + what + (f"  [{detail}]" if detail and not cond else ""))
    if not cond:
        failures.append(what)


def finish():
    """Prints the summary line and exits 1 if any check failed."""
    print("%d failure(s)" % len(failures))
    sys.exit(1 if failures else 0)


def start_image_on_pty(image, *args):
    """Starts IMAGE --allow-non-rt --link pty ARGS...; returns (process, 'serial:<pty>'), or exits
    with a failure when the image does not print its pty. A `pty,...` spec in ARGS replaces the
    plain one."""
    spec = next((a for a in args if a.startswith("pty")), "pty")
    rest = [a for a in args if a is not spec]
    # --stall-ms 1000: this image runs without real-time priority on a CPU shared with the other
    # suites, where a tick was measured waking 100 ms late under load; the rig's 5 ms bound is tested alone
    # (image_stall.sh) and on the virtual clock (test_fault_matrix).
    img = subprocess.Popen([image, "--allow-non-rt", "--stall-ms", "1000", "--link", spec, *rest], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    line = img.stdout.readline()
    m = re.search(r"link pty (\S+)", line)
    if not m:
        img.kill()
        print("FAIL: the image did not print its pty:", line, img.stderr.read())
        sys.exit(1)
    return img, "serial:" + m.group(1)


def hapticctl(ctl, link, *args, timeout=20):
    """Runs hapticctl --link LINK ARGS...; returns (exit code, stdout + stderr)."""
    p = subprocess.run([ctl, "--link", link, *args], capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout + p.stderr


def stop_image(img, timeout=10):
    """Waits for the image (after terminate() or its own end); returns (stdout, stderr)."""
    try:
        return img.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        img.kill()
        return img.communicate()
