#!/usr/bin/env bash
# One-time machine set-up for bubbly: Debian packages and a LAMMPS build with the plugin loader.
# Safe to re-run: every step checks whether its result already exists and returns in seconds if so.
# Environment: BUBBLY_CACHE (default ~/.cache/bubbly) holds the LAMMPS prefix, keyed by version.
set -euo pipefail

log() { printf '[setup] %s\n' "$*" >&2; }

sudo_cmd=""
if [ "$(id -u)" -ne 0 ]; then sudo_cmd="sudo"; fi

packages=(
  build-essential cmake ninja-build pkg-config dpkg-dev clang-format
  libopenmpi-dev openmpi-bin
  trilinos-all-dev libptscotch-dev
  libeigen3-dev libhdf5-openmpi-dev libtomlplusplus-dev librandom123-dev
  libgtest-dev libcli11-dev
  python3-numpy python3-h5py python3-matplotlib
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  log "installing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -qq
  $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# --- LAMMPS from Debian's source package, same version as the binary package ---------------
cache="${BUBBLY_CACHE:-$HOME/.cache/bubbly}"
src_list=/etc/apt/sources.list.d/bubbly-deb-src.sources
if [ ! -f "$src_list" ]; then
  # the archive this machine already uses for its binary packages
  uris="$(sed -n 's/^URIs: *//p' /etc/apt/sources.list.d/debian.sources 2>/dev/null | head -n 1)"
  [ -n "$uris" ] || uris="$(awk '$1 == "deb" { for (i = 2; i <= NF; i++) if ($i ~ /:\/\//) { print $i; exit } }' \
    /etc/apt/sources.list 2>/dev/null)"
  [ -n "$uris" ] || { echo "setup: no Debian archive found in /etc/apt (debian.sources or sources.list)" >&2; exit 1; }
  log "adding deb-src entry in $src_list ($uris)"
  printf 'Types: deb-src\nURIs: %s\nSuites: bookworm bookworm-updates\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
    "$uris" | $sudo_cmd tee "$src_list" >/dev/null
  $sudo_cmd apt-get update -qq
fi

lammps_version=$(apt-cache showsrc lammps 2>/dev/null | awk '/^Version:/{print $2; exit}')
if [ -z "$lammps_version" ]; then
  log "cannot find the Debian source package 'lammps' (apt-cache showsrc lammps is empty)"
  exit 1
fi
# the prefix is keyed by the Debian version and by our patches, so a changed patch rebuilds
patch_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/lammps-patches"
patch_key=$(cat "$patch_dir"/*.patch | md5sum | cut -c1-8)
prefix="$cache/lammps-${lammps_version//[:~]/_}-$patch_key"
if [ -x "$prefix/bin/lmp" ] && [ -f "$prefix/.complete" ] && [ -f "$prefix/include/lammps-src/fmt/format.h" ]; then
  log "LAMMPS $lammps_version (patches $patch_key) found in $prefix"
else
  log "building LAMMPS $lammps_version into $prefix (a few minutes on 2 cores)"
  work="$cache/build-lammps"
  rm -rf "$work" "$prefix"
  mkdir -p "$work"
  (cd "$work" && apt-get source -qq lammps >"$work/source.log" 2>&1) \
    || { log "apt-get source lammps failed, see $work/source.log"; exit 1; }
  srcdir=$(find "$work" -maxdepth 1 -type d -name 'lammps-*' | head -n 1)
  for p in "$patch_dir"/*.patch; do
    log "applying $(basename "$p")"
    patch -d "$srcdir" -p1 --quiet <"$p"
  done
  cmake -S "$srcdir/cmake" -B "$work/build" -G Ninja \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$prefix" -DCMAKE_INSTALL_LIBDIR=lib \
    -DCMAKE_INSTALL_RPATH="$prefix/lib" -DLAMMPS_INSTALL_RPATH=on \
    -DBUILD_MPI=on -DBUILD_OMP=off -DPKG_PLUGIN=on -DLAMMPS_EXCEPTIONS=on \
    -DBUILD_SHARED_LIBS=on -DPKG_GRANULAR=on -DBUILD_TOOLS=off -DBUILD_DOC=off \
    -DWITH_JPEG=off -DWITH_PNG=off -DWITH_FFMPEG=off -DWITH_GZIP=off \
    >"$work/cmake.log" 2>&1 \
    || { log "LAMMPS configure failed, see $work/cmake.log"; tail -n 30 "$work/cmake.log" >&2; exit 1; }
  cmake --build "$work/build" -j "${BUBBLY_JOBS:-2}" >"$work/build.log" 2>&1 \
    || { log "LAMMPS build failed, see $work/build.log"; tail -n 30 "$work/build.log" >&2; exit 1; }
  cmake --install "$work/build" >"$work/install.log" 2>&1
  # the installed headers are only the library API; a plugin style needs the whole src/ set
  mkdir -p "$prefix/include/lammps-src"
  cp "$srcdir"/src/*.h "$prefix/include/lammps-src/"
  cp -r "$srcdir"/src/fmt "$prefix/include/lammps-src/"
  "$prefix/bin/lmp" -h >/dev/null || { log "the built lmp does not start"; exit 1; }
  echo "$lammps_version $patch_key" >"$prefix/.complete"
  rm -rf "$work"
  log "LAMMPS installed in $prefix"
fi
ln -sfn "$prefix" "$cache/lammps"
echo "$prefix"
