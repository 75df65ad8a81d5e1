#!/usr/bin/env bash
# The presets' rows with binary ADOF into OUT/presets-TAG: both scenes, all five options.
#
# Run once with the binary of the last landed commit (TAG=old) and once with this one
# (TAG=now), then `cmp` each pair of episodes.csv files: the presets must not change.
source "$(dirname "$0")/common.sh"
TAG=${TAG:-now}
for S in $SCENES; do
  "$ADOF" eval --scene $S --options 1,2,3,4,5 --users expert,novice,arrow-expert,arrow-novice \
    --episodes 20 --seed 1 --model cnn --log-every 0 --out "$OUT/presets-$TAG/$S" > /dev/null
done
