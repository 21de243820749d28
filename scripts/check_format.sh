#!/usr/bin/env bash
# Checks every tracked C++/CUDA source (.h, .cpp, .cu) against .clang-format without changing anything.
# Prints each file that would change and the count; exits non-zero when any would (or clang-format is missing).
# Usage: scripts/check_format.sh          check
#        scripts/check_format.sh --fix    reformat those files in place
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export PATH="/usr/bin:/bin:$PATH"

if ! command -v clang-format >/dev/null 2>&1; then
  echo "check_format: clang-format not found (Debian package clang-format; scripts/setup.sh installs it)"
  exit 2
fi
mapfile -t files < <(git ls-files '*.h' '*.cpp' '*.cu')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  echo "check_format: formatted ${#files[@]} files"
  exit 0
fi
# One clang-format for all files (one per file is slow on a loaded machine); it names each file it would change.
out="$(clang-format --dry-run -Werror "${files[@]}" 2>&1)"
rc=$?
mapfile -t bad < <(echo "$out" | grep -oE '^[^:]+:[0-9]+:[0-9]+: error' | cut -d: -f1 | sort -u)
if [ "$rc" -ne 0 ] && [ "${#bad[@]}" -eq 0 ]; then echo "$out"; echo "check_format: clang-format failed ($rc)"; exit 2; fi
for f in "${bad[@]}"; do echo "check_format: would change $f"; done
echo "check_format: ${#bad[@]} of ${#files[@]} files would change ($(clang-format --version | head -n 1))"
[ "${#bad[@]}" -eq 0 ]
