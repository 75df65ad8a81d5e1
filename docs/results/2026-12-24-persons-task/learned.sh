#!/usr/bin/env bash
# The learned intent's check again, on option 3, with each fold's published pair.
#
# The learned-intent page's runs: FOLDS (scene:person:lambda:single axis, default the
# mean's table), the pauses of the wider-grid fit (fits-p46.json here), SUMMARY (mean or
# median), EXTRA (e.g. --both-boxes, as that page ran).
source "$(dirname "$0")/common.sh"
TAG=${TAG:-learned}
mkdir -p "$OUT/$TAG"
for fold in ${FOLDS:-square:FoP:10:1 square:PbY:10:1 square:sDJRPFA_100:10:1 spikes:FmP:0.3:1 spikes:GmP:3:0.9 spikes:YmP_K:10:1}; do
  IFS=: read -r S C L A <<< "$fold"
  others=$(for P in $(people $S); do if [ $P != $C ]; then printf '%s,' "$DATA/$(folder $S)/$P"; fi; done)
  pause=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]][0])' "$(dirname "$0")/fits-p46.json" $C)
  run="$OUT/$TAG/$S-$C"
  "$ADOF" eval --scene $S --options 3 --users "people:$DATA/$(folder $S)/$C@$L" --learned-intent "${others%,}" \
    --learned-summary ${SUMMARY:-mean} \
    $PROTOCOL --phase-pause $pause --single-axis $A ${EXTRA:-} --log-every 0 --out "$run" --record "$run-rec" > /dev/null
  "$ADOF" motion --json "$DATA/$(folder $S)/$C" "$run-rec" > "$run.motion.json"
done
