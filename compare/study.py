"""Studies: work items computed anywhere, one line of a log each, outputs made from them all.

A study is a class that declares what it computes; :func:`run` owns the loop, the log, the
workers, the progress and the outputs, as ``solve_ivp`` owns the steps of an ``OdeSolver``.
Implementing one:

1. ``name``: the verb, and the log's name (``<name>.jsonl``); ``table``: the case's TOML
   table it reads (``case.extra[table]``).
2. ``settings(case, overrides)``: the table's values, the caller's non-None ``overrides`` on
   top, checked (a :class:`cases.CaseError` naming the field and the value) and made of plain
   JSON values. A log line made under other settings is not this study's: it is recomputed
   (``rows_depend_on(settings)`` may name the part of them a row depends on: lines made under
   the same part are kept, and only the items asked for now are the rows).
3. ``items(case, settings)``: the work items (JSON values), each computed once and kept as one
   log line; ``key(item)`` names it.
4. ``compute``: a module-level function ``compute(case, settings, item) -> dict`` (it runs in
   the workers, so it must be picklable), returning the item's row. ``answered(case, settings,
   runs)``: the rows that runs the caller has already made hold (``beamjump report``'s own
   runs: a study repeating them takes them instead); none by default.
5. ``more(case, settings, rows)``: the items a finished pass asks for, such as a finer speed
   step around a resonance; :func:`run` computes them and asks again until none is new.
   None by default.
6. ``findings(case, settings, rows) -> dict``: what the study concludes, its verdicts
   included, as JSON (no inf or NaN).
7. ``write(folder, case, settings, rows, found)``: its CSV and figures.
8. ``section(case, settings, found) -> list[str]``: its markdown, for its own report and for
   ``beamjump report``; ``captions(found)``: (file name, caption) of each figure ``write`` draws.
9. ``verdicts(found) -> list[str]``: the pass/fail verdicts of the validation it carries, which
   ``beamjump report`` adds to the case's (none by default: a bridge that fails the standard's
   check is a finding, not a failed validation); ``unresolved(found)``: {method: [warnings]} of
   the settings that ran but could not resolve the problem, which the report records and which
   fail its verdict as a run's do (none by default).
"""
from __future__ import annotations

import functools
import json
from pathlib import Path

from cases import Case, CaseError

from .io import check_folder, json_text, staged, write_atomic
from .progress import Progress
from .sweep import execute, persist


class Study:
    """The declarations of a study (the checklist above); :func:`run` executes it."""

    name: str = ""
    table: str = ""

    def __init_subclass__(cls, **kwargs):
        """A study's declarations are documented once, here: an override without a docstring
        takes the protocol's (what it must do is the checklist's, how is its own code)."""
        super().__init_subclass__(**kwargs)
        for name, value in vars(cls).items():
            protocol = getattr(Study, name, None)
            target = value.__func__ if isinstance(value, (staticmethod, classmethod)) else value
            if callable(target) and not getattr(target, "__doc__", None) and getattr(protocol, "__doc__", None):
                target.__doc__ = protocol.__doc__

    def applies(self, case: Case) -> bool:
        """Whether the case asks for this study (it has the study's table).

        Parameters
        ----------
        case : cases.Case
            The problem.

        Returns
        -------
        bool
            True if ``beamjump report`` runs it on the case.
        """
        return self.table in case.extra

    def settings(self, case: Case, overrides: dict | None = None) -> dict:
        """Checklist item 2: the study's table with ``overrides`` on top, checked.

        Parameters
        ----------
        case : cases.Case
            The problem; ``case.extra[table]`` its table.
        overrides : dict, optional
            The caller's values (the CLI's flags); None values are left out.

        Returns
        -------
        dict
            Plain JSON values.

        Raises
        ------
        cases.CaseError
            A bad value, the field and the value named.
        """
        raise NotImplementedError

    def rows_depend_on(self, settings: dict) -> dict:
        """The settings a row depends on (all, by default): a log line made under others is
        recomputed; those left out (a design's target, its list of lengths) keep the rows.

        Parameters
        ----------
        settings : dict
            :meth:`settings`'s.

        Returns
        -------
        dict
            A part of them.
        """
        return settings

    def items(self, case: Case, settings: dict) -> list:
        """Checklist item 3: the work items.

        Parameters
        ----------
        case : cases.Case
            The problem.
        settings : dict
            :meth:`settings`'s.

        Returns
        -------
        list
            JSON values, one log line each.
        """
        raise NotImplementedError

    @staticmethod
    def key(item) -> str:
        """The item's name in the log.

        Parameters
        ----------
        item : object
            One of :meth:`items`'.

        Returns
        -------
        str
            Unique among the items.
        """
        return json.dumps(item)

    @staticmethod
    def compute(case: Case, settings: dict, item) -> dict:
        """Checklist item 4: one item's row (a module-level function, run in the workers).

        Parameters
        ----------
        case : cases.Case
            The problem.
        settings : dict
            :meth:`settings`'s.
        item : object
            One of :meth:`items`'.

        Returns
        -------
        dict
            The row, JSON.
        """
        raise NotImplementedError

    def answered(self, case: Case, settings: dict, runs: dict) -> dict:
        """Checklist item 4: the rows the caller's runs already hold, by item key (none by
        default). Each must be the row :meth:`compute` would return for its item: the same
        registry run, made once.

        Parameters
        ----------
        case : cases.Case
            The problem.
        settings : dict
            :meth:`settings`'s.
        runs : dict
            {v: {method: cases.RunResult}}: runs of the case itself, at its runs' positions
            (:func:`compare.methods.runs_for`), with the registry's options.

        Returns
        -------
        dict
            {key: row} of some of :meth:`items`'.
        """
        return {}

    def more(self, case: Case, settings: dict, rows: list[dict]) -> list:
        """Checklist item 5: the items a finished pass asks for (none by default).

        Parameters
        ----------
        case : cases.Case
            The problem.
        settings : dict
            :meth:`settings`'s.
        rows : list of dict
            Every row so far.

        Returns
        -------
        list
            Items; those already computed are not computed again.
        """
        return []

    def expected(self, case: Case, settings: dict) -> int:
        """How many items a fresh run computes, ``more``'s included (for a progress bar).

        Parameters
        ----------
        case : cases.Case
            The problem.
        settings : dict
            :meth:`settings`'s.

        Returns
        -------
        int
            Items.
        """
        return len(self.items(case, settings))

    def findings(self, case: Case, settings: dict, rows: list[dict]) -> dict:
        """Checklist item 6: what the study concludes.

        Parameters
        ----------
        case : cases.Case
            The problem.
        settings : dict
            :meth:`settings`'s.
        rows : list of dict
            Every item's row.

        Returns
        -------
        dict
            JSON, no inf or NaN.
        """
        raise NotImplementedError

    def write(self, folder: Path, case: Case, settings: dict, rows: list[dict], found: dict) -> None:
        """Checklist item 7: the CSV and figures, into ``folder`` (staged by :func:`run`).

        Parameters
        ----------
        folder : pathlib.Path
            Where.
        case : cases.Case
            The problem.
        settings : dict
            :meth:`settings`'s.
        rows : list of dict
            Every item's row.
        found : dict
            :meth:`findings`'.
        """
        raise NotImplementedError

    def section(self, case: Case, settings: dict, found: dict) -> list[str]:
        """Checklist item 8: the study's markdown.

        Parameters
        ----------
        case : cases.Case
            The problem.
        settings : dict
            :meth:`settings`'s.
        found : dict
            :meth:`findings`'.

        Returns
        -------
        list of str
            Lines.
        """
        raise NotImplementedError

    def captions(self, found: dict) -> list[tuple[str, str]]:
        """Checklist item 8: each figure :meth:`write` draws and its caption.

        Parameters
        ----------
        found : dict
            :meth:`findings`'.

        Returns
        -------
        list of (str, str)
            (file name, caption).
        """
        return []

    def verdicts(self, found: dict) -> list[str]:
        """Checklist item 9: the pass/fail verdicts of the validation the study carries.

        Parameters
        ----------
        found : dict
            :meth:`findings`'.

        Returns
        -------
        list of str
            "pass" or "fail" each (none by default).
        """
        return []

    def unresolved(self, found: dict) -> dict:
        """Checklist item 9: the settings that ran but could not resolve the problem.

        Parameters
        ----------
        found : dict
            :meth:`findings`'.

        Returns
        -------
        dict
            {method: [warnings]} (none by default).
        """
        return {}


def read_log(path: Path, settings: dict, case: str) -> dict:
    """The rows of a study's log made under ``settings`` from the case whose fingerprint is
    ``case`` (:meth:`cases.Case.fingerprint`), by item key: a row of other settings or of an
    edited case is recomputed. A line cut by an interruption (not JSON) is recomputed too; a
    JSON line that is not a row of a study (an object with ``key``, ``settings``, ``case`` and
    ``row``) is refused by its number: the log is then not a study's, or was edited, and
    resuming from it would mix them."""
    done: dict = {}
    for n, entry in persist.entries(path, "study's log"):
        if not isinstance(entry, dict) or not isinstance(entry.get("key"), str) \
                or not isinstance(entry.get("row"), dict) or "settings" not in entry \
                or not isinstance(entry.get("case"), str):
            raise CaseError(f"{path}: line {n} is not a study's row (a JSON object with key, settings, case "
                            "and row); remove the line or the file to recompute")
        if entry["settings"] == settings and entry["case"] == case:
            done[entry["key"]] = entry["row"]
    return done


def plain_settings(settings: dict) -> dict:
    """``settings`` as they read back from JSON (tuples become lists), for comparing with a log;
    a value JSON cannot hold is refused."""
    try:
        return json.loads(json_text(settings))
    except ValueError as exc:
        raise CaseError(f"settings: {exc}") from None


def run(study: Study, case: Case, folder, overrides: dict | None = None, workers: int = 1, scheduler=None,
        stream=None, progress=None, resume: bool = True, runs: dict | None = None) -> tuple[dict, list[dict], dict]:
    """Every work item of ``study`` on ``case``, resuming from ``folder/<name>.jsonl``, and its
    outputs in ``folder`` (all together or none: :func:`compare.io.staged`).

    Parameters
    ----------
    study : Study
        The declarations (the checklist above).
    case : cases.Case
        The problem; a log line made from another content of it is recomputed
        (:meth:`cases.Case.fingerprint`).
    folder : path
        Where the log and the outputs go; made if missing.
    overrides : dict, optional
        Settings on top of the case's table (None values left out).
    workers : int
        Local processes for the items (1: in this one).
    scheduler : str or dask.distributed.Client, optional
        A Dask scheduler to run the items on instead.
    stream : file, optional
        Where the default progress bar is drawn.
    progress : callable, optional
        ``progress(label)`` after each finished item, in place of the bar.
    resume : bool
        Whether the log's rows are kept (False: every item is computed again and the log
        started afresh, as ``beamjump report`` does, whose numbers are this code's).
    runs : dict, optional
        {v: {method: cases.RunResult}} the caller has made of the case (``beamjump report``'s):
        the items they answer (:meth:`Study.answered`) are taken from them, not computed again.

    Returns
    -------
    settings : dict
        The checked settings, as JSON reads them back.
    rows : list of dict
        Every item's row, the log's included.
    findings : dict
        ``study.findings``, as written to ``findings.json``.

    Raises
    ------
    cases.CaseError
        A bad setting, an output folder that cannot be one, or a log that is not the study's.
    """
    settings = plain_settings(study.settings(case, overrides))
    folder = check_folder(folder, "out")
    log = folder / f"{study.name}.jsonl"
    fingerprint = case.fingerprint()
    depends = study.rows_depend_on(settings)
    done = read_log(log, depends, fingerprint) if resume else {}
    if not resume and log.is_file():
        log.unlink()  # its rows may be another version's
    work = functools.partial(_compute, study.compute, settings)
    # the items not in the log; a log holding them all may still lack what ``more`` asks for
    todo = [item for item in study.items(case, settings) if study.key(item) not in done] \
        or _more(study, case, settings, done)
    bar = None if progress is not None else Progress(len(todo), stream)
    step = progress or bar.step
    folder.mkdir(parents=True, exist_ok=True)
    given = study.answered(case, settings, runs) if runs else {}
    if given:
        _log_given(log, study, case, depends, fingerprint, todo, given, done, step)
        todo = [item for item in todo if study.key(item) not in done]
    while todo:
        finished = execute.rows(work, case, todo, workers, scheduler)
        try:
            with open(log, "a") as fh:
                for item, row in finished:
                    _keep(fh, study.key(item), row, depends, fingerprint, done)
                    step(f"{case.name} {study.name} {study.key(item)}")
        finally:
            finished.close()  # stops the workers now, whatever ended the loop
        todo = _more(study, case, settings, done)
        if bar is not None:
            bar.total += len(todo)
    rows = list(done.values())
    if depends != settings:  # a log kept across other settings may hold other items' rows
        wanted = {study.key(item) for item in study.items(case, settings)} | \
            {study.key(item) for item in study.more(case, settings, rows)}
        rows = [row for key, row in done.items() if key in wanted]
    found = study.findings(case, settings, rows)
    text = json_text(found)  # made before anything is written: a value JSON cannot hold stops here
    with staged(folder) as stage:
        study.write(stage, case, settings, rows, found)
        write_atomic(stage / "findings.json", text)
        write_atomic(stage / f"{study.name}_report.md", "\n".join(study.section(case, settings, found)) + "\n")
    return settings, rows, found


def _log_given(log: Path, study: Study, case: Case, depends: dict, fingerprint: str, todo: list, given: dict,
               done: dict, step) -> None:
    """The items of ``todo`` that ``given`` answers, logged as computed ones are (each a step of
    the progress)."""
    with open(log, "a") as fh:
        for item in todo:
            key = study.key(item)
            if key in given:
                _keep(fh, key, given[key], depends, fingerprint, done)
                step(f"{case.name} {study.name} {key} (the caller's run)")


def _keep(fh, key: str, row: dict, depends: dict, fingerprint: str, done: dict) -> None:
    """One row: a line of the log (:func:`read_log` reads it back) and an entry of ``done``."""
    persist.append(fh, {"key": key, "settings": depends, "case": fingerprint, "row": row})
    done[key] = row


def _more(study: Study, case: Case, settings: dict, done: dict) -> list:
    """The items ``study.more`` asks for that are not done yet."""
    return [item for item in study.more(case, settings, list(done.values())) if study.key(item) not in done]


def _compute(compute, settings, case, item):
    """One item on a worker: (the item, its row)."""
    return item, compute(case, settings, item)
