#!/usr/bin/env bash
# Installs vp4d for C/C++ hosts:
#   PREFIX/lib/libvp4d.{a,so}, PREFIX/include/vp4d.h (C) and vp4d.hpp (C++17),
#   PREFIX/lib/pkgconfig/vp4d.pc, PREFIX/lib/cmake/vp4d/vp4dConfig{,Version}.cmake.
# Usage: bindings/install.sh [--prefix DIR] [--lib-dir DIR]
#   --prefix   where to install (default /usr/local)
#   --lib-dir  a folder that already holds libvp4d.a and libvp4d.so
#              (default: build them with `cargo build --release`)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix=/usr/local
libdir=""
while [ $# -gt 0 ]; do
  case "$1" in
    --prefix) prefix="$2"; shift 2 ;;
    --lib-dir) libdir="$2"; shift 2 ;;
    *) echo "install.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
if [ -z "$libdir" ]; then
  (cd "$root" && cargo build --release --lib)
  libdir="${CARGO_TARGET_DIR:-$root/target}/release"
fi
for f in libvp4d.a libvp4d.so; do
  [ -f "$libdir/$f" ] || { echo "install.sh: $libdir/$f not found" >&2; exit 1; }
done
version="$(sed -n 's/^version = "\(.*\)"/\1/p' "$root/Cargo.toml" | head -n 1)"
mkdir -p "$prefix/lib/pkgconfig" "$prefix/lib/cmake/vp4d" "$prefix/include"
install -m 0644 "$libdir/libvp4d.a" "$prefix/lib/"
install -m 0755 "$libdir/libvp4d.so" "$prefix/lib/"
install -m 0644 "$root/include/vp4d.h" "$root/bindings/cpp/vp4d.hpp" "$prefix/include/"
sed -e "s|@PREFIX@|$prefix|" -e "s|@VERSION@|$version|" "$root/bindings/pkg/vp4d.pc.in" > "$prefix/lib/pkgconfig/vp4d.pc"
install -m 0644 "$root/bindings/cmake/vp4dConfig.cmake" "$prefix/lib/cmake/vp4d/"
cat > "$prefix/lib/cmake/vp4d/vp4dConfigVersion.cmake" <<CMAKE
# vp4d $version: compatible with requests of the same major version (0.x: the same minor).
set(PACKAGE_VERSION "$version")
set(PACKAGE_VERSION_COMPATIBLE FALSE)
string(REPLACE "." ";" _v "\${PACKAGE_VERSION}")
string(REPLACE "." ";" _r "\${PACKAGE_FIND_VERSION}")
list(GET _v 0 _vmaj)
list(GET _v 1 _vmin)
if(PACKAGE_FIND_VERSION_COUNT GREATER 0)
  list(GET _r 0 _rmaj)
  if(_vmaj EQUAL _rmaj AND NOT PACKAGE_FIND_VERSION VERSION_GREATER PACKAGE_VERSION)
    if(_vmaj GREATER 0 OR PACKAGE_FIND_VERSION_MINOR EQUAL _vmin)
      set(PACKAGE_VERSION_COMPATIBLE TRUE)
    endif()
  endif()
else()
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
endif()
if(PACKAGE_FIND_VERSION STREQUAL PACKAGE_VERSION)
  set(PACKAGE_VERSION_EXACT TRUE)
endif()
CMAKE
echo "installed vp4d $version into $prefix"
