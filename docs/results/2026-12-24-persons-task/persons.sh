#!/usr/bin/env bash
# Each person's own figures: adof motion --json on the person's folder.
source "$(dirname "$0")/common.sh"
for S in $SCENES; do
  for P in $(people $S); do
    "$ADOF" motion --json "$DATA/$(folder $S)/$P" > "$OUT/person-$P.json"
  done
done
