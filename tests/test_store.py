"""Run folders: every file checked when read, and reuse keyed per stage and per model version."""

import dataclasses
import json
import shutil

import pytest
from test_explore import small

import hlevo
from hlevo.cli import main
from hlevo.runs import store
from hlevo.runs.explorer import run_explorer
from hlevo.search.explorer import State


@pytest.fixture(scope="module")
def finished(gz, tmp_path_factory):
    """A small finished explorer run, copied afresh by each test that damages it."""
    return run_explorer(small(gz), tmp_path_factory.mktemp("runs") / "run").path


@pytest.fixture
def folder(finished, tmp_path):
    return shutil.copytree(finished, tmp_path / "run")


def _one_line_error(capsys, argv, *expected):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for text in expected:
        assert text in err, err


def test_a_truncated_front_is_named_not_misread(folder, capsys):
    text = (folder / "front.csv").read_text()
    (folder / "front.csv").write_text(text[: len(text) * 2 // 3])
    with pytest.raises(hlevo.ConfigError, match="front.csv: .*damaged or was edited"):
        hlevo.load_run(folder)
    _one_line_error(capsys, ["report", str(folder)], "front.csv", "rerun")


def test_a_hand_edited_front_is_refused(folder):
    lines = (folder / "front.csv").read_text().splitlines()
    lines[1] = lines[1].replace("1", "2", 1)
    (folder / "front.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(hlevo.ConfigError, match=r"front.csv: differs from the file its run wrote"):
        hlevo.load_run(folder)


def test_a_front_without_checksums_is_still_checked_for_completeness(folder):
    """A run.json without file checksums (edited) leaves the structural checks."""
    info = json.loads((folder / "run.json").read_text())
    del info["files"]
    (folder / "run.json").write_text(json.dumps(info))
    text = (folder / "front.csv").read_text().rstrip("\n")
    (folder / "front.csv").write_text(text[: text.rindex(",", 0, len(text) - 200)] + "\n")
    with pytest.raises(hlevo.ConfigError, match="front.csv: row .* has no value in column"):
        hlevo.load_run(folder)


def test_a_folder_from_before_a_metric_existed_is_refused(folder):
    """front.csv written before ``peak_thrust_N`` and ``min_cell_voltage_V`` were metrics
    (its checksum matching): a one-line error naming the file and the first missing
    column, which says to rerun it."""
    whole = hlevo.load_run(folder).front
    whole.drop(columns=["peak_thrust_N", "min_cell_voltage_V"]).to_csv(folder / "front.csv",
                                                                       index=False)
    info = json.loads((folder / "run.json").read_text())
    info["files"]["front.csv"] = store.sha256_of(folder / "front.csv")
    (folder / "run.json").write_text(json.dumps(info))
    first = next(m for m in hlevo.model.forward.METRICS
                 if m in ("peak_thrust_N", "min_cell_voltage_V"))
    with pytest.raises(hlevo.ConfigError, match=f"front.csv: {first}: no such column: the "
                       "folder was written by an older hlevo") as error:
        hlevo.load_run(folder)
    assert "\n" not in str(error.value) and "rerun it" in str(error.value)


@pytest.mark.parametrize("damage, expected", [
    ("{", "run.json: not valid JSON"),
    ('{"status": "complete"}', "run.json: missing kind, objectives"),
])
def test_a_damaged_run_json_is_named(folder, damage, expected):
    (folder / "run.json").write_text(damage)
    with pytest.raises(hlevo.ConfigError, match=expected):
        hlevo.load_run(folder)


def test_damaged_evaluations_and_checkpoint_are_named(folder, gz):
    (folder / "evaluations.parquet").write_bytes(b"PAR1 not really")
    run = hlevo.load_run(folder)
    with pytest.raises(hlevo.ConfigError, match="evaluations.parquet: differs"):
        _ = run.evaluations
    (folder / store.CHECKPOINT).write_bytes(b"\x80\x05 truncated")
    with pytest.raises(hlevo.ConfigError, match="checkpoint.json: cannot be read"):
        store.load_checkpoint(folder, small(gz), State.from_data)


def test_reuse_is_keyed_per_stage_and_ignores_the_output_folder(finished, gz):
    exp = small(gz)
    assert store.reuse(finished, exp, "explorer") == (
        True, f"reusing the finished run in {finished}")
    elsewhere = dataclasses.replace(exp, output="somewhere/else/{name}",
                                    search=dataclasses.replace(exp.search, checkpoint_every=3))
    assert store.reuse(finished, elsewhere, "explorer")[0]
    longer = small(gz, generations=9)
    done, why = store.reuse(finished, longer, "explorer")
    assert not done and "solved other inputs" in why
    # the explorer's budget is not the baseline's input; its weights are
    assert store.stage_key(longer, "baseline") == store.stage_key(exp, "baseline")
    fewer = dataclasses.replace(exp, baseline=dataclasses.replace(exp.baseline, weights=(1.0,)))
    assert store.stage_key(fewer, "baseline") != store.stage_key(exp, "baseline")
    assert store.stage_key(fewer, "explorer") == store.stage_key(exp, "explorer")


def test_every_problem_section_keys_every_stage(gz):
    """Each section of an experiment but its search and method settings and its output
    folder keys every stage's reuse: a timetable or a life changed is recomputed (they
    keyed none before, and a run with another timetable was reused)."""
    config = store.resolved_config(gz)
    problem = set(config) - {"name", "search", "baseline", "output"}
    for stage in store.STAGES.values():
        assert problem <= {key.split(".")[0] for key in stage.inputs}, stage.kind
    timetable = hlevo.load_experiment(gz.source.parent / "geneva_zurich_timetable.yaml")
    fewer = hlevo.problem.config.changed(timetable, {"timetable.trips_per_day": 11})
    assert store.stage_key(fewer, "explorer") != store.stage_key(timetable, "explorer")


def test_a_run_of_another_model_version_is_recomputed_and_says_so(finished, gz, monkeypatch):
    monkeypatch.setattr(store, "code_version", lambda stage: "0123456789ab")
    done, why = store.reuse(finished, small(gz), "explorer")
    assert not done
    assert "computed by another model version" in why and "now 0123456789ab" in why


def test_the_code_version_ignores_docstrings_and_comments_only(monkeypatch):
    def digest(source):
        with monkeypatch.context() as m:
            m.setattr(store, "_source", lambda module: source)
            return store._parsed.__wrapped__("any")[1]

    base = 'def f(x):\n    """Square."""\n    return x * x\n'
    assert digest(base) == digest('def f(x):  # note\n    """Other words."""\n\n    return x * x\n')
    assert digest(base) != digest('def f(x):\n    """Square."""\n    return x * x + 0.0\n')
    # a module's, a method's and a function's in a branch, a handler and a match case
    nested = ('"""{}"""\nclass A:\n    """{}"""\n    def m(self):\n        """{}"""\n'
              '        if self:\n            def g():\n                """{}"""\n'
              '        try:\n            pass\n        except OSError:\n'
              '            def h():\n                """{}"""\n'
              '        match self:\n            case 1:\n                def k():\n'
              '                    """{}"""\n')
    assert digest(nested.format(*"abcdef")) == digest(nested.format(*"uvwxyz"))
    # a string that is not a docstring counts
    assert digest('def f():\n    x = 1\n    "a"\n') != digest('def f():\n    x = 1\n    "b"\n')
    assert len(store.code_version("explorer")) == 12
    assert store.code_version("explorer") != store.code_version("baseline")


def test_the_code_version_covers_every_module_a_stage_imports(monkeypatch):
    """The modules of a reuse key are read from the import graph: one imported anywhere,
    even inside a function and through another module, counts; none is left out."""
    explorer = set(store.stage_modules("explorer"))
    assert {"runs.explorer", "search.explorer", "search.edge", "model.spaces", "model.forward",
            "model.kernel", "physics", "problem.config"} <= explorer
    assert "references.gradient" not in explorer and "cli" not in explorer
    assert not any(m.startswith(("review.", "studies.")) for m in explorer)
    assert "references.gradient" in store.stage_modules("baseline")
    sources = {"runs.explorer": "from ..search.edge import x\n",
               "search.edge": "def f():\n    from . import extra\n",
               "search.extra": "import numpy\n"}
    monkeypatch.setattr(store, "_source", sources.__getitem__)
    store._parsed.cache_clear()
    store.stage_modules.cache_clear()
    try:
        assert store.stage_modules("explorer") == ("runs.explorer", "search.edge", "search.extra")
    finally:
        store._parsed.cache_clear()
        store.stage_modules.cache_clear()


def test_a_folder_has_one_writer_and_a_killed_one_does_not_block(tmp_path):
    """A second writer is refused in one line naming the holder; the OS frees the lock of a
    process that dies, even by SIGKILL."""
    import os
    import signal
    import subprocess
    import sys

    folder = tmp_path / "run"
    with store.folder_lock(folder):
        with pytest.raises(hlevo.ConfigError) as info:
            with store.folder_lock(folder):
                pass
    message = str(info.value)
    assert f"is being written by process {os.getpid()} on " in message and "\n" not in message
    with subprocess.Popen(
            [sys.executable, "-c", "import sys, time; from hlevo.runs import store; "
             f"cm = store.folder_lock({str(folder)!r}); cm.__enter__(); "
             "print('held', flush=True); time.sleep(60)"],
            stdout=subprocess.PIPE, text=True) as holder:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(hlevo.ConfigError, match=f"process {holder.pid} on "):
            with store.folder_lock(folder):
                pass
        holder.send_signal(signal.SIGKILL)
    with store.folder_lock(folder):  # the killed writer's lock is gone
        pass


def test_a_forked_child_never_holds_the_folder(tmp_path):
    """A process forked while a run holds its folder (the edge stage's, a figure's) does
    not hold it: once the run ends, the folder is free though the child lives on (a killed
    run's children end a moment after it)."""
    import multiprocessing
    import time

    fork = multiprocessing.get_context("fork")
    running = fork.Event()

    def live():
        running.set()
        time.sleep(60)

    with store.folder_lock(tmp_path / "run"):
        child = fork.Process(target=live, daemon=True)
        child.start()
        assert running.wait(30)
    try:
        with store.folder_lock(tmp_path / "run"):
            pass
    finally:
        child.terminate()
        child.join()


def test_hlevo_run_refuses_a_folder_being_written(gz, tmp_path, capsys):
    from hlevo.cli import main

    with store.folder_lock(tmp_path / "run"):
        code = main(["run", str(gz.source), "--out", str(tmp_path / "run"), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "is being written by process" in err[0]
