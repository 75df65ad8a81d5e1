#!/usr/bin/env bash
# The curve over lambda: options 2, 4, 5 at each path weight, pooled, then adof lambda-curve.
#
# Every held-out person with the fold's model and the primary's fitted hands; lambda 0 is
# primary.sh's run (its option 3 is not read). Writes OUT/curve-S.txt and OUT/lambda-S.png.
source "$(dirname "$0")/common.sh"
here="$(dirname "$0")"
LAMBDAS=${LAMBDAS:-0.1 0.3 1 3 10 1000}
for L in $LAMBDAS; do
  NAME="curve-l$L" LAMBDA=$L OPTIONS=2,4,5 bash "$here/primary.sh"
done
for S in $SCENES; do
  "$ADOF" lambda-curve "$OUT/primary-$S-pooled" $(for L in $LAMBDAS; do echo "$OUT/curve-l$L-$S-pooled"; done) \
    --out "$OUT/lambda-$S.png" > "$OUT/curve-$S.txt"
done
