#!/usr/bin/env bash
# The models check: each fold's model on the person's own rows and on the user's option 3.
#
# CHECK names the check's folder (default check); writes OUT/CHECK/S-P.score-person.json
# and S-P.score-user.json (adof score --json: L, C1, C2 on every row, no dead zone).
source "$(dirname "$0")/common.sh"
CHECK=${CHECK:-check}
for S in $SCENES; do
  for P in $(people $S); do
    model="$OUT/${MODELS:-$S-plain}/fold-$P"
    "$ADOF" score --model "$model" --data "$DATA/$(folder $S)/$P" --json > "$OUT/$CHECK/$S-$P.score-person.json"
    "$ADOF" score --model "$model" --data "$OUT/$CHECK/$S-$P-rec" --json > "$OUT/$CHECK/$S-$P.score-user.json"
  done
done
python3 - "$OUT/$CHECK" <<'PY'
import json, pathlib, sys
folder = pathlib.Path(sys.argv[1])
for person in sorted(folder.glob("*.score-person.json")):
    name = person.name.removesuffix(".score-person.json")
    p = json.loads(person.read_text())
    u = json.loads((folder / f"{name}.score-user.json").read_text())
    print(name, " ".join(f"{k} {p[k]:.3f}/{u[k]:.3f}" for k in ("L", "C1", "C2")))
PY
