"""Evolve the paper's lone-ancestor world from Python, watch its leading type get faster, then
run a selection rule of your own.

    python python/examples/evolve.py                 # 200,000 steps (about a minute)
    python python/examples/evolve.py --steps 20000   # a quick look

Part 1 steps the world under the paper's rules and, every 10,000 steps, records the most
numerous type and the mean speed of its creatures (distance per 1,000 steps since birth, as
summary.json reports it). With matplotlib installed it draws evolve.png; without, it prints the
table.

Part 2 is a custom selection loop on the same world: every 5,000 steps the slowest hunter (a
creature with a mouth) is removed and a copy of the fastest is placed at a random spot, as its
own type's child. Nothing in the library does this; a few lines of the API do.
"""

import argparse
import pathlib

import numpy as np

import sticky_feet as sf

HERE = pathlib.Path(__file__).resolve().parent
SCENARIO = HERE.parents[1] / "scenarios" / "lone_ancestor.ron"


def leading_speed(world):
    """(leading type, mean speed of its creatures per 1,000 steps)."""
    top = world.counters()["top_type"]
    census = world.census()
    mine = census["type"] == top
    return top, float(census["speed_per_1000_steps"][mine].mean()) if mine.any() else 0.0


def evolve(world, steps, every=10_000):
    """Part 1: the paper's rules; a row per `every` steps."""
    rows = []
    while world.step_count < steps:
        world.step(min(every, steps - world.step_count))
        top, speed = leading_speed(world)
        c = world.counters()
        rows.append((world.step_count, top, speed, c["captures"], c["live_types"]))
    return rows


def select(world, rounds, every=5_000, seed=0):
    """Part 2: cull the slowest hunter, clone the fastest; returns the fastest speed per round."""
    rng = np.random.default_rng(seed)
    width, height = world.size
    best = []
    for _ in range(rounds):
        world.step(every)
        a = world.arrays()
        census = world.census()
        hunters = ~np.isnan(a["mouths"][:, 0])
        if hunters.sum() < 2:
            break
        speed = np.where(hunters, census["speed_per_1000_steps"], np.nan)
        fastest, slowest = int(np.nanargmax(speed)), int(np.nanargmin(speed))
        world.remove(int(a["ids"][slowest]))
        body = world.body(int(a["ids"][fastest]))
        x, y = rng.uniform(0, width), rng.uniform(0, height)
        world.spawn(body, x, y, angle_degrees=rng.uniform(0, 360), type=int(a["types"][fastest]))
        best.append(float(speed[fastest]))
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=10, help="rounds of the custom selection")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("evolve.png"))
    args = parser.parse_args()

    world = sf.World.from_scenario(SCENARIO, seed=args.seed)
    rows = evolve(world, args.steps)
    print(f"{world}: state hash {world.state_hash()} (stickyfeet run --seed {args.seed} "
          f"--steps {args.steps} gives the same)")
    best = select(world, args.rounds)
    print("custom selection, fastest hunter per round:", " ".join(f"{s:.2f}" for s in best))

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("step  leading_type  speed_per_1000_steps  captures  live_types")
        for step, top, speed, captures, live in rows:
            print(f"{step:>7}  {top:>12}  {speed:>20.3f}  {captures:>8}  {live:>10}")
        return
    steps = [r[0] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(steps, [r[2] for r in rows], marker="o")
    ax.set_xlabel("step")
    ax.set_ylabel("leading type's speed (distance per 1,000 steps)")
    ax.set_title(f"lone ancestor, seed {args.seed}")
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
