#!/usr/bin/env bash
# The check on each held-out person: option 3 on the person's layouts with the fold's hands.
#
# FITS is the fits file (default OUT/fits.json), CHECK the folder (default check), EXTRA
# adds eval flags (a variant). Each person's motion report lies beside the user's, so
# side_angle_ks is the KS distance of the user's off-side angles from the person's.
source "$(dirname "$0")/common.sh"
FITS=${FITS:-$OUT/fits.json}
CHECK=${CHECK:-check}
mkdir -p "$OUT/$CHECK"
for S in $SCENES; do
  for P in $(people $S); do
    run="$OUT/$CHECK/$S-$P"
    "$ADOF" eval --scene $S --options 3 --users "people:$DATA/$(folder $S)/$P" $PROTOCOL \
      $(hands "$FITS" $P) ${EXTRA:-} --log-every 0 --out "$run" --record "$run-rec" > /dev/null
    "$ADOF" motion --json "$DATA/$(folder $S)/$P" "$run-rec" > "$run.motion.json"
  done
done
