"""Checkpoints are data: JSON and NumPy arrays read without pickles, so resuming a run
folder someone sent runs no code of theirs; an older hlevo's ``checkpoint.pkl`` is never
opened; and a run interrupted twice still resumes to the uninterrupted front, bit for bit."""

import json
import pathlib
import pickle
import signal
import zipfile

import numpy as np
import pandas as pd
import pytest
from conftest import EXPERIMENTS

import hlevo
from hlevo.cli import main
from hlevo.problem.config import changed
from hlevo.runs import store
from hlevo.runs.explorer import explorer_run, run_explorer

#: A run of a few seconds that checkpoints every other generation.
SETTINGS = {"search.population_size": 12, "search.generations": 8, "search.seed": 5,
            "search.checkpoint_every": 2, "search.edge_packs": 1, "search.edge_iterations": 1,
            "search.edge_samples": 50}
ARGV = [f"--set={key}={value}" for key, value in SETTINGS.items()]


class Payload:
    """What a crafted pickle holds: unpickling it creates ``path``."""

    def __init__(self, path):
        self.path = path

    def __reduce__(self):
        return (pathlib.Path.touch, (self.path,))


def ctrl_c_at(generation):
    def on_progress(progress):
        if getattr(progress, "generation", None) == generation:
            signal.raise_signal(signal.SIGINT)
    return on_progress


@pytest.fixture(scope="module")
def experiment(gz):
    return changed(gz, SETTINGS)


@pytest.fixture(scope="module")
def reference(experiment, tmp_path_factory):
    return run_explorer(experiment, tmp_path_factory.mktemp("reference") / "run")


def interrupted(experiment, folder, generation=3):
    run = run_explorer(experiment, folder, on_progress=ctrl_c_at(generation))
    assert run.info["status"] == "interrupted" and (folder / store.CHECKPOINT).exists()
    return run


def assert_data_only(folder):
    """The checkpoint's files: JSON that parses, naming npz files each of whose arrays
    loads without pickles (no object arrays); nothing else of the checkpoint is there."""
    checkpoint = json.loads((folder / store.CHECKPOINT).read_text())
    named = {checkpoint["arrays"]["file"], *(e["file"] for e in checkpoint["archive"])}
    assert {p.name for p in folder.glob("checkpoint.*")} == named | {store.CHECKPOINT}
    for name in named:
        with np.load(folder / name, allow_pickle=False) as data:
            assert data.files and all(data[k].dtype != object for k in data.files)
        with zipfile.ZipFile(folder / name) as zf:  # plain .npy members, nothing else
            assert all(m.endswith(".npy") for m in zf.namelist())
    assert checkpoint["format"] == store.CHECKPOINT_FORMAT
    state = checkpoint["state"]
    assert state["algorithm"]["random_state"]["bit_generator"] == "PCG64"
    assert not any(p.read_bytes().startswith(b"\x80") for p in folder.iterdir() if p.is_file())
    return checkpoint


def test_a_checkpoint_is_json_and_arrays_and_resumes_bit_for_bit(experiment, reference, tmp_path):
    """Interrupted twice (the second time after a resume), each checkpoint is data only,
    and the run ends with the uninterrupted run's front, evaluations and history."""
    folder = tmp_path / "run"
    interrupted(experiment, folder, 3)
    first = assert_data_only(folder)
    assert len(first["archive"]) == 2  # generations 1-2, then 3 (written at Ctrl-C)
    again = run_explorer(experiment, folder, resume=True, on_progress=ctrl_c_at(6))
    assert again.info["status"] == "interrupted" and again.info["generations_done"] == 6
    second = assert_data_only(folder)
    # the evaluations written before stay as they were; only what is new is written
    assert second["archive"][:2] == first["archive"] and len(second["archive"]) == 4
    done = run_explorer(experiment, folder, resume=True)
    assert done.info["status"] == "complete"
    assert not list(folder.glob("checkpoint.*"))
    pd.testing.assert_frame_equal(done.front, reference.front, check_exact=True)
    pd.testing.assert_frame_equal(done.evaluations, reference.evaluations, check_exact=True)
    assert done.info["history"] == reference.info["history"]
    assert done.info["edge"] is not None and len(done.info["edge"]) == len(reference.info["edge"])


def test_a_damaged_array_file_is_a_one_line_error(experiment, tmp_path):
    folder = tmp_path / "run"
    interrupted(experiment, folder)
    checkpoint = json.loads((folder / store.CHECKPOINT).read_text())
    part = folder / checkpoint["archive"][0]["file"]
    part.write_bytes(part.read_bytes()[:-10])
    with pytest.raises(hlevo.ConfigError, match=f"{part.name}: cannot be read") as info:
        run_explorer(experiment, folder, resume=True)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("with_checkpoint", [True, False])
def test_a_pickled_checkpoint_is_never_opened(experiment, tmp_path, monkeypatch, capsys,
                                              with_checkpoint):
    """A crafted ``checkpoint.pkl`` (whose unpickling creates a file) in an interrupted
    run's folder, beside its checkpoint or alone (an older hlevo's folder): resuming it,
    by ``hlevo run --resume`` or by explorer_run, is a one-line error that names it; it is
    never unpickled (the file is not created), never deleted, and only --force replaces
    it."""
    folder = tmp_path / "run"
    interrupted(experiment, folder)
    if not with_checkpoint:
        store.remove_checkpoint(folder)
    made = tmp_path / "payload_ran"
    crafted = pickle.dumps(Payload(made))
    pickle.loads(pickle.dumps(Payload(tmp_path / "probe")))  # the payload is real
    assert (tmp_path / "probe").exists()
    (folder / store.PICKLED_CHECKPOINT).write_bytes(crafted)
    def data(folder):  # the folder's files but the lock, which names who last held it
        return {p.name: p.read_bytes() for p in folder.iterdir()
                if p.is_file() and p.name != store.LOCK}

    files = data(folder)
    calls = []

    def never(name):
        def called(*args, **kwargs):
            calls.append(name)
            raise RuntimeError(f"{name} called")
        return called

    def no_pickles(*args, allow_pickle=False, **kwargs):
        if allow_pickle:
            calls.append("np.load(allow_pickle=True)")
        return np_load(*args, allow_pickle=False, **kwargs)

    np_load = np.load
    with monkeypatch.context() as m:
        for name in ("load", "loads", "Unpickler"):
            m.setattr(pickle, name, never(f"pickle.{name}"))
        m.setattr(np, "load", no_pickles)
        m.setattr(pd, "read_pickle", never("pandas.read_pickle"))
        code = main(["run", str(EXPERIMENTS["geneva_zurich"]), *ARGV, "--out", str(folder),
                     "--resume", "--quiet", "--no-report"])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1, err
        assert f"{folder / 'checkpoint.pkl'}: the checkpoint of an older hlevo version" in err[0]
        assert "remove it, or replace the run with --force" in err[0]
        for attempt in (lambda: explorer_run(experiment, folder),
                        lambda: explorer_run(experiment, folder, resume=True),
                        lambda: explorer_run(experiment, folder, resume=False),
                        lambda: run_explorer(experiment, folder),
                        lambda: run_explorer(experiment, folder, resume=True),
                        lambda: store.load_checkpoint(folder, experiment, None)):
            with pytest.raises(hlevo.ConfigError, match="checkpoint.pkl: the checkpoint of an "
                               "older hlevo version, a pickle, which this version does not "
                               "read") as info:
                attempt()
            assert "\n" not in str(info.value)
    assert calls == [] and not made.exists()
    assert data(folder) == files
    if with_checkpoint:  # the pickle removed by hand: the run goes on from its checkpoint
        (folder / store.PICKLED_CHECKPOINT).unlink()
        run, outcome = explorer_run(experiment, folder)
        assert outcome == "resumed" and run.info["status"] == "complete"
    else:  # --force replaces the run, the pickle removed unread
        run, outcome = explorer_run(experiment, folder, force=True)
        assert outcome == "computed" and run.info["status"] == "complete"
    assert not (folder / store.PICKLED_CHECKPOINT).exists() and not made.exists()


def test_an_algorithm_rebuilt_from_its_data_goes_on_to_the_same_result():
    """ArrayNSGA2's state through JSON and an npz file, into one made anew: the same
    populations as the run that never stopped, bit for bit."""
    import io

    from pymoo.core.repair import NoRepair
    from pymoo.operators.sampling.rnd import FloatRandomSampling
    from pymoo.problems import get_problem

    from hlevo.search.nsga import ArrayNSGA2

    problem = get_problem("zdt1")

    def steps(algorithm, n):
        for _ in range(n):
            X = algorithm.ask()
            F = problem.evaluate(X, return_as_dictionary=True)["F"]
            algorithm.tell(X, F, np.zeros((len(X), 0)))
        return algorithm

    def made():
        return ArrayNSGA2(problem, 40, 12, 5, FloatRandomSampling(), NoRepair())

    a = steps(made(), 12)
    values, arrays = steps(made(), 6).to_data()
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    buf.seek(0)
    with np.load(buf, allow_pickle=False) as data:
        b = made().restore(json.loads(json.dumps(values)), {k: data[k] for k in data.files})
    assert b.n_iter == 6
    steps(b, 6)
    for k in ("X", "F", "G", "crowding"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
    assert a.random_state.bit_generator.state == b.random_state.bit_generator.state
    with pytest.raises(ValueError):
        made().restore(values, {**arrays, "X": arrays["X"][:, :3]})
