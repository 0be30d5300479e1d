#!/usr/bin/env bash
# ParaView reader test: the checks in pvbatch (reading needs no X display),
# then a PNG of the last step rendered under xvfb-run. The picture is not
# compared, and Debian's pvbatch renders only through X (it aborts with "bad
# X server connection" now and then under Xvfb), so a failed rendering is
# reported but does not fail the test.
#  usage: run_paraview.sh READERS_DIR OUTPUT_DIR PNG
set -uo pipefail
readers=$1; out=$2; png=$3
pvbatch "$readers/read_paraview.py" "$out" 2>&1 | grep -av '^ *[0-9]* *0x' || exit 1
for attempt in 1 2; do
  if xvfb-run -a -s "-screen 0 1024x768x24" pvbatch "$readers/read_paraview.py" "$out" --png "$png" \
       > "$png.log" 2>&1; then
    echo "rendered $png"; exit 0
  fi
done
echo "warning: rendering the PNG failed twice (not compared; see $png.log)"
