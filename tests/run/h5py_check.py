"""run.h5 read back with h5py, a second HDF5 reader, against the CSV tables
of the same scene: datasets, shapes, storage (chunked, deflated, extendible),
the columns, units and scene attributes, and every value (CSV keeps 9
significant digits). Also that lockworm run wrote the report from run.h5.

usage: h5py_check.py LOCKWORM SCENE   (exit 77: h5py or numpy missing)
"""
import csv
import json
import math
import pathlib
import subprocess
import sys
import tempfile

try:
    import h5py
    import numpy as np
except ImportError as e:
    print(f"skipped: {e} (Debian's python3-h5py and python3-numpy, for /usr/bin/python3; "
          "scripts/install-deps.sh installs them)")
    sys.exit(77)

lockworm, scene = sys.argv[1], sys.argv[2]
failures = []


def check(name, ok):
    print(("ok: " if ok else "FAIL: ") + name)
    if not ok:
        failures.append(name)


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def read_csv(file):
    with open(file, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


with tempfile.TemporaryDirectory() as work:
    work = pathlib.Path(work)
    for name, extra in (("csv", []), ("h5", ["--set", "run.format=hdf5"])):
        subprocess.run([lockworm, "run", scene, "--out", str(work / name), "-q", *extra], check=True)
    h5_dir, csv_dir = work / "h5", work / "csv"
    check("hdf5 writes no CSV tables", not list(h5_dir.glob("*.csv")))
    with h5py.File(h5_dir / "run.h5", "r") as f:
        tables = ["trajectory", "neurons", "muscles", "stimuli"]
        check("one dataset per table", sorted(f.keys()) == sorted(tables))
        resolved = json.loads((h5_dir / "scene.resolved.json").read_text())
        check("the root attribute scene is the resolved scene", json.loads(text(f.attrs["scene"])) == resolved)
        for table in tables:
            header, rows = read_csv(csv_dir / f"{table}.csv")
            ds = f[table]
            columns = [text(c) for c in ds.attrs["columns"]]
            units = [text(u) for u in ds.attrs["units"]]
            check(f"{table}: columns attribute is the CSV header", columns == header)
            check(f"{table}: a unit per column, time_s in s", len(units) == len(header) and units[0] == "s")
            check(f"{table}: chunked, shuffled, deflated, extendible",
                  ds.chunks is not None and ds.compression == "gzip" and ds.shuffle and ds.maxshape[0] is None)
            if table != "stimuli":
                expected = np.array([[float(v) for v in r] for r in rows])
                check(f"{table}: 2-D float64 of the CSV's shape {expected.shape}",
                      ds.dtype == np.float64 and ds.shape == expected.shape)
                if ds.shape == expected.shape:
                    values = ds[...]
                    check(f"{table}: values equal the CSV's to 9 significant digits",
                          bool(np.all(np.abs(values - expected) <= 5e-9 * np.abs(expected))))
                if table == "trajectory":
                    check("trajectory: node columns in m", set(units[1:]) == {"m"})
                if table == "neurons":
                    check("neurons: V in mV", set(units[1:]) == {"mV"})
            else:
                check("stimuli: one compound record per CSV row, a member per column",
                      ds.ndim == 1 and ds.shape[0] == len(rows) and list(ds.dtype.names) == header)
                records = ds[...]
                same = len(records) == len(rows)
                for record, row in zip(records, rows):
                    for name, field in zip(header, row):
                        v = record[name]
                        if isinstance(v, (bytes, str)):
                            same &= text(v) == field
                        elif isinstance(v, (np.floating, float)) and math.isnan(v):
                            same &= field == ""
                        else:
                            same &= field != "" and abs(float(v) - float(field)) <= 5e-9 * abs(float(field))
                check("stimuli: texts, integers and numbers (NaN for an empty cell) equal the CSV's", same)
    page = (h5_dir / "report.html").read_text()
    check("lockworm run writes the report from run.h5",
          '"source":"run.h5:/neurons"' in page and '"source":"run.h5:/muscles"' in page)

sys.exit(1 if failures else 0)
