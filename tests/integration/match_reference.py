#!/usr/bin/env python3
"""match_reference.py RUN_CSV REFERENCE_CSV COLUMNS: check an exported run against a reference.

COLUMNS picks the reference's columns: "wb" (reference-line-paper2022.csv: wb_x, wb_z,
wb_pitch_deg), "ode" (its ode_* columns), "run1"/"run2" (the authors' seed logs: two header rows,
then run 1 = columns 0-6, run 2 = columns 7-13). Every row must match: |dx|, |dz| <= 1e-4 m and
|dpitch| <= 0.01 deg. Prints the worst deviations; exits 1 on any violation or a row-count
mismatch."""
import csv
import sys

TOL = {"x": 1e-4, "z": 1e-4, "pitch": 0.01}


def load_run(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return [(float(r["x"]), float(r["z"]), float(r["pitch_deg"])) for r in rows]


def load_reference(path, columns):
    with open(path) as f:
        rows = list(csv.reader(f))
    if columns in ("wb", "ode"):
        head = rows[0]
        ix, iz, ip = (head.index(f"{columns}_{c}") for c in ("x", "z", "pitch_deg"))
        body = rows[1:]
    else:
        base = 0 if columns == "run1" else 7
        ix, iz, ip = base + 1, base + 3, base + 5
        body = rows[2:]
    return [(float(r[ix]), float(r[iz]), float(r[ip])) for r in body]


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    run, ref = load_run(sys.argv[1]), load_reference(sys.argv[2], sys.argv[3])
    if len(run) != len(ref):
        print(f"FAIL: {len(run)} rows in the run, {len(ref)} in the reference")
        return 1
    worst = {k: (0.0, 0) for k in TOL}
    bad = 0
    for m, (a, b) in enumerate(zip(run, ref), start=1):
        for k, va, vb in zip(("x", "z", "pitch"), a, b):
            d = abs(va - vb)
            if d > worst[k][0]:
                worst[k] = (d, m)
            if d > TOL[k]:
                if bad < 5:
                    print(f"row {m}: |d{k}| = {d:.3g} > {TOL[k]} (run {va!r}, reference {vb!r})")
                bad += 1
    for k, (d, m) in worst.items():
        print(f"max |d{k}| = {d:.3g} at row {m} (tolerance {TOL[k]})")
    print(f"{len(run)} rows, {bad} outside tolerance")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
