"""Reading an imrl run directory, for the figure and comparison scripts: the resolved manifest,
the CSV files (with the csv module, or with pandas for the large ones) and the host's order of
variants and seeds; and writing the scripts' files atomically, a failure named by its file. It
imports neither matplotlib nor pandas (pandas only when read_frame is
called), so a script can read while another process loads them.
"""

import csv
import gzip
import json
import os
import re
import tempfile

EVALUATION_COLUMNS = ("variant", "seed", "step", "event", "steps", "achieved")
INTRINSIC_COLUMNS = ("variant", "seed", "step", "event", "reward")
# intrinsic.csv.gz, or the uncompressed file of run directories written before it.
INTRINSIC_FILES = ("intrinsic.csv.gz", "intrinsic.csv")
INTRINSIC_BINS_FILE = "intrinsic_bins.json"

def current_umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


FILE_MODE_MASK = current_umask()


class input_error(Exception):
    """A problem with the run directory, said in one line."""


class output_error(Exception):
    """A figure or result file that cannot be written, said in one line: which file, and the
    system's reason."""


# The host's status for bad input, its writes' failures among them: the script has said in one
# line what failed, so the host adds no guess of its own (such as a missing library).
OUTPUT_ERROR_STATUS = 2


def make_output_folder(folder):
    """Makes `folder` (and its parents) unless it is there; output_error when that fails."""
    try:
        os.makedirs(folder, exist_ok=True)
    except FileExistsError:
        raise output_error(f"cannot write into {folder}: it is not a folder") from None
    except OSError as error:
        raise output_error(f"cannot make the folder {folder}: {error.strerror}") from None


def write_atomically(path, write, binary):
    """Writes `path` through a temporary file in the same folder, renamed over it: write(stream)
    fills it. A file that cannot be written (a folder that does not take new files, a full disk)
    is output_error naming `path`, not the temporary, with the system's reason."""
    folder = os.path.dirname(path)
    try:
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=f".{os.path.basename(path)}.",
                                             suffix=".tmp")
    except OSError as error:
        raise output_error(f"cannot write {path}: {error.strerror}") from None
    try:
        with (os.fdopen(handle, "wb") if binary else
              os.fdopen(handle, "w", encoding="utf-8")) as stream:
            # mkstemp makes the file private; the results get the permissions of any new file.
            os.fchmod(stream.fileno(), 0o666 & ~FILE_MODE_MASK)
            write(stream)
        os.replace(temporary, path)
    except OSError as error:
        os.unlink(temporary)
        raise output_error(f"cannot write {path}: {error.strerror}") from None
    except BaseException:
        os.unlink(temporary)
        raise


def merge_patch(target, patch):
    """RFC 7386 JSON merge patch of `patch` over `target`; neither argument is modified."""
    if not isinstance(patch, dict):
        return patch
    result = dict(target) if isinstance(target, dict) else {}
    for key, value in patch.items():
        if value is None:
            result.pop(key, None)
        else:
            result[key] = merge_patch(result.get(key), value)
    return result


def read_manifest(run_dir):
    path = os.path.join(run_dir, "manifest.resolved.json")
    if not os.path.isfile(path):
        raise input_error(f"missing {path}")
    try:
        with open(path, encoding="utf-8") as stream:
            manifest = json.load(stream)
    except (OSError, ValueError) as error:
        raise input_error(f"{path}: cannot read: {error}") from error
    if not isinstance(manifest, dict):
        raise input_error(f"{path}: expected a JSON object")
    return manifest


def open_text(path):
    """The CSV file at `path` as text, unpacked on the fly when it is gzip (a name ending in .gz)."""
    if path.endswith(".gz"):
        return gzip.open(path, "rt", encoding="utf-8", newline="")
    return open(path, encoding="utf-8", newline="")


def read_frame(path, columns, numeric):
    """The CSV at `path` (gzip when its name ends in .gz) as a pandas DataFrame of `columns` (other
    columns are ignored), read by pandas' C parser: the columns in `numeric` as float, the others as
    text (categorical, as they repeat). A file without a header or rows gives an empty frame.
    pandas is imported here, by the only readers that need it: importing it takes longer than
    reading most run directories' files."""
    import pandas as pd
    if not os.path.isfile(path):
        raise input_error(f"missing {path}")
    try:
        header = pd.read_csv(path, nrows=0).columns
    except pd.errors.EmptyDataError:
        header = None
    if header is None:
        return pd.DataFrame({name: pd.Series(dtype=float if name in numeric else "category")
                             for name in columns})
    absent = [name for name in columns if name not in header]
    if absent:
        raise input_error(f"{path}: missing column(s) {', '.join(absent)}; "
                          f"expected a header starting {','.join(columns)}")
    types = {name: float if name in numeric else "category" for name in columns}
    try:
        # round_trip: every number as Python's float() reads it, bit for bit (pandas' default
        # parser is off in the last bits), at the same speed.
        frame = pd.read_csv(path, usecols=list(columns), dtype=types, keep_default_na=False,
                            engine="c", float_precision="round_trip")
    except ValueError:
        frame = None  # a value that is not a number: found and named below
    if frame is None or frame[[name for name in columns if name in numeric]].isna().any().any():
        raise input_error(table_problem(path, columns, numeric))
    return frame[list(columns)]


def table_problem(path, columns, numeric):
    """The message naming the first field of `numeric` at `path` that is not a number, or the first
    row with too few fields."""
    try:
        read_table(path, columns, numeric)
    except input_error as error:
        return str(error)
    return f"{path}: a value is not a number"


def read_table(path, columns, numeric):
    """Rows of the CSV at `path` (gzip when its name ends in .gz) as dicts of `columns` (other
    columns are ignored): those in `numeric` as float, as Python's float() reads them, the others
    as text. A file without a header or rows gives no rows. Read with the csv module: for the
    files of a few megabytes it reads, that takes less time than importing pandas."""
    if not os.path.isfile(path):
        raise input_error(f"missing {path}")
    with open_text(path) as stream:
        reader = csv.reader(stream)
        header = next(reader, None)
        if header is None:
            return []
        absent = [name for name in columns if name not in header]
        if absent:
            raise input_error(f"{path}: missing column(s) {', '.join(absent)}; "
                              f"expected a header starting {','.join(columns)}")
        fields = [(name, header.index(name), float if name in numeric else str)
                  for name in columns]
        rows = []
        for values in reader:
            try:
                rows.append({name: kind(values[at]) for name, at, kind in fields})
            except (IndexError, ValueError):
                raise input_error(field_problem(path, reader.line_num, values, fields)) from None
        return rows


def field_problem(path, line, values, fields):
    for name, at, kind in fields:
        if at >= len(values):
            return f"{path}:{line}: a row has too few fields"
        if kind is float:
            try:
                float(values[at])
            except ValueError:
                return f"{path}:{line}: {name} is '{values[at]}', not a number"
    return f"{path}:{line}: cannot read the row"


def ordered_unique(values):
    return list(dict.fromkeys(values))


def manifest_variants(manifest):
    """The variant names the manifest runs, in the host's order: "base" (unless run_base is
    false), then the variants by name; none with a sweep, whose points the result files name."""
    if manifest.get("sweep"):
        return []
    names = [] if manifest.get("run_base", True) is False else ["base"]
    patches = manifest.get("variants")
    if isinstance(patches, dict):
        names += sorted(patches)
    return names


def manifest_seeds(manifest):
    """Seed indices as they appear in the CSVs, in the manifest's order."""
    seeds = manifest.get("seeds")
    if not isinstance(seeds, dict):
        return []
    if isinstance(seeds.get("list"), list):
        return [str(seed) for seed in seeds["list"]]
    if isinstance(seeds.get("count"), int):
        return [str(seed) for seed in range(seeds["count"])]
    return []


def variant_settings(manifest, variant):
    """The base manifest with the variant's merge patch applied."""
    patches = manifest.get("variants")
    if isinstance(patches, dict) and variant in patches:
        return merge_patch(manifest, patches[variant])
    return manifest


def positive_number(value, fallback):
    """`value` when it is a positive JSON number, else `fallback`."""
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0:
        return value
    return fallback


def file_safe(name):
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name) or "_"


def event_label(event):
    return event.replace("_", " ")
