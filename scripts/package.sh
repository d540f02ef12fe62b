#!/usr/bin/env bash
# The .deb, end to end: builds it from a configured and built folder (default ./build), checks it with
# lintian, installs it with apt-get, uses the installed Poise from an empty folder as a user would (version,
# validation, a sample with the shipped model, the manual page, bash completion, desktop files through
# their validators), and removes it again, checking that nothing of it is left. Run as root, after
# ./scripts/setup.sh.
#   usage: ./scripts/package.sh [build folder]
set -euo pipefail
build=$(realpath "${1:-$(dirname "$0")/../build}")
cd "$(dirname "$0")/.."
step() { echo "package: $*" >&2; }

rm -f "$build"/poise_*.deb
(cd "$build" && cpack -G DEB >/dev/null)
debs=("$build"/poise_*.deb)
deb=${debs[0]}
step "built $(basename "$deb") ($(du -h "$deb" | cut -f1))"
dpkg-deb --field "$deb" Package Version Depends >&2
# Debian's own checks; an upload would close its ITP bug, a local package closes none
if ! report=$(lintian --fail-on error,warning --suppress-tags initial-upload-closes-no-bugs "$deb" 2>&1); then
  echo "$report" >&2
  exit 1
fi
step "lintian: no errors, no warnings"

export DEBIAN_FRONTEND=noninteractive
apt-get install -y -q "$deb" >/dev/null
installed=1
cleanup() {
  if ((installed)); then apt-get remove -y -q poise >/dev/null || true; fi
  rm -rf "$work"
}
work=$(mktemp -d)
trap cleanup EXIT
cd "$work"
unset POISE_DATA_DIR

step "poise --version: $(/usr/bin/poise --version)"
[[ $(/usr/bin/poise --version) == "poise "*" ("*")" ]]
/usr/bin/poise --no-gui scene validate table cantilever balance shelf cube >&2
/usr/bin/poise --no-gui model info all >/dev/null
/usr/bin/poise --no-gui sample table --model all --count 4 --out placements.json 2>&1 | tail -1 >&2
grep -q '"valid": true' placements.json
step "sample on the installed data: $(grep -c '"valid": true' placements.json) of 4 candidates valid"
/usr/bin/poise --no-gui simulate table --placement 0,0,2.93,0,0,0,1 --out simulated.json 2>/dev/null >/dev/null
grep -q '"verdict": "settled"' simulated.json
/usr/bin/poise --no-gui export table --format urdf --out table.urdf 2>/dev/null
step "MuJoCo run and URDF export on the installed data: ok"

man -l /usr/share/man/man1/poise.1.gz >/dev/null
grep -q "sample table --model all" <<< "$(MANWIDTH=80 man poise 2>/dev/null)"
bash --norc --noprofile -c 'source /usr/share/bash-completion/completions/poise
  COMP_WORDS=(poise --no-gui sam); COMP_CWORD=2; _poise; [[ "${COMPREPLY[*]}" == sample ]]'
step "manual page and bash completion: ok"

desktop-file-validate /usr/share/applications/io.poise.Poise.desktop
appstreamcli validate --no-net /usr/share/metainfo/io.poise.Poise.metainfo.xml >&2
for size in 16 22 24 32 48 64 128 256; do
  [[ -f /usr/share/icons/hicolor/${size}x${size}/apps/poise.png ]]
done
[[ -f /usr/share/icons/hicolor/scalable/apps/poise.svg ]]
# dpkg's triggers have rebuilt the MIME database and the desktop database: a file manager (GIO) sees
# scene and object files as such and opens them with Poise
cp /usr/share/poise/scenes/table.json table.poise.json
cp /usr/share/poise/scenes/objects/cube.json cube.poise-object.json
[[ $(gio info -a standard::content-type table.poise.json) == *"content-type: application/x-poise-scene"* ]]
[[ $(gio info -a standard::content-type cube.poise-object.json) == *"content-type: application/x-poise-object"* ]]
[[ $(gio mime application/x-poise-scene) == *"x-poise-scene"*": io.poise.Poise.desktop"* ]]  # the default application
step "desktop file, AppStream metainfo, icons and MIME type: ok"

apt-get remove -y -q poise >/dev/null
installed=0
if dpkg-query -W -f='${Status}' poise 2>/dev/null | grep -q "install ok installed"; then
  echo "package: poise is still installed after apt-get remove" >&2
  exit 1
fi
[[ ! -e /usr/bin/poise && ! -e /usr/bin/poise-full && ! -e /usr/share/poise ]]
step "removed; nothing left in /usr/bin or /usr/share/poise"
