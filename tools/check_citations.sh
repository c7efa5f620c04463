#!/usr/bin/env bash
# Checks that every model citation in the sources names a section of docs/MODEL.md.
#
#   bash tools/check_citations.sh [ROOT]      (ROOT: the repository root, default: the current directory)
#
# A citation is "MODEL §n" or "MODEL §n.m" (also "MODEL.md §n", "docs/MODEL.md §n"), searched in
# src/ kernels/ tests/ tools/ bench/ README.md docs/ (docs/MODEL.md itself excluded). Lists and
# ranges after the first number are followed: "MODEL §2, §4.1-4.4" cites 2, 4.1 and 4.4, and
# "MODEL §6-§8" cites 6 and 8 (only the ends of a range are checked). A section exists when
# docs/MODEL.md has a Markdown heading whose title starts with that number ("## 4. Title",
# "### 4.3 Title").
#
# It also fails on any reference left to the external specification this document replaces:
# the word PHYSICS in capitals (which covers "PHYSICS.md", "PHYSICS §n", "PHYSICS n", and JSON's
# "PHYSICS \u00a7n") or "../shared".
#
# Prints each problem as FILE:LINE: ..., and exits 1 if there is any; otherwise prints
# "check_citations: N citations, all present" (N = cited section numbers, counted per occurrence)
# and exits 0.
set -u
export LC_ALL=C

root=${1:-.}
if ! cd "$root" 2>/dev/null; then
  echo "check_citations: cannot enter '$root'" >&2
  exit 1
fi
model=docs/MODEL.md
if [[ ! -f $model ]]; then
  echo "check_citations: $model not found under $(pwd)" >&2
  exit 1
fi

scan=()
for p in src kernels tests tools bench README.md docs; do
  [[ -e $p ]] && scan+=("$p")
done

# Heading numbers of docs/MODEL.md, one per line, e.g. "4" for "## 4. Title", "4.3" for "### 4.3 Title".
headings=$(sed -nE 's/^#{1,6}[[:space:]]+([0-9]+(\.[0-9]+)*)\.?([[:space:]].*)?$/\1/p' "$model" | sort -u)

has_heading() { grep -qxF -- "$1" <<<"$headings"; }

# Drops matches in docs/MODEL.md itself and in this script, whose comments and patterns name
# what they look for (grep prints FILE:LINE:MATCH).
not_model() { grep -v -e '^docs/MODEL\.md:' -e '^tools/check_citations\.sh:' || true; }

num='[0-9]+(\.[0-9]+)*'
sep_list='[[:space:]]*(,|/|and)[[:space:]]*§'
sep_range='[[:space:]]*(-|–)[[:space:]]*§?'
cite="(docs/)?MODEL(\.md)?[[:space:]]*§$num(($sep_list|$sep_range)$num)*"

problems=0
count=0

if ((${#scan[@]})); then
  while IFS= read -r hit; do
    [[ -z $hit ]] && continue
    file=${hit%%:*}
    rest=${hit#*:}
    line=${rest%%:*}
    text=${rest#*:}
    body=${text#*§}                       # the part after the first §: numbers and separators only
    while IFS= read -r n; do
      [[ -z $n ]] && continue
      count=$((count + 1))
      if ! has_heading "$n"; then
        echo "$file:$line: cites MODEL §$n, but $model has no heading $n  [$text]"
        problems=$((problems + 1))
      fi
    done < <(grep -oE "$num" <<<"$body")
  done < <(grep -rIonE -- "$cite" "${scan[@]}" 2>/dev/null | not_model)

  while IFS= read -r hit; do
    [[ -z $hit ]] && continue
    file=${hit%%:*}
    rest=${hit#*:}
    line=${rest%%:*}
    text=${rest#*:}
    text=$(sed -E 's/^[[:space:]]+//' <<<"$text")
    echo "$file:$line: reference to the external specification left (cite docs/MODEL.md as MODEL §n): $text"
    problems=$((problems + 1))
  done < <(grep -rInE -- '\<PHYSICS\>|\.\./shared' "${scan[@]}" 2>/dev/null | not_model)
fi

if ((problems > 0)); then
  echo "check_citations: $problems problem(s) in $count citation(s)" >&2
  exit 1
fi
echo "check_citations: $count citations, all present"
exit 0
