"""imrl.run and imrl.open: run directories as DataFrames with the documented columns and dtypes."""

import json

import pandas as pd
import pytest

import imrl

MANIFEST = {
    "name": "small",
    "environment": {"plugin": "imrl/gridworld-v1", "params": {"size": 4}},
    "learner": {"plugin": "imrl/q-learning-v1", "params": {"alpha": 0.1, "gamma": 0.99, "epsilon": 0.1}},
    "motivation": [{"plugin": "imrl/count-novelty-v1", "params": {"beta": 0.1}}],
    "steps": 2000,
    "seeds": {"count": 2, "root": 7},
    "evaluation": {"every": 250, "horizon": 50},
    "occupancy": {"features": ["x"], "from": 0.5},
    "variants": {"extrinsic-only": {"motivation": []}},
}

DTYPES = {
    "episodes": {"variant": "category", "seed": "int64", "phase": "category", "episode": "int64", "start_step": "int64", "steps": "int64",
                 "return_ext": "float64", "return_int": "float64"},
    "intrinsic": {"variant": "category", "seed": "int64", "phase": "category", "step": "int64", "event": "category", "reward": "float64",
                  "raw_0": "float64"},
    "evaluation": {"variant": "category", "seed": "int64", "phase": "category", "step": "int64", "event": "category", "steps": "int64",
                   "achieved": "bool"},
    "runs": {"variant": "category", "seed": "int64", "status": "category", "reason": "string", "seconds": "float64"},
    "occupancy": {"variant": "category", "seed": "int64", "phase": "category", "feature": "category", "value": "int64", "steps": "int64"},
}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "small"
    return imrl.run(MANIFEST, out=out, quiet=True)


@pytest.mark.parametrize("table", sorted(DTYPES))
def test_tables_have_the_documented_columns_and_dtypes(run, table):
    frame = getattr(run, table)
    assert isinstance(frame, pd.DataFrame)
    assert {c: str(t) for c, t in frame.dtypes.items()} == DTYPES[table]
    assert len(frame) > 0


def test_tables_hold_what_the_csv_files_hold(run):
    episodes = pd.read_csv(run.path / "episodes.csv")
    assert run.episodes["return_ext"].tolist() == episodes["return_ext"].tolist()
    assert set(run.runs["variant"]) == {"base", "extrinsic-only"} and run.ok
    assert (run.runs["reason"] == "").all()
    # The variant without signals has no raw values: NaN in raw_0.
    assert run.intrinsic[run.intrinsic["variant"] == "extrinsic-only"]["raw_0"].isna().all()
    assert set(run.evaluation["event"]) == {"goal", "switch"}


def test_json_files_are_dicts(run):
    assert run.manifest["name"] == "small" and run.manifest["steps"] == 2000
    assert isinstance(run.provenance, dict) and "plugins" in json.dumps(run.provenance)
    assert isinstance(run.summary, dict)
    assert isinstance(run.comparison, dict)


def test_open_reads_the_same_directory(run):
    again = imrl.open(run.path)
    pd.testing.assert_frame_equal(again.evaluation, run.evaluation)
    assert again.summary == run.summary


def test_open_refuses_a_folder_that_is_not_a_run(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"\[imrl.python.not_a_run\]"):
        imrl.open(tmp_path)


def test_a_run_without_occupancy_or_variants(tmp_path):
    manifest = {k: v for k, v in MANIFEST.items() if k not in ("occupancy", "variants")}
    run = imrl.run(manifest, out=tmp_path / "plain", plot=False, quiet=True, seeds=1)
    assert run.occupancy.empty and list(run.occupancy.columns) == list(DTYPES["occupancy"])
    assert run.comparison is None


def test_a_refused_manifest_raises_run_error_with_the_hosts_message(tmp_path):
    bad = dict(MANIFEST, steps=-1)
    with pytest.raises(imrl.RunError, match=r"\[imrl.manifest.range\].*/steps"):
        imrl.run(bad, out=tmp_path / "bad", quiet=True)


def test_overrides_and_seeds_reach_the_host(tmp_path):
    run = imrl.run(MANIFEST, out=tmp_path / "set", plot=False, quiet=True, seeds=1,
                   set={"/steps": 500, "/learner/params/alpha": 0.2})
    assert run.manifest["steps"] == 500 and run.manifest["learner"]["params"]["alpha"] == 0.2
    assert sorted(run.runs["seed"].unique()) == [0]
