"""Farama's MiniGrid stepped with uniformly random actions, the observation built every step (as
MiniGridEnv.step always does), reset when an episode terminates or truncates: the peer that
imrl-bench's `minigrid` group times beside imrl/minigrid-v1 on the same worlds.

Each world is made with gymnasium.make("MiniGrid-<ENV>-v0") (the wrappers a user gets:
OrderEnforcing and PassiveEnvChecker), reset with seed 1, then stepped STEPS times with actions drawn
beforehand from numpy's default_rng(1) (integers in 0..6), so the figure is the environment's cost
alone. Prints one header line, then one line per world:

    farama minigrid=<version> gymnasium=<version> numpy=<version> python=<version>
    <ENV> <steps per second, wall time> <steps per second, process CPU time> <episodes ended>

Farama's code is never part of this repository. It is imported from the folders given by --path
or, without it, by $IMRL_FARAMA_PATH (colon-separated, searched before sys.path): the folders that
hold the `minigrid` and `gymnasium` packages (bench/README.md shows how to export them from their git
repositories). When they cannot be imported the script prints one line, `skip: <reason>`, and
exits with status 0, so that the benchmark reports the comparison as skipped.

Usage: minigrid_farama.py [--path DIRS] [--repetitions N] STEPS ENV [ENV ...]
(--repetitions repeats the timed part in the one process, for use by hand; imrl-bench starts the
script once per repetition, with the default 1.)
"""
import argparse
import os
import platform
import sys
import time


def import_farama(path):
    """Imports gymnasium and minigrid (which registers its worlds); returns (gymnasium, minigrid,
    numpy) or raises ImportError with the reason."""
    for folder in reversed([p for p in path.split(os.pathsep) if p]):
        sys.path.insert(0, os.path.abspath(folder))
    # Minigrid imports pygame even without rendering: no window, no banner.
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import typing_extensions  # noqa: F401
    except ImportError:
        # Minigrid's __init__ imports its WFC worlds, whose modules import typing_extensions.Literal
        # at run time (Gymnasium imports typing_extensions only for type checking). Without Debian's
        # python3-typing-extensions, the standard library's typing.Literal (the same object since
        # Python 3.8) stands in; none of the worlds timed here uses it.
        import types
        import typing

        shim = types.ModuleType("typing_extensions")
        shim.Literal = typing.Literal
        sys.modules["typing_extensions"] = shim
    try:
        import numpy
        import gymnasium
        import minigrid
    except Exception as error:  # any failure to import is a reason to skip, reported as it is
        raise ImportError(f"{type(error).__name__}: {error}") from error
    return gymnasium, minigrid, numpy


def time_world(gymnasium, numpy, name, steps):
    env = gymnasium.make(f"MiniGrid-{name}-v0")
    actions = [int(a) for a in numpy.random.default_rng(1).integers(7, size=steps)]
    env.reset(seed=1)
    step, reset = env.step, env.reset
    ended = 0
    start, cpu_start = time.perf_counter(), time.process_time()
    for a in actions:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            reset()
            ended += 1
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu_start
    env.close()
    return steps / wall, steps / max(cpu, 1e-9), ended


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--path", default=os.environ.get("IMRL_FARAMA_PATH", ""),
                        help="folders holding the minigrid and gymnasium packages (default: $IMRL_FARAMA_PATH)")
    parser.add_argument("--repetitions", type=int, default=1)
    parser.add_argument("steps", type=int)
    parser.add_argument("envs", nargs="+", metavar="ENV", help="e.g. DoorKey-8x8 (without MiniGrid- and -v0)")
    args = parser.parse_args()
    try:
        gymnasium, minigrid, numpy = import_farama(args.path)
    except ImportError as error:
        where = f"from {args.path}" if args.path else "without IMRL_FARAMA_PATH"
        print(f"skip: Farama's MiniGrid is not importable {where} ({error}); set IMRL_FARAMA_PATH to the "
              f"folders holding minigrid/ and gymnasium/ (bench/README.md)", flush=True)
        return 0
    print(f"farama minigrid={minigrid.__version__} gymnasium={gymnasium.__version__} numpy={numpy.__version__} "
          f"python={platform.python_version()}", flush=True)
    for _ in range(args.repetitions):
        for name in args.envs:
            wall_rate, cpu_rate, ended = time_world(gymnasium, numpy, name, args.steps)
            print(f"{name} {wall_rate:.6g} {cpu_rate:.6g} {ended}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
