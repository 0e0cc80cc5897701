"""imrl.run and imrl.open: run directories as pandas DataFrames and dicts."""

import builtins
import collections
import functools
import json
import os
import pathlib
import signal
import subprocess
import sys
import tempfile

import pandas as pd

from . import _imrl, _locations

# The columns of each result file and their dtypes (README.md, "The run directory").
_columns = {
    "episodes": {
        "variant": "category",
        "seed": "int64",
        "phase": "category",
        "episode": "int64",
        "start_step": "int64",
        "steps": "int64",
        "return_ext": "float64",
        "return_int": "float64",
    },
    "intrinsic": {
        "variant": "category",
        "seed": "int64",
        "phase": "category",
        "step": "int64",
        "event": "category",
        "reward": "float64",
    },
    "evaluation": {
        "variant": "category",
        "seed": "int64",
        "phase": "category",
        "step": "int64",
        "event": "category",
        "steps": "int64",
        "achieved": "bool",
    },
    "runs": {
        "variant": "category",
        "seed": "int64",
        "status": "category",
        "reason": "string",
        "seconds": "float64",
    },
    "occupancy": {
        "variant": "category",
        "seed": "int64",
        "phase": "category",
        "feature": "category",
        "value": "int64",
        "steps": "int64",
    },
}


class Run:
    """A run directory: its CSV files as DataFrames and its JSON files as dicts, each read when
    first asked for. `occupancy` is an empty DataFrame (with its columns) when the manifest recorded
    none; `comparison` is None when the manifest had no variants to compare."""

    def __init__(self, path):
        self.path = pathlib.Path(path)
        if not (self.path / "manifest.resolved.json").is_file():
            raise FileNotFoundError(
                f"[imrl.python.not_a_run] {self.path} is not a run directory (it has no manifest.resolved.json); "
                "give the folder `imrl run` wrote"
            )

    def _table(self, name):
        dtypes = dict(_columns[name])
        # intrinsic.csv.gz is gzip, which pandas unpacks by its name; run directories written
        # before it hold intrinsic.csv.
        candidates = [self.path / f"{name}.csv.gz", self.path / f"{name}.csv"]
        file = next((candidate for candidate in candidates if candidate.exists()), candidates[-1])
        if not file.exists():
            return pd.DataFrame({c: pd.Series(dtype=t) for c, t in dtypes.items()})
        # Reasons are free text: read as text, an empty one as "", not NaN.
        text = {c: str for c, t in dtypes.items() if t == "string"}
        frame = pd.read_csv(file, dtype=text, keep_default_na=not text)
        if name == "intrinsic":
            dtypes.update({c: "float64" for c in frame.columns if c.startswith("raw_")})
        return frame.astype(dtypes)

    @functools.cached_property
    def episodes(self):
        return self._table("episodes")

    @functools.cached_property
    def evaluation(self):
        return self._table("evaluation")

    @functools.cached_property
    def intrinsic(self):
        return self._table("intrinsic")

    @functools.cached_property
    def runs(self):
        return self._table("runs")

    @functools.cached_property
    def occupancy(self):
        return self._table("occupancy")

    def _json(self, name):
        file = self.path / name
        if not file.exists():
            return None
        with builtins.open(file, encoding="utf-8") as f:
            return json.load(f)

    @functools.cached_property
    def manifest(self):
        return self._json("manifest.resolved.json")

    @functools.cached_property
    def provenance(self):
        return self._json("provenance.json")

    @functools.cached_property
    def summary(self):
        return self._json("summary.json")

    @functools.cached_property
    def comparison(self):
        return self._json("comparison.json")

    @property
    def ok(self):
        """True when every run succeeded."""
        return bool((self.runs["status"] == "ok").all())

    def __repr__(self):
        return f"<imrl.Run {self.path}>"


def open(path):  # noqa: A001 - the package's name for it, as in the issue's API
    """The run directory at `path` (as written by `imrl run` or imrl.run)."""
    return Run(path)


class RunError(_imrl.Error):
    """`imrl run` refused the manifest or its options (exit status 2); the message is the host's."""


def _host():
    host = os.environ.get("IMRL_HOST", _locations.HOST)
    if not os.path.isfile(host):
        raise FileNotFoundError(f"[imrl.python.no_host] the imrl command is not at {host}; set IMRL_HOST to its path")
    return host


def run(manifest, *, out=None, seeds=None, jobs=None, set=None, isolate=False, force=False, resume=False,
        plot=True, quiet=False):
    """Runs a manifest as `imrl run` does and returns its Run.

    `manifest` is a path, or a dict (its relative paths are taken from the current folder); `out`
    the run directory (default: the manifest's `output`, else runs/<name>); `seeds` a seed count;
    `jobs` runs at a time; `set` a dict {"/json/pointer": value} or a list of "/pointer=value"
    overrides. The host runs as a child process, so the GIL is free while it computes; its
    progress goes to stderr unless `quiet`. Raises RunError when the host refuses the manifest;
    a sweep in which some runs failed returns normally (see Run.runs). Ctrl-C stops the sweep as
    `imrl run` does (the finished runs are saved; `resume=True` finishes it)."""
    temporary = None
    try:
        if isinstance(manifest, dict):
            document = manifest
            temporary = tempfile.NamedTemporaryFile(
                "w", suffix=".json", prefix=".imrl-manifest-", dir=os.getcwd(), delete=False, encoding="utf-8"
            )
            with temporary:
                json.dump(manifest, temporary, indent=2)
            path = temporary.name
        else:
            path = os.fspath(manifest)
            with builtins.open(path, encoding="utf-8") as f:
                document = json.load(f)
        if out is None:
            out = document.get("output") or os.path.join("runs", str(document.get("name", "")))
        command = [_host(), "run", path, "--out", os.fspath(out)]
        if seeds is not None:
            command += ["--seeds", str(int(seeds))]
        if jobs is not None:
            command += ["--jobs", str(int(jobs))]
        for assignment in _assignments(set):
            command += ["--set", assignment]
        command += [flag for flag, on in (("--isolate", isolate), ("--force", force), ("--resume", resume),
                                          ("--no-plot", not plot)) if on]
        status, tail = _run_host(command, quiet)
        if status == 2:
            raise RunError("".join(tail).strip())
        if status not in (0, 1):
            raise _imrl.Error(f"imrl run ended with status {status}: " + "".join(tail).strip())
        return Run(out)
    finally:
        if temporary is not None:
            os.unlink(temporary.name)


def _assignments(overrides):
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{pointer}={json.dumps(value)}" for pointer, value in overrides.items()]
    return [str(a) for a in overrides]


def _run_host(command, quiet):
    """Runs the host, passing its stderr on as it comes; (exit status, its last lines of stderr)."""
    tail = collections.deque(maxlen=40)
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, bufsize=1)
    try:
        for line in process.stderr:
            tail.append(line)
            if not quiet:
                sys.stderr.write(line)
        return process.wait(), list(tail)
    except KeyboardInterrupt:
        # As a Ctrl-C at a terminal: the host saves the runs that finished and stops.
        process.send_signal(signal.SIGINT)
        process.wait()
        raise
    finally:
        process.stderr.close()
