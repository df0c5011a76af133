#!/bin/sh
# The 18 default learns behind the all-scenarios transfer table (README.md here): each
# shipped marine scenario, seeds 0-2. Run from the repository root. A folder whose
# best.json is a finished learn's is skipped, an interrupted one resumed, so the script
# goes on where it stopped.
set -e
for S in marine marine-classic marine-fixed marine-crosscurrent marine-harbour marine-mcm; do
  for k in 0 1 2; do
    D=docs/results/transfer/all-scenarios/learn-$S-s$k
    if [ -f "$D/best.json" ] && ! grep -q '"stopped": "interrupted"' "$D/best.json"; then
      continue
    fi
    if [ -f "$D/run.json" ]; then
      bt-search learn --resume "$D" --quiet
    else
      bt-search learn "$S" --seed "$k" --out "$D" --workers 1 --quiet
    fi
  done
done
