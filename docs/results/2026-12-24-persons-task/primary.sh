#!/usr/bin/env bash
# Options 2-5 on every held-out person's runs with the fold's model and hands, then pooled.
#
# NAME names the runs (default primary), FITS the fits file (default OUT/fits.json),
# MODELS the folds' folder per scene (default S-plain), OPTIONS the options (default
# 2,3,4,5), LAMBDA the path weight (default none: the primary, lambda 0), EXTRA adds
# eval flags (a variant or --both-boxes).
source "$(dirname "$0")/common.sh"
NAME=${NAME:-primary}
FITS=${FITS:-$OUT/fits.json}
for S in $SCENES; do
  folds=()
  for P in $(people $S); do
    run="$OUT/$NAME-$S-$P"
    "$ADOF" eval --scene $S --options ${OPTIONS:-2,3,4,5} --users "people:$DATA/$(folder $S)/$P${LAMBDA:+@$LAMBDA}" \
      --model "$OUT/${MODELS:-$S-plain}/fold-$P" $PROTOCOL $(hands "$FITS" $P) ${EXTRA:-} \
      --log-every 0 --out "$run" > /dev/null
    folds+=("$run")
  done
  "$ADOF" eval-merge --pool "${folds[@]}" --out "$OUT/$NAME-$S-pooled" > /dev/null
done
