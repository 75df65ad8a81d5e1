#!/usr/bin/env bash
# The model-comparing preset tables with the balanced default: the evaluation page's and
# the arrow-users page's expert runs. Writes OUT/bal/S-RUN.
source "$(dirname "$0")/common.sh"
for S in $SCENES; do
  "$ADOF" eval --scene $S --options 2,3,4,5 --users expert --episodes 100 --seed 1001 --time-limit 300 \
    --model balanced --log-every 0 --out "$OUT/bal/$S-expert1001" > /dev/null
  for U in expert novice; do
    "$ADOF" eval --scene $S --options 2,4,5 --users $U --episodes 100 --seed 1 --time-limit 240 \
      --model balanced --log-every 0 --out "$OUT/bal/$S-$U" > /dev/null
  done
done
