"""The hands' fit per held-out person: the grid point nearest the scene's two other people.

The cost of a grid point (pause T, single axis A) for held-out person P is the sum over
the scene's two other people Q of the squared differences, in points, of the input and
combined shares between the user's option-3 runs on Q's layouts (grid.sh) and Q's own
(persons.sh). P is never used. Usage: fit.py FITS_JSON (FIT names the grid's folder);
writes FITS_JSON ({person: [pause, single axis]}) and OUT/FIT.txt. On a part of the
grid (grid.sh with PAUSES or SHARES) it fits among the points run and says so.
"""

import json
import os
import pathlib
import sys

from common import OUT, SCENES

FIT = os.environ.get("FIT", "fit")
PAUSES = ["0", "0.25", "0.5", "0.75", "1", "1.5", "2"]
SHARES = ["0", "0.25", "0.5", "0.75", "0.9", "0.95", "1"]


def shares(path):
    """The input and combined shares, in points, of a motion report."""
    statistics = json.loads(path.read_text())[0]["statistics"]
    return 100 * statistics["active_share"], 100 * statistics["combined_share"]


def main():
    fits, lines = {}, ["scene held_out fitted_pause fitted_single_axis cost next_pause next_single_axis next_cost"]
    for scene, people in SCENES.items():
        person = {q: shares(OUT / f"person-{q}.json") for q in people}
        for held_out in people:
            costs = []
            for pause in PAUSES:
                for share in SHARES:
                    cells = [OUT / FIT / f"{scene}-{q}-p{pause}-a{share}.motion.json" for q in people if q != held_out]
                    if not all(cell.exists() for cell in cells):
                        continue
                    cost = 0.0
                    for q, cell in zip([q for q in people if q != held_out], cells):
                        cost += sum((u - p) ** 2 for u, p in zip(shares(cell), person[q]))
                    costs.append((cost, pause, share))
            if len(costs) < len(PAUSES) * len(SHARES):
                print(f"{held_out}: a part of the grid only ({len(costs)} points)")
            if len(costs) < 2:
                continue
            costs.sort(key=lambda c: c[0])
            (cost, pause, share), (next_cost, next_pause, next_share) = costs[0], costs[1]
            fits[held_out] = [float(pause), float(share)]
            lines.append(f"{scene} {held_out} {pause} {share} {cost:.1f} {next_pause} {next_share} {next_cost:.1f}")
    pathlib.Path(sys.argv[1]).write_text(json.dumps(fits, indent=1))
    (OUT / f"{FIT}.txt").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
