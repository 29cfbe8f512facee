#!/usr/bin/env python3
"""Check that no function in core/, app/, plugins/ or cli/ is longer than 150 lines, except those listed.

  /usr/bin/python3 scripts/check_function_length.py [--root REPO]   check the tree (default: this one)
  /usr/bin/python3 scripts/check_function_length.py --self-test     check the checker on made-up files

A function is a definition in a .cpp file whose signature starts at column 0 (a free function, a
member defined out of line, a study's StudySpec function with its lambdas): its length runs from
the signature's first line to the closing brace. LONG below lists the ones that may exceed the
limit, each with its current length as a ceiling and the reason it stays; a listed function that
grows past its ceiling fails too, and so does a listed one that no longer exists or is short (the
list only shrinks). Exit status: 0 clean, 1 violations, 2 usage or unreadable tree.
"""
import os
import re
import sys
import tempfile

LIMIT = 150

# (file, function name) -> (ceiling in lines, why it stays long)
LONG = {
    ("app/romopt/study/simulate_study.cpp", "simulate_study"):
        (400, "the simulate study's run; to be split as the evaluate and track studies were"),
    ("app/romopt/study/model_optimization_study.cpp", "run_model_optimization"):
        (169, "Algorithm 1's loop with its checkpoint and output closures over one run's state"),
    ("app/romopt/study/evaluate_study.cpp", "evaluate_study"):
        (225, "the C1 waves and C2 runs with their checkpoint closures over one run's state"),
    ("plugins/solvers/ipopt/kkt/block_ldl.cpp", "analyze"):
        (217, "one symbolic analysis (pairing, ordering, elimination tree, supernodes, slots) "
              "whose phases share their arrays"),
}

SIGNATURE = re.compile(r"^[A-Za-z_][\w:<>,\s\*&]*[\s\*&]([~\w:]+)\s*\(")
NOT_A_FUNCTION = re.compile(r"^(namespace|struct|class|enum|union|using|typedef|return|static_assert|template|extern)\b")


def functions(path, text):
    """(name, first line, length) of every definition starting at column 0."""
    lines = text.split("\n")
    out = []
    i = 0
    while i < len(lines):
        m = SIGNATURE.match(lines[i])
        if m and not NOT_A_FUNCTION.match(lines[i]):
            # the body opens within the signature's next lines, before any ';' (a declaration)
            depth, k, opened = 0, i, False
            while k < len(lines):
                code = lines[k].split("//")[0]
                if not opened and ";" in code and "{" not in code:
                    break
                depth += code.count("{") - code.count("}")
                opened = opened or "{" in code
                if opened and depth <= 0:
                    break
                if not opened and k >= i + 8:
                    break
                k += 1
            if opened and k < len(lines):
                out.append((m.group(1), i + 1, k - i + 1))
                i = k
        i += 1
    return out


def check(root):
    problems = []
    seen = {}
    for top in ("core", "app", "plugins", "cli"):
        for d, _, files in os.walk(os.path.join(root, top)):
            for f in sorted(files):
                if not f.endswith(".cpp"):
                    continue
                path = os.path.join(d, f)
                rel = os.path.relpath(path, root)
                try:
                    text = open(path, encoding="utf-8", errors="replace").read()
                except OSError as e:
                    print(f"check_function_length: cannot read {rel}: {e}", file=sys.stderr)
                    sys.exit(2)
                for name, line, n in functions(rel, text):
                    key = (rel, name)
                    if key in LONG:
                        seen[key] = max(seen.get(key, 0), n)
                    if n <= LIMIT:
                        continue
                    if key not in LONG:
                        problems.append(f"{rel}:{line}: {name} is {n} lines (the limit is {LIMIT}): split it "
                                        "along the steps it already marks")
                    elif n > LONG[key][0]:
                        problems.append(f"{rel}:{line}: {name} grew to {n} lines, past its listed ceiling "
                                        f"{LONG[key][0]} ({LONG[key][1]})")
    for key, (ceiling, why) in LONG.items():
        if key not in seen:
            problems.append(f"{key[0]}: {key[1]} is listed as long but not found: remove it from LONG")
        elif seen[key] <= LIMIT:
            problems.append(f"{key[0]}: {key[1]} is {seen[key]} lines now, within the limit: remove it from LONG")
    return problems


def self_test():
    global LONG
    saved = LONG
    failures = []
    with tempfile.TemporaryDirectory() as root:
        os.makedirs(os.path.join(root, "core"))
        def write(name, body_lines):
            with open(os.path.join(root, "core", name), "w") as f:
                f.write("int " + name.replace(".cpp", "") + "(int x) {\n" + "  x += 1;\n" * body_lines + "  return x;\n}\n")
        write("short.cpp", 10)
        LONG = {}
        if check(root):
            failures.append("a short function was reported")
        write("long.cpp", 200)
        if not any("long is" in p for p in check(root)):
            failures.append("a 203-line function was not reported")
        LONG = {("core/long.cpp", "long"): (210, "test")}
        if check(root):
            failures.append("a listed function within its ceiling was reported")
        LONG = {("core/long.cpp", "long"): (180, "test")}
        if not any("grew" in p for p in check(root)):
            failures.append("a listed function past its ceiling was not reported")
        LONG = {("core/long.cpp", "long"): (210, "test"), ("core/short.cpp", "short"): (200, "test")}
        if not any("within the limit" in p for p in check(root)):
            failures.append("a listed function that is short now was not reported")
        LONG = {("core/long.cpp", "long"): (210, "test"), ("core/gone.cpp", "gone"): (200, "test")}
        if not any("not found" in p for p in check(root)):
            failures.append("a listed function that does not exist was not reported")
        with open(os.path.join(root, "core", "multi.cpp"), "w") as f:
            f.write("static double long_signature(int a,\n                             int b) {\n" + "  a += b;\n" * 160 +
                    "  return a;\n}\ndouble one_line(double x) { return x; }\nint declared(int);\n")
        LONG = {("core/long.cpp", "long"): (210, "test")}
        if not any("long_signature" in p for p in check(root)):
            failures.append("a long function with a signature over several lines was not reported")
    LONG = saved
    for f in failures:
        print("check_function_length self-test: " + f, file=sys.stderr)
    return 1 if failures else 0


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if len(argv) == 3 and argv[1] == "--root":
        root = argv[2]
    elif len(argv) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    problems = check(root)
    for p in problems:
        print(p)
    if not problems:
        print(f"check_function_length: every function in core, app, plugins and cli is within {LIMIT} lines "
              f"but the {len(LONG)} listed")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
