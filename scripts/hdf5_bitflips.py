#!/usr/bin/env python3
"""Single bit flips in an HDF5 file shaped like a checkpoint, read back with h5dump.

Why checkpoints are a flat file with their own checksums and not HDF5 (src/io/checkpoint/):
this measures what libhdf5 makes of one flipped bit, in its metadata (superblock, object
headers, B-trees, heaps: every byte outside the datasets' raw data) and in the raw data of a
contiguous dataset.

File: what a checkpoint of the test scene holds, as HDF5 would store it: a 96 x 96 float64
potential, 2 x 97 x 96 face velocities, 6-value per-body arrays, a few scalars as
attributes and the scene text as a string attribute (h5py defaults: contiguous layout, no
filters, libver 'earliest'; once more with libver 'latest', whose superblock and object
headers carry Jenkins checksums).

Each trial flips one bit of a fresh copy at a random offset (fixed seed) and runs
`h5dump` with a 10 s limit. Outcomes: "refused" (non-zero exit), "crashed" (killed by a
signal), "hung" (limit reached), "read" (exit 0: the damage went unnoticed).

    python3 scripts/hdf5_bitflips.py [TRIALS]      # 300 by default, about 3 minutes
"""
import os
import random
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np


def make(path, libver):
    rng = np.random.default_rng(1)
    with h5py.File(path, "w", libver=libver) as f:
        f.attrs["time"] = 0.1
        f.attrs["step"] = 4
        f.attrs["scene"] = "[domain]\ncells = [96, 96]\n" * 20
        g = f.create_group("force")
        g.create_dataset("phi", data=rng.standard_normal((96, 96)))
        m = f.create_group("mobility")
        m.create_dataset("lambda", data=rng.standard_normal((300, 2)))
        m.create_dataset("u", data=rng.standard_normal((97, 96)))
        m.create_dataset("v", data=rng.standard_normal((96, 97)))
        f.create_dataset("bodies/state", data=rng.standard_normal(6))
        f.create_dataset("stepper/evaluation", data=rng.standard_normal(12))


def raw_ranges(path):
    out = []
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                off = obj.id.get_offset()
                if off is not None:
                    out.append((off, off + obj.id.get_storage_size()))
        f.visititems(visit)
    return out


def trial(src, work, at, bit):
    shutil.copyfile(src, work)
    with open(work, "r+b") as fh:
        fh.seek(at)
        b = fh.read(1)[0]
        fh.seek(at)
        fh.write(bytes([b ^ (1 << bit)]))
    try:
        r = subprocess.run(["h5dump", work], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, timeout=10)
    except subprocess.TimeoutExpired:
        return "hung"
    if r.returncode < 0:
        return "crashed"
    return "refused" if r.returncode else "read"


def main():
    trials = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    tmp = tempfile.mkdtemp(prefix="hdf5-bitflips-")
    print(f"{'libver':8} {'region':9} {'bytes':>6} {'trials':>6} "
          f"{'refused':>7} {'crashed':>7} {'hung':>4} {'read':>5}")
    for libver in ["earliest", "latest"]:
        src = os.path.join(tmp, f"ck-{libver}.h5")
        make(src, libver)
        size = os.path.getsize(src)
        raw = raw_ranges(src)
        in_raw = lambda k: any(a <= k < b for a, b in raw)
        meta = [k for k in range(size) if not in_raw(k)]
        data = [k for k in range(size) if in_raw(k)]
        rng = random.Random(2026)
        for region, offsets, n in [("metadata", meta, trials), ("raw data", data, trials // 3)]:
            counts = {"refused": 0, "crashed": 0, "hung": 0, "read": 0}
            for _ in range(n):
                counts[trial(src, os.path.join(tmp, "work.h5"), rng.choice(offsets),
                             rng.randrange(8))] += 1
            print(f"{libver:8} {region:9} {len(offsets):6} {n:6} {counts['refused']:7} "
                  f"{counts['crashed']:7} {counts['hung']:4} {counts['read']:5}")
    shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
