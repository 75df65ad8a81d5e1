"""The people's own time per run: each run of at least 2 rows, its rows times its file's frame time.

The frame time is the file's median over frames with a pure forward command (the goal's
relative x drops by 50 px/s times it), as `adof_data::fingers::estimate_frame_time`
measures it; 1/30 s without such frames. Writes OUT/person-time.json: per person the
runs, mean and SD (n - 1) in seconds.
"""

import csv
import json
import statistics

from common import DATA, FOLDERS, OUT, SCENES


def runs_of(path):
    """The file's runs: lists of 12-value rows between rows of all zeros."""
    runs, current = [], []
    with open(path, newline="") as handle:
        rows = csv.reader(handle)
        next(rows)
        for fields in rows:
            if not fields or (len(fields) == 1 and not fields[0]):
                continue
            values = [float(v) for v in fields[:12]]
            if all(v == 0.0 for v in values):
                if current:
                    runs.append(current)
                current = []
                continue
            current.append(values)
    if current:
        runs.append(current)
    return runs


def frame_time(runs):
    """The median per-frame time over pure forward frames, as the Rust reader measures it."""
    estimates = []
    for run in runs:
        for row, after in zip(run, run[1:]):
            forward, sideways, rotation = row[0], row[1], row[2]
            if forward > 0.5 and sideways == 0.0 and rotation == 0.0:
                estimates.append((row[4] - after[4]) / (50.0 * min(forward, 1.0)))
    estimates.sort()
    if not estimates or estimates[len(estimates) // 2] <= 0.0:
        return 1.0 / 30.0
    return estimates[len(estimates) // 2]


def main():
    result = {}
    for scene, people in SCENES.items():
        folder = FOLDERS[scene]
        for person in people:
            times = []
            for path in sorted((DATA / folder / person).rglob("*.csv")):
                runs = runs_of(path)
                dt = frame_time(runs)
                times += [len(run) * dt for run in runs if len(run) >= 2]
            result[person] = {
                "runs": len(times),
                "mean_s": statistics.mean(times),
                "sd_s": statistics.stdev(times),
            }
            print(f"{person:<12} {len(times):>4} runs  {result[person]['mean_s']:.3f} s  SD {result[person]['sd_s']:.3f}")
    (OUT / "person-time.json").write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
