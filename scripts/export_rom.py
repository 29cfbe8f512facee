#!/usr/bin/env python3
"""Copy a model_optimization run's ROM into a model file, with an origin that says where it came from.

  /usr/bin/python3 scripts/export_rom.py RUN_DIR OUT.json [--experiment FILE] [--snapshot K]

RUN_DIR is a model_optimization result folder (or its .partial-* folder while it runs): rom.json
and result.json. The origin names the experiment, the iterations done of the budget, and the mean
normalized cost of the first and the last iteration. --snapshot K exports roms/rom_<K>.json (the
setting rom_every) instead: the ROM after K iterations, with the cost of iteration K − 1.
"""
import json
import os
import sys
import tempfile


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    run, out = argv[1], argv[2]
    experiment = argv[argv.index("--experiment") + 1] if "--experiment" in argv else None
    snapshot = int(argv[argv.index("--snapshot") + 1]) if "--snapshot" in argv else None
    rom_file = os.path.join(run, "rom.json") if snapshot is None else os.path.join(run, "roms", f"rom_{snapshot:04d}.json")
    try:
        rom = json.load(open(rom_file))
        res = json.load(open(os.path.join(run, "result.json")))
    except (OSError, ValueError) as e:
        print(f"export_rom: {run}: {e}", file=sys.stderr)
        return 2
    hist = res.get("history", [])
    if not hist:
        print(f"export_rom: {run}/result.json: no iteration done", file=sys.stderr)
        return 2
    budget = None
    if experiment:
        try:
            budget = json.load(open(experiment))["settings"].get("iterations")
        except (OSError, ValueError, KeyError) as e:
            print(f"export_rom: {experiment}: {e}", file=sys.stderr)
            return 2
    src = experiment or rom.get("origin", "model_optimization").replace("model_optimization of ", "")
    done = res["iterations_done"]
    last = hist[-1] if snapshot is None else hist[snapshot - 1]
    if snapshot is None:
        when = f"after {done}" + (f" of {budget}" if budget else "") + " iterations"
    else:
        when = (f"after {snapshot} iterations (snapshot roms/rom_{snapshot:04d}.json of a run of {done}"
                + (f" of {budget}" if budget else "") + " iterations)")
    rom["origin"] = (f"model_optimization of {src} {when}"
                     + f" (mean normalized cost {hist[0]['mean_normalized_cost']:.4f} at iteration 0,"
                     + f" {last['mean_normalized_cost']:.4f} at iteration {last['iteration']})")
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(out)), suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        json.dump(rom, f, indent=1)
        f.write("\n")
    os.replace(tmp, out)
    print(f"export_rom: {out}: {rom['origin']}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
