#!/usr/bin/env python3
"""The EDS and the object table: the committed docs/exohaptics.eds and docs/link.md's table equal
what `hapticctl eds` / `od-table` print now (host_tools/hapticctl/od_docs.py --check); and the EDS
read back by an independent INI reader (configparser) has every section and key CiA 306 asks
for, each object described consistently, and the CiA 301 facts a master relies on."""
import configparser, os, subprocess, sys

sys.path.insert(0, os.path.join(os.environ["EXO_ROOT"], "tests", "support"))
from integ import check, finish  # noqa: E402

root = os.environ["EXO_ROOT"]
ctl = os.path.join(os.environ["EXO_HOST_BUILD"], "hapticctl")
p = subprocess.run([sys.executable, os.path.join(root, "host_tools", "hapticctl", "od_docs.py"), "--hapticctl", ctl],
                   capture_output=True, text=True)
check("docs/exohaptics.eds and docs/link.md's object table are fresh (`make eds`)", p.returncode == 0, p.stdout + p.stderr)

DATATYPES = {0x0005: 1, 0x0006: 2, 0x0007: 4, 0x0009: None, 0x000F: None}
ACCESS = {"ro", "wo", "rw", "rwr", "rww", "const"}


def parse(text):
    ini = configparser.ConfigParser(interpolation=None, strict=True)
    ini.optionxform = str  # CiA 306 keys are case-insensitive; keep them as written
    ini.read_string(text)
    return ini


def check_var(ini, sec, where):
    s = ini[sec]
    missing = [k for k in ("ParameterName", "ObjectType", "DataType", "AccessType", "DefaultValue", "PDOMapping") if k not in s]
    if missing:
        return f"{where}: missing {missing}"
    dt = int(s["DataType"], 0)
    if int(s["ObjectType"], 0) != 0x7 or dt not in DATATYPES or s["AccessType"] not in ACCESS or s["PDOMapping"] not in ("0", "1"):
        return f"{where}: bad ObjectType/DataType/AccessType/PDOMapping {dict(s)}"
    d = s["DefaultValue"]
    if DATATYPES[dt]:
        v = int(d.replace("$NODEID+", ""), 0) + (1 if d.startswith("$NODEID") else 0)
        if v >= 1 << (8 * DATATYPES[dt]):
            return f"{where}: DefaultValue {d} does not fit {DATATYPES[dt]} bytes"
    return None


def check_eds(name, text):
    ini = parse(text)
    for sec, keys in (("FileInfo", ("FileName", "FileVersion", "FileRevision", "EDSVersion", "Description", "CreationDate", "CreatedBy")),
                      ("DeviceInfo", ("VendorName", "VendorNumber", "ProductName", "ProductNumber", "RevisionNumber",
                                      "BaudRate_1000", "SimpleBootUpSlave", "Granularity", "NrOfRXPDO", "NrOfTXPDO", "LSS_Supported"))):
        check(f"{name}: [{sec}] has {', '.join(keys)}", sec in ini and all(k in ini[sec] for k in keys))
    bad, objects = [], {}
    for group in ("MandatoryObjects", "OptionalObjects", "ManufacturerObjects"):
        g = ini[group] if group in ini else {}
        n = int(g.get("SupportedObjects", "0"))
        idx = [int(g[str(i)], 0) for i in range(1, n + 1) if str(i) in g]
        check(f"{name}: [{group}] lists {n} objects", n > 0 and len(idx) == n)
        for i in idx:
            objects[i] = group
            sec = "%04X" % i
            if sec not in ini:
                bad.append(f"[{sec}] missing")
                continue
            ot = int(ini[sec].get("ObjectType", "0"), 0)
            if ot == 0x7:
                bad.append(check_var(ini, sec, sec))
                continue
            subs = [s for s in ini.sections() if s.upper().startswith(sec + "SUB")]
            if ot not in (0x8, 0x9) or int(ini[sec].get("SubNumber", "0"), 0) != len(subs) or "ParameterName" not in ini[sec]:
                bad.append(f"[{sec}]: ObjectType {ot}, SubNumber vs {len(subs)} sub sections")
            bad += [check_var(ini, s, s) for s in subs]
    bad = [b for b in bad if b]
    check(f"{name}: every object and sub-index has ParameterName, ObjectType, DataType, AccessType, DefaultValue, "
          f"PDOMapping ({len(objects)} objects)", not bad, bad[:5])
    check(f"{name}: the CiA 301 mandatory objects 0x1000, 0x1001, 0x1018 are [MandatoryObjects]",
          all(objects.get(i) == "MandatoryObjects" for i in (0x1000, 0x1001, 0x1018)))
    check(f"{name}: manufacturer objects are 0x2000-0x5FFF, the others below",
          all((g == "ManufacturerObjects") == (0x2000 <= i < 0x6000) for i, g in objects.items()))
    facts = [("1000", "0x0007", "ro"), ("1001", "0x0005", "ro"), ("1017", "0x0006", "rw"), ("1018sub1", "0x0007", "ro"),
             ("1018sub4", "0x0007", "ro"), ("1016sub1", "0x0007", "rw"), ("1003sub0", "0x0005", "rw")]
    check(f"{name}: 0x1000 u32 ro, 0x1001 u8 ro, 0x1017 u16 rw, 0x1018:1..4 u32 ro, 0x1016:1 u32 rw, 0x1003:0 u8 rw (CiA 301)",
          all(s in ini and ini[s]["DataType"] == t and ini[s]["AccessType"] == a for s, t, a in facts))
    check(f"{name}: COB-IDs are node-relative ($NODEID+0x80, +0x600, +0x580)",
          ini["1014"]["DefaultValue"] == "$NODEID+0x80" and ini["1200sub1"]["DefaultValue"] == "$NODEID+0x600"
          and ini["1200sub2"]["DefaultValue"] == "$NODEID+0x580")
    return ini


check_eds("docs/exohaptics.eds", open(os.path.join(root, "docs", "exohaptics.eds")).read())
sim = subprocess.run([ctl, "eds", "--board", "sim"], capture_output=True, text=True, check=True).stdout
ini = check_eds("sim EDS", sim)
check("the sim's EDS names its board (product 2)", ini["DeviceInfo"]["ProductNumber"] == "0x00000002"
      and ini["1008"]["DefaultValue"] == "exohaptics sim")
finish()
