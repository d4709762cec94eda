#!/usr/bin/env bash
# Bad problem, schedule and sweep files and bad command lines, each against
# the message contract (docs: guide, "one message format"): exit status 1 (2
# for a malformed command line), not a crash; nothing on stdout; exactly one
# line on stderr, either "FILE:LINE:COL: error: MESSAGE" at the expected
# place or "biodyn: error: MESSAGE", with "error:" once, no control
# characters, no library wording, MESSAGE containing the expected text; and
# no file written. The cases and what each must say are in
# bad_inputs/expected.txt; first the valid base files are run (they must
# succeed, or the cases prove nothing).
#
#   check_bad_inputs.sh BIODYN
set -uo pipefail
biodyn=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/bad_inputs" && pwd)
cases=$here/cases
work=$(mktemp -d "${TMPDIR:-/tmp}/bad_inputs.XXXXXX")
trap 'rm -rf "$work"' EXIT
passed=0 failed=0
fail() { echo "FAIL $1: $2${3:+ [stderr: $(head -c 400 "$3" | tr '\n' ' ')]}"; failed=$((failed + 1)); }
trim() { local s=$1; s=${s#"${s%%[![:space:]]*}"}; printf '%s' "${s%"${s##*[![:space:]]}"}"; }

# ----- the valid bases ----------------------------------------------------------
base() {  # base NAME ARGS...: must exit 0
  local name=$1; shift
  mkdir -p "$work/$name" && cd "$work/$name" || exit 2
  if "$biodyn" "$@" >stdout 2>stderr; then passed=$((passed + 1)); else fail "$name" "the valid base fails" stderr; fi
  cd "$work" || exit 2
}
base valid_problem optimize "$cases/valid_problem.yaml" --progress no
base valid_schedule simulate bicycle_1dof --inputs "$cases/valid_schedule.yaml" --t-end 0.1 --out x.csv
base valid_sweep sweep "$cases/valid_sweep.yaml" --jobs 1

# ----- the cases -----------------------------------------------------------------
declare -A used=()
n=0
while IFS= read -r raw || [[ -n $raw ]]; do
  line=$(trim "$raw")
  [[ -z $line || $line == \#* ]] && continue
  IFS='|' read -r f_exit f_where f_text f_args <<<"$line"
  status=$(trim "$f_exit") where=$(trim "$f_where") text=$(trim "$f_text") args_text=$(trim "$f_args")
  n=$((n + 1))
  name="line $n: $args_text"
  if [[ -z $status || -z $where || -z $text || -z $args_text ]]; then fail "$name" "malformed line in expected.txt"; continue; fi
  # @NAME is cases/NAME; the first one is the file a WHERE of LINE:COL is in.
  read -r -a words <<<"$args_text"
  args=() first=""
  for w in "${words[@]}"; do
    if [[ $w == @* ]]; then
      used[${w#@}]=1
      w=$cases/${w#@}
      [[ -z $first ]] && first=$w
    fi
    args+=("$w")
  done
  dir=$work/case$n
  mkdir -p "$dir/run" && cd "$dir/run" || exit 2
  timeout 120 "$biodyn" "${args[@]}" >"$dir/stdout" 2>"$dir/stderr"
  got=$?
  cd "$work" || exit 2
  if [[ $got -ne $status ]]; then fail "$name" "exit $got, expected $status" "$dir/stderr"; continue; fi
  if [[ -s $dir/stdout ]]; then fail "$name" "printed to stdout" "$dir/stderr"; continue; fi
  if [[ -n $(ls -A "$dir/run") ]]; then fail "$name" "wrote $(ls -A "$dir/run" | head -1) although it failed" "$dir/stderr"; continue; fi
  if [[ $(wc -l <"$dir/stderr") -ne 1 ]]; then fail "$name" "stderr has $(wc -l <"$dir/stderr") lines" "$dir/stderr"; continue; fi
  msg=$(cat "$dir/stderr")
  if LC_ALL=C grep -q '[[:cntrl:]]' <<<"$msg"; then fail "$name" "control characters in the message" "$dir/stderr"; continue; fi
  if [[ $(grep -o 'error:' <<<"$msg" | wc -l) -ne 1 ]]; then fail "$name" "'error:' not exactly once" "$dir/stderr"; continue; fi
  if grep -Eqi 'json\.exception|invalid node|bad file|basic_filebuf|yaml-cpp|bad conversion|bad subscript|internal error' <<<"$msg"; then
    fail "$name" "a library's wording" "$dir/stderr"; continue
  fi
  if [[ $where == - ]]; then
    prefix="biodyn: error: "
  else
    file=$first pos=$where
    if [[ $where == @* ]]; then
      file=${where%%:*} pos=${where#*:}
      file=$cases/${file#@}
      used[$(basename "$file")]=1
    fi
    prefix="$file:$pos: error: "
  fi
  if [[ $msg != "$prefix"* ]]; then fail "$name" "does not start with '$prefix'" "$dir/stderr"; continue; fi
  if [[ $msg != *"$text"* ]]; then fail "$name" "lacks \"$text\"" "$dir/stderr"; continue; fi
  if [[ ${#msg} -gt 500 ]]; then fail "$name" "longer than 500 characters (${#msg})" "$dir/stderr"; continue; fi
  passed=$((passed + 1))
done <"$here/expected.txt"

# Every case file is used by a line (the valid bases by the runs above).
for f in "$cases"/*; do
  b=$(basename "$f")
  [[ $b == valid_* || -n ${used[$b]:-} ]] || fail "$b" "is in cases/ but no line of expected.txt uses it"
done
echo "$passed passed, $failed failed"
[[ $failed -eq 0 ]]
