"""Greg Turk's "Sticky Feet" (2010) artificial-life simulator, for Python.

A `World` is the library's headless world: open one from a scenario file or a checkpoint, step
it, read its creatures as NumPy arrays (copies), take its captures and births, save it. The
same scenario, seed and steps give the same bits as ``stickyfeet run`` (``world.state_hash()``
equals ``summary.json``'s ``state_hash``).

``run``, ``resume``, ``contest``, ``batch`` and ``replicate`` write the same folders as the
command line's commands (without pictures, as with ``--no-pictures``) and return what they
report as Python dicts.

Every error the library reports is raised as `StickyFeetError`, whose message is the command
line's one line (file, line, what is wrong, what to do).
"""

import json as _json

from . import _native
from ._native import StickyFeetError, World, check_creature

__all__ = [
    "World",
    "StickyFeetError",
    "check_creature",
    "run",
    "resume",
    "contest",
    "batch",
    "replicate",
]


def run(scenario, out=None, steps=None, seed=None, overwrite=False, census_every=None,
        record_every=None, checkpoint_every=None, threads=0):
    """Run scenario file `scenario` to its end into folder `out`, as ``stickyfeet run``.

    `out` defaults to the scenario's ``output.dir`` or ``runs/<name>``; `steps`, `seed`,
    `census_every`, `record_every` and `checkpoint_every` replace the scenario's, as the
    command line's flags do; `overwrite` replaces a run already in `out` (``--force``).
    Pictures are not drawn (``--no-pictures``). Returns ``summary.json`` as a dict.
    """
    return _json.loads(_native.run(
        str(scenario), None if out is None else str(out), steps, seed, overwrite,
        census_every, record_every, checkpoint_every, threads))


def resume(checkpoint, out=None, steps=None, overwrite=False, threads=0):
    """Resume the run of a checkpoint file to `steps` in all, as ``stickyfeet run --resume``.

    By default into the run folder that holds the checkpoint, whose tables it continues.
    Returns ``summary.json`` as a dict.
    """
    return _json.loads(_native.resume(
        str(checkpoint), None if out is None else str(out), steps, overwrite, threads))


def contest(scenario, out=None, steps=None, seed=None, overwrite=False, threads=0):
    """Run a contest or tournament scenario, as ``stickyfeet contest``.

    Returns ``summary.json`` as a dict; its ``"contest"`` entry says who won and how.
    """
    return _json.loads(_native.contest(
        str(scenario), None if out is None else str(out), steps, seed, overwrite, threads))


def batch(scenario, out, runs, first_seed=1, steps=None, jobs=0, callback=None):
    """Run `scenario` once per seed into ``out/seed_NNNN``, as ``stickyfeet batch``.

    Seeds are ``first_seed .. first_seed + runs - 1``, on `jobs` workers (0: one per core). A
    finished seed is skipped, so calling it again resumes. ``callback(seed)`` is called as each
    run finishes. Writes ``out/batch.csv`` and returns its row count.
    """
    return _native.batch(str(scenario), str(out), runs, first_seed, steps, jobs, callback)


def replicate(file, out=None, runs=None, steps=None, contest_steps=None, tournament_steps=None,
              jobs=0, callback=None):
    """Run the paper's replication study of a replication file, as ``stickyfeet replicate``.

    ``callback(stage, done, total)`` is called as each piece of work finishes. Returns
    ``report/report.json`` as a dict.
    """
    return _json.loads(_native.replicate(
        str(file), None if out is None else str(out), runs, steps, contest_steps,
        tournament_steps, jobs, callback))
