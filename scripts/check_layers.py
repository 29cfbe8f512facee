#!/usr/bin/env python3
"""Check that romopt's layers and areas depend on one another only along the allowed graph
(docs/ARCHITECTURE.md).

  /usr/bin/python3 scripts/check_layers.py [--root REPO]     check the tree (default: this one)
  /usr/bin/python3 scripts/check_layers.py --self-test       check the checker on broken inputs

The layers are folders: core/ (romopt_core), app/ (romopt_app: the application on the library),
plugins/ and cli/. LAYERS below says which layer may use which: cli -> app -> core <- plugins.
core/ and app/ are split into areas, the folders of core/romopt/ and app/romopt/; AREAS says which
area may use which: an area may use the areas it lists and, through them, everything they may use.
Every source file of the four layers and of their tests (tests/<layer>/) is scanned for
  #include "romopt/<area>/..."      (or <romopt/<area>/...>), and
  namespace romopt::<area> {        (a forward declaration, a dependency all the same);
an <area> of a layer that the file's layer may not use, or in core/ and app/ an area that the
file's area may not use, fails the check, naming the file, the line and the edge. So do a folder
of core/romopt/ or app/romopt/ that is not an area of that layer, an include of an area that does
not exist, a ROMOPT_CORE_AREAS (core/CMakeLists.txt) or ROMOPT_APP_AREAS (app/CMakeLists.txt)
list that does not name every area of its layer after the areas it uses, and a
docs/ARCHITECTURE.md whose drawing of the layers, graph, layers of areas or tables of areas differ
from LAYERS and AREAS. Plugins are each on their own: a file of one plugin (plugins/<kind>/<name>/,
and its tests under tests/plugins/<kind>/<name>/) that includes, by a quoted name, a header of
another plugin fails too (what two plugins share belongs in core). Exit status: 0 clean, 1
violations, 2 usage or unreadable tree.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

# The layers and the layers each may use. Changing this is changing the architecture:
# docs/ARCHITECTURE.md draws it as LAYER_DRAWING.
LAYERS = {
    "core": [],
    "app": ["core"],
    "plugins": ["core"],
    "cli": ["app", "core"],
}
LAYER_DRAWING = "cli ──> app ──> core <── plugins"
# The layers split into areas, each the folder <layer>/romopt/ with the list of its areas in
# <layer>/CMakeLists.txt; the others are scanned whole.
AREA_LAYERS = {"core": "ROMOPT_CORE_AREAS", "app": "ROMOPT_APP_AREAS"}

# The areas of each layer and the areas each may use directly, from the bottom up. Changing an edge
# here is changing the architecture: docs/ARCHITECTURE.md draws it (and the check holds the page to
# it). An area may use the areas of its own layer and of the layers that layer may use.
CORE_AREAS = {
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
}
APP_AREAS = {
    "experiment": ["io", "plugin"],
    "study": ["experiment", "exec", "closed_loop", "modelopt", "viewer"],
    "run": ["study"],
}
AREAS = {**CORE_AREAS, **APP_AREAS}
LAYER_OF = {**{a: "core" for a in CORE_AREAS}, **{a: "app" for a in APP_AREAS}}

SOURCE_SUFFIXES = (".h", ".hpp", ".cpp", ".cc", ".inc")
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]romopt/([A-Za-z0-9_]+)/([^">]*)[">]')
NAMESPACE = re.compile(r"^\s*namespace\s+romopt\s*::\s*([A-Za-z0-9_]+)")


def closure(areas, layer_of=None, layers=LAYERS):
    """Each area's allowed areas (reachable through the listed ones); raises on a cycle, an unknown
    name or an edge into a layer that the area's layer may not use."""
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
            if layer_of and layer_of[b] != layer_of[a] and layer_of[b] not in layers[layer_of[a]]:
                raise ValueError(f"AREAS: '{a}' ({layer_of[a]}) uses '{b}' ({layer_of[b]}), against the layers")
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


def describe_layer(layer, layers):
    uses = layers[layer]
    return f"{layer} may use " + (", ".join(uses) + " only" if uses else "no other layer")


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


def source_files(root, folder):
    """The source files under root/folder, sorted, as (path, path relative to root)."""
    for dirpath, dirnames, filenames in os.walk(os.path.join(root, folder)):
        dirnames.sort()
        for name in sorted(filenames):
            if name.endswith(SOURCE_SUFFIXES):
                path = os.path.join(dirpath, name)
                yield path, os.path.relpath(path, root)


def read_lines(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        return f.read().splitlines()


def check_file(path, rel, layer, area, areas, layer_of, allowed, layers):
    """The violations of one file of `layer` (and of `area`, in a layer of areas)."""
    problems = []
    subject = area if area else "it"
    for number, other, what, is_include in uses_of(read_lines(path)):
        if other == area:
            continue
        if other not in areas:
            if is_include:
                problems.append(f"{rel}:{number}: {subject} {what}: '{other}' is not an area of "
                                + " or ".join(AREA_LAYERS))
            continue  # a namespace of no area (e.g. romopt::plugins in a plugin) is not an edge
        other_layer = layer_of[other]
        if other_layer != layer and other_layer not in layers[layer]:
            problems.append(f"{rel}:{number}: {layer} -> {other_layer} is against the layers: {subject} {what} "
                            f"({other} is in {other_layer}); {describe_layer(layer, layers)}")
            continue
        if area is None or other in allowed[area]:
            continue
        upward = f" (an upward edge: {other} is above {area})" if area in allowed[other] else ""
        problems.append(f"{rel}:{number}: {area} -> {other} is not in the layers{upward}: {area} {what}; "
                        f"{describe(area, allowed)}")
    return problems


QUOTED_INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')


def plugin_of(rel):
    """The plugin folder (plugins/<kind>/<name>) of a path under plugins/, else None."""
    parts = rel.split("/")
    return "/".join(parts[:3]) if len(parts) >= 4 and parts[0] == "plugins" else None


def check_plugin_includes(root):
    """Each quoted include, in a plugin or a plugin's tests, of a header that is another plugin's:
    by its path, or by a name that only other plugins' folders hold."""
    owners = {}  # header name -> the plugins that have a header of that name
    for _, rel in source_files(root, "plugins"):
        if rel.endswith((".h", ".hpp", ".inc")):
            owners.setdefault(os.path.basename(rel), set()).add(plugin_of(rel))
    problems = []
    for folder in ("plugins", os.path.join("tests", "plugins")):
        for path, rel in source_files(root, folder):
            own = plugin_of(rel[len("tests/"):] if rel.startswith("tests/") else rel)
            if own is None:
                continue
            for number, line in enumerate(read_lines(path), 1):
                m = QUOTED_INCLUDE.match(line)
                if not m or m.group(1).startswith("romopt/"):
                    continue
                name = m.group(1)
                beside = os.path.normpath(os.path.join(os.path.dirname(rel), name))
                if os.path.exists(os.path.join(root, beside)):
                    others = {plugin_of(beside)} - {None, own}
                else:
                    others = set() if own in owners.get(os.path.basename(name), {own}) else owners[os.path.basename(name)]
                if others:
                    problems.append(f'{rel}:{number}: {own} includes "{name}", a header of {", ".join(sorted(others))}: '
                                    "a plugin may use core and its own files only (share it through core)")
    return problems


def check(root, areas=AREAS, layer_of=LAYER_OF, layers=LAYERS):
    """The violations in the tree at `root`, as 'file:line: message' strings (paths relative to root)."""
    allowed = closure(areas, layer_of, layers)
    if not os.path.isdir(os.path.join(root, "core", "romopt")):
        raise OSError(f"{os.path.join(root, 'core', 'romopt')}: no such folder (is --root the repository?)")
    problems = []
    for layer in layers:
        # the tests mirror the layers (tests/<layer>/) and keep to their rules
        for path, rel in source_files(root, os.path.join("tests", layer)):
            problems += check_file(path, rel, layer, None, areas, layer_of, allowed, layers)
        if layer not in AREA_LAYERS:
            for path, rel in source_files(root, layer):
                problems += check_file(path, rel, layer, None, areas, layer_of, allowed, layers)
            continue
        top = os.path.join(root, layer, "romopt")
        folders = sorted(d for d in os.listdir(top) if os.path.isdir(os.path.join(top, d))) \
            if os.path.isdir(top) else []
        for area in folders:
            if area not in areas:
                problems.append(f"{layer}/romopt/{area}/: an area that scripts/check_layers.py's AREAS does not list "
                                "(add it there, with the areas it may use, and to docs/ARCHITECTURE.md)")
                continue
            if layer_of[area] != layer:
                problems.append(f"{layer}/romopt/{area}/: {area} is an area of {layer_of[area]}, not of {layer} "
                                f"(its folder is {layer_of[area]}/romopt/{area}/)")
                continue
            for path, rel in source_files(root, os.path.join(layer, "romopt", area)):
                problems += check_file(path, rel, layer, area, areas, layer_of, allowed, layers)
        problems += check_area_list(root, layer, [a for a in areas if layer_of[a] == layer], allowed)
    problems += check_plugin_includes(root)
    problems += check_docs(root, areas, layer_of, allowed)
    return problems


def check_area_list(root, layer, layer_areas, allowed):
    """<layer>/CMakeLists.txt's list of the layer's areas: every one, each after those it may use."""
    variable = AREA_LAYERS[layer]
    rel = os.path.join(layer, "CMakeLists.txt")
    try:
        with open(os.path.join(root, rel), encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        return [f"{rel}: cannot read it ({e.strerror})"]
    m = re.search(r"set\(\s*" + variable + r"\s+([^)]*)\)", text)
    if not m:
        return [f"{rel}: no set({variable} ...) found"]
    line = text.count("\n", 0, m.start()) + 1
    listed = m.group(1).split()
    problems = []
    for a in sorted(set(layer_areas) - set(listed)):
        problems.append(f"{rel}:{line}: {variable} does not list the area {a}")
    seen = set()
    for a in listed:
        if a not in layer_areas:
            problems.append(f"{rel}:{line}: {variable} lists {a}, which is not an area of {layer}")
        elif a in seen:
            problems.append(f"{rel}:{line}: {variable} lists {a} twice")
        else:
            late = sorted((allowed[a] & set(listed)) - seen)  # an unlisted area is reported once, above
            if late:
                problems.append(f"{rel}:{line}: {variable} is not in dependency order: {a} comes before "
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


def check_graph(rel, lines, areas, layer_of):
    """The mermaid graph: AREAS' edges, each drawn in the subgraph of its area's layer."""
    start = next((k for k, l in enumerate(lines) if l.startswith("```mermaid")), None)
    if start is None:
        return [f"{rel}: no mermaid graph of the areas"]
    problems = []
    block, first = fenced_block(lines, start)
    edges = {(a, b) for a in areas for b in areas[a]}
    drawn = set()
    subgraph = None
    for k, l in enumerate(block):
        m = re.match(r"^\s*subgraph\s+(\w+)", l)
        if m:
            subgraph = m.group(1)
            continue
        if re.match(r"^\s*end\s*$", l):
            subgraph = None
            continue
        m = re.match(r"^\s*(\w+)\s*-->\s*(\w+)\s*$", l)
        if not m:
            continue
        a, b = m.group(1), m.group(2)
        drawn.add((a, b))
        if (a, b) not in edges:
            problems.append(f"{rel}:{first + k}: the graph draws {a} --> {b}, an edge AREAS does not have")
        elif subgraph is not None and layer_of[a] != subgraph:
            problems.append(f"{rel}:{first + k}: the graph draws {a} --> {b} in the subgraph {subgraph}; "
                            f"{a} is an area of {layer_of[a]}")
    for a, b in sorted(edges - drawn):
        problems.append(f"{rel}:{first}: the graph lacks {a} --> {b} (AREAS has it)")
    return problems


def check_by_layer(rel, lines, areas, layer_of, allowed):
    """The drawing of the areas by layer: each area above those it may use, a layer's areas above
    those of the layers it uses (a row of ─ between them is a separator)."""
    start = next((k for k, l in enumerate(lines) if "by layer" in l), None)
    if start is None:
        return [f"{rel}: no drawing of the areas by layer"]
    problems = []
    block, first = fenced_block(lines, start)
    below = set()
    seen = {}
    for k in range(len(block) - 1, -1, -1):
        if re.match(r"^[\s─]*$", block[k]):
            continue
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
                over = sorted(b for b in below if layer_of[b] != layer_of[a] and layer_of[a] in LAYERS[layer_of[b]])
                if over:
                    problems.append(f"{rel}:{first + k}: the layers put {a} ({layer_of[a]}) above "
                                    + ", ".join(over) + f" ({layer_of[over[0]]})")
        below |= {a for a in row if a in areas}
    for a in areas:
        if a not in seen:
            problems.append(f"{rel}:{first}: the layers lack the area {a}")
    return problems


def check_tables(rel, lines, areas, layer_of):
    """Each layer's table of areas (its header `| area of <layer> | ...`) lists its areas."""
    problems = []
    rows = {}
    table = None
    for k, l in enumerate(lines):
        m = re.match(r"^\|\s*area of (\w+)\s*\|", l)
        if m:
            table = m.group(1)
            rows.setdefault(table, set())
            continue
        if not l.startswith("|"):
            table = None
            continue
        m = re.match(r"^\|\s*`(\w+)`\s*\|", l)
        if m and table is not None:
            a = m.group(1)
            rows[table].add(a)
            if a not in areas:
                problems.append(f"{rel}:{k + 1}: the table of {table}'s areas has {a}, which is not an area")
            elif layer_of[a] != table:
                problems.append(f"{rel}:{k + 1}: the table of {table}'s areas has {a}, an area of {layer_of[a]}")
    for layer in AREA_LAYERS:
        if layer not in rows:
            problems.append(f"{rel}: no table of {layer}'s areas (a table headed | area of {layer} |)")
            continue
        for a in sorted(a for a in areas if layer_of[a] == layer and a not in rows[layer]):
            problems.append(f"{rel}: the table of {layer}'s areas lacks {a}")
    return problems


def check_docs(root, areas, layer_of, allowed):
    """docs/ARCHITECTURE.md: it draws LAYERS, its mermaid graph has AREAS' edges, its layers of areas
    respect them, its tables list every area."""
    rel = os.path.join("docs", "ARCHITECTURE.md")
    try:
        with open(os.path.join(root, rel), encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError as e:
        return [f"{rel}: cannot read it ({e.strerror}); it draws the layers and the graph of their areas"]
    problems = []
    if not any(l.strip() == LAYER_DRAWING for l in lines):
        problems.append(f"{rel}: no drawing of the layers ({LAYER_DRAWING}, as LAYERS has them)")
    problems += check_graph(rel, lines, areas, layer_of)
    problems += check_by_layer(rel, lines, areas, layer_of, allowed)
    problems += check_tables(rel, lines, areas, layer_of)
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
        print(f"check_layers: {n} {'problem' if n == 1 else 'problems'} with the layers (the allowed graph: "
              "LAYERS and AREAS in scripts/check_layers.py, drawn in docs/ARCHITECTURE.md)", file=sys.stderr)
        return 1
    print(f"check_layers: {', '.join(LAYERS)} and the {len(AREAS)} areas of core/romopt and app/romopt depend "
          "on one another along the allowed graph")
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


def inject(root, rel, include):
    """Puts `include` before the first #include of root/rel; returns its line number."""
    lines = read_lines(os.path.join(root, rel))
    at = next(i for i, l in enumerate(lines) if l.startswith("#include")) + 1
    lines.insert(at - 1, include)
    write(root, rel, "\n".join(lines) + "\n")
    return at


def copy_of_tree(here, real):
    """The four layers and their tests, with their CMakeLists.txt, and docs/ARCHITECTURE.md, copied to
    `real`."""
    keep = shutil.ignore_patterns("*.json", "*.xml", "*.urdf", "*.stl", "*.obj", "*.csv", "*.png")
    for layer in LAYERS:
        shutil.copytree(os.path.join(here, layer), os.path.join(real, layer), ignore=keep)
        if os.path.isdir(os.path.join(here, "tests", layer)):
            shutil.copytree(os.path.join(here, "tests", layer), os.path.join(real, "tests", layer), ignore=keep)
    os.makedirs(os.path.join(real, "docs"))
    shutil.copy(os.path.join(here, "docs", "ARCHITECTURE.md"), os.path.join(real, "docs"))


def self_test_real(here, tmp, expect):
    """A copy of this tree with an upward include, a plugin's include of app and core's include of
    app injected: the real graph and lists. It passes before the injections and fails after."""
    real = os.path.join(tmp, "real")
    copy_of_tree(here, real)
    rc, out = run_checker(real)
    expect(rc == 0, f"the copy of the tree should pass before the injection (exit {rc}):\n{out}")
    at = inject(real, "core/romopt/common/error.h", '#include "romopt/sim/simulator.h"')
    plugin = next(rel for path, rel in source_files(real, "plugins")
                  if rel.endswith(".cpp") and any(l.startswith("#include") for l in read_lines(path)))
    at_plugin = inject(real, plugin, '#include "romopt/study/study.h"')
    at_core = inject(real, "core/romopt/viewer/viewer.h", '#include "romopt/experiment/experiment.h"')
    rc, out = run_checker(real)
    expect(rc == 1, f"the injected includes should exit 1 (exit {rc})")
    for w in [f"core/romopt/common/error.h:{at}: common -> sim is not in the layers (an upward edge: sim is above "
              f'common): common includes "romopt/sim/simulator.h"',
              f'{plugin}:{at_plugin}: plugins -> app is against the layers: it includes "romopt/study/study.h" '
              "(study is in app); plugins may use core only",
              f'core/romopt/viewer/viewer.h:{at_core}: core -> app is against the layers: viewer includes '
              '"romopt/experiment/experiment.h" (experiment is in app); core may use no other layer']:
        expect(w in out, f"the report should name the file, the line and the edge: {w}\n--- the report:\n{out}")


def small_tree(here, small):
    """A small tree with one of each violation, and what must not be one."""
    write(small, "core/CMakeLists.txt",
          "set(ROMOPT_CORE_AREAS common plugin io multibody optim rom robot terrain sim control\n"
          "  closed_loop exec viewer trajopt modelopt)\n")
    write(small, "app/CMakeLists.txt", "set(ROMOPT_APP_AREAS study experiment)\n")
    for a in AREAS:
        write(small, f"{LAYER_OF[a]}/romopt/{a}/CMakeLists.txt", "")
    write(small, "core/romopt/sim/simulate.cpp",
          '#include "romopt/sim/simulate.h"\n'            # its own area
          '#include "romopt/terrain/terrain.h"\n'         # allowed directly
          '#include "romopt/common/error.h"\n'            # allowed through robot -> multibody -> common
          '#include "romopt/control/controller.h"\n')     # line 4: sim -> control (no edge either way)
    write(small, "core/romopt/sim/simulate.h",
          "#pragma once\n"
          "namespace romopt::control {\n"                 # line 2: a forward declaration
          "class Controller;\n}\n")
    write(small, "core/romopt/io/io.cpp", "#include <romopt/study/study.h>\n")  # line 1: core -> app
    write(small, "app/romopt/experiment/experiment.cpp",
          '// #include "romopt/study/study.h" (a comment)\n'
          "#include <romopt/study/study.h>\n")            # line 2: upward within app, in angle brackets
    write(small, "app/romopt/study/study.cpp",
          '#include "romopt/experiment/experiment.h"\n'   # allowed: app -> app
          '#include "romopt/trajopt/task.h"\n')           # allowed: app -> core, through modelopt
    write(small, "core/romopt/rom/rom.h", '#include "romopt/nosuch/x.h"\n')
    write(small, "core/romopt/io/notes.txt", '#include "romopt/study/study.h"\n')  # not a source file
    write(small, "core/romopt/extra/extra.h", "")
    write(small, "core/romopt/study/misplaced.h", "")     # an area of app under core/
    write(small, "plugins/solvers/x/x.cpp",
          '#include "romopt/optim/nlp_solver.h"\n'        # allowed: plugins -> core
          '#include "romopt/experiment/experiment.h"\n'   # line 2: plugins -> app
          "namespace romopt::study {\n"                   # line 3: a forward declaration into app
          "namespace romopt::plugins {\n"                 # not an area: no edge
          '#include "romopt/nosuch/y.h"\n'                # line 5
          '#include "x_own.h"\n'                          # its own header: allowed
          '#include "y_solver.h"\n'                       # line 7: another plugin's, by name
          '#include "../y/y_solver.h"\n')                 # line 8: another plugin's, by path
    write(small, "plugins/solvers/x/x_own.h", "#pragma once\n")
    write(small, "plugins/solvers/y/y_solver.h", "#pragma once\n")
    write(small, "tests/plugins/solvers/y/y_test.cpp",
          '#include "y_solver.h"\n'                       # its own plugin's: allowed
          '#include "x_own.h"\n')                         # line 2: another plugin's
    write(small, "tests/core/sim/sim_test.cpp",
          '#include "romopt/control/controller.h"\n'     # allowed: a test of core may use all of core
          '#include "romopt/study/study.h"\n')           # line 2: core -> app
    write(small, "tests/cli/cli_test.cpp", '#include "romopt/run/run.h"\n')  # allowed: cli -> app
    write(small, "cli/cmd_x.cpp",
          '#include "romopt/study/study.h"\n'             # allowed: cli -> app
          '#include "romopt/io/json_file.h"\n'            # allowed: cli -> core
          '#include "romopt/nosuch/z.h"\n')               # line 3
    with open(os.path.join(here, "docs", "ARCHITECTURE.md"), encoding="utf-8") as f:
        doc = f.read()
    doc = doc.replace("    trajopt --> control\n", "    control --> trajopt\n")  # an edge turned round
    doc = doc.replace("| `viewer` |", "| `viewers` |")
    doc = doc.replace("| `experiment` |", "| `experiment` |\n| `sim` | (in app's table) |")
    doc = doc.replace("robot           rom", "robot           rom   trajopt")  # trajopt put too low
    doc = doc.replace(LAYER_DRAWING, "cli ──> core <── plugins")
    doc = doc.replace("    viewer --> trajopt\n  end\n  subgraph app\n",
                      "  end\n  subgraph app\n    viewer --> trajopt\n")  # drawn in app's subgraph
    doc = doc.replace("study\nexperiment\n", "closed_loop\nstudy\nexperiment\n")  # a core area above app's
    doc = doc.replace("                closed_loop     trajopt", "                                trajopt")
    write(small, "docs/ARCHITECTURE.md", doc)


SMALL_TREE_REPORT = [
    'core/romopt/sim/simulate.cpp:4: sim -> control is not in the layers: sim includes '
    '"romopt/control/controller.h"; sim may use common, multibody, robot, terrain',
    "core/romopt/sim/simulate.h:2: sim -> control is not in the layers: sim declares into namespace "
    "romopt::control",
    'core/romopt/io/io.cpp:1: core -> app is against the layers: io includes "romopt/study/study.h" (study is in '
    "app); core may use no other layer",
    'app/romopt/experiment/experiment.cpp:2: experiment -> study is not in the layers (an upward edge: study '
    'is above experiment): experiment includes "romopt/study/study.h"',
    "core/romopt/rom/rom.h:1: rom includes \"romopt/nosuch/x.h\": 'nosuch' is not an area of core or app",
    "core/romopt/extra/: an area that scripts/check_layers.py's AREAS does not list",
    "core/romopt/study/: study is an area of app, not of core (its folder is app/romopt/study/)",
    'plugins/solvers/x/x.cpp:2: plugins -> app is against the layers: it includes '
    '"romopt/experiment/experiment.h" (experiment is in app); plugins may use core only',
    "plugins/solvers/x/x.cpp:3: plugins -> app is against the layers: it declares into namespace romopt::study "
    "(study is in app); plugins may use core only",
    "plugins/solvers/x/x.cpp:5: it includes \"romopt/nosuch/y.h\": 'nosuch' is not an area of core or app",
    'plugins/solvers/x/x.cpp:7: plugins/solvers/x includes "y_solver.h", a header of plugins/solvers/y: a plugin '
    "may use core and its own files only (share it through core)",
    'plugins/solvers/x/x.cpp:8: plugins/solvers/x includes "../y/y_solver.h", a header of plugins/solvers/y',
    'tests/plugins/solvers/y/y_test.cpp:2: plugins/solvers/y includes "x_own.h", a header of plugins/solvers/x',
    'tests/core/sim/sim_test.cpp:2: core -> app is against the layers: it includes "romopt/study/study.h" '
    "(study is in app); core may use no other layer",
    "cli/cmd_x.cpp:3: it includes \"romopt/nosuch/z.h\": 'nosuch' is not an area of core or app",
    "core/CMakeLists.txt:1: ROMOPT_CORE_AREAS is not in dependency order: viewer comes before trajopt, "
    "which it may use",
    "app/CMakeLists.txt:1: ROMOPT_APP_AREAS is not in dependency order: study comes before experiment, "
    "which it may use",
    "docs/ARCHITECTURE.md: no drawing of the layers (cli ──> app ──> core <── plugins, as LAYERS has them)",
    "docs/ARCHITECTURE.md:", "the graph draws control --> trajopt, an edge AREAS does not have",
    "the graph lacks trajopt --> control (AREAS has it)",
    "the layers put trajopt at or below control, robot, rom, which it may use",
    "the layers name trajopt twice",
    "docs/ARCHITECTURE.md: the table of core's areas lacks viewer",
    "the table of core's areas has viewers, which is not an area",
    "the table of app's areas has sim, an area of core",
    "the graph draws viewer --> trajopt in the subgraph app; viewer is an area of core",
    "the layers put closed_loop (core) above experiment, study (app)",
    "the layers put study at or below closed_loop, which it may use",
]


def self_test():
    failures = []

    def expect(cond, what):
        if not cond:
            failures.append(what)

    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with tempfile.TemporaryDirectory() as tmp:
        # 1. The real tree with violations injected.
        self_test_real(here, tmp, expect)

        # 2. A small tree with one of each violation, and what must not be one.
        small = os.path.join(tmp, "small")
        small_tree(here, small)
        rc, out = run_checker(small)
        expect(rc == 1, f"the small tree should exit 1 (exit {rc})")
        for w in SMALL_TREE_REPORT:
            expect(w in out, f"missing from the small tree's report: {w}\n--- the report:\n{out}")
        reported = [l for l in out.splitlines() if l.split("/")[0] in LAYERS or l.startswith("tests/")]
        expect(not any("experiment.cpp:1:" in l or "notes.txt" in l or "simulate.cpp:1:" in l
                       or "simulate.cpp:2:" in l or "simulate.cpp:3:" in l or "study.cpp" in l
                       or "x.cpp:1:" in l or "x.cpp:4:" in l or "cmd_x.cpp:1:" in l or "cmd_x.cpp:2:" in l
                       or "sim_test.cpp:1:" in l or "cli_test.cpp" in l
                       for l in reported),
               f"a comment, a non-source file or an allowed include was reported:\n{out}")

    # 3. The graph itself must be acyclic, and its edges must follow the layers.
    try:
        closure({"a": ["b"], "b": ["a"]})
        failures.append("a cyclic AREAS should be refused")
    except ValueError as e:
        expect("cycle" in str(e), f"the cycle message should say so: {e}")
    try:
        closure({"low": ["high"], "high": []}, {"low": "core", "high": "app"})
        failures.append("a core area that uses an app area should be refused")
    except ValueError as e:
        expect("against the layers" in str(e), f"the layer message should say so: {e}")

    for f in failures:
        print("check_layers self-test: FAILED: " + f, file=sys.stderr)
    if failures:
        return 1
    print("check_layers self-test: an upward include, an include against the layers (core, a plugin or a test "
          "of core into app), a forward declaration, an unknown area, an unlisted or misplaced folder, a "
          "misordered area list, a plugin's include of another plugin's header, a page that draws other layers or "
          "another graph and a cyclic or layer-crossing graph are all caught")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
