"""The creatures as NumPy arrays: shapes, dtypes, and values equal to a checkpoint's."""

import json

import numpy as np

import sticky_feet as sf
from conftest import LONE_ANCESTOR


def world_at(steps, seed=3):
    world = sf.World.from_scenario(LONE_ANCESTOR, seed=seed)
    world.step(steps)
    return world


def test_shapes_and_types():
    world = world_at(5_000)
    n, p = world.n_creatures, world.n_points
    assert world.ids.shape == (n,) and world.ids.dtype == np.uint64
    assert world.types.shape == (n,)
    assert world.positions.shape == (p, 2) and world.positions.dtype == np.float64
    assert world.velocities.shape == (p, 2)
    assert world.frictions.shape == (p,) and world.masses.shape == (p,)
    assert world.point_creature.shape == (p,)
    assert world.hearts.shape == (n, 2) and world.mouths.shape == (n, 2)
    assert world.point_counts.sum() == p
    assert np.all(np.diff(world.ids.astype(np.int64)) > 0), "in id order"
    width, height = world.size
    pos = world.positions
    assert np.all((pos[:, 0] >= 0) & (pos[:, 0] < width) & (pos[:, 1] >= 0) & (pos[:, 1] < height))
    assert np.all((world.frictions >= 0) & (world.frictions <= 1))


def test_arrays_equal_the_checkpoint(tmp_path):
    world = world_at(7_000)
    world.save_checkpoint(tmp_path / "cp.json")
    saved = json.loads((tmp_path / "cp.json").read_text())
    creatures = sorted(saved["creatures"], key=lambda c: c["id"])
    a = world.arrays()
    assert a["ids"].tolist() == [c["id"] for c in creatures]
    assert a["types"].tolist() == [c["species"] for c in creatures]
    points = [p for c in creatures for p in c["points"]]
    assert a["positions"].tolist() == [p["point"]["position"] for p in points]
    assert a["velocities"].tolist() == [p["point"]["velocity"] for p in points]
    assert a["frictions"].tolist() == [p["point"]["friction"] for p in points]
    assert a["masses"].tolist() == [p["point"]["mass"] for p in points]
    assert a["point_index"].tolist() == [p["point"]["index"] for p in points]
    owners = [row for row, c in enumerate(creatures) for _ in c["points"]]
    assert a["point_creature"].tolist() == owners
    for row, c in enumerate(creatures):
        heart = [p["point"]["position"] for p in c["points"] if p["heart"]]
        mouth = [p["point"]["position"] for p in c["points"] if p["mouth"]]
        assert a["hearts"][row].tolist() == heart[0]
        if mouth:
            assert a["mouths"][row].tolist() == mouth[0]
        else:
            assert np.all(np.isnan(a["mouths"][row]))
    # The properties read the same state as arrays() does.
    assert np.array_equal(world.positions, a["positions"])
    assert np.array_equal(world.ids, a["ids"])


def test_arrays_are_copies():
    world = world_at(100)
    before = world.positions
    kept = before.copy()
    world.step(100)
    assert np.array_equal(before, kept), "a later step does not change an array already read"
    assert not np.array_equal(world.positions, kept), "the world moved"


def test_points_of_one_creature_and_the_census():
    world = world_at(3_000)
    a = world.arrays()
    first = int(a["ids"][0])
    mine = world.points_of(first)
    k = int(a["point_counts"][0])
    assert np.array_equal(mine["positions"], a["positions"][:k])
    census = world.census()
    assert census["id"].tolist() == a["ids"].tolist()
    assert census["points"].tolist() == a["point_counts"].tolist()
    assert census["centre"].shape == (world.n_creatures, 2)
    assert len(census["type_name"]) == world.n_creatures
    types = world.types_table()
    alive = dict(zip(types["type"].tolist(), types["alive"].tolist()))
    counts = np.bincount(a["types"])
    for t, n in enumerate(counts):
        if n:
            assert alive[t] == n
