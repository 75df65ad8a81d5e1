#!/usr/bin/env bash
# Issue 37's kept models (people balanced, symmetric) judged by the primary on options 2, 4, 5.
#
# Trains the folds (square seed 42, spikes seeds 42 and 43) with issue 36's recipe plus
# --balance-people --symmetric, then runs primary.sh with them and the primary's hands.
source "$(dirname "$0")/common.sh"
here="$(dirname "$0")"
for run in square:42 spikes:42 spikes:43; do
  S=${run%:*}
  models="$S-balsym-${run#*:}"
  SCENES=$S SEED=${run#*:} MODELS=$models EXTRA="--balance-people --symmetric" bash "$here/models.sh"
  SCENES=$S MODELS=$models NAME="var-$models" OPTIONS=2,4,5 bash "$here/primary.sh"
done
