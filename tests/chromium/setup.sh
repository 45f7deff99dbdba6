#!/usr/bin/env bash
# Makes Debian's Chromium, pinned, available for tests/it/dashboard.rs:
# installs it with apt-get when /usr/bin/chromium is missing (.ci/run does
# so first). Needs root and the Debian mirror. Safe to run from several
# processes at once.
set -euo pipefail
version="156.0.8078.149-1~deb12u1"
exec 9>/tmp/itersteer-chromium.lock
flock 9
if [ -x /usr/bin/chromium ]; then
  exit 0
fi
[ "$(id -u)" = 0 ] || { echo "chromium: not installed, and installing it needs root"; exit 1; }
command -v apt-get >/dev/null || { echo "chromium: not installed, and no apt-get to install it"; exit 1; }
apt-get update -qq
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "chromium=$version" >/dev/null
