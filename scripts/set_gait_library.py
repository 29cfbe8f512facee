#!/usr/bin/python3
"""Put a gait library (a gait_library result's gait_library.json) into a ROM file's
metadata.gait_library, atomically: scripts/set_gait_library.py ROM.json GAIT_LIBRARY.json"""
import json, os, sys, tempfile

if len(sys.argv) != 3:
    sys.exit(__doc__)
rom_path, lib_path = sys.argv[1], sys.argv[2]
rom = json.load(open(rom_path))
lib = json.load(open(lib_path))
if rom.get("schema") != "romopt.rom/1" or lib.get("schema") != "romopt.gait_library/1":
    sys.exit("expected a romopt.rom/1 file and a romopt.gait_library/1 file")
rom.setdefault("metadata", {})["gait_library"] = lib
fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(rom_path)), prefix=".rom-")
with os.fdopen(fd, "w") as f:
    json.dump(rom, f, indent=1)
os.chmod(tmp, 0o644)
os.replace(tmp, rom_path)
print(f"{rom_path}: gait library with {len(lib['gaits'])} gaits")
