"""The layer check (tests/support/layer_check.py): the repository passes with no exception listed,
and the checker fails, naming file:line, on each kind of include the rule of docs/architecture.md
forbids: fed to it as one bad line in a copy of the real tree, and as small trees of their own."""
import os
import shutil
import subprocess
import sys
import tempfile

root = os.environ.get("EXO_ROOT", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
sys.path.insert(0, os.path.join(root, "tests", "support"))
from integ import check, finish  # noqa: E402

checker = os.path.join(root, "tests", "support", "layer_check.py")


def run(tree):
    p = subprocess.run([sys.executable, checker, tree], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def tree(files):
    """A temporary tree of {path: text}; returns its folder."""
    d = tempfile.mkdtemp(prefix="layer_check.")
    for path, text in files.items():
        os.makedirs(os.path.join(d, os.path.dirname(path)), exist_ok=True)
        with open(os.path.join(d, path), "w") as f:
            f.write(text)
    return d


rc, out = run(root)
check("the repository follows the rule", rc == 0, out)

# The real tree with one bad line: a control law including a driver.
copy = tempfile.mkdtemp(prefix="layer_check.")
for top in ("firmware", "boards", "host_tools"):
    shutil.copytree(os.path.join(root, top), os.path.join(copy, top))
law = os.path.join(copy, "firmware", "control", "coil.hpp")
with open(law) as f:
    text = f.read().split("\n")
at = next(i for i, l in enumerate(text) if l.startswith("#include"))
text.insert(at, '#include "firmware/drivers/at_ao10/at_ao10.hpp"')
with open(law, "w") as f:
    f.write("\n".join(text))
rc, out = run(copy)
check("a control law including a driver fails, naming the line",
      rc == 1 and f"firmware/control/coil.hpp:{at + 1}: firmware/control includes firmware/drivers/at_ao10/at_ao10.hpp" in out, out)
shutil.rmtree(copy)

fw = {"firmware/core/status.hpp": "", "firmware/control/law.hpp": '#include "firmware/core/status.hpp"\n',
      "boards/sim/board.hpp": '#include "firmware/core/status.hpp"\n',
      "boards/isu_haptic/board.hpp": "", "boards/isu_haptic/rig.hpp": ""}
cases = [
    ("a good tree passes", {"firmware/app/app.hpp": '#include "board.hpp"\n#include "firmware/control/law.hpp"\n'}, 0, "0 offence"),
    ("the app including a board's file", {"firmware/app/app.hpp": '#include "boards/isu_haptic/rig.hpp"\n'},
     1, "firmware/app/app.hpp:1: the app includes boards/isu_haptic/rig.hpp"),
    ("a control law including the board interface", {"firmware/control/x.hpp": '// why\n#include "board.hpp"\n'},
     1, "firmware/control/x.hpp:2: includes the board interface"),
    ("a board including another board", {"boards/sim/plant.hpp": '#include "boards/isu_haptic/rig.hpp"\n'},
     1, "boards/sim/plant.hpp:1: boards/sim includes another board's boards/isu_haptic/rig.hpp"),
    ("firmware including a host tool", {"host_tools/clay/clay.hpp": "", "firmware/link/x.cpp": '#include <host_tools/clay/clay.hpp>\n'},
     1, "firmware/link/x.cpp:1: firmware/link includes host_tools/clay/clay.hpp"),
    ("the executive including a control law", {"firmware/exec/x.hpp": '#include "firmware/control/law.hpp"\n'},
     1, "firmware/exec/x.hpp:1: firmware/exec includes firmware/control/law.hpp"),
    ("a host tool including a board", {"host_tools/t/t.cpp": '#include "boards/sim/board.hpp"\n'},
     1, "host_tools/t/t.cpp:1: host_tools/t includes boards/sim/board.hpp"),
    ("host tools in a cycle", {"host_tools/a/a.hpp": '#include "host_tools/b/b.hpp"\n', "host_tools/b/b.hpp": '#include "host_tools/c/c.hpp"\n',
                               "host_tools/c/c.hpp": '\n#include "host_tools/a/a.hpp"\n'},
     1, "cycle: host_tools/a <-> host_tools/b <-> host_tools/c: host_tools/a/a.hpp:1 (host_tools/a -> host_tools/b); "
        "host_tools/b/b.hpp:1 (host_tools/b -> host_tools/c); host_tools/c/c.hpp:2 (host_tools/c -> host_tools/a)"),
    ("host tools sharing a library without a cycle pass", {"host_tools/a/a.hpp": '#include "host_tools/s/s.hpp"\n', "host_tools/s/s.hpp": "",
                                                          "host_tools/b/b.cpp": '#include "host_tools/s/s.hpp"\n#include "host_tools/a/a.hpp"\n'}, 0, "0 offence"),
]
for name, files, want_rc, want in cases:
    d = tree({**fw, **files})
    rc, out = run(d)
    ok = rc == want_rc and (want in out if want_rc else "every include follows" in out)
    check(name, ok, out)
    shutil.rmtree(d)
finish()
