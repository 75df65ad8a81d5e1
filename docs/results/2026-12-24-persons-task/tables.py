"""The tables of a primary.sh run: pooled, per person, by phase, and the mechanism.

Usage: tables.py NAME (the runs' NAME, default primary; SCENES limits the scenes). Reads OUT/NAME-S-pooled and
OUT/NAME-S-P summary.json files; prints and writes OUT/NAME.txt. Paired tests are the
pooled summary's own (the same recorded runs on each option, p two-sided).
"""

import json
import os
import sys

from common import OUT, SCENES

PHASES = ["Approach", "Enter", "Grasp", "Carry", "Release", "BackOff"]


def summary(name):
    return json.loads((OUT / name / "summary.json").read_text())


def paired(s, a, b):
    return next(c for c in s["paired"] if c["a"] == a and c["b"] == b)


def p_text(p):
    return "< 0.0001" if p < 1e-4 else f"{p:.2g}" if p < 0.01 else f"{p:.2f}"


def main():
    name = sys.argv[1] if len(sys.argv) > 1 else "primary"
    lines = []
    scenes = os.environ.get("SCENES", "square spikes").split()
    for scene, people in SCENES.items():
        if scene not in scenes:
            continue
        s = summary(f"{name}-{scene}-pooled")
        options = sorted(s["options"])
        success = " / ".join(f"{100 * s['options'][o]['success_rate']:.1f}" for o in options)
        time = " / ".join(f"{s['options'][o]['mean_time_s']:.1f}" for o in options)
        four, five = paired(s, "4", "2"), paired(s, "5", "2")
        lines.append(
            f"{scene} pooled ({four['pairs']} runs): success {'/'.join(options)} {success} %; "
            f"time {time} s; 4/2 {four['time_ratio']:.2f} {four['mean_diff_s']:+.1f} s p {p_text(four['p'])}; "
            f"5/2 {five['time_ratio']:.2f} {five['mean_diff_s']:+.1f} s p {p_text(five['p'])}"
        )
        for p in people:
            sp = summary(f"{name}-{scene}-{p}")
            time = " / ".join(f"{sp['options'][o]['mean_time_s']:.1f}" for o in options)
            lines.append(
                f"  {p}: 4/2 {paired(sp, '4', '2')['time_ratio']:.2f} 5/2 {paired(sp, '5', '2')['time_ratio']:.2f}; time {time} s"
            )
        phases = " ".join(
            f"{phase} {s['options']['4']['phase_time_s'][phase] - s['options']['2']['phase_time_s'][phase]:+.1f}"
            for phase in PHASES
        )
        lines.append(f"  option 4 - option 2 by phase, s: {phases}")
        for o in options:
            if o == "3":
                continue
            option = s["options"][o]
            first = option.get("first_dof_share")
            lines.append(
                f"  option {o}: switches {option['mode_switches']:.1f}, approaching {option['phase_switches']['Approach']:.1f}, "
                f"waiting {100 * (option.get('switch_wait_share') or 0):.1f} %, DoF 1 "
                + (f"{100 * first:.0f} %" if first is not None else "-")
            )
    (OUT / f"{name}.txt").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
