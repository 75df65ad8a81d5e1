# Shared settings of the person's-task runs; sourced by the other scripts.
#
# Run from the repository root. ADOF is the binary (default runs/p49/adof, a copy of
# target/debug/adof), DATA the reference data, OUT the folder every run writes under.
set -euo pipefail
ADOF=${ADOF:-runs/p49/adof}
DATA=${DATA:-../shared/datasets/reference-2d}
OUT=${OUT:-runs/p49}
mkdir -p "$OUT"
SCENES=${SCENES:-square spikes}
# The scene's data folder.
folder() { case $1 in square) echo Dataset_square_boxes ;; spikes) echo Dataset_boxes_with_poles ;; esac; }
# The scene's people.
people() { case $1 in square) echo FoP PbY sDJRPFA_100 ;; spikes) echo FmP GmP YmP_K ;; esac; }
# The scene's flag for training and scoring.
spikes_flag() { [ "$1" = spikes ] && echo --spikes || true; }
# Issue 36's model recipe (the shipped MLP recipe), seed SEED (default 42).
RECIPE="--input mlp --fingers --step 2 --batch-size 128 --eps 0.1 --hidden 128,128,128 --members 5 --seed ${SEED:-42} --time-limit 1500"
# The protocol: seed 1, 300 s a run, the primary (lambda 0, a bare people:PATH).
PROTOCOL="--time-limit 300 --seed 1"
# The fitted hands of person $2 from fits file $1 as eval flags.
hands() { python3 -c 'import json,sys; t,a=json.load(open(sys.argv[1]))[sys.argv[2]]; print(f"--phase-pause {t} --single-axis {a}")' "$1" "$2"; }
