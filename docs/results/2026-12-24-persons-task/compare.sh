#!/usr/bin/env bash
# Each run folder of NEW (default runs/p51) against OLD's (default runs/p49), episodes.csv
# byte for byte; NEW/readme-S against OLD/ship-readme-S.
NEW=${NEW:-runs/p51}; OLD=$(realpath "${OLD:-runs/p49}")
cd "$NEW"
same=0; diff=0; missing=0
for f in $(find . -name episodes.csv | sort); do
  d=${f%/episodes.csv}; d=${d#./}
  case $d in readme-*) old=$OLD/ship-readme-${d#readme-} ;; *) old=$OLD/$d ;; esac
  if [ ! -f "$old/episodes.csv" ]; then echo "MISSING $d"; missing=$((missing+1));
  elif cmp -s "$f" "$old/episodes.csv"; then same=$((same+1));
  else echo "DIFF $d"; diff=$((diff+1)); fi
done
echo "identical $same, different $diff, no counterpart $missing"
