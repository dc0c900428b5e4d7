#!/usr/bin/env bash
# replay.html in a real browser: installs Debian's chromium (and Node.js and
# npm) when missing, installs playwright-core from the npm registry at the
# version tests/browser/package-lock.json pins, builds the release `vigil`,
# and runs tests/browser/replay.test.mjs headless (node --test).
#   tests/browser.sh
# Skips, with the reason, only where Chromium or Node.js cannot be
# installed; a page that fails to load or to play is a failure. The suite
# takes about a minute.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

skip() { echo "browser test: SKIPPED: $*"; exit 0; }

install_debian() {
  if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then
    return 1
  fi
  echo "browser test: installing $* from Debian's packages"
  export DEBIAN_FRONTEND=noninteractive
  (apt-get install -y -qq "$@" >/dev/null 2>&1) || (apt-get update -qq && apt-get install -y -qq "$@" >/dev/null)
}

chromium="${CHROMIUM:-$(command -v chromium || true)}"
if [ -z "$chromium" ]; then
  install_debian chromium || skip "Chromium is not installed and this user cannot install Debian's chromium"
  chromium="$(command -v chromium)" || skip "Debian's chromium installed no chromium command"
fi
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  install_debian nodejs npm || skip "Node.js is not installed and this user cannot install Debian's nodejs and npm"
fi
node_major="$(node -p 'process.versions.node.split(".")[0]')"
[ "$node_major" -ge 20 ] || skip "Node.js $node_major is too old for the test runner (needs 20 or later)"

cd tests/browser
if [ ! -f node_modules/playwright-core/package.json ] \
  || [ "$(node -p 'require("./node_modules/playwright-core/package.json").version')" != "$(node -p 'require("./package-lock.json").packages["node_modules/playwright-core"].version')" ]; then
  timeout 300 npm ci --no-audit --no-fund --loglevel=error || skip "npm could not install playwright-core"
fi
cd "$root"
vigil="$("$root/tests/release-bin.sh")"
echo "browser test: $("$chromium" --version 2>/dev/null | head -1), Node.js $(node --version)"
CHROMIUM="$chromium" VIGIL_BIN="$vigil" \
  timeout 600 node --test --test-concurrency=1 --test-reporter=spec tests/browser/replay.test.mjs
