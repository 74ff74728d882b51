#!/usr/bin/python3
"""Compares two directories of genu result files (validation/bit_identity.sh) bit for bit.

Every numeric dataset of every HDF5 file in the first directory must exist in the second with
the same shape and the same bytes, NaNs included; string datasets and attributes must be equal.
What a run measures of itself (wall and CPU time, provenance: the commit, host, date) is left
out, also as a row of an outcome table or a column of a sweep's outcomes. Prints one line per difference and a summary; exits 1 when anything differs.

  python3 validation/compare_results.py BEFORE_DIR AFTER_DIR
"""

import pathlib
import sys

import h5py
import numpy as np

# Datasets and attributes that describe the run rather than its result.
IGNORED = ("wall_time", "cpu_time", "provenance", "elapsed", "created", "git", "host", "date",
           "command", "version", "build")


def ignored(name):
    lower = name.lower()
    return any(word in lower for word in IGNORED)


def kept(names):
    """A mask of the names (bytes or str) that are not measures of the run."""
    return np.array([not ignored(n.decode() if isinstance(n, bytes) else str(n)) for n in names],
                    dtype=bool)


def without_run_measures(obj, name):
    """A dataset's value, with the rows or columns that name a measure of the run removed: an
    outcome table's wall_time_s row, a sweep's wall_time_s column of outcomes."""
    value = obj[()]
    if value.dtype.names and "name" in value.dtype.names:
        return value[kept(value["name"])]
    last = name.rsplit("/", 1)[-1]
    names = obj.parent.get(last + "_names") or obj.parent.get(last.rstrip("s") + "_names")
    if names is not None and value.ndim == 2 and value.shape[1] == names.shape[0]:
        return value[:, kept(names[()])]
    return value


def items(f):
    out = {}

    def visit(name, obj):
        if ignored(name):
            return
        if isinstance(obj, h5py.Dataset):
            out[name] = without_run_measures(obj, name)
        for key, value in obj.attrs.items():
            if not ignored(key):
                out[name + "@" + key] = value

    f.visititems(visit)
    for key, value in f.attrs.items():
        if not ignored(key):
            out["@" + key] = value
    return out


def same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype.kind != b.dtype.kind:
        return False
    if a.dtype.kind in "fc" or a.dtype.names:
        return a.tobytes() == b.tobytes() if not a.dtype.names else all(
            same(a[n], b[n]) for n in a.dtype.names)
    return np.array_equal(a, b)


def main(before, after):
    differences = compared = 0
    files = sorted(pathlib.Path(before).glob("*.h5"))
    if not files:
        print(f"no result files in {before}")
        return 1
    for path in files:
        other = pathlib.Path(after) / path.name
        if not other.exists():
            print(f"{path.name}: missing in {after}")
            differences += 1
            continue
        with h5py.File(path, "r") as fa, h5py.File(other, "r") as fb:
            a, b = items(fa), items(fb)
        for name in sorted(set(a) | set(b)):
            compared += 1
            if name not in a or name not in b:
                print(f"{path.name}: {name}: only in {'after' if name in b else 'before'}")
                differences += 1
            elif not same(a[name], b[name]):
                x, y = np.asarray(a[name]), np.asarray(b[name])
                detail = ""
                if x.shape == y.shape and x.dtype.kind == "f":
                    detail = f" (largest difference {np.nanmax(np.abs(x - y)):.3g})"
                print(f"{path.name}: {name}: differs{detail}")
                differences += 1
    print(f"{len(files)} files, {compared} datasets and attributes compared, "
          f"{differences} differ")
    return 1 if differences else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
