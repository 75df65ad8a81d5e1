#!/usr/bin/env bash
# The published preset tables on their own seeds: the arrow users, the oracle and expert rows.
#
# Writes OUT/pub-TAG/...: the README's and the arrow-users page's runs (seeds 1001-1200,
# 300 s) and the evaluation page's (seeds 1-100, 240 s), both scenes, one user preset per
# run of the evaluation page, the same user for every option.
source "$(dirname "$0")/common.sh"
TAG=${TAG:-now}
dir="$OUT/pub-$TAG"
run() { local name=$1; shift; "$ADOF" eval "$@" --log-every 0 --out "$dir/$name" > /dev/null; }
for S in $SCENES; do
  run "$S-arrow-cnn" --scene $S --options 2,3,4,5 --users arrow-expert,arrow-novice --episodes 200 --seed 1001 --time-limit 300 --model cnn
  run "$S-arrow-oracle" --scene $S --options 2,4,5 --users arrow-expert,arrow-novice --episodes 200 --seed 1001 --time-limit 300 --model oracle
  run "$S-expert1001-cnn" --scene $S --options 2,3,4,5 --users expert --episodes 100 --seed 1001 --time-limit 300 --model cnn
  for U in expert novice; do
    run "$S-$U-cnn" --scene $S --options 2,3,4,5 --users $U --episodes 100 --seed 1 --time-limit 240 --model cnn
    run "$S-$U-mlp" --scene $S --options 2,4,5 --users $U --episodes 100 --seed 1 --time-limit 240 --model mlp
    run "$S-$U-oracle" --scene $S --options 2,4,5 --users $U --episodes 100 --seed 1 --time-limit 240 --model oracle
  done
done
