"""The same scenario, seed and steps give the same bits in Python as on the command line."""

import json

import sticky_feet as sf
from conftest import LONE_ANCESTOR, run_cli

STEPS = 20_000


def test_world_matches_the_golden_hash():
    # tests/golden.rs: `stickyfeet run lone_ancestor.ron --seed 3 --steps 200000`.
    world = sf.World.from_scenario(LONE_ANCESTOR, seed=3)
    world.step(200_000)
    assert world.step_count == 200_000
    assert world.state_hash() == "f41fd79365ea6972"
    assert world.counters()["captures"] > 1000


def test_world_matches_the_command_line(tmp_path):
    out = tmp_path / "cli"
    done = run_cli("run", LONE_ANCESTOR, "--seed", 5, "--steps", STEPS, "--quiet", "--no-pictures",
                   "--out", out, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    summary = json.loads((out / "summary.json").read_text())
    world = sf.World.from_scenario(LONE_ANCESTOR, seed=5)
    world.step(STEPS)
    assert world.state_hash() == summary["state_hash"]
    assert world.counters()["captures"] == summary["captures"]
    assert world.n_creatures == summary["population"]


def test_run_writes_the_command_lines_summary(tmp_path):
    summary = sf.run(LONE_ANCESTOR, out=tmp_path / "py", steps=STEPS, seed=5)
    on_disk = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert summary["state_hash"] == on_disk["state_hash"]
    world = sf.World.from_scenario(LONE_ANCESTOR, seed=5)
    world.step(STEPS)
    assert world.state_hash() == summary["state_hash"]
    for name in ["census.csv", "events.csv", "types.csv"]:
        assert (tmp_path / "py" / name).is_file(), name


def test_stepping_in_pieces_and_through_a_checkpoint_gives_the_same_bits(tmp_path):
    straight = sf.World.from_scenario(LONE_ANCESTOR, seed=2)
    straight.step(STEPS)
    pieces = sf.World.from_scenario(LONE_ANCESTOR, seed=2)
    seen = []
    pieces.step(STEPS // 2, callback=lambda done, n: seen.append((done, n)), every=3_000)
    assert seen[-1] == (STEPS // 2, STEPS // 2) and len(seen) == 4
    pieces.save_checkpoint(tmp_path / "half.json")
    resumed = sf.World.from_checkpoint(tmp_path / "half.json")
    assert resumed.state_hash() == pieces.state_hash()
    for _ in range(10):
        resumed.step(STEPS // 20)
    assert resumed.step_count == STEPS
    assert resumed.state_hash() == straight.state_hash()


def test_another_seed_gives_another_world():
    a = sf.World.from_scenario(LONE_ANCESTOR, seed=1)
    b = sf.World.from_scenario(LONE_ANCESTOR, seed=2)
    assert a.state_hash() != b.state_hash()
    assert a.seed == 1 and b.seed == 2
