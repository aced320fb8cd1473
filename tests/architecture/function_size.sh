#!/usr/bin/env bash
# No function over 100 lines in hil/, control/ and firmware_if/: clang-tidy 14's
# readability-function-size (LineThreshold 100, the one check) on those folders' .cpp files from
# the build's compile_commands.json, their headers through the header filter. Fails listing each
# offending function as file:line: 'name' N lines.
#
# Usage: function_size.sh SOURCE_DIR BUILD_DIR [JOBS]   (JOBS: parallel clang-tidy runs, default 2)
# Exit status: 0 none over the threshold, 1 findings or a clang-tidy failure.
set -uo pipefail

src="$(cd "$1" && pwd)"
build="$(cd "$2" && pwd)"
jobs="${3:-2}"
threshold=100
folders='hil|control|firmware_if'
tidy="${CLANG_TIDY:-clang-tidy-14}"

if ! command -v "${tidy}" >/dev/null 2>&1; then
  echo "function_size: ${tidy} not found (toolchain/install-deps.sh installs clang-tidy-14)" >&2
  exit 1
fi
db="${build}/compile_commands.json"
if [[ ! -f "${db}" ]]; then
  echo "function_size: no ${db} (configure with CMAKE_EXPORT_COMPILE_COMMANDS=ON)" >&2
  exit 1
fi

# The translation units: CMake writes one "file": line per entry. Generated sources in the
# build tree are not the project's to split.
mapfile -t files < <(sed -n 's/^ *"file": "\(.*\)",\{0,1\}$/\1/p' "${db}" |
  grep -E "^${src}/(${folders})/.*\.cpp$" | grep -v "^${build}/" | sort -u)
if ((${#files[@]} == 0)); then
  echo "function_size: no ${folders//|/, } source in ${db}" >&2
  exit 1
fi

# Only the line count: the statement, branch and nesting thresholds off.
config="{Checks: '-*,readability-function-size', WarningsAsErrors: '',
  HeaderFilterRegex: '^${src}/(${folders})/',
  CheckOptions: [{key: readability-function-size.LineThreshold, value: ${threshold}},
                 {key: readability-function-size.StatementThreshold, value: -1},
                 {key: readability-function-size.BranchThreshold, value: -1},
                 {key: readability-function-size.ParameterThreshold, value: -1},
                 {key: readability-function-size.NestingThreshold, value: -1},
                 {key: readability-function-size.VariableThreshold, value: -1}]}"

out=$(mktemp)
trap 'rm -f "${out}"' EXIT
start=${SECONDS}
# One clang-tidy per file, JOBS at a time; its own exit status is non-zero only when a file
# does not compile.
printf '%s\0' "${files[@]}" |
  xargs -0 -n 1 -P "${jobs}" "${tidy}" -p "${build}" --quiet --config="${config}" >"${out}" 2>&1
rc=$?
elapsed=$((SECONDS - start))
if ((rc != 0)); then
  echo "function_size: clang-tidy failed (exit ${rc}):" >&2
  grep -E "error:" "${out}" | sort -u >&2
  exit 1
fi

# "F:L:C: warning: function 'N' exceeds ..." then "F:L:C: note: K lines including ...": a
# header's functions come once per file that includes it.
findings=$(awk -v src="${src}/" '
  / warning: function .* exceeds recommended size\/complexity thresholds/ {
    split($0, a, ":"); file = a[1]; line = a[2]
    name = $0; sub(/^.* warning: function /, "", name); sub(/ exceeds .*$/, "", name)
    next
  }
  file != "" && / note: [0-9]+ lines including whitespace and comments/ {
    n = $0; sub(/^.* note: /, "", n); sub(/ lines.*$/, "", n)
    sub("^" src, "", file)
    printf "%s:%s: %s %s lines\n", file, line, name, n
    file = ""
  }' "${out}" | sort -u -t: -k1,1 -k2,2n)

echo "function_size: ${#files[@]} files of ${folders//|/, } checked in ${elapsed} s (${jobs} jobs)"
if [[ -n "${findings}" ]]; then
  echo "function_size: $(wc -l <<<"${findings}") function(s) over ${threshold} lines; split them:"
  echo "${findings}"
  exit 1
fi
echo "function_size: no function over ${threshold} lines"
