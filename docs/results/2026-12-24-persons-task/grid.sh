#!/usr/bin/env bash
# Option 3 at every grid point of the hands, every person: the data the fit reads.
#
# FIT names the folder (default fit), EXTRA adds eval flags (e.g. a variant). PAUSES,
# SHARES and PEOPLE (a person or a scene's people) run a part of the grid. Cells whose
# motion report exists are skipped, so an interrupted grid goes on where it stopped.
source "$(dirname "$0")/common.sh"
FIT=${FIT:-fit}
mkdir -p "$OUT/$FIT"
for S in $SCENES; do
  for P in $(people $S); do
    case " ${PEOPLE:-$P} " in *" $P "*) ;; *) continue ;; esac
    for T in ${PAUSES:-0 0.25 0.5 0.75 1 1.5 2}; do
      for A in ${SHARES:-0 0.25 0.5 0.75 0.9 0.95 1}; do
        cell="$OUT/$FIT/$S-$P-p$T-a$A"
        [ -f "$cell.motion.json" ] && continue
        "$ADOF" eval --scene $S --options 3 --users "people:$DATA/$(folder $S)/$P" $PROTOCOL \
          --threads 1 --phase-pause $T --single-axis $A ${EXTRA:-} --log-every 0 \
          --out "$cell" --record "$cell-rec" > /dev/null
        "$ADOF" motion --json "$cell-rec" > "$cell.motion.json"
      done
    done
  done
done
