#!/usr/bin/env python3
"""Reader of fluidize level-end snapshots (format "fluidize-snapshot" version 1, src/io/snapshot.hpp).

    from snapshot import read_snapshot
    s = read_snapshot("RUN/snapshots/level_0012.snap")
    s["meta"]["q_star"], s["position"].shape, s["contact_force"][:, 1]

    /usr/bin/python3 tools/plot/snapshot.py FILE.snap     # prints the header and array shapes

Layout: 8 bytes magic b"FLZSNAP\\n", uint64 little-endian header length H, H bytes of JSON
({"format", "version", "meta", "arrays": {name: {"dtype", "shape", "offset"}}}), then the data
block; each array starts at 16 + H + offset, little-endian, row-major.
"""
import json
import struct
import sys

import numpy as np

MAGIC = b"FLZSNAP\n"


def read_snapshot(path):
    """Returns a dict: "meta" (the scalars) and one numpy array per name."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != MAGIC:
        raise ValueError(f"{path}: not a fluidize snapshot (magic {data[:8]!r})")
    (hlen,) = struct.unpack("<Q", data[8:16])
    head = json.loads(data[16:16 + hlen].decode("utf-8"))
    if head.get("format") != "fluidize-snapshot" or head.get("version") != 1:
        raise ValueError(f"{path}: format {head.get('format')} version {head.get('version')}, expected version 1")
    out = {"meta": head["meta"]}
    start = 16 + hlen
    for name, a in head["arrays"].items():
        count = int(np.prod(a["shape"])) if a["shape"] else 0
        out[name] = np.frombuffer(data, dtype=np.dtype(a["dtype"]), count=count,
                                  offset=start + a["offset"]).reshape(a["shape"])
    return out


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0)
    s = read_snapshot(sys.argv[1])
    print(json.dumps(s["meta"], indent=1, sort_keys=True))
    for k, v in s.items():
        if k != "meta":
            print(f"{k:16s} {v.dtype} {v.shape}")
