#!/usr/bin/env python3
"""The dependency rule of docs/architecture.md, checked on the sources' #include lines.

    layer_check.py [ROOT]     exit 0 when every include of firmware/, boards/ and host_tools/
                              follows the rule; else one line per offence (file:line: what and
                              the rule it breaks) and exit 1.

The sources, not the build's .d files: the rule holds for every board and every #if branch, and
the check needs no build. Tests and benchmarks may include anything; they are not scanned.
"""
import os
import re
import sys

# Who may include whom (firmware layers by folder; "board" is boards/<name>/, "host" is
# host_tools/<tool>/). Keep in step with the table in docs/architecture.md.
ALLOWED = {
    "core": set(),
    "ports": {"core"},
    "drivers": {"ports", "core"},
    "control": {"core"},
    "exec": {"core"},
    # scene_codec serialises control::Scene, the one scene type the firmware renders.
    "link": {"core", "control"},
    # The rig's constants: card regions and codings (drivers' register headers), the exoskeleton
    # geometry (control's type).
    "rig": {"core", "ports", "drivers", "control"},
    # The composition root; the board only through "board.hpp" (BOARD_INTERFACE).
    "app": {"core", "ports", "drivers", "control", "exec", "link", "rig", "board-interface"},
    # A board: its own folder (checked below), and the layers it emulates or runs on.
    "board": {"core", "ports", "drivers", "control", "rig"},
    # Host tools share the board-independent firmware code; other host tools without a cycle.
    "host": {"core", "control", "link", "host"},
}
BOARD_INTERFACE = "board.hpp"  # resolved through -Iboards/$(BOARD) (Makefile)
SCANNED = ("firmware", "boards", "host_tools")
SOURCE_EXT = (".hpp", ".cpp", ".h", ".hh", ".cc", ".ipp")
INCLUDE = re.compile(r'^\s*#\s*include\s*(?:"([^"]+)"|<((?:firmware|boards|host_tools)/[^>]+)>)')


def unit(rel):
    """(layer, unit) of a repository path: the unit is the folder cycles and boards are told by."""
    p = rel.split("/")
    if p[0] == "firmware" and len(p) > 2:
        return p[1], "firmware/" + p[1]
    if p[0] == "boards" and len(p) > 2:
        return "board", "boards/" + p[1]
    if p[0] == "host_tools" and len(p) > 2:
        return "host", "host_tools/" + p[1]
    return None, None


def scan(root):
    """Yields (file, line number, included path as written, resolved repository path or None)."""
    for top in SCANNED:
        for d, _, files in sorted(os.walk(os.path.join(root, top))):
            for f in sorted(files):
                if not f.endswith(SOURCE_EXT):
                    continue
                path = os.path.join(d, f)
                rel = os.path.relpath(path, root).replace(os.sep, "/")
                with open(path, encoding="utf-8", errors="replace") as fh:
                    for n, line in enumerate(fh, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        inc = m.group(1) or m.group(2)
                        local = os.path.normpath(os.path.join(os.path.dirname(rel), inc)).replace(os.sep, "/")
                        if m.group(1) and os.path.isfile(os.path.join(root, local)):
                            yield rel, n, inc, local  # quote include found beside the file
                        elif os.path.isfile(os.path.join(root, inc)):
                            yield rel, n, inc, inc
                        else:
                            yield rel, n, inc, None


def check(root):
    errors = []
    host_edges = {}  # (from unit, to unit) -> first "file:line"
    for rel, n, inc, target in scan(root):
        layer, u = unit(rel)
        if layer is None:
            continue
        where = f"{rel}:{n}"
        if target is None:
            if inc == BOARD_INTERFACE:
                if "board-interface" not in ALLOWED[layer]:
                    errors.append(f"{where}: includes the board interface \"{inc}\": only firmware/app may (a {layer} does not know the board)")
            elif "/" in inc:
                errors.append(f"{where}: \"{inc}\" does not resolve against the repository root")
            continue
        tlayer, tu = unit(target)
        if tlayer is None or tu == u:
            continue
        if layer == "board" and tlayer == "board":
            errors.append(f"{where}: {u} includes another board's {target}: shared rig facts belong in firmware/rig")
        elif layer == "app" and tlayer == "board":
            errors.append(f"{where}: the app includes {target}: it reaches the board only through \"board.hpp\"")
        elif tlayer not in ALLOWED[layer]:
            allowed = ", ".join(sorted(ALLOWED[layer] - {"board-interface"})) or "nothing"
            errors.append(f"{where}: {u} includes {target}: {layer} may include only {allowed} (docs/architecture.md)")
        elif layer == "host" and tlayer == "host":
            host_edges.setdefault((u, tu), where)
    errors += cycles(host_edges)
    return errors


def cycles(edges):
    """One message per strongly connected set of host tools (Tarjan), naming an include per edge."""
    graph = {}
    for a, b in edges:
        graph.setdefault(a, []).append(b)
        graph.setdefault(b, [])
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comp = sorted(comp)
                via = "; ".join(f"{edges[(a, b)]} ({a} -> {b})" for a in comp for b in comp if (a, b) in edges)
                out.append(f"host tools include each other in a cycle: {' <-> '.join(comp)}: {via}")

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("EXO_ROOT", ".")
    errors = check(root)
    for e in errors:
        print(e)
    print(f"layer check: {len(errors)} offence(s)" if errors else "layer check: every include follows docs/architecture.md")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
