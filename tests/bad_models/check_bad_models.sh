#!/usr/bin/env bash
# Runs biodyn-gen on every bad model file listed in expected.txt and checks the
# diagnostic contract: a non-zero exit that is not a crash (status < 128),
# exactly one line on stderr of the form "FILE:LINE:COL: error: MESSAGE" with
# the expected LINE:COL and a MESSAGE containing the expected substring, and
# no files written to the output folder. A fourth field gives biodyn-gen
# options. Then runs the cases of raised.txt with the options that raise the
# limit they exceed, which must be accepted.
#
#   check_bad_models.sh BIODYN_GEN_PATH
#
# Prints one line per failing case and then "N passed, M failed"; exits
# non-zero when any case failed. First checks that valid/base.yaml, the model
# every case is derived from, is accepted (counted as one case).
set -euo pipefail

if [[ $# -ne 1 ]]; then
  echo "usage: $0 BIODYN_GEN_PATH" >&2
  exit 2
fi
gen=$1
if [[ ! -x $gen ]]; then
  echo "$0: '$gen' is not an executable" >&2
  exit 2
fi
[[ $gen == */* ]] && gen=$(cd "$(dirname "$gen")" && pwd)/$(basename "$gen")

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cases=$here/cases
expected=$here/expected.txt
timeout_cmd=()
command -v timeout >/dev/null && timeout_cmd=(timeout 120)

work=$(mktemp -d "${TMPDIR:-/tmp}/bad_models.XXXXXX")
trap 'rm -rf "$work"' EXIT

passed=0
failed=0
fail() {  # fail CASE REASON [STDERR-FILE]
  local detail=""
  if [[ $# -ge 3 && -s $3 ]]; then
    detail=$(head -c 300 "$3" | tr '\n' ' ')
    detail=" [stderr: $detail]"
  fi
  echo "FAIL $1: $2$detail"
  failed=$((failed + 1))
}

trim() {  # prints $1 without leading/trailing blanks
  local s=$1
  s=${s#"${s%%[![:space:]]*}"}
  s=${s%"${s##*[![:space:]]}"}
  printf '%s' "$s"
}

expect_accepted() {  # expect_accepted LABEL DIR MODEL [OPTIONS...]: exit 0 and a .cpp written
  local label=$1 dir=$2 model=$3
  shift 3
  mkdir -p "$dir"
  local rc=0
  "${timeout_cmd[@]}" "$gen" "$model" --out "$dir/out" --quiet "$@" >"$dir/stdout" 2>"$dir/stderr" || rc=$?
  if [[ $rc -ne 0 ]]; then
    fail "$label" "rejected (exit $rc); expected it accepted" "$dir/stderr"
  elif [[ -z $(find "$dir/out" -name '*.cpp' 2>/dev/null) ]]; then
    fail "$label" "accepted but wrote no .cpp file"
  else
    passed=$((passed + 1))
  fi
}

# ----- the base model must be accepted, or every case proves nothing --------
expect_accepted "valid/base.yaml (the base of every case)" "$work/base" "$here/valid/base.yaml"

# ----- an output folder that cannot take the outputs: one line, nothing written -
for kind in folder-in-the-way not-a-folder; do
  dir=$work/outputs-$kind
  mkdir -p "$dir"
  if [[ $kind == folder-in-the-way ]]; then
    mkdir -p "$dir/out/base.cpp"
    want="cannot write $dir/out/base.cpp: a folder of that name is in the way"
  else
    echo "a file" >"$dir/out"
    want="cannot create the output folder '$dir/out': it exists and is not a folder"
  fi
  rc=0
  "${timeout_cmd[@]}" "$gen" "$here/valid/base.yaml" --out "$dir/out" --quiet >"$dir/stdout" 2>"$dir/stderr" || rc=$?
  if [[ $rc -ne 1 || $(cat "$dir/stderr") != "biodyn-gen: error: $want" ]]; then
    fail "output $kind" "expected exit 1 and 'biodyn-gen: error: $want'" "$dir/stderr"
  elif [[ -e $dir/out/base.hpp ]]; then
    fail "output $kind" "wrote base.hpp although base.cpp could not be written"
  else
    passed=$((passed + 1))
  fi
done

# ----- every bad case ----------------------------------------------------------
declare -A listed=()
n=0
while IFS= read -r raw || [[ -n $raw ]]; do
  line=$(trim "$raw")
  [[ -z $line || $line == \#* ]] && continue
  IFS='|' read -r f_name f_pos f_text f_options <<<"$line"
  name=$(trim "${f_name:-}")
  pos=$(trim "${f_pos:-}")
  text=$(trim "${f_text:-}")
  read -r -a options <<<"${f_options:-}"
  if [[ -z $name || -z $pos || -z $text ]]; then
    fail "expected.txt" "malformed line: $raw"
    continue
  fi
  listed[$name]=1
  n=$((n + 1))

  path=$cases/$name
  dir=$work/case$n
  mkdir -p "$dir"
  out=$dir/out
  rc=0
  "${timeout_cmd[@]}" "$gen" "$path" --out "$out" --quiet "${options[@]}" >"$dir/stdout" 2>"$dir/stderr" || rc=$?

  if [[ $rc -eq 0 ]]; then
    fail "$name" "accepted (exit 0); expected an error" "$dir/stderr"
    continue
  fi
  if [[ $rc -ge 128 || $rc -eq 124 ]]; then
    fail "$name" "crashed or hung (exit $rc)" "$dir/stderr"
    continue
  fi
  leftovers=$(find "$dir" -mindepth 1 ! -path "$out" ! -path "$dir/stdout" ! -path "$dir/stderr" -print -quit)
  if [[ -n $leftovers ]]; then
    fail "$name" "wrote output although it failed: ${leftovers#"$dir"/}" "$dir/stderr"
    continue
  fi
  mapfile -t err <"$dir/stderr"
  if [[ ${#err[@]} -ne 1 || -z ${err[0]} ]]; then
    fail "$name" "stderr has ${#err[@]} lines; expected exactly one" "$dir/stderr"
    continue
  fi
  msg=${err[0]}
  if [[ $msg != "$path:"* ]]; then
    fail "$name" "message does not start with '$path:'" "$dir/stderr"
    continue
  fi
  rest=${msg#"$path:"}
  if [[ ! $rest =~ ^([0-9]+):([0-9]+):\ error:\ (.+)$ ]]; then
    fail "$name" "message is not of the form FILE:LINE:COL: error: MESSAGE" "$dir/stderr"
    continue
  fi
  got_line=${BASH_REMATCH[1]}
  got_col=${BASH_REMATCH[2]}
  body=${BASH_REMATCH[3]}
  if [[ $pos != "*" ]]; then
    want_line=${pos%%:*}
    want_col=${pos#*:}
    if [[ $got_line != "$want_line" || ($want_col != "*" && $got_col != "$want_col") ]]; then
      fail "$name" "points at $got_line:$got_col; expected $pos" "$dir/stderr"
      continue
    fi
  fi
  if [[ $body != *"$text"* ]]; then
    fail "$name" "message lacks \"$text\"" "$dir/stderr"
    continue
  fi
  passed=$((passed + 1))
done <"$expected"

# ----- limits raised on the command line: the same files are then accepted ----
while IFS= read -r raw || [[ -n $raw ]]; do
  line=$(trim "$raw")
  [[ -z $line || $line == \#* ]] && continue
  IFS='|' read -r f_name f_options <<<"$line"
  name=$(trim "${f_name:-}")
  read -r -a options <<<"${f_options:-}"
  listed[$name]=1
  n=$((n + 1))
  expect_accepted "$name ${options[*]} (the option raises the limit it exceeds)" "$work/case$n" "$cases/$name" \
    "${options[@]}"
done <"$here/raised.txt"

# ----- every case file must be listed -----------------------------------------
for f in "$cases"/*; do
  base=$(basename "$f")
  if [[ -z ${listed[$base]:-} ]]; then
    fail "$base" "is in cases/ but has no line in expected.txt"
  fi
done

echo "$passed passed, $failed failed"
[[ $failed -eq 0 ]]
