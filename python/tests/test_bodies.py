"""Creature descriptions as RON text: read back, checked, spawned, removed."""

import numpy as np
import pytest

import sticky_feet as sf
from conftest import LONE_ANCESTOR, REPO


def test_spawn_and_remove():
    world = sf.World.from_scenario(LONE_ANCESTOR, seed=1)
    ancestor = int(world.ids[0])
    body = world.body(ancestor)
    assert sf.check_creature(body) == body, "a body read back is a valid creature file"
    n = world.n_creatures
    new = world.spawn(body, 10.0, 10.0, angle_degrees=90.0, type=int(world.types[0]))
    assert new == max(world.ids.tolist()) and world.n_creatures == n + 1
    mine = world.points_of(new)["positions"]
    centre = (mine.min(axis=0) + mine.max(axis=0)) / 2
    assert np.allclose(centre, [10.0, 10.0])
    world.step(100)
    world.remove(new)
    assert world.n_creatures == n and new not in world.ids.tolist()
    with pytest.raises(sf.StickyFeetError, match="type 999 is not kept"):
        world.spawn(body, 10.0, 10.0, type=999)


def test_a_new_type_and_the_type_body():
    world = sf.World.from_scenario(LONE_ANCESTOR, seed=1)
    text = (REPO / "assets" / "creatures" / "ancestor.ron").read_text()
    new = world.spawn(text, 20.0, 30.0)
    row = world.ids.tolist().index(new)
    t = int(world.types[row])
    assert t not in world.types[:row].tolist(), "a new founding type"
    assert sf.check_creature(world.type_body(t)) == world.type_body(t)


def test_a_body_that_needs_a_stage_the_world_lacks_is_refused(tmp_path):
    food = (REPO / "assets" / "creatures" / "food.ron").read_text()
    ancestor = (REPO / "assets" / "creatures" / "ancestor.ron").read_text()
    scenario = tmp_path / "still.ron"
    (tmp_path / "food.ron").write_text(food)
    scenario.write_text('(steps: 10, population: [(creature: "food.ron", count: 3)])\n')
    world = sf.World.from_scenario(scenario)
    with pytest.raises(sf.StickyFeetError, match="needs the oscillation"):
        world.spawn(ancestor, 10.0, 10.0)
