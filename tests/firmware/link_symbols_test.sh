#!/usr/bin/env bash
# The serial link library must run on a microcontroller without an OS: no allocation, no I/O, no
# clock, no maths library. So the only symbols it may take from outside itself are memcpy and memset
# (and what a sanitizer or stack protector build adds). Checks the archive CMake built.
set -euo pipefail
lib=$1
defined=$(nm --defined-only --format=posix "$lib" 2>/dev/null | awk 'NF >= 2 && $2 ~ /^[TDRBC]$/ {print $1}' | sort -u)
undefined=$(nm --undefined-only --format=posix "$lib" 2>/dev/null | awk 'NF >= 2 {print $1}' | sort -u)
outside=$(comm -23 <(echo "$undefined") <(echo "$defined") | grep -v '^$' || true)
allowed='^(memcpy|memset|memmove|__stack_chk_fail|__stack_chk_guard|_GLOBAL_OFFSET_TABLE_|__(asan|ubsan|sanitizer|sancov|msan|tsan)_.*)$'
bad=$(echo "$outside" | grep -Ev "$allowed" | grep -v '^$' || true)
if [ -n "$bad" ]; then
  echo "fogbot_link uses symbols from outside itself that a bare microcontroller may not have:"
  echo "$bad"
  exit 1
fi
echo "fogbot_link needs only: $(echo $outside)"
