"""The fusion of a long recording with numpy's hugepage advice on (numpy's default) and off (vgyro's
choice where the kernel compacts synchronously, :mod:`vgyro_gui.hugepages`), measured in the same run.

Each run is a fresh process (numpy reads ``NUMPY_MADVISE_HUGEPAGE`` at import), the two alternate, and
each prints its wall, user and sys time of the fusion alone (the file is read and analysed first):

    .venv/bin/python tests/benchmarks/bench_hugepages.py [--hours 8] [--repeats 2]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

FUSE_ONLY = """
import json, resource, sys, time
from vgyro_gui.core.analysis import analyze_recording
from vgyro_gui.core.fusion.recording_input import fuse_input, fusion_input
from vgyro_gui.hugepages import active_policy
from vgyro_gui.io.loader import load_recording
from vgyro_gui.workspace.terms import term_set_from
rec = load_recording(sys.argv[1])
terms = term_set_from(analyze_recording(rec), "range", recording=rec).terms
given = fusion_input(rec)
r0, t0 = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
fuse_input(given, terms=terms)
r1, t1 = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
print(json.dumps({"wall": t1 - t0, "user": r1.ru_utime - r0.ru_utime, "sys": r1.ru_stime - r0.ru_stime,
                  "policy": active_policy()}))
"""


def fuse_seconds(path: Path, advice: str) -> dict[str, float]:
    env = {**os.environ, "NUMPY_MADVISE_HUGEPAGE": advice}
    out = subprocess.run([sys.executable, "-c", FUSE_ONLY, str(path)], env=env, check=True,
                         capture_output=True, text=True).stdout  # fmt: skip
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=8.0)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    from bench_open_to_results import make_recording

    with tempfile.TemporaryDirectory() as folder:
        path = make_recording(args.hours, Path(folder))
        runs: dict[str, list[dict[str, float]]] = {"1": [], "0": []}
        for _ in range(args.repeats):
            for advice in runs:
                runs[advice].append(fuse_seconds(path, advice))
    print(f"fusion of {args.hours:g} h x 3 at 100 Hz; THP defrag policy: {runs['1'][0]['policy']}")
    for advice, label in (("1", "hugepage advice on (numpy default)"), ("0", "advice off (vgyro)")):
        cells = ", ".join(
            f"{r['wall']:.2f} s wall ({r['user']:.2f} user, {r['sys']:.2f} sys)" for r in runs[advice]
        )
        print(f"{label:>36}: {cells}")
    on, off = (statistics.median(r["wall"] for r in runs[a]) for a in ("1", "0"))
    print(f"ratio advice off / on (median wall): {off / on:.2f}")


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).parent))
    main()
