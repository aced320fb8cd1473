#!/usr/bin/env bash
# The project speaks of itself alone. Fails, printing file:line, the rule and the line, when a
# file under git (code, comments, CMake, scripts, docs) carries one of:
#   milestone   a milestone tag: M and a number in square brackets, or the word milestone(s)
#   issue       a ticket: issue and a number or a tag after it, "the issue", issue's
#   task        words of a task description: "as briefed", "the brief"
#   machine     words that place the code on the machine building it: the demonstrative before
#               machine, container, sandbox or kernel, a machine or host said to be shared, a
#               figure or a "no CAN" / "false" followed by the adverb of place, that adverb with a
#               colon before figures (the patterns below spell each one)
#   design      a design file outside the repository: its upper-case name (with or without the
#               .md suffix or a possessive), a design guide
#   outside     a path into the parent's sibling folder of shared references
#   abspath     an absolute path of a build machine: /work/, /home/, /root/
# The one exception is the configurable default of the reference-URDF folder for tests
# (ICUB_REFERENCE_DIR in the top CMakeLists.txt), whose tests skip with a message where it is
# absent: exactly that line is allowed. Generated model data (model/generated/*.hpp, *.urdf) and
# binary files are not scanned, nor this script and its test
# (tests/architecture/hygiene_test.sh), which name the phrases.
#
# Usage: check-hygiene.sh [ROOT]   (ROOT: a git work tree, default: this script's repository)
# Exit status: 0 clean, 1 findings, 77 ROOT is not a git work tree (ctest reports a skip).
set -uo pipefail

root="${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
if ! git -C "${root}" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  echo "SKIP: ${root} is not a git work tree (the check scans the files under git)"
  exit 77
fi

# rule name, grep flags (-i: any case), extended regular expression.
rules=(
  "milestone|-i|\[M[0-9]+\]|\<milestones?\>"
  "issue|-i|\<issue (#?[0-9]|\[)|\<issues?'s\>|\<the issue\>"
  "task|-i|\<as briefed\>|\<the brief\>"
  "machine|-i|\<this (shared |[0-9]+-core )*(machine|computer|container|sandbox)\>|\<shared (machine|host|computer)s?\>|\<the sandbox\>|\<(on|in) this kernel\>|\(this kernel\>|[0-9] ?(s|ms|us|min|x|%) here\>|\<no CAN here\>|\<(false|true) here\>"
  "machine||\<Here: "
  "design||\<DES""IGN\>"
  "design|-i|\<design guide\>"
  "outside|-i|\.\./sha""red\>|(^|[^A-Za-z0-9_./-])shared/"
  "abspath||/(work|home|root)/"
)
# This script and its test name the phrases they look for.
self_files='^(toolchain/check-hygiene\.sh|tests/architecture/hygiene_test\.sh)$'
allowed_file="CMakeLists.txt"
allowed_line='set(ICUB_REFERENCE_DIR "${CMAKE_SOURCE_DIR}/../shared/reference/icub" CACHE PATH'

# The files under git, minus generated model data and binary files (grep -I skips the latter).
mapfile -d '' files < <(git -C "${root}" ls-files -z | grep -zvE '^model/generated/.*\.(hpp|urdf)$' | grep -zvE "${self_files}")
((${#files[@]} > 0)) || { echo "check-hygiene: no files under git in ${root}"; exit 1; }

found=0
for rule in "${rules[@]}"; do
  name="${rule%%|*}"
  rest="${rule#*|}"
  flags="${rest%%|*}"
  regex="${rest#*|}"
  # shellcheck disable=SC2086  # flags is empty or one option
  while IFS= read -r hit; do
    file="${hit%%:*}"
    tail="${hit#*:}"
    line="${tail%%:*}"
    text="${tail#*:}"
    if [[ "${file}" == "${allowed_file}" && "${text}" == "${allowed_line}" ]]; then
      continue
    fi
    printf '%s:%s: [%s] %s\n' "${file}" "${line}" "${name}" "${text}"
    found=1
  done < <(cd "${root}" && printf '%s\0' "${files[@]}" | xargs -0 grep -nHIE ${flags} -e "${regex}" -- 2>/dev/null)
done

if ((found)); then
  echo "check-hygiene: the lines above speak of a milestone, an issue, the build machine or a file outside the repository; rephrase them (rules: toolchain/check-hygiene.sh)"
  exit 1
fi
echo "check-hygiene: ${#files[@]} files clean"
