#!/usr/bin/env bash
# Review.PageInChromium: the raters' page in Debian's headless Chromium (page_test.mjs).
#   run_page_test.sh VOICEFACE SOURCE_DIR WORK_DIR DEPS_DIR [page_test.mjs options]
# Installs playwright-core into DEPS_DIR with `npm ci` (package.json and package-lock.json
# are copied there by CMake) unless the locked version is there already. Never downloads
# a browser. Fails, saying what to install, when node, npm or chromium is missing: CI
# installs them (.ci/install-deps), so a missing one is an error, not a skip.
set -euo pipefail
voiceface=$(realpath "$1") source_dir=$(realpath "$2") work_dir=$(realpath -m "$3") deps=$(realpath "$4")
shift 4
missing() { echo "FAIL: $1 is missing: $2 (bash .ci/install-deps installs it)" >&2; exit 1; }
command -v node >/dev/null || missing node "install Node.js (Debian: nodejs)"
command -v npm >/dev/null || missing npm "install npm (Debian: npm)"
chromium=${VOICEFACE_CHROMIUM:-/usr/bin/chromium}
[ -x "$chromium" ] || missing "$chromium" "install Debian's chromium package"

locked=$(node -e 'const l = require(process.argv[1]); console.log(l.packages["node_modules/playwright-core"].version)' "$deps/package-lock.json")
installed=$(node -e 'try { console.log(require(process.argv[1]).version) } catch (e) { console.log("none") }' "$deps/node_modules/playwright-core/package.json")
if [ "$installed" != "$locked" ]; then
  echo "installing playwright-core $locked into $deps (npm ci)"
  (cd "$deps" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error) ||
    { echo "FAIL: npm ci in $deps failed: the npm registry must be reachable to install playwright-core" >&2; exit 1; }
fi
exec node "$source_dir/tests/review/page_test.mjs" "$voiceface" "$source_dir" "$work_dir" "$deps" "$@"
