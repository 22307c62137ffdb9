#!/usr/bin/env bash
# Style.sizes: no hub (issue 28 item 4). Every tracked C/C++ file under common/ and services/ has at
# most 400 lines (wc -l), every service's app (services/*/*_app.cpp, services/*/main.cpp) at most 200:
# a file that grows past it is split by what it does, not made to fit. Lists the files over and the
# largest ones.
set -uo pipefail
cd "$(dirname "$0")/../.."
mapfile -t files < <(git ls-files 'common/*.cpp' 'common/*.hpp' 'common/*.h' 'common/*.cc' \
  'services/*.cpp' 'services/*.hpp' 'services/*.h' 'services/*.cc' 2> /dev/null)
[ ${#files[@]} -gt 0 ] || { echo "Style.sizes: no sources found (not a git checkout?)"; exit 1; }
over=()
largest=0 largest_file=""
for f in "${files[@]}"; do
  n=$(wc -l < "$f")
  limit=400
  [[ "$f" =~ ^services/[^/]+/([^/]+_app\.cpp|main\.cpp)$ ]] && limit=200
  [ "$n" -gt "$limit" ] && over+=("$f: $n lines (at most $limit)")
  [ "$n" -gt "$largest" ] && largest=$n largest_file=$f
done
if [ ${#over[@]} -gt 0 ]; then
  echo "Style.sizes: ${#over[@]} of ${#files[@]} files are too long:"
  printf '  %s\n' "${over[@]}"
  exit 1
fi
echo "Style.sizes: ${#files[@]} files within their limits (the largest: $largest_file, $largest lines)"
