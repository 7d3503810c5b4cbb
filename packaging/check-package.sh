#!/usr/bin/env bash
# The Debian package: validates the desktop entry and the AppStream metainfo, builds the .deb
# from build/<preset> (default release; build it first), installs it, and runs the installed
# drawerctl --version, drawerctl demo and drawerbench --version. CI runs it after the tests.
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
build="build/$preset"
sudo_cmd=""
[ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
[ -f "$build/CPackConfig.cmake" ] || { echo "check-package: no $build/CPackConfig.cmake; run cmake --preset $preset and build first"; exit 1; }

desktop-file-validate packaging/desktop/drawerbench.desktop
appstreamcli validate --no-net packaging/desktop/io.github.drawerbench.DrawerBench.metainfo.xml

rm -f "$build"/drawerbench_*.deb
(cd "$build" && cpack -G DEB)
deb=$(ls "$build"/drawerbench_*.deb)
echo "check-package: built $deb"
dpkg-deb --field "$deb" Package Version Depends
dpkg-deb --contents "$deb" | awk '{print $6}'
$sudo_cmd apt-get install -y --reinstall "./$deb"

/usr/bin/drawerctl --version
QT_QPA_PLATFORM=offscreen /usr/bin/drawerbench --version
appstreamcli validate --no-net /usr/share/metainfo/io.github.drawerbench.DrawerBench.metainfo.xml
desktop-file-validate /usr/share/applications/drawerbench.desktop
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$work" && /usr/bin/drawerctl demo --json > demo.json)
python3 -c "import json,sys; j=json.load(open('$work/demo.json')); print('check-package: installed drawerctl demo:', 'success' if j['success'] else 'FAILED', '-', j['comment']); sys.exit(0 if j['success'] else 1)"
