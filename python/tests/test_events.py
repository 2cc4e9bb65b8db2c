"""Captures and births seen in Python are the command line's events.csv rows."""

import csv

import sticky_feet as sf
from conftest import LONE_ANCESTOR

STEPS = 20_000


def test_captures_equal_the_runs_events(tmp_path):
    sf.run(LONE_ANCESTOR, out=tmp_path / "run", steps=STEPS, seed=4)
    with open(tmp_path / "run" / "events.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) > 5, "a busy world"
    world = sf.World.from_scenario(LONE_ANCESTOR, seed=4)
    seen = []
    for _ in range(4):
        world.step(STEPS // 4)
        seen.extend(world.captures(records=True))
    assert world.captures(records=True) == [], "each capture is handed over once"
    assert len(seen) == len(rows)
    for mine, row in zip(seen, rows):
        assert mine["step"] == int(row["step"])
        assert mine["time"] == float(row["time"])
        assert mine["predator"] == int(row["predator"])
        assert mine["predator_type"] == int(row["predator_type"])
        assert mine["prey"] == int(row["prey"])
        assert mine["prey_type"] == int(row["prey_type"])
        assert mine["child"] == (int(row["child"]) if row["child"] else None)
        assert mine["child_type"] == (int(row["child_type"]) if row["child_type"] else None)
        assert " ".join(mine["mutations"]) == row["mutations"]


def test_births_and_captures_are_kept_apart():
    world = sf.World.from_scenario(LONE_ANCESTOR, seed=4)
    world.step(STEPS)
    births = world.births()
    captures = world.captures()
    placed = captures["child"] >= 0
    assert births["child"].tolist() == captures["child"][placed].tolist()
    assert births["parent"].tolist() == captures["predator"][placed].tolist()
    assert len(births["child"]) == world.counters()["births"]
    assert len(captures["prey"]) == world.counters()["captures"]
    # Children alive are creatures of the world.
    alive = set(world.ids.tolist())
    assert alive & set(births["child"].tolist())
