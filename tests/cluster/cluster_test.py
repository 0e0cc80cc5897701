"""Tests of a sweep split between processes: shards (imrl run --shard), gathering (imrl gather),
status (imrl status) and, against a real single-node Slurm, imrl submit.

Usage: cluster_test.py IMRL_HOST MANIFEST FAULTY_WORLD_PLUGIN [unittest arguments, e.g. a test class name]

The Slurm tests expect the Slurm that `slurm.sh start` started in $IMRL_TEST_SLURM_DIR.
"""

import csv
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

HOST = None  # the imrl host, from the command line
MANIFEST = None  # manifests/compare-motivation.json
FAULTY_WORLD = None  # the robustness tests' world plugin, whose steps can be made slow
# compare-motivation shortened: 8 variants x 3 seeds = 24 runs of a fraction of a second each.
SHORT = ["--set", "/steps=1500", "--set", "/evaluation/every=100", "--seeds", "3"]
RUNS = 24
# The files that must be the same byte for byte, whoever wrote them.
SAME_FILES = ("manifest.resolved.json", "episodes.csv", "intrinsic.csv.gz", "intrinsic_bins.json", "evaluation.csv",
              "summary.json")


def imrl(*args, env=None):
    """Runs the host; its exit status and output (stdout and stderr together)."""
    done = subprocess.run([HOST, *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          env=env, check=False)
    return done.returncode, done.stdout


def read(path):
    with open(path, "rb") as f:
        return f.read()


def runs_without_seconds(path):
    """runs.csv without its wall times, which differ from one execution of a run to another."""
    rows = list(csv.reader(io.StringIO(read(path).decode())))
    return [row[:-1] for row in rows]


def records(run_dir):
    """The run records in a run directory's store, by path relative to its runs/ folder."""
    runs = os.path.join(run_dir, ".imrl", "runs")
    found = {}
    for folder, _, files in os.walk(runs):
        for name in files:
            found[os.path.relpath(os.path.join(folder, name), runs)] = read(os.path.join(folder, name))
    return found


class Scratch(unittest.TestCase):
    """A folder of its own for each test, removed afterwards unless the test failed."""

    def setUp(self):
        self.root = tempfile.mkdtemp(prefix="imrl-cluster-")
        # A shared file system on many machines is a folder that everyone can reach.
        os.chmod(self.root, 0o755)
        self.dir = os.path.join(self.root, "run")
        # The sweep under test: the manifest and its options, and its number of runs.
        self.sweep = (MANIFEST, *SHORT)
        self.runs = RUNS

    def tearDown(self):
        outcome = getattr(self, "_outcome", None)
        errors = getattr(outcome, "errors", None) or getattr(getattr(outcome, "result", None), "errors", [])
        failed = any(error for _, error in errors) if isinstance(errors, list) else False
        if not failed:
            shutil.rmtree(self.root, ignore_errors=True)

    def one_process_reference(self):
        """The files of one `imrl run` of the sweep into self.dir, moved to <root>/reference."""
        status, out = imrl("run", *self.sweep, "--no-plot", "--jobs", "2", "--out", self.dir)
        self.assertEqual(status, 0, out)
        reference = os.path.join(self.root, "reference")
        os.rename(self.dir, reference)
        return reference

    def assert_same_results(self, reference, shards=None):
        for name in SAME_FILES:
            self.assertEqual(read(os.path.join(self.dir, name)), read(os.path.join(reference, name)),
                             f"{name} differs from one process's")
        self.assertEqual(runs_without_seconds(os.path.join(self.dir, "runs.csv")),
                         runs_without_seconds(os.path.join(reference, "runs.csv")))
        ours = json.loads(read(os.path.join(self.dir, "provenance.json")))
        theirs = json.loads(read(os.path.join(reference, "provenance.json")))
        if shards is not None:
            self.assertEqual([s["shard"] for s in ours["shards"]], list(range(shards)))
            self.assertTrue(all(s["count"] == shards for s in ours["shards"]))
        for p in (ours, theirs):
            for key in ("started_at", "finished_at", "resumed_at", "command", "shards"):
                p.pop(key, None)
        self.assertEqual(ours, theirs, "provenance differs in more than its timestamps, command and shards")
        self.assertEqual(len(records(self.dir)), self.runs)
        for folder, _, files in os.walk(self.dir):
            for name in files:
                self.assertNotIn(".tmp", name, os.path.join(folder, name))

    def shard(self, k, n, *extra, env=None):
        return subprocess.Popen([HOST, "run", *self.sweep, "--jobs", "1", "--out", self.dir, "--shard",
                                 f"{k}/{n}", *extra], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                env=env)


class shards_test(Scratch):
    def test_four_shards_at_once_then_gather_give_the_files_of_one_process(self):
        reference = self.one_process_reference()
        # One of them with each run in a process of its own: the same records.
        shards = [self.shard(k, 4, *(["--isolate"] if k == 1 else [])) for k in range(4)]
        for k, p in enumerate(shards):
            out, _ = p.communicate()
            self.assertEqual(p.returncode, 0, f"shard {k}: {out}")
            self.assertIn(f"imrl: shard {k}/4 done: 6 runs saved", out)
        # A shard writes no result file.
        self.assertEqual(sorted(os.listdir(self.dir)), [".imrl"])
        status, out = imrl("gather", self.dir, "--no-plot")
        self.assertEqual(status, 0, out)
        self.assert_same_results(reference, shards=4)

    def test_a_run_finished_twice_is_kept_once(self):
        # The same shard twice at once, as a requeued task can be while its first run still ends.
        reference = self.one_process_reference()
        twins = [self.shard(0, 2, "--resume"), self.shard(0, 2, "--resume")]
        for p in twins:
            out, _ = p.communicate()
            self.assertEqual(p.returncode, 0, out)
        first = records(self.dir)
        self.assertEqual(len(first), RUNS // 2)
        p = self.shard(1, 2, "--resume")
        out, _ = p.communicate()
        self.assertEqual(p.returncode, 0, out)
        # Resumed again, a complete shard runs nothing and leaves its records as they were.
        p = self.shard(0, 2, "--resume")
        out, _ = p.communicate()
        self.assertEqual(p.returncode, 0, out)
        after = records(self.dir)
        for name, data in first.items():
            self.assertEqual(after[name], data, f"{name} was written again")
        status, out = imrl("gather", self.dir, "--no-plot")
        self.assertEqual(status, 0, out)
        self.assert_same_results(reference, shards=2)

    def test_a_shard_without_resume_refuses_runs_saved_already(self):
        p = self.shard(1, 4)
        p.communicate()
        status, out = imrl("run", MANIFEST, *SHORT, "--out", self.dir, "--shard", "1/4")
        self.assertEqual(status, 2, out)
        self.assertIn("[imrl.shard.runs_saved] shard 1/4: 6 of its 6 runs are saved", out)
        self.assertIn("pass --resume", out)

    def test_missing_runs_are_listed_by_gather_and_status(self):
        for k in (0, 1, 3):
            p = self.shard(k, 4)
            out, _ = p.communicate()
            self.assertEqual(p.returncode, 0, out)
        status, out = imrl("gather", self.dir, "--no-plot")
        self.assertEqual(status, 1, out)
        self.assertIn("6 of 24 runs", out)
        # Run 2 of the canonical order is the first of shard 2: variant bayesian-surprise, seed 2.
        self.assertIn("missing: bayesian-surprise seed 2 (shard 2/4)", out)
        self.assertEqual(sorted(os.listdir(self.dir)), [".imrl"], "gather wrote files with runs missing")

        status, out = imrl("status", self.dir)
        self.assertEqual(status, 0, out)
        self.assertIn("incomplete shards: 2", out)
        self.assertIn("missing: bayesian-surprise seed 2 (shard 2)", out)
        status, out = imrl("status", self.dir, "--json")
        self.assertEqual(status, 0, out)
        report = json.loads(out)
        self.assertEqual((report["runs"], report["ok"], report["failed"]), (24, 18, 0))
        self.assertEqual(report["incomplete_shards"], [2])
        self.assertEqual(len(report["missing"]), 6)
        self.assertTrue(all(m["shard"] == 2 for m in report["missing"]))
        self.assertEqual(report["variants"]["bayesian-surprise"], {"ok": 2, "failed": 0, "damaged": 0, "missing": 1})

        status, out = imrl("gather", self.dir, "--no-plot", "--partial")
        self.assertEqual(status, 0, out)
        rows = list(csv.DictReader(io.StringIO(read(os.path.join(self.dir, "runs.csv")).decode())))
        self.assertEqual(sum(r["status"] == "missing" for r in rows), 6)
        self.assertEqual(sum(r["status"] == "ok" for r in rows), 18)
        summary = json.loads(read(os.path.join(self.dir, "summary.json")))
        self.assertEqual(summary["failed_runs"], [])
        self.assertEqual(summary["variants"]["bayesian-surprise"]["seeds"], [0, 1])

    def test_a_shard_of_another_sweep_is_refused_with_the_difference_named(self):
        p = self.shard(0, 2)
        out, _ = p.communicate()
        self.assertEqual(p.returncode, 0, out)
        status, out = imrl("run", MANIFEST, *SHORT, "--set", "/steps=1600", "--out", self.dir, "--shard", "1/2")
        self.assertEqual(status, 2, out)
        self.assertIn("[imrl.shard.mismatch] shard 1/2 refused", out)
        self.assertIn("/steps: 1500 in the run directory, 1600 in this manifest", out)

        other = os.path.join(self.root, "other.json")
        with open(MANIFEST, encoding="utf-8") as f:
            doc = json.load(f)
        doc["name"] = "another-sweep"
        with open(other, "w", encoding="utf-8") as f:
            json.dump(doc, f)
        status, out = imrl("run", other, *SHORT, "--out", self.dir, "--shard", "1/2")
        self.assertEqual(status, 2, out)
        self.assertIn('/name: "compare-motivation" in the run directory, "another-sweep" in this manifest', out)

        status, out = imrl("run", MANIFEST, *SHORT, "--out", self.dir, "--shard", "1/3")
        self.assertEqual(status, 2, out)
        self.assertIn("[imrl.shard.count_mismatch]", out)
        self.assertIn("split into 2 shards, not 3", out)

    def test_a_node_with_other_plugin_files_is_refused_by_hash(self):
        p = self.shard(0, 2)
        out, _ = p.communicate()
        self.assertEqual(p.returncode, 0, out)
        # An installation of its own (bin/imrl and lib/imrl/plugins), one plugin file changed.
        install = os.path.dirname(os.path.dirname(HOST))
        copy = os.path.join(self.root, "node")
        os.makedirs(os.path.join(copy, "bin"))
        shutil.copy2(HOST, os.path.join(copy, "bin", "imrl"))
        shutil.copytree(os.path.join(install, "lib", "imrl", "plugins"), os.path.join(copy, "lib", "imrl", "plugins"))
        plugin = next(os.path.join(folder, name)
                      for folder, _, files in os.walk(os.path.join(copy, "lib", "imrl", "plugins"))
                      for name in files if "playworld" in name and name.endswith(".so"))
        with open(plugin, "ab") as f:
            f.write(b"\0")
        done = subprocess.run([os.path.join(copy, "bin", "imrl"), "run", MANIFEST, *SHORT, "--out", self.dir,
                               "--shard", "1/2"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              check=False)
        self.assertEqual(done.returncode, 2, done.stdout)
        self.assertIn("[imrl.shard.mismatch]", done.stdout)
        self.assertIn("plugin imrl/playworld-v1 sha256:", done.stdout)

    def test_submit_dry_run_writes_plain_scripts_and_submits_nothing(self):
        env = {**os.environ, "PATH": "/nonexistent"}  # no sbatch to be found, none needed
        status, out = imrl("submit", MANIFEST, *SHORT, "--out", self.dir, "--tasks", "4", "--dry-run",
                           "--sbatch=--time=00:10:00", "--sbatch=--mem=1G", env=env)
        self.assertEqual(status, 0, out)
        array = read(os.path.join(self.dir, "slurm", "array.sbatch")).decode()
        gather = read(os.path.join(self.dir, "slurm", "gather.sbatch")).decode()
        logs = os.path.join(self.dir, "slurm", "logs")
        self.assertTrue(os.path.isdir(logs))
        for line in ("#SBATCH --array=0-3", f"#SBATCH --output={logs}/array-%A_%a.out", "#SBATCH --requeue",
                     "#SBATCH --job-name=imrl-compare-motivation", "#SBATCH --time=00:10:00", "#SBATCH --mem=1G",
                     "export IMRL_SHARD_COUNT=4",
                     f"exec {os.path.abspath(HOST)} run {os.path.abspath(MANIFEST)} --set /steps=1500 --set "
                     f"/evaluation/every=100 --seeds 3 --out {self.dir} --shard auto --resume"):
            self.assertIn(line + "\n", array)
        for line in ("#SBATCH --job-name=imrl-compare-motivation-gather", f"#SBATCH --output={logs}/gather-%j.out",
                     "#SBATCH --time=00:10:00", f"exec {os.path.abspath(HOST)} gather {self.dir}"):
            self.assertIn(line + "\n", gather)
        self.assertIn("--dependency=afterok:<array job id> --kill-on-invalid-dep=yes", out)
        self.assertFalse(os.path.exists(os.path.join(self.dir, ".imrl")), "a dry run started the sweep")

        status, out = imrl("submit", MANIFEST, *SHORT, "--out", self.dir, "--tasks", "25", "--dry-run")
        self.assertEqual(status, 2, out)
        self.assertIn("[imrl.submit.tasks] --tasks 25: the sweep has 24 runs", out)

    def test_bad_shard_values_exit_2_saying_what_is_expected(self):
        env = {k: v for k, v in os.environ.items() if not k.startswith("SLURM_") and k != "IMRL_SHARD_COUNT"}
        for value, message in (("3/2", "shard 3 does not exist among 2 shards, which are numbered 0 to 1"),
                               ("0/0", "the number of shards must be at least 1"),
                               ("0/25", "the sweep has 24 runs, so at most 24 shards have runs to do"),
                               ("0/18446744073709551615", "the sweep has 24 runs, so at most 24 shards"),
                               ("a/b", "expected K/N, two whole numbers with 0 <= K < N"),
                               ("auto", "neither SLURM_ARRAY_TASK_ID (a task of a Slurm job array) nor SLURM_PROCID")):
            status, out = imrl("run", MANIFEST, *SHORT, "--out", self.dir, "--shard", value, env=env)
            self.assertEqual(status, 2, out)
            self.assertIn(f"[imrl.shard.invalid] --shard {value}", out)
            self.assertIn(message, out)
            self.assertFalse(os.path.exists(self.dir), f"--shard {value} wrote into the run directory")
        status, out = imrl("run", MANIFEST, *SHORT, "--out", self.dir, "--shard", "auto",
                           env={**env, "SLURM_ARRAY_TASK_ID": "4", "SLURM_ARRAY_TASK_COUNT": "4"})
        self.assertEqual(status, 2, out)
        self.assertIn("shard 4 does not exist among 4 shards", out)

    def test_a_damaged_shard_count_in_sweep_json_is_an_error_naming_the_file_and_field(self):
        p = self.shard(0, 4)
        p.communicate()
        self.assertEqual(p.returncode, 0)
        sweep_file = os.path.join(self.dir, ".imrl", "sweep.json")
        sweep = json.loads(read(sweep_file))
        for damaged in (0, 25, -1, 2.5, "4", None):
            with open(sweep_file, "w") as f:
                json.dump({**sweep, "shards": damaged}, f)
            for command in (("status", self.dir), ("gather", self.dir, "--no-plot"),
                            ("run", *self.sweep, "--out", self.dir, "--resume"),
                            ("run", *self.sweep, "--out", self.dir, "--shard", "1/4", "--resume"),
                            ("submit", *self.sweep, "--out", self.dir, "--tasks", "4", "--resume", "--dry-run")):
                status, out = imrl(*command)
                self.assertEqual(status, 2, f"{command} with shards {damaged!r}: {out}")
                self.assertIn(f"[imrl.run.damaged_sweep] {sweep_file} is damaged: /shards: expected a whole number "
                              f"from 1 to 24 (the sweep's runs), found {json.dumps(damaged)}", out)

    def test_shard_auto_takes_the_task_from_slurm(self):
        env = {k: v for k, v in os.environ.items() if not k.startswith("SLURM_")}
        env.update({"SLURM_PROCID": "1", "SLURM_NTASKS": "3"})
        status, out = imrl("run", MANIFEST, *SHORT, "--out", self.dir, "--shard", "auto", env=env)
        self.assertEqual(status, 0, out)
        self.assertIn("shard 1/3: 8 of 24 runs", out)
        env.update({"SLURM_ARRAY_TASK_ID": "2", "SLURM_ARRAY_TASK_COUNT": "2", "IMRL_SHARD_COUNT": "3"})
        status, out = imrl("run", MANIFEST, *SHORT, "--out", self.dir, "--shard", "auto", env=env)
        self.assertEqual(status, 0, out)
        self.assertIn("shard 2/3: 8 of 24 runs", out)


def slurm_env():
    """The environment of a Slurm client of the test Slurm."""
    slurm_dir = os.environ.get("IMRL_TEST_SLURM_DIR")
    if not slurm_dir:
        raise unittest.SkipTest("IMRL_TEST_SLURM_DIR is not set: the Slurm fixture did not run")
    return {**{k: v for k, v in os.environ.items() if not k.startswith("SLURM_")},
            "SLURM_CONF": os.path.join(slurm_dir, "slurm.conf")}


class SlurmScratch(Scratch):
    def setUp(self):
        super().setUp()
        self.env = slurm_env()

    def slurm(self, *args):
        return subprocess.run(list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              env=self.env, check=False).stdout

    def slow_sweep(self):
        """A sweep whose tasks run long enough to be caught running: 2 variants x 8 seeds of 2,000
        steps that sleep 200 us each, about 0.4 s per run and 1.6 s per task."""
        doc = {"name": "slow",
               "plugin_path": [os.path.dirname(FAULTY_WORLD)],
               "environment": {"plugin": "test/faulty-world-v1", "params": {"delay_us": 200}},
               "learner": {"plugin": "imrl/q-learning-v1", "params": {"alpha": 0.2, "epsilon": 0.2}},
               "motivation": [{"plugin": "imrl/count-novelty-v1", "params": {"beta": 0.1}, "weight": 0.5}],
               "steps": 2000, "seeds": {"count": 8, "root": 5}, "evaluation": {"every": 250, "horizon": 20},
               "variants": {"quiet": {"motivation": []}}}
        manifest = os.path.join(self.root, "slow.json")
        with open(manifest, "w", encoding="utf-8") as f:
            json.dump(doc, f)
        self.sweep = (manifest,)
        self.runs = 16

    def submit(self, *extra):
        status, out = imrl("submit", *self.sweep, "--out", self.dir, "--tasks", "4", "--no-plot", *extra,
                           env=self.env)
        self.assertEqual(status, 0, out)
        array = int(out.split("array job ")[1].split(":")[0])
        gather = int(out.split("gather job ")[1].split(":")[0])
        self.submitted = out
        return array, gather

    def states(self, job):
        """The state of each listed task or job of `job` ("" when squeue lists none)."""
        return self.slurm("squeue", "-h", "-j", str(job), "-o", "%i %T").split("\n")

    def wait_gone(self, *jobs, timeout=300):
        deadline = time.monotonic() + timeout
        while any(self.slurm("squeue", "-h", "-j", str(job)).strip() for job in jobs):
            self.assertLess(time.monotonic(), deadline, self.slurm("squeue"))
            time.sleep(0.3)

    def job_state(self, job):
        out = self.slurm("scontrol", "show", "job", str(job))
        return out.split("JobState=")[1].split()[0] if "JobState=" in out else ""

    def shard_record(self, task):
        return os.path.join(self.dir, ".imrl", "shards", f"{task.split('_')[1]}.json")

    def wait_started(self, array, timeout=120):
        """The id (<array>_<task>) of a task seen as its shard starts in imrl (its record appears),
        with its runs still ahead. A task squeue lists as running, or whose record was there at the
        first look, may be all but done, and a task stopped then would have nothing left to lose."""
        shards = os.path.join(self.dir, ".imrl", "shards")
        listed = lambda: {name for name in (os.listdir(shards) if os.path.isdir(shards) else [])
                          if name.endswith(".json")}  # not the partial files of an atomic write
        seen = listed()
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            fresh = sorted(listed() - seen)
            if fresh:
                return f"{array}_{fresh[0].removesuffix('.json')}"
            time.sleep(0.02)
        self.fail(f"no shard of {array} started within {timeout} s after {sorted(seen)}: {self.slurm('squeue')}")


class slurm_test(SlurmScratch):
    def test_a_submitted_array_and_its_gathering_give_the_files_of_one_process(self):
        reference = self.one_process_reference()
        array, gather = self.submit()
        for script in ("array.sbatch", "gather.sbatch"):
            self.assertTrue(os.path.isfile(os.path.join(self.dir, "slurm", script)))
        self.wait_gone(array, gather)
        self.assertEqual(self.job_state(gather), "COMPLETED", self.slurm("scontrol", "show", "job", str(gather)))
        self.assert_same_results(reference, shards=4)
        logs = os.listdir(os.path.join(self.dir, "slurm", "logs"))
        self.assertEqual(sum(name.startswith("array-") for name in logs), 4, logs)

    def test_a_cancelled_task_cancels_the_gathering_and_resume_completes_it(self):
        self.slow_sweep()
        reference = self.one_process_reference()
        array, gather = self.submit()
        task = self.wait_started(array)
        self.slurm("scancel", task)
        self.wait_gone(array, gather)
        self.assertEqual(self.job_state(gather), "CANCELLED")
        self.assertFalse(os.path.exists(os.path.join(self.dir, "runs.csv")))
        shard = int(task.split("_")[1])
        status, out = imrl("status", self.dir, "--json")
        self.assertEqual(status, 0, out)
        report = json.loads(out)
        self.assertEqual(report["incomplete_shards"], [shard], out)
        self.assertTrue(report["missing"])
        self.assertTrue(all(m["shard"] == shard for m in report["missing"]))

        array, gather = self.submit("--resume")
        self.assertIn(f"array job {array}: 1 of 4 tasks (--array={shard})", self.submitted)
        self.wait_gone(array, gather)
        self.assertEqual(self.job_state(gather), "COMPLETED")
        self.assert_same_results(reference, shards=4)

    def test_a_task_requeued_while_running_leaves_no_duplicate_nor_torn_run(self):
        self.slow_sweep()
        reference = self.one_process_reference()
        array, gather = self.submit()
        task = self.wait_started(array)
        record = self.shard_record(task)
        self.slurm("scontrol", "requeue", task)
        self.wait_gone(array, gather)
        self.assertEqual(self.job_state(gather), "COMPLETED", self.slurm("scontrol", "show", "job", str(gather)))
        self.assert_same_results(reference, shards=4)
        self.assertEqual(len(json.loads(read(record))["started_at"]), 2, "the task did not start again")


if __name__ == "__main__":
    HOST, MANIFEST, FAULTY_WORLD = sys.argv[1:4]
    unittest.main(argv=[sys.argv[0], *sys.argv[4:]], verbosity=2)
