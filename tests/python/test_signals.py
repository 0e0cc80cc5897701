"""imrl/python-v1: signals written in Python inside the host."""

import json
import os
import pathlib
import subprocess

import pytest

import imrl
from imrl import _locations

from conftest import EXAMPLES, SIGNALS

WORLD = {"plugin": "imrl/gridworld-v1", "params": {"size": 5}}
LEARNER = {"plugin": "imrl/q-learning-v1", "params": {"alpha": 0.1, "gamma": 0.99, "epsilon": 0.1}}


def manifest(name, motivation, steps=3000, seeds=3, **extra):
    return {"name": name, "environment": WORLD, "learner": LEARNER, "motivation": motivation, "steps": steps,
            "seeds": {"count": seeds, "root": 3}, "evaluation": {"every": 500, "horizon": 50}, **extra}


def python_signal(cls, module=str(SIGNALS / "faulty.py"), **args):
    return {"plugin": "imrl/python-v1", "params": {"module": module, "class": cls, "args": args}}


COUNT_PARAMS = {"beta": 0.2, "over": "state-action", "scope": "transitions"}


@pytest.mark.parametrize("options", [{}, {"jobs": 2}, {"isolate": True, "jobs": 2}], ids=["serial", "threads", "isolate"])
def test_python_count_novelty_gives_the_intrinsic_rewards_of_the_cpp_plugin(in_tmp, options):
    cpp = imrl.run(manifest("cpp", [{"plugin": "imrl/count-novelty-v1", "params": COUNT_PARAMS}]), out="cpp",
                   plot=False, quiet=True, **options)
    py = imrl.run(manifest("py", [python_signal("CountNovelty", module=str(EXAMPLES / "count_novelty.py"),
                                                **COUNT_PARAMS)]), out="py", plot=False, quiet=True, **options)
    assert cpp.ok and py.ok
    assert len(cpp.intrinsic) > 0
    assert (in_tmp / "cpp" / "intrinsic.csv.gz").read_bytes() == (in_tmp / "py" / "intrinsic.csv.gz").read_bytes()
    assert (in_tmp / "cpp" / "episodes.csv").read_bytes() == (in_tmp / "py" / "episodes.csv").read_bytes()


def test_the_module_path_is_taken_from_the_manifests_folder(in_tmp):
    folder = in_tmp / "experiment"
    folder.mkdir()
    (folder / "count_novelty.py").write_text((EXAMPLES / "count_novelty.py").read_text())
    (folder / "m.json").write_text(json.dumps(manifest("rel", [python_signal("CountNovelty", module="count_novelty.py")],
                                                       steps=500, seeds=1)))
    run = imrl.run(folder / "m.json", out="rel", plot=False, quiet=True)
    assert run.ok
    assert run.manifest["motivation"][0]["params"]["module"] == str(folder / "count_novelty.py")


def test_a_signal_that_raises_fails_its_run_alone_with_the_message(in_tmp):
    run = imrl.run(manifest("raises", [python_signal("RaisesAt", step=1234)], seeds=2,
                            variants={"fine": {"motivation": []}}), out="raises", plot=False, quiet=True)
    runs = run.runs.set_index(["variant", "seed"])
    assert list(runs.loc["fine", "status"]) == ["ok", "ok"]
    failed = runs.loc["base"]
    assert list(failed["status"]) == ["failed", "failed"]
    for reason in failed["reason"]:
        assert "ValueError: deliberate failure at step 1234" in reason
        assert "faulty.py" in reason and "in reward" in reason
        assert "imrl/python-v1" in reason
    assert set(run.episodes["variant"]) == {"fine"}


def test_a_signal_calling_os_exit_fails_its_run_alone_and_its_forked_child_exits_as_asked(in_tmp):
    # os._exit skips every exit handler: it ended the whole sweep with status 0 and no result files.
    run = imrl.run(manifest("exits", [python_signal("ExitsAt", step=1000)], seeds=2,
                            variants={"fine": {"motivation": []}}), out="exits", plot=False, quiet=True)
    runs = run.runs.set_index(["variant", "seed"])
    assert list(runs.loc["fine", "status"]) == ["ok", "ok"]
    assert list(runs.loc["base", "status"]) == ["failed", "failed"]
    for reason in runs.loc["base", "reason"]:
        assert "os._exit(0) was called" in reason and "imrl/python-v1" in reason
    assert (in_tmp / "exits" / "summary.json").exists()


def test_a_signal_returning_nan_fails_its_run_alone(in_tmp):
    run = imrl.run(manifest("nan", [python_signal("NaNAt", step=77)], seeds=1, variants={"fine": {"motivation": []}}),
                   out="nan", plot=False, quiet=True)
    runs = run.runs.set_index("variant")
    assert runs.loc["fine", "status"] == "ok"
    assert runs.loc["base", "status"] == "failed"
    assert "non-finite" in runs.loc["base", "reason"] and "nan" in runs.loc["base", "reason"]


def test_the_transition_spec_seed_and_args_reach_the_class(in_tmp):
    run = imrl.run(manifest("probe", [python_signal("Probe", scale=0.5)], steps=500, seeds=1), out="probe", plot=False,
                   quiet=True)
    assert run.ok, run.runs
    # reward = 0.5 * next_state: the raw value of each event step is half a state id.
    raw = run.intrinsic["raw_0"]
    assert len(raw) > 0 and ((raw * 2) % 1 == 0).all() and (raw >= 0).all()


def test_a_class_that_cannot_be_loaded_is_refused_with_the_reason(in_tmp):
    run = imrl.run(manifest("missing", [python_signal("NoSuchClass")], steps=100, seeds=1), out="missing", plot=False,
                   quiet=True)
    reason = run.runs["reason"][0]
    assert run.runs["status"][0] == "failed"
    assert "has no class 'NoSuchClass'" in reason and "RaisesAt" in reason


def load_failure(module):
    """The reason the run of a signal from `module` failed with: the module is read when the run
    starts. A host that waits (on a FIFO) is ended by the timeout, failing the test."""
    path = pathlib.Path("m.json")
    path.write_text(json.dumps(manifest("module", [python_signal("Signal", module=str(module))], steps=100, seeds=1)))
    done = subprocess.run([_locations.HOST, "run", str(path), "--no-plot", "--out", "run"], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 1, done.stdout + done.stderr
    reason = imrl.open("run").runs["reason"][0]
    factory = (f"[imrl.plugin.exception] plugin imrl/python-v1 threw from create(): imrl/python-v1: Signal from "
               f"{module}: ")
    assert reason.startswith(factory), reason
    return reason.removeprefix(factory)


def test_a_module_that_is_a_fifo_is_refused_without_waiting_for_a_writer(in_tmp):
    os.mkfifo(in_tmp / "signal.py")
    assert load_failure(in_tmp / "signal.py") == f"{in_tmp / 'signal.py'} is a FIFO, not a Python file"


def test_a_module_that_is_a_folder_is_refused(in_tmp):
    (in_tmp / "signal.py").mkdir()
    assert load_failure(in_tmp / "signal.py") == f"{in_tmp / 'signal.py'} is a folder, not a Python file"


def test_a_module_that_is_a_binary_file_is_refused(in_tmp):
    (in_tmp / "signal.py").write_bytes(b"\x7fELF\x02\x01\x01\x00" + bytes(range(256)))
    assert load_failure(in_tmp / "signal.py") == (f"{in_tmp / 'signal.py'} is not a Python file: it holds a null "
                                                  "byte (at byte 7), as a binary file does")


def test_a_module_that_is_not_text_is_refused(in_tmp):
    (in_tmp / "signal.py").write_bytes(b"\x92\xff class Signal:\n")
    assert load_failure(in_tmp / "signal.py") == (f"{in_tmp / 'signal.py'} is not a Python file: it is not text in "
                                                  "its encoding ('utf-8' codec can't decode byte 0x92 in position "
                                                  "0: invalid start byte)")


def test_a_module_with_a_syntax_error_is_refused_naming_the_line(in_tmp):
    (in_tmp / "signal.py").write_text("class Signal:\n    def reward(self t):\n        return 0.0\n")
    assert load_failure(in_tmp / "signal.py") == (f"{in_tmp / 'signal.py'} is not valid Python: line 2, column 21: "
                                                  "invalid syntax")


def check(*args):
    return subprocess.run([_locations.HOST, "check", *args], capture_output=True, text=True)


def test_the_example_signal_passes_the_conformance_suite():
    params = json.dumps({"module": str(EXAMPLES / "count_novelty.py"), "class": "CountNovelty"})
    result = check("imrl/python-v1", "--params", params)
    assert result.returncode == 0, result.stdout + result.stderr


def test_a_threaded_sweep_of_python_signals_suggests_isolate(in_tmp):
    path = in_tmp / "m.json"
    path.write_text(json.dumps(manifest("gil", [python_signal("CountNovelty", module=str(EXAMPLES / "count_novelty.py"))],
                                        steps=200, seeds=2)))
    threaded = subprocess.run([_locations.HOST, "run", str(path), "--jobs", "2", "--no-plot", "--out", "a"],
                              capture_output=True, text=True)
    assert threaded.returncode == 0, threaded.stderr
    assert "--isolate" in threaded.stderr and "imrl/python-v1" in threaded.stderr
    isolated = subprocess.run([_locations.HOST, "run", str(path), "--jobs", "2", "--isolate", "--no-plot", "--out", "b"],
                              capture_output=True, text=True)
    assert isolated.returncode == 0, isolated.stderr
    assert "GIL" not in isolated.stderr
