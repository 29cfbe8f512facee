#!/usr/bin/env python3
"""scripts/scaling_estimate.py on a result with known sample times: samples of 1, 2, 3 and 4 s and
a measured wall of 6.5 s on 2 workers (the busiest rank, 2 + 4 s, plus 0.5 s of overhead) give
10.5 s on 1 rank, 6.5 on 2 and 4.5 (the slowest sample plus the overhead) from 4 ranks on; a
result without per-sample times is refused with its path named."""
import json
import os
import subprocess
import sys
import tempfile

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "scaling_estimate.py")


def run(result):
    with tempfile.TemporaryDirectory() as d:
        with open(os.path.join(d, "result.json"), "w") as f:
            json.dump(result, f)
        p = subprocess.run([sys.executable, SCRIPT, d, "--ranks", "1,2,4,8"], capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr, d


def strong(out, section):
    lines = out.splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith(section))
    table = {}
    for l in lines[start + 2:start + 6]:
        cols = l.split()
        table[int(cols[0])] = float(cols[1])
    return table


def main():
    h = {"sample_seconds": [1.0, 2.0, 3.0, 4.0], "wall_seconds": 6.5}
    res = {"executor": {"plugin": "processes", "workers": 2},
           "history": [dict(h, iteration=0), dict(h, iteration=1), dict(h, iteration=2)]}
    code, out, err, _ = run(res)
    assert code == 0, err
    for section in ("iteration 0", "iterations 1 on"):
        t = strong(out, section)
        assert t == {1: 10.5, 2: 6.5, 4: 4.5, 8: 4.5}, (section, t, out)
    assert "overhead 0.50 s" in out, out
    res["history"][1].pop("sample_seconds")
    code, out, err, d = run(res)
    assert code != 0 and "no sample_seconds" in err and "result.json" in err, (code, err)
    print("scaling_estimate: ok")


if __name__ == "__main__":
    main()
