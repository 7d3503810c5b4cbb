#!/usr/bin/env bash
# The package's desktop entry and AppStream metainfo pass their validators (installed by
# packaging/install-deps.sh), and the metainfo's version is the project's.
set -euo pipefail
root="$1"
version="$2"
desktop-file-validate "$root/packaging/desktop/drawerbench.desktop"
appstreamcli validate --no-net "$root/packaging/desktop/io.github.drawerbench.DrawerBench.metainfo.xml"
grep -q "<release version=\"$version\"" "$root/packaging/desktop/io.github.drawerbench.DrawerBench.metainfo.xml" ||
  { echo "the metainfo has no <release version=\"$version\">: add the release"; exit 1; }
grep -q '^Exec=drawerbench$' "$root/packaging/desktop/drawerbench.desktop"
echo "desktop entry and metainfo valid"
