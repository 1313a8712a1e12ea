#!/usr/bin/env python3
"""scree and LIGGGHTS 3.8 side by side on the paper's base drum (6832 spheres of 3 mm).

Both codes step the same drum, settled and turning, for the same number of steps at each time
step, alternating three times (scree, LIGGGHTS on 1 rank, LIGGGHTS on 2 ranks, then again), so
that a shared machine's drift hits both alike. Prints particle-steps per second from the timed
steps and from the whole process, per run, the medians and the ratio scree / LIGGGHTS (LIGGGHTS's
better rank count), that ratio round by round, and writes the runs as CSV.

usage (from the repository root, after `cargo build --release`):

    python3 crates/scree_cli/benches/side_by_side.py PEER_DIR [--state DIR] [--steps 8000]
        [--rounds 3] [--dt 1e-5 --dt 4e-7] [--threads 2] [--csv FILE]

PEER_DIR is a writable copy of the LIGGGHTS peer set-up (its `bench.sh`, `in.*` and
`make_drum_stl.py`; LIGGGHTS from Debian's `liggghts` package). Its `bench.sh` builds its own
settled state on first use (about ten minutes). scree's state is made once at dt = 1e-5 s
(`scree run configs/paper/base.toml --set time.dt=1e-5 --stop-after spin-up`) and timed at every
dt from that checkpoint. LIGGGHTS runs in its `angvel` wall mode, its fastest.
"""

import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import time

BASE = "configs/paper/base.toml"


def scree_state(scree, state):
    """The scree checkpoint of the settled, turning base drum, made on first use."""
    checkpoint = os.path.join(state, "checkpoint")
    if not os.path.exists(checkpoint):
        print(f"# making scree's state in {state} (a few minutes)", file=sys.stderr)
        subprocess.run(
            [scree, "run", BASE, "--set", "time.dt=1e-5", "--stop-after", "spin-up",
             "--out", state, "--quiet"],
            check=True,
        )
    return checkpoint


def run_scree(scree, checkpoint, dt, steps, threads):
    """(timed, whole-process) particle-steps per second of one scree run."""
    start = time.monotonic()
    out = subprocess.run(
        [scree, "bench", "--from", checkpoint, "--steps", str(steps), "--set", f"time.dt={dt}",
         "--threads", str(threads), "--json"],
        check=True, capture_output=True, text=True,
    ).stdout
    wall = time.monotonic() - start
    report = json.loads(out)
    return report["particle_steps_per_s"], report["particles"] * steps / wall


def run_liggghts(peer, dt, steps, ranks):
    """(timed, whole-process) particle-steps per second of one LIGGGHTS run (`bench.sh`)."""
    line = subprocess.run(
        ["./bench.sh", dt, str(steps), str(ranks), "angvel"],
        cwd=peer, check=True, capture_output=True, text=True,
    ).stdout.strip().splitlines()[-1]
    fields = dict(f.split("=", 1) for f in line.split() if "=" in f)
    atoms, wall = int(fields["atoms"]), float(fields["wall_s"])
    return float(fields["psteps_per_s"]), atoms * steps / wall


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("peer", help="writable copy of the LIGGGHTS peer folder")
    parser.add_argument("--state", default="out/base-state", help="scree's state folder")
    parser.add_argument("--scree", default="target/release/scree", help="the scree binary")
    parser.add_argument("--steps", type=int, default=8000)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--dt", action="append", help="time steps, s (default 1e-5 and 4e-7)")
    parser.add_argument("--threads", type=int, default=2, help="scree's threads")
    parser.add_argument("--csv", default="side-by-side.csv")
    args = parser.parse_args()
    dts = args.dt or ["1e-5", "4e-7"]

    peer = os.path.abspath(args.peer)
    if not os.path.exists(os.path.join(peer, "meshes", "drum.stl")):
        os.makedirs(os.path.join(peer, "meshes"), exist_ok=True)
        subprocess.run(["python3", "make_drum_stl.py", "meshes/drum.stl"], cwd=peer, check=True)
    checkpoint = scree_state(args.scree, args.state)

    codes = {
        f"scree, {args.threads} threads":
            lambda dt: run_scree(args.scree, checkpoint, dt, args.steps, args.threads),
        "LIGGGHTS, 1 rank": lambda dt: run_liggghts(peer, dt, args.steps, 1),
        "LIGGGHTS, 2 ranks": lambda dt: run_liggghts(peer, dt, args.steps, 2),
    }
    rows = []
    for dt in dts:
        for round_ in range(1, args.rounds + 1):
            for code, run in codes.items():
                timed, whole = run(dt)
                rows.append({"dt_s": dt, "round": round_, "code": code,
                             "timed_psteps_per_s": timed, "process_psteps_per_s": whole})
                print(f"dt {dt}  round {round_}  {code:<20} timed {timed:.3e}  "
                      f"whole process {whole:.3e} particle-steps/s", flush=True)

    tmp = args.csv + ".tmp"
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    os.replace(tmp, args.csv)

    print(f"\nmedians over {args.rounds} rounds, {args.steps} steps, particle-steps/s")
    for dt in dts:
        medians = {}
        for code in codes:
            for key in ("timed_psteps_per_s", "process_psteps_per_s"):
                medians[code, key] = statistics.median(
                    r[key] for r in rows if r["dt_s"] == dt and r["code"] == code)
        scree = next(iter(codes))
        for key, label in (("timed_psteps_per_s", "timed"), ("process_psteps_per_s", "process")):
            peer_best = max(medians[c, key] for c in codes if c != scree)
            cells = "  ".join(f"{c} {medians[c, key]:.3e}" for c in codes)
            print(f"dt {dt} {label:<8} {cells}  ratio {medians[scree, key] / peer_best:.2f}")
        # Per round: scree against the better LIGGGHTS of that round (timed steps).
        per_round = []
        for round_ in range(1, args.rounds + 1):
            speed = {r["code"]: r["timed_psteps_per_s"] for r in rows
                     if r["dt_s"] == dt and r["round"] == round_}
            per_round.append(speed[scree] / max(v for c, v in speed.items() if c != scree))
        print(f"dt {dt} rounds   " + ", ".join(f"{q:.2f}" for q in per_round)
              + f"  (lowest {min(per_round):.2f})")
    print(f"written: {args.csv}")


if __name__ == "__main__":
    main()
