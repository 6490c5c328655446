#!/usr/bin/env python3
"""Runs Eclipse SUMO's NaSch car-following model on a ring configured as the
Nagel-Schreckenberg cellular automaton and writes what its detectors saw:

- `loop.xml`: the `instantInductionLoop` output (SUMO's own file, the records
  before the warm-up dropped), one record per front entering and rear leaving
  each loop;
- `trajectories.csv` (with `--fcd-window`): SUMO's FCD (trajectory) output of
  the same run as a trajectory CSV `id,time,x,lane,length`, where `x` is the
  front's position along the ring in metres (edge offset + lane position,
  in [0, ring length): it wraps), only the rows within the window around the
  first loop, so the file stays small.

Needs Eclipse SUMO 1.28 or newer (the NaSch model; made with 1.29.0 from
PyPI: `python3 -m venv venv && venv/bin/pip install eclipse-sumo`; then run
this script with `venv/bin/python`). Nothing in ns-tui runs SUMO: the files
it made are shipped beside this script. Their commands:

    python make.py --vmax 1 --p 0.5 --density 0.25 --steps 10000 \
        --loops 2 --fcd-window 15 --out-dir .                      # loop.xml, trajectories.csv
    python make.py --vmax 5 --p 0.3 --density 0.15 --warmup 2000 --steps 2200 \
        --loops 1 --out-dir . --name loop-vmax5.xml                # loop-vmax5.xml

The CA's rules in SUMO's units (one cell 7.5 m, one step 1 s): `accel` 7.5
(one cell per step per step), `sigma` = p, `maxSpeed` = Vmax * 7.5,
`length` 7.5, `minGap` 0, `speedDev` 0, and `decel` at least Vmax * 7.5:
SUMO's NaSch applies the random slowdown as at most `decel` * step, so a
smaller `decel` (its default is 4.5) slows by a fraction of a cell and the
vehicles leave the cell grid (`--decel 4.5` shows it).
"""
import argparse
import os
import random
import subprocess
import sys
import tempfile

CELL = 7.5
SIDES = 4  # the ring is four edges of a square


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def network(tmp, cells, sumo_bin):
    """A one-lane ring of `cells` cells: four straight edges with no internal
    junction lanes, so a vehicle leaving one edge is at once on the next."""
    side = cells // SIDES * CELL
    corners = [(0, 0), (side, 0), (side, side), (0, side)]
    nodes = "".join(
        f'  <node id="n{i}" x="{x}" y="{y}" type="priority"/>\n'
        for i, (x, y) in enumerate(corners)
    )
    edges = "".join(
        f'  <edge id="e{i}" from="n{i}" to="n{(i + 1) % SIDES}" numLanes="1" '
        f'speed="100" length="{side}"/>\n'
        for i in range(SIDES)
    )
    write(os.path.join(tmp, "ring.nod.xml"), f"<nodes>\n{nodes}</nodes>\n")
    write(os.path.join(tmp, "ring.edg.xml"), f"<edges>\n{edges}</edges>\n")
    net = os.path.join(tmp, "ring.net.xml")
    subprocess.run(
        [
            os.path.join(sumo_bin, "netconvert"),
            "-n", os.path.join(tmp, "ring.nod.xml"),
            "-e", os.path.join(tmp, "ring.edg.xml"),
            "--no-internal-links", "true",
            "--no-turnarounds", "true",
            "-o", net,
        ],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    return net, side


def routes(tmp, args, cells, side):
    """N = round(c * cells) vehicles at rest on distinct random cells, each
    going round the ring for ever."""
    n = round(args.density * cells)
    rng = random.Random(args.seed)
    sites = sorted(rng.sample(range(cells), n))
    per_side = cells // SIDES
    vtype = (
        f'  <vType id="ca" carFollowModel="NaSch" accel="{CELL}" decel="{args.decel}" '
        f'sigma="{args.p}" maxSpeed="{args.vmax * CELL}" length="{CELL}" minGap="0" '
        f'speedDev="0" speedFactor="1"/>\n'
    )
    vehicles = []
    for k, x in enumerate(sites):
        edge = x // per_side
        # The front of a vehicle on cell x is at the cell's downstream end.
        pos = (x % per_side + 1) * CELL
        order = " ".join(f"e{(edge + i) % SIDES}" for i in range(SIDES))
        vehicles.append(
            f'  <vehicle id="v{k}" type="ca" depart="0" departPos="{pos}" '
            f'departSpeed="0" departLane="0">\n'
            f'    <route edges="{order}" repeat="{args.steps}"/>\n  </vehicle>\n'
        )
    path = os.path.join(tmp, "ring.rou.xml")
    write(path, "<routes>\n" + vtype + "".join(vehicles) + "</routes>\n")
    return path, n


def loops(tmp, args, side, out):
    """`--loops` instantInductionLoops spread evenly round the ring, each on
    a cell boundary; the first one cell downstream of the ring's origin, so a
    trajectory window around it wraps."""
    cells = round(args.cells)
    text = ""
    places = []
    for i in range(args.loops):
        ring_pos = (1 + i * cells // args.loops) * CELL
        edge = int(ring_pos // side)
        pos = ring_pos - edge * side
        places.append((f"loop{i}", ring_pos))
        text += (
            f'  <instantInductionLoop id="loop{i}" lane="e{edge}_0" pos="{pos}" '
            f'file="{out}"/>\n'
        )
    path = os.path.join(tmp, "ring.add.xml")
    write(path, f"<additional>\n{text}</additional>\n")
    return path, places


def keep_after(path, out, warmup, name):
    """SUMO's loop file without the records before `warmup` seconds (the
    relaxation from the random start) and without the `stay` records (one
    per step a vehicle is over a loop: most of the file, and no crossing),
    with a comment saying so."""
    with open(path) as f, open(out, "w") as o:
        for line in f:
            s = line.strip()
            if s.startswith("<instantOut"):
                t = float(s.split('time="', 1)[1].split('"', 1)[0])
                if t <= warmup or 'state="stay"' in s:
                    continue
            o.write(line)
            if s.startswith("<instantE1"):
                o.write(
                    f"    <!-- {name}: the enter and leave records after the {warmup} s warm-up -->\n"
                )


def trajectories(fcd, out, side, x0, window, warmup):
    """FCD rows as `id,time,x,lane,length`, `x` along the ring (edge offset +
    lane position, wrapping at the ring's length), only within `window`
    metres of `x0` (measured round the ring) and after the warm-up."""
    ring = SIDES * side
    rows = 0
    with open(fcd) as f, open(out, "w") as o:
        o.write("id,time,x,lane,length\n")
        time = None
        for line in f:
            s = line.strip()
            if s.startswith("<timestep"):
                time = float(s.split('time="', 1)[1].split('"', 1)[0])
                continue
            # From the warm-up's end on, so the first step after it, which
            # the loop file has, can be interpolated.
            if not s.startswith("<vehicle") or time is None or time < warmup:
                continue
            attrs = dict(
                part.split('="', 1) for part in s[len("<vehicle "):].rstrip("/>").split('" ')
            )
            attrs = {k.strip(): v.strip('"') for k, v in attrs.items()}
            edge, lane = attrs["lane"].rsplit("_", 1)
            x = int(edge[1:]) * side + float(attrs["pos"])
            d = (x - x0 + ring / 2) % ring - ring / 2
            if abs(d) > window:
                continue
            o.write(f'{attrs["id"]},{time:g},{x % ring:.2f},{lane},{CELL}\n')
            rows += 1
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--vmax", type=int, default=1)
    ap.add_argument("--p", type=float, default=0.5)
    ap.add_argument("--density", type=float, default=0.25)
    ap.add_argument("--decel", type=float, help="m/s^2 [default: Vmax * 7.5]")
    ap.add_argument("--cells", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=15000, help="measured steps after the warm-up")
    ap.add_argument("--warmup", type=int, default=1000)
    ap.add_argument("--loops", type=int, default=2)
    ap.add_argument("--fcd-window", type=float, help="metres either side of loop0")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out-dir", default=".")
    ap.add_argument("--name", default="loop.xml")
    ap.add_argument("--sumo-bin", default=os.path.dirname(sys.executable))
    args = ap.parse_args()
    if args.decel is None:
        args.decel = args.vmax * CELL
    if args.cells % SIDES:
        sys.exit("--cells must be a multiple of 4")
    with tempfile.TemporaryDirectory() as tmp:
        net, side = network(tmp, args.cells, args.sumo_bin)
        rou, n = routes(tmp, args, args.cells, side)
        add, places = loops(tmp, args, side, "loops.xml")
        # SUMO runs in the scratch folder with relative names, so the
        # configuration it copies into its outputs names no scratch path.
        cmd = [
            os.path.join(args.sumo_bin, "sumo"),
            "-n", os.path.basename(net), "-r", os.path.basename(rou),
            "-a", os.path.basename(add),
            "--step-length", "1",
            "--begin", "0", "--end", str(args.warmup + args.steps),
            "--seed", str(args.seed),
            "--no-step-log", "true", "--no-warnings", "true",
            "--collision.action", "warn",
            "--time-to-teleport", "-1",
        ]
        if args.fcd_window:
            cmd += ["--fcd-output", "fcd.xml"]
        subprocess.run(cmd, check=True, cwd=tmp)
        raw = os.path.join(tmp, "loops.xml")
        fcd = os.path.join(tmp, "fcd.xml")
        name = (
            f"SUMO NaSch ring of {args.cells} cells, {n} vehicles (c {args.density}), "
            f"Vmax {args.vmax}, p {args.p}, decel {args.decel}, seed {args.seed}, "
            f"loops at {', '.join(f'{k} {x:g} m' for k, x in places)} along the ring"
        )
        out = os.path.join(args.out_dir, args.name)
        keep_after(raw, out, args.warmup, name)
        print(f"{out}: {name}", file=sys.stderr)
        if args.fcd_window:
            tr = os.path.join(args.out_dir, "trajectories.csv")
            rows = trajectories(fcd, tr, side, places[0][1], args.fcd_window, args.warmup)
            print(f"{tr}: {rows} rows within {args.fcd_window} m of {places[0][0]}", file=sys.stderr)


if __name__ == "__main__":
    main()
