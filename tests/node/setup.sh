#!/usr/bin/env bash
# Installs the live tests' Node client (package.json, pinned by
# package-lock.json) into $1, default target/node-client, with `npm ci`.
# Does nothing when it is there with the same lock file. Needs node, npm and
# the npm registry. Safe to run from several processes at once.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
dir="${1:-$here/../../target/node-client}"
stamp="$dir/.package-lock.json"
mkdir -p "$(dirname "$dir")"
exec 9>"$dir.lock"
flock 9
if [ -d "$dir/node_modules" ] && cmp -s "$here/package-lock.json" "$stamp"; then
    exit 0
fi
rm -rf "$dir"
mkdir -p "$dir"
cp "$here/package.json" "$here/package-lock.json" "$dir/"
(cd "$dir" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
cp "$here/package-lock.json" "$stamp"
