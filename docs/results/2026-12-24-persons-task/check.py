"""The check's table: each held-out person's user on option 3 beside the person.

Reads OUT/CHECK/S-P/summary.json and S-P.motion.json (check.sh: the person's report,
with the person's time per run, then the user's); prints and writes OUT/CHECK.txt with how many people meet each target:
input, combined, turning and fingers within 5 points, off side within 5 degrees, KS at
most 0.2, time per run within one SD of the person's mean.
"""

import json
import os

from common import OUT, SCENES

CHECK = os.environ.get("CHECK", "check")
SHARES = [
    ("input", "active_share"),
    ("combined", "combined_share"),
    ("turning", "turn_in_place_share"),
    ("fingers", "finger_command_share"),
]


def main():
    met = {name: [] for name in ["input", "combined", "turning", "fingers", "off side", "KS", "time"]}
    lines = []
    for scene, people in SCENES.items():
        for p in people:
            person, user = json.loads((OUT / CHECK / f"{scene}-{p}.motion.json").read_text())
            option = json.loads((OUT / CHECK / f"{scene}-{p}" / "summary.json").read_text())["options"]["3"]
            cells = [scene, p]
            for name, key in SHARES:
                u, q = 100 * user["statistics"][key], 100 * person["statistics"][key]
                cells.append(f"{name} {u:.1f}/{q:.1f}")
                if abs(u - q) <= 5:
                    met[name].append(p)
            u, q = user["grasps"]["side_angle_deg"], person["grasps"]["side_angle_deg"]
            ks = user["side_angle_ks"]
            cells.append(f"off side {u:.1f}/{q:.1f} KS {ks:.2f}")
            if abs(u - q) <= 5:
                met["off side"].append(p)
            if ks <= 0.2:
                met["KS"].append(p)
            t = option["mean_time_s"]
            mean, sd = person["statistics"]["run_time_mean_s"], person["statistics"]["run_time_sd_s"]
            cells.append(f"time {t:.2f}/{mean:.2f} ({sd:.2f})")
            if abs(t - mean) <= sd:
                met["time"].append(p)
            cells.append(f"success {100 * option['success_rate']:.1f} %")
            lines.append("  ".join(cells))
    lines.append("")
    lines += [f"{name}: {len(who)} of 6 {' '.join(who)}" for name, who in met.items()]
    (OUT / f"{CHECK}.txt").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
