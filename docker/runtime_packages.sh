#!/usr/bin/env bash
# Prints the Debian packages an install space runs with, one per line: the owners of the shared libraries its
# programs and libraries load (ldd, dpkg -S), plus docker/runtime-packages.txt (ROS tools, Python modules).
# Usage: docker/runtime_packages.sh PREFIX     (in the image that built PREFIX; used by docker/Dockerfile)
set -euo pipefail
prefix="$1"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export LD_LIBRARY_PATH="$prefix/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"

owner() {  # the package owning a library file; usrmerge: dpkg may list it under /lib or /usr/lib
  local f="$1" alt
  case "$f" in /usr/*) alt="${f#/usr}" ;; *) alt="/usr$f" ;; esac
  for p in "$f" "$alt" "$(readlink -f "$f")"; do
    if out="$(dpkg -S "$p" 2>/dev/null)"; then echo "${out%%:*}"; return 0; fi
  done
  echo "runtime_packages: no Debian package owns $f" >&2
  return 1
}

{
  sed -e 's/#.*//' -e 's/[[:space:]]//g' "$here/runtime-packages.txt" | grep -v '^$'
  find "$prefix" -type f \( -perm -u+x -o -name '*.so*' \) -print0 |
    while IFS= read -r -d '' f; do
      [ "$(head -c 4 "$f" | od -An -c | tr -d ' ')" = '177ELF' ] || continue
      deps="$(ldd "$f")"
      if grep -q 'not found' <<<"$deps"; then echo "runtime_packages: $f: $(grep 'not found' <<<"$deps")" >&2; exit 1; fi
      awk '$2 == "=>" && $3 ~ /^\// {print $3} $1 ~ /^\// {print $1}' <<<"$deps"
    done | sort -u | grep -v "^$prefix/" |
    while read -r lib; do owner "$lib"; done
} | sed 's/:.*//' | sort -u
