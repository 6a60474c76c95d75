#!/usr/bin/env python3
"""Every key of every shipped scene with every bad value: floe must refuse it cleanly or run.

For each scene in scenes/ (the study files in scenes/studies/ and scenes/stability/ are not
scenes) and each key `floe keys SCENE` lists, each value of BAD_VALUES is given with
`--set KEY=VALUE` to `floe check` (and, where check accepts it and the scene is small, to a
`floe run` of a few steps). A case passes when floe ends by itself within the time limit (no
signal, no hang), exits 0 or 2 (a value check accepts must also run: a numerical failure of
a run is a value the check should have refused), and an exit 2 prints a message naming the key. Keys of an array of tables
([[observable]], [[floe_array]], ...) are set on its first element.

    tools/sweep_keys.py --floe build/floe                      # every case (~38,000; hours)
    tools/sweep_keys.py --floe build/floe --sample 2500 --seed 1   # what .ci/run runs

Exits 1 if any case fails, listing each with its command line and output.
"""
import argparse
import os
import random
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

BAD_VALUES = ["-1", "0", "nan", "inf", "1e308", "-1e308", "9000000000000000000", '"str"', "[]", '""', "{ a = 1 }"]
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# A run is tried only for scenes this small (particles floe check reports), for speed.
RUN_PARTICLES = 60000


def scene_files():
    d = os.path.join(ROOT, "scenes")
    return sorted(os.path.join(d, f) for f in os.listdir(d) if f.endswith(".toml"))


def keys_of(floe, scene):
    """The keys `floe keys` lists, as --set paths (an array of tables: its element 0)."""
    out = subprocess.run([floe, "keys", scene], capture_output=True, text=True, timeout=120).stdout
    keys, table = [], ""
    for line in out.splitlines():
        if not line.strip():
            continue
        if line == "top level":
            table = ""
        elif line.startswith("["):
            table = line.strip("[]")
            table = table[:-2] + ".0" if table.endswith("[]") else table  # fluid_block[] -> fluid_block.0
            table = table.replace("[].", ".0.").replace('"', "")
        elif line.startswith("  "):
            name = line.split()[0]
            keys.append(f"{table}.{name}" if table else name)
    return keys


def particles_of(floe, scene):
    r = subprocess.run([floe, "check", scene], capture_output=True, text=True, timeout=300)
    m = re.search(r"particles: ~(\d+)", r.stdout)
    return int(m.group(1)) if m else 10**9


def run_case(floe, scene, key, value, small, timeout):
    """Returns None when the case passes, else a description of what went wrong."""
    cmd = [floe, "check", scene, "--set", f"{key}={value}"]
    failure = judge(cmd, key, timeout, allow_numerical=False)
    if failure or not small:
        return failure
    last = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if last.returncode != 0 or key.split(".")[-1] in ("end_time",):
        return None
    with tempfile.TemporaryDirectory() as out:
        run = [floe, "run", scene, "--set", f"{key}={value}", "--set", "end_time=0.0005", "--out", out,
               "--quiet", "--threads", "1", "--checkpoint-every", "0"]
        return judge(run, key, timeout, allow_numerical=False)


def judge(cmd, key, timeout, allow_numerical):
    shown = " ".join(f"'{c}'" if " " in c or '"' in c or c == "" else c for c in cmd)
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, errors="replace")
    except subprocess.TimeoutExpired:
        return f"{shown}\n  no end within {timeout} s (a hang?)"
    text = (r.stdout + r.stderr).strip()
    if r.returncode < 0:
        return f"{shown}\n  killed by signal {-r.returncode}\n  {text[-400:]}"
    if r.returncode == 0:
        return None
    if r.returncode == 1 and allow_numerical and "numerical failure:" in text and "step" in text:
        return None
    if r.returncode != 2:
        return f"{shown}\n  exit {r.returncode}, expected 0 or 2\n  {text[-400:]}"
    name = key.split(".")[-1]
    errors = [l for l in text.splitlines() if l.startswith("floe: input error") or l.startswith("floe: ")]
    if not any(name in l or key in l for l in errors):
        return f"{shown}\n  exit 2 without naming '{name}'\n  {text[-400:]}"
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--floe", default=os.path.join(ROOT, "build", "floe"))
    ap.add_argument("--sample", type=int, default=0, help="this many cases, drawn with --seed (0: all)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds a case may take")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()

    cases, small = [], {}
    for scene in scene_files():
        small[scene] = particles_of(args.floe, scene) <= RUN_PARTICLES
        for key in keys_of(args.floe, scene):
            for value in BAD_VALUES:
                cases.append((scene, key, value))
    total = len(cases)
    if args.sample and args.sample < total:
        cases = random.Random(args.seed).sample(cases, args.sample)
    print(f"sweep: {len(cases)} of {total} cases ({len(small)} scenes, {len(BAD_VALUES)} values a key)"
          f"{f', seed {args.seed}' if args.sample else ''}", flush=True)
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(lambda c: run_case(args.floe, c[0], c[1], c[2], small[c[0]], args.timeout), cases))
    failures = [r for r in results if r]
    for f in failures:
        print("FAIL " + f.replace(ROOT + "/", ""))
    print(f"sweep: {len(cases) - len(failures)} of {len(cases)} cases passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
