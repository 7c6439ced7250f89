#!/usr/bin/env bash
# Installs Debian's Chromium for the headless-browser report test
# (tests/it/report.rs::report_renders_in_headless_chromium), which fails under CI=true without it.
# Source or run this from .ci/run before `cargo test`. Needs root (CI runs as root).
set -euo pipefail
if [ ! -x /usr/bin/chromium ]; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq chromium >/dev/null
fi
/usr/bin/chromium --version
