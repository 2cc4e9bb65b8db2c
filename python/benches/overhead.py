"""What a call from Python costs, in instructions (deterministic under any load), for worlds of
100 and 10,000 creatures. Run by overhead.sh under callgrind: each case is one process that
builds the world, steps it 100 steps, then makes `k` calls of one kind; the difference between
k calls and none, divided by k, is the cost of one call.

    python overhead.py CREATURES CASE K
"""

import pathlib
import sys
import tempfile

import sticky_feet as sf

HERE = pathlib.Path(__file__).resolve().parent
ANCESTOR = HERE.parents[1] / "assets" / "creatures" / "ancestor.ron"


def world(creatures):
    # crowd.ron's world (ancestors placed at random, physics only), made larger to keep the
    # same density: 100 ancestors in the default 70 x 52.5 world, 10,000 in one 10 times wider
    # and taller.
    scale = (creatures / 100) ** 0.5
    text = f"""(
        name: "crowd{creatures}", seed: 3, steps: 100,
        world: (width: {70.0 * scale}, height: {52.5 * scale}),
        population: [(creature: "{ANCESTOR}", count: {creatures}, placement: Random(tries: 40))],
    )"""
    path = pathlib.Path(tempfile.mkdtemp()) / "crowd.ron"
    path.write_text(text)
    w = sf.World.from_scenario(path)
    w.step(100)
    return w


CASES = {
    "none": lambda w, k: None,
    # k steps, one call each; against k steps in one call (the library's own loop).
    "step1": lambda w, k: [w.step(1) for _ in range(k)],
    "stepk": lambda w, k: w.step(k),
    "positions": lambda w, k: [w.positions for _ in range(k)],
    "ids": lambda w, k: [w.ids for _ in range(k)],
    "arrays": lambda w, k: [w.arrays() for _ in range(k)],
    "census": lambda w, k: [w.census() for _ in range(k)],
    "state_hash": lambda w, k: [w.state_hash() for _ in range(k)],
}

if __name__ == "__main__":
    creatures, case, k = int(sys.argv[1]), sys.argv[2], int(sys.argv[3])
    w = world(creatures)
    CASES[case](w, k)
