#!/usr/bin/env bash
# Do two builds of roadtrain give the same outputs, to the byte?
#
#   scripts/diff-builds.sh OLD_ROADTRAIN NEW_ROADTRAIN [WORK_DIR]
#
# Runs the same commands with both binaries — every subcommand's help, the assessment of the default vehicle, its
# stability study, a comparison of three presets, a drive through a scene, a sweep, the
# longitudinal standards, the jackknife limits, the tyre inspector, and `simulate` of every
# catalogue manoeuvre — each into a directory of its own, then compares the two trees file by
# file. Exit 0 when every file is identical, 1 with the differing files listed otherwise.
# Run it from the repository's root (it reads presets/ and scenes/).
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 OLD_ROADTRAIN NEW_ROADTRAIN [WORK_DIR]" >&2
  exit 2
fi
work="${3:-$(mktemp -d)}"
mkdir -p "$work/bin-old" "$work/bin-new"
# Both binaries under the same name, so that usage lines and messages name them alike.
cp "$1" "$work/bin-old/roadtrain"
cp "$2" "$work/bin-new/roadtrain"
old="$work/bin-old/roadtrain"
new="$work/bin-new/roadtrain"

repo="$PWD"
fmu_binary="$(dirname "$(realpath "$2")")/libroadtrain_fmu.so"
# run BIN OUT_DIR: every command once, its outputs and its terminal text under OUT_DIR; the
# outputs are named relative to OUT_DIR, so that messages naming them read alike.
run() {
  local bin="$1" out="$2"
  rm -rf "$out"
  mkdir -p "$out/simulate"
  cd "$out"
  out=.
  # The command line itself: every subcommand's help.
  "$bin" --help >"$out/help.txt" 2>&1
  for c in simulate manoeuvres assess longitudinal stability sweep compare fmu drive jackknife \
    tyre presets preset; do
    "$bin" "$c" --help >"$out/help-$c.txt" 2>&1
  done
  # Each command's terminal output is kept (the tables are part of what a user reads).
  "$bin" assess --out "$out/assess" >"$out/assess.txt" 2>&1
  "$bin" stability --out "$out/stability" >"$out/stability.txt" 2>&1
  "$bin" compare ems-truck-dolly-semitrailer tractor-semitrailer a-double --out "$out/compare" \
    >"$out/compare.txt" 2>&1
  "$bin" drive "$repo/scenes/t-junction.geojson" --path right-turn all --out "$out/drive" \
    >"$out/drive.txt" 2>&1 || echo "drive exit $?" >>"$out/drive.txt"
  "$bin" drive "$repo/scenes/roundabout.geojson" --path east-to-west all --out "$out/drive-roundabout" \
    >"$out/drive-roundabout.txt" 2>&1 || echo "drive exit $?" >>"$out/drive-roundabout.txt"
  "$bin" drive "$repo/scenes/t-junction.xodr" --path=-90,-1.75:1.75,90 all --out "$out/drive-xodr" \
    >"$out/drive-xodr.txt" 2>&1 || echo "drive exit $?" >>"$out/drive-xodr.txt"
  "$bin" drive "$repo/scenes/loading-dock.geojson" --path reverse-into-bay --reverse --speed 5 \
    --out "$out/drive-dock" >"$out/drive-dock.txt" 2>&1 || echo "drive exit $?" >>"$out/drive-dock.txt"
  "$bin" sweep --vary 'units.dolly.axles[0].x_m=2.8:3.4:0.3' --manoeuvre pbs-lane-change \
    --out "$out/sweep" >"$out/sweep.txt" 2>&1
  "$bin" longitudinal --out "$out/longitudinal.json" >"$out/longitudinal.txt" 2>&1
  "$bin" simulate --manoeuvre reverse-90-bay --out "$out/bay.csv" --animation "$out/bay.svg" \
    >"$out/bay.txt" 2>&1
  "$bin" jackknife >"$out/jackknife.txt" 2>&1
  "$bin" tyre --out "$out/tyre" >"$out/tyre.txt" 2>&1
  # The FMUs' model descriptions, with the FMU binary of the new build (if it is built beside
  # it: cargo build --release -p roadtrain-fmu), unpacked from the archives.
  if [ -f "$fmu_binary" ]; then
    for v in 2 3; do
      "$bin" fmu --fmi "$v" --binary "$fmu_binary" --out "$out/fmi$v.fmu" >"$out/fmu$v.txt" 2>&1
      python3 -c 'import sys, zipfile; sys.stdout.buffer.write(zipfile.ZipFile(sys.argv[1]).read("modelDescription.xml"))' \
        "$out/fmi$v.fmu" >"$out/fmi$v-modelDescription.xml"
      rm "$out/fmi$v.fmu"
    done
  fi
  for m in $("$bin" manoeuvres | grep -E '^[a-z0-9-]+$'); do
    "$bin" simulate --manoeuvre "$m" --out "$out/simulate/$m.csv" >"$out/simulate/$m.txt" 2>&1 \
      || echo "exit $?" >>"$out/simulate/$m.txt"
  done
  # What may differ between two runs of one build: the date a record was made and the wall
  # time a command took. Both are blanked; nothing else is touched.
  find . -type f \( -name '*.txt' -o -name '*.json' -o -name '*.html' -o -name '*.xml' \) -exec sed -i -E \
    -e 's/[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z/DATE/g' \
    -e 's/ in [0-9]+(\.[0-9]+)? s([;,.])/ in T s\2/g' \
    -e 's/ \([0-9]+(\.[0-9]+)? s\)$/ (T s)/' {} +
  cd "$repo"
}

echo "old: $1 -> $work/old"
run "$old" "$work/old"
echo "new: $2 -> $work/new"
run "$new" "$work/new"
if diff -r -q "$work/old" "$work/new"; then
  echo "identical: $(find "$work/old" -type f | wc -l) files, $(du -sh "$work/old" | cut -f1)"
else
  echo "the builds differ (above); the trees are in $work" >&2
  exit 1
fi
