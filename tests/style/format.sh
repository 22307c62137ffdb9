#!/usr/bin/env bash
# Style.format: every C/C++ file of the tree is as clang-format (14, the committed .clang-format)
# makes it; lists the files that are not and how to fix them. Generated code is in build/, the live
# page's JavaScript (services/monitor/web/) is not C++.
set -uo pipefail
cd "$(dirname "$0")/../.."
command -v clang-format > /dev/null || { echo "Style.format: clang-format is missing (deploy/setup.sh installs it)"; exit 1; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.c' 2> /dev/null | grep -v '^services/monitor/web/')
[ ${#files[@]} -gt 0 ] || { echo "Style.format: no sources found (not a git checkout?)"; exit 1; }
# One clang-format for all (about 1 s): each file that would change is named in its warnings.
out=$(clang-format --dry-run -Werror "${files[@]}" 2>&1)
rc=$?
mapfile -t bad < <(grep -oE '^[^: ]+\.(cpp|hpp|h|c):[0-9]+:[0-9]+: error' <<< "$out" | cut -d: -f1 | sort -u)
if [ $rc -ne 0 ] && [ ${#bad[@]} -eq 0 ]; then echo "Style.format: clang-format failed:"; echo "$out" | head -20; exit 1; fi
if [ ${#bad[@]} -gt 0 ]; then
  echo "Style.format: ${#bad[@]} of ${#files[@]} files are not formatted ($(clang-format --version | head -n 1)):"
  printf '  %s\n' "${bad[@]}"
  echo "fix: clang-format -i ${bad[*]:0:3}$([ ${#bad[@]} -gt 3 ] && echo ' ...')"
  exit 1
fi
echo "Style.format: ${#files[@]} files formatted"
