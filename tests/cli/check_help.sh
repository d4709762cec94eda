#!/usr/bin/env bash
# The command line as people expect it (issue 12 item 5): --version, every
# command's --help (its options, each with a meaning, and an example),
# biodyn-gen --help, numbers with deg and pi meaning their radian value, and
# "did you mean" for every kind of misspelled name.
#
#   check_help.sh BIODYN BIODYN_GEN PROJECT_VERSION
set -uo pipefail
biodyn=$1 gen=$2 version=$3
passed=0 failed=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*"; failed=$((failed + 1)); }

# bad NAME STATUS SUBSTRING -- ARGS...: exit STATUS, one stderr line containing SUBSTRING, empty stdout.
bad() {
  local name=$1 status=$2 substring=$3; shift 4
  "$biodyn" "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [ "$got" -ne "$status" ]; then fail "$name: exit $got, expected $status ($(head -c 300 "$tmp/err"))"; return; fi
  if [ "$(wc -l <"$tmp/err")" -ne 1 ]; then fail "$name: stderr has $(wc -l <"$tmp/err") lines"; return; fi
  if ! grep -Fq -- "$substring" "$tmp/err"; then fail "$name: stderr '$(cat "$tmp/err")' lacks '$substring'"; return; fi
  if [ -s "$tmp/out" ]; then fail "$name: printed to stdout"; return; fi
  passed=$((passed + 1))
}

# ---- versions
if out=$("$biodyn" --version 2>&1) && [[ $out == "biodyn $version "* ]]; then passed=$((passed + 1))
else fail "biodyn --version printed '$out', expected biodyn $version"; fi
if out=$("$gen" --version 2>&1) && [[ $out == *"(biodyn $version)"* ]]; then passed=$((passed + 1))
else fail "biodyn-gen --version printed '$out', expected the project version $version"; fi

# ---- help: every command, its options (exactly these), an example; exit 0
declare -A options=(
  [models]="--json --help"
  [describe]="--preset --param --degrees --json --help"
  [eval]="--q --qd --u --param --preset --degrees --json --help"
  [simulate]="--q --qd --u --inputs --t-end --until --rtol --atol --integrator --interval --max-rows --out --plot --animation --param --preset --degrees --json --help"
  [studies]="--json --help"
  [study]="--out --name --model --set --preset --param --degrees --json --help"
  [optimize]="--out --intervals --guess --repeat --progress --json --help"
  [sweep]="--out --jobs --shard --max-points --merge --help"
  [check]="--seed --samples --motions --motion-time --preset --param --degrees --json --help"
)
for command in "${!options[@]}"; do
  if ! "$biodyn" "$command" --help >"$tmp/help" 2>"$tmp/err"; then fail "$command --help: exit $?"; continue; fi
  [ -s "$tmp/err" ] && { fail "$command --help wrote to stderr"; continue; }
  grep -q "^usage: biodyn $command" "$tmp/help" || { fail "$command --help: no usage line"; continue; }
  listed=$(sed -n '/^options:/,/^$/p' "$tmp/help" | grep -oE '^  --[a-z-]+' | tr -d ' ' | sort | tr '\n' ' ')
  expected=$(tr ' ' '\n' <<<"${options[$command]}" | sort | tr '\n' ' ')
  [ "$listed" = "$expected" ] || { fail "$command --help lists '$listed', expected '$expected'"; continue; }
  # Each option line has a meaning after the option.
  if sed -n '/^options:/,/^$/p' "$tmp/help" | grep -E '^  --' | grep -vqE '^  --[a-z-]+( [^ ]+)?  +[a-z(]'; then
    fail "$command --help: an option without its meaning"; continue
  fi
  grep -qE "^  biodyn $command" <(sed -n '/^examples\?:/,$p' "$tmp/help") || { fail "$command --help: no example"; continue; }
  # The same text from `biodyn help COMMAND`.
  "$biodyn" help "$command" >"$tmp/help2" 2>&1 && cmp -s "$tmp/help" "$tmp/help2" || { fail "help $command differs"; continue; }
  passed=$((passed + 1))
done
# Every option a command's help lists is accepted by the command (not "unknown option").
for command in eval simulate describe; do
  for option in ${options[$command]}; do
    "$biodyn" "$command" "$option" x --help >/dev/null 2>"$tmp/err" || true
    if grep -q "unknown option" "$tmp/err"; then fail "$command refuses its own option $option"; fi
  done
done
"$biodyn" --help >"$tmp/usage" 2>&1 && for command in "${!options[@]}"; do
  grep -q "^  $command " "$tmp/usage" || fail "biodyn --help does not list $command"
done
if "$gen" --help >"$tmp/gen" 2>&1 && grep -q -- "--out DIR" "$tmp/gen" && grep -q "^  biodyn-gen " "$tmp/gen"; then
  passed=$((passed + 1))
else fail "biodyn-gen --help: exit or content ($(head -c 200 "$tmp/gen"))"; fi

# ---- numbers with deg and pi: the same result as the radian value
same() {  # same NAME ARGS-A... -- ARGS-B...: both succeed with identical stdout
  local name=$1; shift
  local a=() b=()
  while [ "$1" != "--" ]; do a+=("$1"); shift; done
  shift
  b=("$@")
  if ! "$biodyn" "${a[@]}" >"$tmp/a" 2>"$tmp/err"; then fail "$name: ${a[*]}: $(head -c 300 "$tmp/err")"; return; fi
  if ! "$biodyn" "${b[@]}" >"$tmp/b" 2>"$tmp/err"; then fail "$name: ${b[*]}: $(head -c 300 "$tmp/err")"; return; fi
  if ! cmp -s "$tmp/a" "$tmp/b"; then fail "$name: '${a[*]}' and '${b[*]}' differ"; return; fi
  passed=$((passed + 1))
}
rad=1.5707963267948966  # pi/2
same deg_attached eval bicycle_1dof --q theta4=90deg --json -- eval bicycle_1dof --q theta4=$rad --json
same deg_spaced eval bicycle_1dof --q "theta4=90 deg" --json -- eval bicycle_1dof --q theta4=$rad --json
same pi_over_2 eval bicycle_1dof --q theta4=pi/2 --json -- eval bicycle_1dof --q theta4=$rad --json
same degrees_flag eval bicycle_1dof --q theta4=90 --degrees --json -- eval bicycle_1dof --q theta4=$rad --json
same degrees_flag_unit eval bicycle_1dof --q theta4=pi/2 --degrees --json -- eval bicycle_1dof --q theta4=$rad --json
same rate_pi eval bicycle_1dof --qd theta4=2pi --json -- eval bicycle_1dof --qd theta4=6.283185307179586 --json
same param_deg eval bicycle_1dof --param xi=20deg --json -- eval bicycle_1dof --param xi=0.3490658503988659 --json
same input_expr eval bicycle_1dof --u "u_hl=2^3" --json -- eval bicycle_1dof --u u_hl=8 --json
same t_end simulate bicycle_1dof --qd theta4=1 --t-end pi/10 --json --out "$tmp/s1.csv" -- \
  simulate bicycle_1dof --qd theta4=1 --t-end 0.3141592653589793 --json --out "$tmp/s1.csv"
same until simulate bicycle_1dof --qd theta4=3 --until "theta4=100 deg" --json --out "$tmp/s2.csv" -- \
  simulate bicycle_1dof --qd theta4=3 --until theta4=1.7453292519943295 --json --out "$tmp/s2.csv"
# (the radian value differs from the degree one: the comparison can fail)
if "$biodyn" eval bicycle_1dof --q theta4=90 --json >"$tmp/a" 2>/dev/null &&
   "$biodyn" eval bicycle_1dof --q theta4=90deg --json >"$tmp/b" 2>/dev/null && ! cmp -s "$tmp/a" "$tmp/b"; then
  passed=$((passed + 1))
else fail "90 and 90deg gave the same result"; fi
bad bad_number 1 "--q theta4: '90 dgr' is not a finite number" -- eval bicycle_1dof --q "theta4=90 dgr"

# ---- did you mean: every kind of name
bad model 1 "unknown model 'bicycle_1dfo' (did you mean bicycle_1dof" -- eval bicycle_1dfo
bad coordinate 1 "unknown coordinate 'thet4' of model bicycle_1dof (did you mean theta4?)" -- eval bicycle_1dof --q thet4=1
bad input 1 "unknown input 'u_hx' of model bicycle_1dof (did you mean u_hl" -- eval bicycle_1dof --u u_hx=1
bad parameter 1 "unknown parameter 'xii' of model bicycle_1dof (did you mean xi" -- eval bicycle_1dof --param xii=1
bad preset 1 "unknown preset 'recumbant' of model bicycle_1dof (did you mean recumbent?)" -- eval bicycle_1dof --preset recumbant
bad until 1 "unknown coordinate or output 'thetaa4' of model bicycle_1dof (did you mean theta4" -- \
  simulate bicycle_1dof --until thetaa4=1 --out "$tmp/x.csv"
bad study 1 "unknown study 'pictur' (did you mean picture?)" -- study pictur
bad study_option 1 "unknown option 'angel'" -- study picture --out "$tmp/study" --set angel=3
bad option 2 "unknown option '--qq' of biodyn eval (did you mean --q" -- eval bicycle_1dof --qq theta4=1
bad command 2 "unknown command 'evl' (did you mean eval?)" -- evl bicycle_1dof
bad help_command 2 "unknown command 'simulat' (did you mean simulate?)" -- help simulat
printf 'inputs:\n  u_hl: {table: linear, breaks: [0, 1], valuse: [1, 2]}\n' >"$tmp/s.yaml"
bad schedule_key 1 "unknown key 'valuse' in u_hl (did you mean values?)" -- \
  simulate bicycle_1dof --t-end 0.1 --inputs "$tmp/s.yaml" --out "$tmp/x.csv"
printf 'inputs:\n  u_hl: {pd: thetaa4, kp: 1}\n' >"$tmp/s2.yaml"
bad schedule_coordinate 1 "has no coordinate 'thetaa4' (did you mean theta4" -- \
  simulate bicycle_1dof --t-end 0.1 --inputs "$tmp/s2.yaml" --out "$tmp/x.csv"
"$gen" --ouut x >"$tmp/out" 2>"$tmp/err"
if [ $? -eq 2 ] && grep -Fq "unknown option '--ouut' (did you mean --out?)" "$tmp/err"; then passed=$((passed + 1))
else fail "biodyn-gen --ouut: $(cat "$tmp/err")"; fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
