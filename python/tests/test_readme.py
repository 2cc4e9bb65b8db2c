"""The README's Python lines run as pasted, from the repository's folder, and print what their
comment says."""

import contextlib
import io
import os
import re

from conftest import REPO


def readme_python():
    text = (REPO / "README.md").read_text()
    section = text.split("\n## From Python", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1, "the section shows one Python block"
    return blocks[0]


def test_the_readmes_python_runs_as_pasted():
    code = readme_python()
    assert len(code.strip().splitlines()) == 5, "five lines"
    promised = re.search(r"# ([0-9a-f]{16}),", code).group(1)
    out = io.StringIO()
    here = os.getcwd()
    os.chdir(REPO)
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(code, "README.md", "exec"), {})
    finally:
        os.chdir(here)
    printed = out.getvalue().splitlines()
    assert printed[0] == promised
    assert printed[1].startswith("(")
