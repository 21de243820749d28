#!/usr/bin/env bash
# Renders an inspection report (report.html) to a PNG screenshot with headless Chromium, to look at it.
#   render_report.sh REPORT.html OUT.png [WIDTH] [HEIGHT]      (default 1200 x 3000 px)
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 REPORT.html OUT.png [WIDTH] [HEIGHT]" >&2
  exit 2
fi
report="$(realpath "$1")"
out="$(realpath -m "$2")"
browser="$(command -v chromium || command -v chromium-browser || true)"
if [ -z "$browser" ]; then
  echo "$0: chromium is not installed (apt-get install --no-install-recommends chromium)" >&2
  exit 1
fi
profile="$(mktemp -d)"
trap 'rm -rf "$profile"' EXIT
timeout 120 "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars --user-data-dir="$profile" \
  --window-size="${3:-1200},${4:-3000}" --screenshot="$out" "file://$report" >/dev/null 2>&1
[ -s "$out" ] && echo "$out"
