#!/usr/bin/env python3
# ctest: RUN_SERIAL (the image on the real-time clock: a shared CPU makes it miss ticks)
"""An independent client: python-can (Debian python3-can) with its `slcan` interface on the
image's pty, as a CiA 301 NMT master and heartbeat consumer that accepts only 1-byte heartbeats
(as CANopenNode's CO_HBcons_receive does): it sees the node and each state change (pre-operational,
operational, stopped) within one heartbeat period; it receives the telemetry TPDOs and the status
TPDO; and, as an SDO client, reads every object the EDS (docs/exohaptics.eds, read with
configparser) lists, checking the answer's size against the EDS's DataType and that a write to a
read-only object is refused with 0x06010002."""
import configparser, os, re, subprocess, sys, time

try:
    import can
except ImportError:
    print("SKIP: python3-can is not installed (make deps)")
    sys.exit(0)

sys.path.insert(0, os.path.join(os.environ["EXO_ROOT"], "tests", "support"))
from integ import check, failures, finish, start_image_on_pty, stop_image  # noqa: E402

image = os.path.join(os.environ["EXO_BUILD"], "exohaptics")
img, link = start_image_on_pty(image, "--duration", "15", "pty,node=5")
pty_path = link.split(":", 1)[1]


def collect(bus, seconds):
    frames = []
    end = time.time() + seconds
    while time.time() < end:
        msg = bus.recv(0.05)
        if msg is not None:
            frames.append(msg)
    return frames


class HeartbeatConsumer:
    """A consumer as CANopenNode's: a heartbeat that is not 1 byte is dropped."""

    def __init__(self, node):
        self.cob, self.state, self.dropped, self.seen = 0x700 + node, None, 0, 0

    def feed(self, msg):
        if msg.arbitration_id != self.cob:
            return
        if msg.dlc != 1:
            self.dropped += 1
            return
        self.seen += 1
        self.state = msg.data[0]


waited = []  # the frames wait_state() read


def wait_state(bus, hbc, want, period_s=0.1):
    """Seconds until the consumer sees state WANT (None after two periods)."""
    t0 = time.time()
    while time.time() - t0 < 2 * period_s + 0.1:
        msg = bus.recv(0.01)
        if msg is not None:
            waited.append(msg)
            hbc.feed(msg)
            if hbc.state == want:
                return time.time() - t0
    return None


def sdo(bus, node, cmd, index, sub, data=0, timeout=1.0):
    """One SDO request and its answer (the 8 data bytes), other frames skipped."""
    bus.send(can.Message(arbitration_id=0x600 + node, is_extended_id=False,
                         data=[cmd, index & 0xFF, index >> 8, sub] + list(data.to_bytes(4, "little"))))
    end = time.time() + timeout
    while time.time() < end:
        msg = bus.recv(0.05)
        if msg is not None and msg.arbitration_id == 0x580 + node:
            return bytes(msg.data)
    return None


def upload(bus, node, index, sub):
    """(size in bytes or None for a segmented upload, bytes, abort code)."""
    r = sdo(bus, node, 0x40, index, sub)
    if r is None:
        return None, b"", "no answer"
    if r[0] == 0x80:
        return None, b"", int.from_bytes(r[4:8], "little")
    if r[0] & 0x02:  # expedited
        n = 4 - ((r[0] >> 2) & 3) if r[0] & 1 else 4
        return n, r[4:4 + n], 0
    out, toggle = b"", 0
    for _ in range(100):
        s = sdo(bus, node, 0x60 | toggle, 0, 0)
        if s is None or s[0] == 0x80:
            return None, out, "segment"
        out += s[1:8 - ((s[0] >> 1) & 7)]
        if s[0] & 1:
            return None, out, 0
        toggle ^= 0x10
    return None, out, "no end"


try:
    bus = can.Bus(interface="slcan", channel=pty_path, bitrate=1000000, sleep_after_open=0)
    check("version in the python-can format", bus.get_version(1.0) == (10, 13))
    sn = bus.get_serial_number(1.0)
    check("serial number answered (%r)" % sn, sn is not None and len(sn) == 4)
    frames = collect(bus, 0.6)
    hbc = HeartbeatConsumer(5)
    for f in frames:
        hbc.feed(f)
    check("a DLC-1 heartbeat consumer sees node 5 (%d heartbeats, %d dropped)" % (hbc.seen, hbc.dropped),
          hbc.seen >= 3 and hbc.dropped == 0)
    # (The boot-up message went out on `O`; python-can's get_version() read past it.)
    check("pre-operational before the start", hbc.state == 0x7F)
    check("no telemetry before NMT start", not any(f.arbitration_id in (0x185, 0x285, 0x385, 0x485, 0x685) for f in frames))

    # The SDO client: every object of the EDS, with the EDS's size, and read-only refused.
    eds = configparser.ConfigParser(interpolation=None)
    eds.optionxform = str
    eds.read(os.path.join(os.environ["EXO_ROOT"], "docs", "exohaptics.eds"))
    sizes = {0x5: 1, 0x6: 2, 0x7: 4}
    wrong, read = [], 0
    for sec in eds.sections():
        m = re.fullmatch(r"([0-9A-F]{4})(?:sub([0-9A-F]+))?", sec)
        if not m or "DataType" not in eds[sec]:
            continue
        index, sub = int(m.group(1), 16), int(m.group(2) or "0", 16)
        dt, acc = int(eds[sec]["DataType"], 0), eds[sec]["AccessType"]
        n, data, ab = upload(bus, 5, index, sub)
        read += 1
        if acc == "wo":
            if ab != 0x06010001:
                wrong.append((sec, "write-only read gave", ab))
        elif ab != 0 or (dt in sizes and n != sizes[dt]) or (dt == 0x9 and n is not None):
            wrong.append((sec, n, ab))
        if acc in ("ro", "const") and dt in sizes:
            r = sdo(bus, 5, 0x23 | ((4 - sizes[dt]) << 2), index, sub, 0)
            if r is None or r[0] != 0x80 or int.from_bytes(r[4:8], "little") != 0x06010002:
                wrong.append((sec, "write to read-only", r and r.hex()))
    check("SDO: every object of the EDS read with its DataType's size, read-only writes refused (%d read)" % read,
          read >= 80 and not wrong, wrong[:6])
    n, data, ab = upload(bus, 5, 0x1018, 2)
    check("0x1018:2 is the sim's product code 2", ab == 0 and int.from_bytes(data, "little") == 2)
    n, data, ab = upload(bus, 5, 0x1008, 0)
    check("0x1008 by segmented upload: %r" % data, ab == 0 and data == b"exohaptics sim")
    r = sdo(bus, 5, 0x2F, 0x1017, 0, 50)  # 1 byte into the u16
    check("a 1-byte download into 0x1017 is a length mismatch (0x06070010)",
          r is not None and r[0] == 0x80 and int.from_bytes(r[4:8], "little") == 0x06070010)

    bus.send(can.Message(arbitration_id=0x000, data=[0x01, 0x05], is_extended_id=False))  # NMT start node 5
    dt = wait_state(bus, hbc, 0x05)
    check("operational seen within one period (%s s)" % dt, dt is not None and dt <= 0.15)
    frames = waited + collect(bus, 1.0)
    st = [f for f in frames if f.arbitration_id == 0x685]
    check("the status TPDO 0x685 on entering operational: ACTIVE, operational, no fault (%d sent)" % len(st),
          len(st) >= 1 and st[0].dlc == 8 and st[0].data[0] == 2 and st[0].data[1] == 0x05 and st[0].data[2:4] == b"\0\0"
          and st[0].data[4] == 0xFF, [bytes(f.data).hex() for f in st])
    ids = {f.arbitration_id for f in frames}
    check("telemetry TPDO1..4 arrive", {0x185, 0x285, 0x385, 0x485} <= ids, sorted(hex(i) for i in ids))
    tp3 = [f for f in frames if f.arbitration_id == 0x385]
    ticks = [int.from_bytes(bytes(f.data[0:4]), "little") for f in tp3]
    # The sample's own tick never goes back, and advances by the 20-tick divider on average (a
    # late tick on a loaded machine may send one sample twice).
    check("TPDO3 ticks advance (%d samples)" % len(ticks),
          len(ticks) >= 20 and all(b >= a for a, b in zip(ticks, ticks[1:]))
          and ticks[-1] - ticks[0] >= 15 * (len(ticks) - 1), ticks)
    check("TPDO3 reports ACTIVE/operational", tp3 and tp3[-1].data[4] == 2 and tp3[-1].data[5] == 0x05)
    # 50 Hz default telemetry divider on a serial link (docs/link.md): 1 s gives about 50.
    check("telemetry rate near the 50 Hz default (%d in 1 s)" % len(tp3), 30 <= len(tp3) <= 55)
    n, data, ab = upload(bus, 5, 0x2000, 1)
    check("0x2000:1 says ACTIVE", ab == 0 and data == b"\x02")
    bus.send(can.Message(arbitration_id=0x000, data=[0x02, 0x05], is_extended_id=False))  # NMT stop
    dt = wait_state(bus, hbc, 0x04)
    check("stopped seen within one period (%s s)" % dt, dt is not None and dt <= 0.15)
    n, data, ab = upload(bus, 5, 0x2000, 1)
    check("NMT stop: the supervisor READY (0x2000:1)", ab == 0 and data == b"\x01")
    bus.send(can.Message(arbitration_id=0x000, data=[0x80, 0x05], is_extended_id=False))  # NMT pre-operational
    dt = wait_state(bus, hbc, 0x7F)
    check("pre-operational seen within one period (%s s)" % dt, dt is not None and dt <= 0.15)
    bus.send(can.Message(arbitration_id=0x000, data=[0x82, 0x00], is_extended_id=False))  # reset comm, all nodes
    frames = collect(bus, 0.4)
    hbs = [f for f in frames if f.arbitration_id == 0x705]
    states = [f.data[0] for f in hbs]
    # A heartbeat already on its way when the reset frame went out may come first (still pre-operational).
    boot = next((i for i, h in enumerate(states) if h == 0x00), None)
    check("reset communication: a 1-byte boot-up, then pre-operational",
          boot is not None and boot <= 1 and all(f.dlc == 1 for f in hbs) and len(states) > boot + 1
          and all(h == 0x7F for h in states[boot + 1:]), [bytes(f.data).hex() for f in hbs])
    bus.shutdown()
finally:
    img.terminate()
    out, err = stop_image(img)
check("image exited cleanly", img.returncode == 0, err[-300:])
finish()
