#!/usr/bin/env python3
"""pcdsum.py REC_DIR KIND: one line per KIND cloud written by pitsense-recorder, in stamp order:
"stamp_ns points sha256(PCD data bytes) sha256(point records sorted)". Used to compare runs
byte for byte: the last column is blind to the order of the points only (every point record
must still be bit-identical), the third is not."""
import csv, hashlib, os, sys

rec, kind = sys.argv[1], sys.argv[2]
rows = {}
path = os.path.join(rec, "clouds.csv")
if os.path.exists(path):
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["kind"] == kind:
                rows[int(r["index"])] = (int(r["stamp_ns"]), int(r["points"]))
out = []
for name in sorted(os.listdir(rec)):
    if not (name.startswith(kind + "-") and name.endswith(".pcd")):
        continue
    idx = int(name[len(kind) + 1:-4])
    data = open(os.path.join(rec, name), "rb").read()
    pos = data.find(b"\nDATA ")
    end = data.find(b"\n", pos + 1) if pos >= 0 else -1
    if end < 0:
        print(f"# {name}: no DATA line", file=sys.stderr)
        sys.exit(1)
    header = data[:end].decode("ascii", "replace")
    pts = next((int(l.split()[1]) for l in header.splitlines() if l.startswith("POINTS ")), -1)
    step = sum(int(x) * int(c) for x, c in zip(
        next(l for l in header.splitlines() if l.startswith("SIZE ")).split()[1:],
        next(l for l in header.splitlines() if l.startswith("COUNT ")).split()[1:]))
    body = data[end + 1:]
    recs = sorted(body[i:i + step] for i in range(0, len(body), step))
    stamp, npts = rows.get(idx, (-1, pts))
    out.append((stamp, npts, hashlib.sha256(body).hexdigest(), hashlib.sha256(b"".join(recs)).hexdigest()))
for row in sorted(out):
    print(*row)
