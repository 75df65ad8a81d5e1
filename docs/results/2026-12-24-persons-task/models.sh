#!/usr/bin/env bash
# The plain person folds of both scenes: one model per person left out (issue 36's recipe).
source "$(dirname "$0")/common.sh"
for S in $SCENES; do
  "$ADOF" crossval --by person --data "$DATA/$(folder $S)" $(spikes_flag $S) $RECIPE \
    ${EXTRA:-} --out "$OUT/${MODELS:-$S-plain}" > "$OUT/${MODELS:-$S-plain}.log" 2>&1
done
