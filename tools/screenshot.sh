#!/usr/bin/env bash
# Screenshot of a cefas report page in headless Chromium (Debian's `chromium` package).
#
#   tools/screenshot.sh REPORT_DIR/index.html OUT.png [WIDTHxHEIGHT]
#
# The flags keep Chromium off the network (this machine has none) and away from any existing profile.
set -euo pipefail
page="${1:?usage: tools/screenshot.sh PAGE.html OUT.png [WIDTHxHEIGHT]}"
out="${2:?usage: tools/screenshot.sh PAGE.html OUT.png [WIDTHxHEIGHT]}"
size="${3:-1280x2400}"
browser="$(command -v chromium || command -v chromium-browser || true)"
if [ -z "$browser" ]; then
  echo "chromium not found: apt-get install -y chromium" >&2
  exit 1
fi
profile="$(mktemp -d)"
trap 'rm -rf "$profile"' EXIT
abs_page="$(cd "$(dirname "$page")" && pwd)/$(basename "$page")"
abs_out="$(cd "$(dirname "$out")" 2>/dev/null && pwd || { mkdir -p "$(dirname "$out")"; cd "$(dirname "$out")" && pwd; })/$(basename "$out")"
"$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$profile" --hide-scrollbars --window-size="${size/x/,}" \
  --screenshot="$abs_out" "file://$abs_page" >/dev/null 2>&1
test -s "$abs_out"
echo "wrote $abs_out"
