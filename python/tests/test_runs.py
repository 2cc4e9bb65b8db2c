"""The run functions write the command line's folders and reach its hashes."""

import json

import sticky_feet as sf
from conftest import LONE_ANCESTOR, SCENARIOS


def test_contest_matches_the_golden_hash(tmp_path):
    # tests/golden.rs: `stickyfeet contest contest.ron --seed 4`.
    summary = sf.contest(SCENARIOS / "contest.ron", out=tmp_path / "c", seed=4)
    assert summary["state_hash"] == "6896271cd750036b"
    assert summary["contest"]["captures"], "captures by type"
    assert (tmp_path / "c" / "summary.json").is_file()


def test_resume_continues_a_run_bit_for_bit(tmp_path):
    straight = sf.run(LONE_ANCESTOR, out=tmp_path / "a", steps=10_000, seed=6)
    sf.run(LONE_ANCESTOR, out=tmp_path / "b", steps=5_000, seed=6)
    checkpoint = tmp_path / "b" / "checkpoints" / "step_0000005000.json"
    resumed = sf.resume(checkpoint, steps=10_000)
    assert resumed["resumed_from"] == 5_000 and resumed["steps"] == 10_000
    assert resumed["state_hash"] == straight["state_hash"]
    on_disk = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert on_disk["state_hash"] == straight["state_hash"]
    assert (tmp_path / "b" / "events.csv").read_text() == (tmp_path / "a" / "events.csv").read_text()


def test_batch_calls_back_per_seed(tmp_path):
    seen = []
    rows = sf.batch(LONE_ANCESTOR, tmp_path / "batch", runs=2, first_seed=7, steps=2_000, jobs=1,
                    callback=seen.append)
    assert rows == 2 and sorted(seen) == [7, 8]
    world = sf.World.from_scenario(LONE_ANCESTOR, seed=8)
    world.step(2_000)
    summary = json.loads((tmp_path / "batch" / "seed_0008" / "summary.json").read_text())
    assert summary["state_hash"] == world.state_hash()
