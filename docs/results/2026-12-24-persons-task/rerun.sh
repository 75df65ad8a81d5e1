#!/usr/bin/env bash
# Every published eval table again: the scripts of this folder in turn, under OUT.
#
# Run from the repository root. ADOF and OUT as in common.sh (OUT default runs/p51); the
# fitted hands and the plain person folds are taken from FROM (default runs/p49, where
# fit.py and models.sh wrote them), linked into OUT. Writes OUT/times.log.
set -euo pipefail
export ADOF=${ADOF:-runs/p49/adof} OUT=${OUT:-runs/p51}
FROM=${FROM:-runs/p49}
mkdir -p "$OUT"
for f in fits.json fits-hold.json square-plain spikes-plain; do
  [ -e "$OUT/$f" ] || ln -s "$(realpath "$FROM/$f")" "$OUT/$f"
done
H=docs/results/2026-12-24-persons-task
t() { local s=$SECONDS; "$@"; echo "$(date +%T) $* : $((SECONDS - s)) s" >> $OUT/times.log; }
t bash $H/published.sh
t bash $H/presets.sh
for S in square spikes; do
  t $ADOF eval --scene $S --options 2,3,4,5 --users arrow-expert,arrow-novice --episodes 200 --seed 1001 --time-limit 300 --log-every 0 --out $OUT/readme-$S > /dev/null
done
t bash $H/primary.sh
NAME=turn EXTRA=--turn-on-the-way-in t bash $H/primary.sh
NAME=hold EXTRA=--hold-without-squeezing t bash $H/primary.sh
NAME=hold-own FITS=$OUT/fits-hold.json EXTRA=--hold-without-squeezing t bash $H/primary.sh
NAME=both EXTRA=--both-boxes FITS=$H/fits-p46.json t bash $H/primary.sh
t bash $H/check.sh
CHECK=check-turn EXTRA=--turn-on-the-way-in t bash $H/check.sh
CHECK=check-hold EXTRA=--hold-without-squeezing t bash $H/check.sh
CHECK=check-turnkeep EXTRA="--turn-on-the-way-in --keep-the-persons-way" t bash $H/check.sh
TAG=learned-both EXTRA=--both-boxes t bash $H/learned.sh
TAG=learned-median-both SUMMARY=median EXTRA=--both-boxes \
  FOLDS="square:FoP:100:1 square:PbY:30:1 square:sDJRPFA_100:30:1 spikes:FmP:30:1 spikes:GmP:100:1 spikes:YmP_K:3:1" \
  t bash $H/learned.sh
t bash $H/curve.sh
echo done >> $OUT/times.log
