#!/usr/bin/env bash
# Seeds fuzz/corpus/<target>/ from the test data and the scenes (corpus/ is not committed).
set -euo pipefail
cd "$(dirname "$0")"
data=../crates/treefire/tests/data
mkdir -p corpus/import_json corpus/import_obj corpus/import_treeqsm corpus/import_mtg corpus/scene
cp "$data"/*.json corpus/import_json/
cp "$data"/*.obj corpus/import_obj/
cp "$data"/cyl_data*.txt corpus/import_treeqsm/
cp "$data"/*.mtg corpus/import_mtg/
cp ../scenes/*.toml corpus/scene/
# The bad-input corpus is good seed material too.
if [ -d ../tests/bad_inputs ]; then
  for f in ../tests/bad_inputs/*; do
    [ -f "$f" ] || continue
    case "$f" in
      *.json) cp "$f" corpus/import_json/ ;;
      *.obj) cp "$f" corpus/import_obj/ ;;
      *.mtg) cp "$f" corpus/import_mtg/ ;;
      *.toml) cp "$f" corpus/scene/ ;;
      *cyl_data*) cp "$f" corpus/import_treeqsm/ ;;
    esac
  done
fi
