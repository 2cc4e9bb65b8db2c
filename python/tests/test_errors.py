"""Errors are StickyFeetError exceptions carrying the command line's one-line message."""

import pytest

import sticky_feet as sf
from conftest import LONE_ANCESTOR, SCENARIOS, run_cli

BAD = """(
    name: "bad",
    steps: 100,
    populaton: [],
)
"""


def test_a_bad_scenario_raises_the_command_lines_message(tmp_path):
    path = tmp_path / "bad.ron"
    path.write_text(BAD)
    with pytest.raises(sf.StickyFeetError) as caught:
        sf.World.from_scenario(path)
    message = str(caught.value)
    assert message.startswith(str(path) + ":4:"), message
    assert "populaton" in message and "\n" not in message
    assert caught.value.file == str(path) and caught.value.line == 4
    done = run_cli("run", path, "--quiet", "--out", tmp_path / "out", cwd=tmp_path)
    assert done.returncode != 0
    assert message in done.stderr
    with pytest.raises(sf.StickyFeetError) as again:
        sf.run(path, out=tmp_path / "out")
    assert str(again.value) == message


def test_a_missing_creature_file_names_the_scenario_line(tmp_path):
    path = tmp_path / "missing.ron"
    path.write_text('(steps: 10, population: [(creature: "nowhere.ron")])\n')
    with pytest.raises(sf.StickyFeetError, match=r"missing\.ron:1:.*no creature file at"):
        sf.World.from_scenario(path)


def test_other_errors(tmp_path):
    with pytest.raises(sf.StickyFeetError, match="cannot read the checkpoint"):
        sf.World.from_checkpoint(tmp_path / "none.json")
    world = sf.World.from_scenario(LONE_ANCESTOR)
    with pytest.raises(sf.StickyFeetError, match="no creature 12345 is alive"):
        world.remove(12345)
    with pytest.raises(sf.StickyFeetError, match=r"<creature text>:1:"):
        world.spawn("(points: [", 10.0, 10.0)
    with pytest.raises(sf.StickyFeetError, match="not a contest"):
        sf.contest(LONE_ANCESTOR, out=tmp_path / "c")
    assert (SCENARIOS / "contest.ron").is_file()
