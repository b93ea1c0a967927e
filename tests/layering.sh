#!/usr/bin/env bash
# Checks DESIGN.md's dependency direction on #include lines: an area may include only itself
# and the areas below it. Prints every violation and fails if there is one.
set -u
root=${1:-.}
cd "$root" || exit 2
status=0
check() {  # area, allowed-prefix regex
  local area=$1 allowed=$2
  [ -d "$area" ] || return 0
  while IFS= read -r line; do
    file=${line%%:*}
    inc=$(sed -E 's/.*#include[[:space:]]+"([^"]+)".*/\1/' <<<"${line#*:}")
    if [[ "$inc" == */* ]] && ! [[ "$inc" =~ $allowed ]]; then
      echo "layering: $file includes \"$inc\", which $area/ must not depend on"
      status=1
    fi
  done < <(grep -rnE '^[[:space:]]*#include[[:space:]]+"' "$area" --include='*.h' --include='*.hpp' \
             --include='*.cpp' --include='*.c' | sed -E 's/^([^:]+):[0-9]+:/\1:/')
}
check core '^core/'
check scheduler '^scheduler/'
check drivers '^(core|scheduler|drivers)/'
check tools/sim '^(core|scheduler|drivers|tools/sim|firmware/config|firmware/dds)/'
[ $status -eq 0 ] && echo "layering: ok"
exit $status
