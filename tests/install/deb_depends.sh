#!/usr/bin/env bash
# deb_depends.sh BUILD_DIR WORK: builds the Debian packages with `cpack -G DEB` from BUILD_DIR into WORK (made
# afresh) and checks them: the auger package holds bin/auger and the cards under /usr, and its Depends name the
# package that ships each shared library bin/auger links directly. Those packages are looked up here independently
# of dpkg-shlibdeps (which wrote Depends): readelf's NEEDED entries, ldd's path of each, dpkg -S's package of it.
set -euo pipefail
build=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
if ! (cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work" >cpack.log 2>&1); then
  cat "$work/cpack.log" >&2
  exit 1
fi
deb=$(ls "$work"/auger_*.deb)
dev=$(ls "$work"/auger-dev_*.deb)
depends=$(dpkg-deb -f "$deb" Depends)
echo "auger Depends: $depends"
echo "auger Recommends: $(dpkg-deb -f "$deb" Recommends)"
echo "auger-dev Depends: $(dpkg-deb -f "$dev" Depends)"
status=0
fail() { echo "deb_depends: $*" >&2; status=1; }

dpkg-deb -c "$deb" >"$work/auger.contents"
dpkg-deb -c "$dev" >"$work/auger-dev.contents"
for f in ./usr/bin/auger ./usr/share/auger/models/studies/wheat_flour_reference/study.toml ./usr/share/doc/auger/install.md; do
  grep -q -- " $f\$" "$work/auger.contents" || fail "$(basename "$deb") lacks $f"
done
grep -q -- '/cmake/auger/augerConfig.cmake$' "$work/auger-dev.contents" || fail "$(basename "$dev") lacks augerConfig.cmake"
# The package names of Depends, one a line, without version constraints or alternatives.
depends_names=$(sed 's/([^)]*)//g; s/|/,/g' <<<"$depends" | tr ',' '\n' | tr -d ' ')

exe="$build/auger"
needed=$(readelf -d "$exe" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
[[ -n "$needed" ]] || fail "readelf found no NEEDED entry in $exe"
# ldd's path of each NEEDED library, and the paths dpkg may have registered it under (merged /usr: /lib or /usr/lib).
declare -A candidates
all=()
for soname in $needed; do
  path=$(ldd "$exe" | awk -v s="$soname" '$1 == s { print $3 }')
  [[ -n "$path" ]] || { fail "ldd does not resolve $soname"; continue; }
  real=$(readlink -f "$path")
  candidates[$soname]="$path $real /usr$path ${path#/usr} /usr$real ${real#/usr}"
  read -r -a more <<<"${candidates[$soname]}"
  all+=("${more[@]}")
done
# One dpkg -S for every path (it reads the whole database each time): lines "package[:arch]: path".
owners=$(dpkg -S "${all[@]}" 2>/dev/null | grep -v '^diversion' || true)
for soname in "${!candidates[@]}"; do
  pkg=""
  for candidate in ${candidates[$soname]}; do
    pkg=$(awk -v p="$candidate" '{ f = $NF } f == p { split($1, a, ":"); print a[1]; exit }' <<<"$owners")
    [[ -n "$pkg" ]] && break
  done
  [[ -n "$pkg" ]] || { fail "no Debian package ships ${candidates[$soname]%% *} ($soname)"; continue; }
  if grep -qxF -- "$pkg" <<<"$depends_names"; then
    echo "  $soname -> $pkg: in Depends"
  else
    fail "$soname comes from $pkg, which auger's Depends do not name"
  fi
done
exit $status
