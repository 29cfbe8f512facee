#!/usr/bin/env python3
"""Check that core's areas depend on one another only along the allowed graph (docs/ARCHITECTURE.md).

  /usr/bin/python3 scripts/check_layers.py [--root REPO]     check the tree (default: this one)
  /usr/bin/python3 scripts/check_layers.py --self-test       check the checker on broken inputs

Core's areas are the folders of core/romopt/. AREAS below is the one place that says which area
may use which: an area may use the areas it lists and, through them, everything they may use. Every
file under core/romopt/<area>/ is scanned for
  #include "romopt/<other>/..."      (or <romopt/<other>/...>), and
  namespace romopt::<other> {        (a forward declaration, a dependency all the same);
an <other> that the area may not use fails the check, naming the file, the line and the edge. So do
a folder of core/romopt/ missing from AREAS, an include of an area that does not exist, a
ROMOPT_CORE_AREAS list in core/CMakeLists.txt ("in dependency order") that does not name every area
after the areas it uses, and a docs/ARCHITECTURE.md whose graph, layers or table of areas differ
from AREAS. Exit status: 0 clean, 1 violations, 2 usage or unreadable tree.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

# The areas of core and the areas each may use directly, from the bottom up. Changing an edge here
# is changing the architecture: docs/ARCHITECTURE.md draws it (and the check holds the page to it).
AREAS = {
    "common": [],
    "optim": ["common"],
    "plugin": ["common"],
    "io": ["common"],
    "exec": ["common"],
    "multibody": ["common"],
    "terrain": ["common"],
    "robot": ["multibody"],
    "rom": ["io", "plugin"],
    "sim": ["robot", "terrain"],
    "control": ["optim", "robot", "rom", "terrain"],
    "closed_loop": ["sim", "control"],
    "trajopt": ["control"],
    "modelopt": ["trajopt"],
    "viewer": ["trajopt"],
    "experiment": ["io", "plugin"],
    "study": ["experiment", "exec", "closed_loop", "modelopt", "viewer"],
}

SOURCE_SUFFIXES = (".h", ".hpp", ".cpp", ".cc", ".inc")
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]romopt/([A-Za-z0-9_]+)/([^">]*)[">]')
NAMESPACE = re.compile(r"^\s*namespace\s+romopt\s*::\s*([A-Za-z0-9_]+)")
AREA_LIST = re.compile(r"set\(\s*ROMOPT_CORE_AREAS\s+([^)]*)\)")
APP_AREA_LIST = re.compile(r"set\(\s*ROMOPT_APP_AREAS\s+([^)]*)\)")


def closure(areas):
    """Each area's allowed areas (reachable through the listed ones); raises on a cycle or an unknown name."""
    allowed = {}
    state = {}

    def visit(a, path):
        if a not in areas:
            raise ValueError(f"AREAS: '{path[-1]}' uses '{a}', which is not an area")
        if state.get(a) == "done":
            return allowed[a]
        if state.get(a) == "visiting":
            raise ValueError("AREAS has a cycle: " + " -> ".join(path[path.index(a):] + [a]))
        state[a] = "visiting"
        reach = set()
        for b in areas[a]:
            reach.add(b)
            reach |= visit(b, path + [a])
        state[a] = "done"
        allowed[a] = reach
        return reach

    for a in areas:
        visit(a, [a])
    return allowed


def describe(area, allowed):
    uses = sorted(allowed[area])
    return f"{area} may use " + (", ".join(uses) if uses else "no other area")


def uses_of(lines):
    """(line number, area, what the line does, whether it is an include) for each use of an area."""
    for number, line in enumerate(lines, start=1):
        m = INCLUDE.match(line)
        if m:
            yield number, m.group(1), f'includes "romopt/{m.group(1)}/{m.group(2)}"', True
            continue
        m = NAMESPACE.match(line)
        if m:
            yield number, m.group(1), f"declares into namespace romopt::{m.group(1)}", False


def check(root, areas=AREAS):
    """The violations in the tree at `root`, as 'file:line: message' strings (paths relative to root)."""
    allowed = closure(areas)
    core = os.path.join(root, "core", "romopt")
    if not os.path.isdir(core):
        raise OSError(f"{core}: no such folder (is --root the repository?)")
    problems = []
    app = os.path.join(root, "app", "romopt")
    folders = sorted((top, d) for top in (core, app) if os.path.isdir(top)
                     for d in os.listdir(top) if os.path.isdir(os.path.join(top, d)))
    for top, area in folders:
        if area not in areas:
            problems.append(f"{os.path.relpath(top, root)}/{area}/: an area that scripts/check_layers.py's AREAS "
                            "does not list (add it there, with the areas it may use, and to docs/ARCHITECTURE.md)")
            continue
        for dirpath, dirnames, filenames in os.walk(os.path.join(top, area)):
            dirnames.sort()
            for name in sorted(filenames):
                if not name.endswith(SOURCE_SUFFIXES):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, root)
                with open(path, encoding="utf-8", errors="replace") as f:
                    lines = f.read().splitlines()
                for number, other, what, is_include in uses_of(lines):
                    if other == area:
                        continue
                    if other not in areas:
                        if is_include:
                            problems.append(f"{rel}:{number}: {area} {what}: '{other}' is not an area of core")
                        continue  # a namespace of no area (e.g. romopt::test in a helper) is not an edge
                    if other in allowed[area]:
                        continue
                    upward = f" (an upward edge: {other} is above {area})" if area in allowed[other] else ""
                    problems.append(f"{rel}:{number}: {area} -> {other} is not in the layers{upward}: {area} {what}; "
                                    f"{describe(area, allowed)}")
    problems += check_area_list(root, areas, allowed)
    problems += check_docs(root, areas, allowed)
    return problems


def check_area_list(root, areas, allowed):
    path = os.path.join(root, "core", "CMakeLists.txt")
    rel = os.path.relpath(path, root)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        return [f"{rel}: cannot read it ({e.strerror})"]
    m = AREA_LIST.search(text)
    if not m:
        return [f"{rel}: no set(ROMOPT_CORE_AREAS ...) found"]
    line = text.count("\n", 0, m.start()) + 1
    listed = m.group(1).split()
    # app/'s areas (ROMOPT_APP_AREAS) come after core's
    try:
        with open(os.path.join(root, "app", "CMakeLists.txt"), encoding="utf-8") as f:
            m = APP_AREA_LIST.search(f.read())
            listed += m.group(1).split() if m else []
    except OSError:
        pass
    problems = []
    for a in sorted(set(areas) - set(listed)):
        problems.append(f"{rel}:{line}: ROMOPT_CORE_AREAS does not list the area {a}")
    seen = set()
    for a in listed:
        if a not in areas:
            problems.append(f"{rel}:{line}: ROMOPT_CORE_AREAS lists {a}, which is not an area")
        elif a in seen:
            problems.append(f"{rel}:{line}: ROMOPT_CORE_AREAS lists {a} twice")
        else:
            late = sorted((allowed[a] & set(listed)) - seen)  # an unlisted area is reported once, above
            if late:
                problems.append(f"{rel}:{line}: ROMOPT_CORE_AREAS is not in dependency order: {a} comes before "
                                + ", ".join(late) + ", which it may use")
        seen.add(a)
    return problems


def fenced_block(lines, start):
    """The lines of the fenced block that opens at or after `start`, and its first line's number."""
    i = next((k for k in range(start, len(lines)) if lines[k].startswith("```")), None)
    if i is None:
        return [], 0
    j = next((k for k in range(i + 1, len(lines)) if lines[k].startswith("```")), len(lines))
    return lines[i + 1:j], i + 2


def check_docs(root, areas, allowed):
    """docs/ARCHITECTURE.md: its mermaid graph has AREAS' edges, its layers respect them, its table
    lists every area."""
    rel = os.path.join("docs", "ARCHITECTURE.md")
    try:
        with open(os.path.join(root, rel), encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError as e:
        return [f"{rel}: cannot read it ({e.strerror}); it draws the graph of core's areas"]
    problems = []
    start = next((k for k, l in enumerate(lines) if l.startswith("```mermaid")), None)
    if start is None:
        problems.append(f"{rel}: no mermaid graph of the areas")
    else:
        block, first = fenced_block(lines, start)
        drawn = set()
        for k, l in enumerate(block):
            m = re.match(r"^\s*(\w+)\s*-->\s*(\w+)\s*$", l)
            if m:
                drawn.add((m.group(1), m.group(2)))
                if (m.group(1), m.group(2)) not in {(a, b) for a in areas for b in areas[a]}:
                    problems.append(f"{rel}:{first + k}: the graph draws {m.group(1)} --> {m.group(2)}, "
                                    "an edge AREAS does not have")
        for a in areas:
            for b in areas[a]:
                if (a, b) not in drawn:
                    problems.append(f"{rel}:{first}: the graph lacks {a} --> {b} (AREAS has it)")
    start = next((k for k, l in enumerate(lines) if "by layer" in l), None)
    if start is None:
        problems.append(f"{rel}: no drawing of the areas by layer")
    else:
        block, first = fenced_block(lines, start)
        below = set()
        seen = {}
        for k in range(len(block) - 1, -1, -1):
            row = block[k].split()
            for a in row:
                if a not in areas:
                    problems.append(f"{rel}:{first + k}: the layers name {a}, which is not an area")
                elif a in seen:
                    problems.append(f"{rel}:{first + k}: the layers name {a} twice")
                else:
                    seen[a] = first + k
                    high = sorted(b for b in allowed[a] if b not in below)
                    if high:
                        problems.append(f"{rel}:{first + k}: the layers put {a} at or below " + ", ".join(high)
                                        + ", which it may use")
            below |= {a for a in row if a in areas}
        for a in areas:
            if a not in seen:
                problems.append(f"{rel}:{first}: the layers lack the area {a}")
    rows = {m.group(1) for l in lines for m in [re.match(r"^\|\s*`(\w+)`\s*\|", l)] if m}
    for a in sorted(set(areas) - rows):
        problems.append(f"{rel}: the table of areas lacks {a}")
    for a in sorted(rows - set(areas)):
        problems.append(f"{rel}: the table of areas has {a}, which is not an area")
    return problems


def main(argv):
    if "--self-test" in argv:
        return self_test()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if "--root" in argv:
        i = argv.index("--root")
        if i + 1 >= len(argv):
            print(__doc__, file=sys.stderr)
            return 2
        root = argv[i + 1]
    try:
        problems = check(root)
    except (OSError, ValueError) as e:
        print(f"check_layers: {e}", file=sys.stderr)
        return 2
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        n = len(problems)
        print(f"check_layers: {n} {'problem' if n == 1 else 'problems'} with the layers of core (the allowed "
              "graph: AREAS in scripts/check_layers.py, drawn in docs/ARCHITECTURE.md)", file=sys.stderr)
        return 1
    print(f"check_layers: the {len(AREAS)} areas of core/romopt depend on one another along the allowed graph")
    return 0


# ---- self-test: the check must fail on what it exists to catch ----

def write(root, rel, text):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def run_checker(root):
    r = subprocess.run([sys.executable, os.path.abspath(__file__), "--root", root], capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr


def self_test():
    failures = []

    def expect(cond, what):
        if not cond:
            failures.append(what)

    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with tempfile.TemporaryDirectory() as tmp:
        # 1. A copy of this tree's core with one upward include injected: the real graph, the real
        #    ROMOPT_CORE_AREAS. The copy passes before the injection and fails after it.
        real = os.path.join(tmp, "real")
        shutil.copytree(os.path.join(here, "core"), os.path.join(real, "core"))
        shutil.copytree(os.path.join(here, "app"), os.path.join(real, "app"))
        os.makedirs(os.path.join(real, "docs"))
        shutil.copy(os.path.join(here, "docs", "ARCHITECTURE.md"), os.path.join(real, "docs"))
        rc, out = run_checker(real)
        expect(rc == 0, f"the copy of core should pass before the injection (exit {rc}):\n{out}")
        error_h = os.path.join(real, "core", "romopt", "common", "error.h")
        with open(error_h, encoding="utf-8") as f:
            lines = f.read().splitlines()
        at = next(i for i, l in enumerate(lines) if l.startswith("#include")) + 1
        lines.insert(at - 1, '#include "romopt/sim/simulator.h"')
        write(real, "core/romopt/common/error.h", "\n".join(lines) + "\n")
        rc, out = run_checker(real)
        expect(rc == 1, f"an upward include into common should exit 1 (exit {rc})")
        expect(f"core/romopt/common/error.h:{at}: common -> sim is not in the layers (an upward edge: sim is above "
               f'common): common includes "romopt/sim/simulator.h"' in out,
               f"the message should name the file, line {at} and the edge common -> sim:\n{out}")

        # 2. A small tree with one of each violation, and what must not be one.
        small = os.path.join(tmp, "small")
        write(small, "core/CMakeLists.txt",
              "set(ROMOPT_CORE_AREAS common plugin experiment io multibody optim rom robot terrain sim control\n"
              "  closed_loop exec viewer trajopt modelopt study)\n")
        for a in AREAS:
            write(small, f"core/romopt/{a}/CMakeLists.txt", "")
        write(small, "core/romopt/sim/simulate.cpp",
              '#include "romopt/sim/simulate.h"\n'            # its own area
              '#include "romopt/terrain/terrain.h"\n'         # allowed directly
              '#include "romopt/common/error.h"\n'            # allowed through robot -> multibody -> common
              '#include "romopt/control/controller.h"\n')     # line 4: sim -> control (no edge either way)
        write(small, "core/romopt/sim/simulate.h",
              "#pragma once\n"
              "namespace romopt::control {\n"                 # line 2: a forward declaration
              "class Controller;\n}\n")
        write(small, "core/romopt/experiment/experiment.cpp",
              '// #include "romopt/study/study.h" (a comment)\n'
              "#include <romopt/study/study.h>\n")            # line 2: upward, in angle brackets
        write(small, "core/romopt/rom/rom.h", '#include "romopt/nosuch/x.h"\n')
        write(small, "core/romopt/io/notes.txt", '#include "romopt/study/study.h"\n')  # not a source file
        write(small, "core/romopt/extra/extra.h", "")
        with open(os.path.join(here, "docs", "ARCHITECTURE.md"), encoding="utf-8") as f:
            doc = f.read()
        doc = doc.replace("  trajopt --> control\n", "  control --> trajopt\n")  # an edge turned round
        doc = doc.replace("| `viewer` |", "| `viewers` |")
        doc = doc.replace("robot           rom", "robot           rom   trajopt")  # trajopt put too low
        write(small, "docs/ARCHITECTURE.md", doc)
        rc, out = run_checker(small)
        expect(rc == 1, f"the small tree should exit 1 (exit {rc})")
        wanted = [
            'core/romopt/sim/simulate.cpp:4: sim -> control is not in the layers: sim includes '
            '"romopt/control/controller.h"; sim may use common, multibody, robot, terrain',
            "core/romopt/sim/simulate.h:2: sim -> control is not in the layers: sim declares into namespace "
            "romopt::control",
            'core/romopt/experiment/experiment.cpp:2: experiment -> study is not in the layers (an upward edge: study '
            'is above experiment): experiment includes "romopt/study/study.h"',
            "core/romopt/rom/rom.h:1: rom includes \"romopt/nosuch/x.h\": 'nosuch' is not an area of core",
            "core/romopt/extra/: an area that scripts/check_layers.py's AREAS does not list",
            "core/CMakeLists.txt:1: ROMOPT_CORE_AREAS is not in dependency order: viewer comes before trajopt, "
            "which it may use",
            "core/CMakeLists.txt:1: ROMOPT_CORE_AREAS is not in dependency order: experiment comes before io",
            "docs/ARCHITECTURE.md:", "the graph draws control --> trajopt, an edge AREAS does not have",
            "the graph lacks trajopt --> control (AREAS has it)",
            "the layers put trajopt at or below control, robot, rom, which it may use",
            "the layers name trajopt twice",
            "docs/ARCHITECTURE.md: the table of areas lacks viewer",
            "docs/ARCHITECTURE.md: the table of areas has viewers, which is not an area",
        ]
        for w in wanted:
            expect(w in out, f"missing from the small tree's report: {w}\n--- the report:\n{out}")
        reported = [l for l in out.splitlines() if l.startswith("core/")]
        expect(not any("experiment.cpp:1:" in l or "notes.txt" in l or "simulate.cpp:1:" in l
                       or "simulate.cpp:2:" in l or "simulate.cpp:3:" in l for l in reported),
               f"a comment, a non-source file or an allowed include was reported:\n{out}")

        # 3. The graph itself must be acyclic.
        try:
            closure({"a": ["b"], "b": ["a"]})
            failures.append("a cyclic AREAS should be refused")
        except ValueError as e:
            expect("cycle" in str(e), f"the cycle message should say so: {e}")

    for f in failures:
        print("check_layers self-test: FAILED: " + f, file=sys.stderr)
    if failures:
        return 1
    print("check_layers self-test: an upward include, a forward declaration, an unknown area, an unlisted folder, "
          "a misordered ROMOPT_CORE_AREAS, a page that draws another graph and a cyclic graph are all caught")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
