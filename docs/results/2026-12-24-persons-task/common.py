"""Shared settings of the person's-task tables; imported by the other Python scripts.

OUT is the folder the runs wrote under (default runs/p49); the scripts run from the
repository root, as common.sh's do.
"""

import os
import pathlib

OUT = pathlib.Path(os.environ.get("OUT", "runs/p49"))
# Each scene's people, in the order the tables list them.
SCENES = {"square": ["FoP", "PbY", "sDJRPFA_100"], "spikes": ["FmP", "GmP", "YmP_K"]}
