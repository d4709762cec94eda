#!/usr/bin/env bash
# Outputs end to end: hostile paths are plotted and run nothing (no shell,
# every path quoted for gnuplot); names from input files stay in their
# folder; row and grid limits refuse before writing; a failed run keeps the
# earlier complete result and writes NAME.partial.*; a killed simulate or
# sweep leaves no temporaries (SIGTERM) and no child process (SIGTERM and
# SIGKILL), and an earlier result intact; one sweep per folder.
set -uo pipefail
biodyn=$(realpath "$1")
passed=0 failed=0
tmp=$(mktemp -d)
background=()
cleanup() {
  for p in "${background[@]}"; do kill -KILL "$p" 2>/dev/null; done
  wait 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
pass() { passed=$((passed + 1)); }

# bad NAME STATUS SUBSTRING -- ARGS...: exit STATUS, one stderr line containing SUBSTRING.
bad() {
  local name=$1 status=$2 substring=$3; shift 4
  "$biodyn" "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [ "$got" -ne "$status" ]; then fail "$name: exit $got, expected $status ($(head -c 300 "$tmp/err"))"; return 1; fi
  if [ "$(wc -l <"$tmp/err")" -ne 1 ]; then fail "$name: stderr has $(wc -l <"$tmp/err") lines: $(cat "$tmp/err")"; return 1; fi
  if ! grep -Fq -- "$substring" "$tmp/err"; then fail "$name: stderr '$(cat "$tmp/err")' lacks '$substring'"; return 1; fi
  pass
}
temporaries() { find "$@" -name '*.tmp*' 2>/dev/null; }
# Every descendant of process $1 (from /proc: pid and parent of each process).
descendants() {
  cat /proc/[0-9]*/stat 2>/dev/null | sed -E 's/ \(.*\) / /' |
    awk -v root="$1" '{ parent[$1] = $3 } END {
      found[root] = 1
      do { grew = 0; for (p in parent) if (!(p in found) && (parent[p] in found)) { found[p] = 1; grew = 1 } } while (grew)
      for (p in found) if (p != root) print p }'
}
# Alive: exists and is not a zombie.
alive() { [ -r "/proc/$1/stat" ] && ! sed -E 's/.*\) //' "/proc/$1/stat" 2>/dev/null | grep -q '^Z'; }
# wait_for SECONDS COMMAND...: polls COMMAND every 0.05 s.
wait_for() {
  local limit=$(($1 * 20)); shift
  for _ in $(seq 1 "$limit"); do "$@" && return 0; sleep 0.05; done
  return 1
}

# --- 1. Hostile file names: the files are written, nothing runs. ---------
work="$tmp/work"
mkdir -p "$work"
names=("o'brien" 'a`touch PWNED`b' '$(touch PWNED)' 'x"y' $'new\nline' '|touch PWNED' '<touch PWNED' '-' '@x')
for name in "${names[@]}"; do
  if (cd "$work" && "$biodyn" simulate four_bar --t-end 0.05 --out "$name.csv" >/dev/null 2>"$tmp/err") &&
    [ -s "$work/$name.csv" ] && [ "$(head -c 4 "$work/$name.png" | tail -c 3)" = "PNG" ]; then
    pass
  else
    fail "simulate --out '$name.csv': $(cat "$tmp/err")"
  fi
done
if (cd "$work" && "$biodyn" simulate bicycle_1dof --t-end 0.1 --out "anim'\`touch PWNED\`.csv" \
    --animation $'an"im\n$(touch PWNED).gif' >/dev/null 2>"$tmp/err") &&
  [ "$(head -c 6 "$work/"$'an"im\n$(touch PWNED).gif')" = "GIF89a" ]; then
  pass
else
  fail "simulate --animation with a hostile name: $(cat "$tmp/err")"
fi
if (cd "$work" && "$biodyn" study picture --out "st'udy \$(touch PWNED)" >/dev/null 2>"$tmp/err") &&
  ls "$work/st'udy \$(touch PWNED)/"*.png >/dev/null 2>&1; then
  pass
else
  fail "study --out with a hostile folder: $(cat "$tmp/err")"
fi
source "$(dirname "$0")/double_integrator.sh"  # di FILE EXTRA-YAML...
di "$work/quote.yaml" "output: \"out/it's \`touch PWNED\`\""
if (cd "$work" && "$biodyn" optimize quote.yaml --progress no >/dev/null 2>"$tmp/err") &&
  [ -s "$work/out/it's \`touch PWNED\`.png" ] && [ -s "$work/out/it's \`touch PWNED\`.json" ]; then
  pass
else
  fail "optimize with a hostile output: $(cat "$tmp/err")"
fi
if [ -n "$(find "$tmp" -name PWNED)" ]; then fail "a file name ran a command: $(find "$tmp" -name PWNED)"; else pass; fi
[ -z "$(temporaries "$work")" ] && pass || fail "temporaries left: $(temporaries "$work")"

# --- 2. Names from input files stay in their folder. ---------------------
sweep_named() { printf 'name: %s\nsimulate: bicycle_1dof\ngrid:\n  d: [0.6]\n' "$2" >"$work/$1.yaml"; }
sweep_named up "../../x"
(cd "$work" && bad sweep_name_up 1 "up.yaml:1:7: error: name '../../x' has a '..' component" -- sweep up.yaml)
sweep_named abs "/tmp/biodyn_x"
(cd "$work" && bad sweep_name_absolute 1 "name '/tmp/biodyn_x' is an absolute path" -- sweep abs.yaml)
sweep_named slash "a/b"
(cd "$work" && bad sweep_name_slash 1 "name 'a/b' contains '/'" -- sweep slash.yaml)
if [ -e "$work/results" ] || [ -e "$tmp/x" ] || [ -e /tmp/biodyn_x ]; then fail "a refused sweep name created a folder"; else pass; fi
di "$work/up.yaml" "output: ../../escaped"
(cd "$work" && bad problem_output_up 1 "up.yaml: output: '../../escaped' has a '..' component" -- optimize up.yaml)
di "$work/abs.yaml" "output: /tmp/biodyn_escaped"
(cd "$work" && bad problem_output_absolute 1 "output: '/tmp/biodyn_escaped' is an absolute path" -- optimize abs.yaml)

# --- 3. Limits before work. ----------------------------------------------
lim="$tmp/limits"
mkdir -p "$lim"
bad rows_t_end 1 "would write 1e+14 rows, over the limit of 1000000 (--max-rows N raises it)" -- \
  simulate four_bar --t-end 1e12 --out "$lim/a.csv"
bad rows_interval 1 "over the limit of 1000000" -- simulate four_bar --t-end 1 --interval 1e-300 --out "$lim/a.csv"
bad rows_option 1 "over the limit of 50" -- simulate four_bar --t-end 1 --max-rows 50 --out "$lim/a.csv"
bad rows_bad_option 1 "--max-rows must be a whole number >= 1" -- simulate four_bar --t-end 1 --max-rows 0.5 \
  --out "$lim/a.csv"
if "$biodyn" simulate four_bar --t-end 1 --max-rows 101 --out "$lim/ok.csv" >/dev/null 2>"$tmp/err" &&
  [ "$(wc -l <"$lim/ok.csv")" -eq 102 ]; then pass; else fail "--max-rows 101 for 101 rows: $(cat "$tmp/err")"; fi
[ -z "$(ls "$lim" | grep -v '^ok\.')" ] && pass || fail "a refused run wrote files: $(ls "$lim")"
# 110 bytes, 10^7 points: refused before the folder exists.
printf 'simulate: bicycle_1dof\ngrid:\n  d: {from: 0.5, to: 0.6, count: 1000}\n  xi: {from: 0, to: 1, count: 10000}\n' \
  >"$lim/huge.yaml"
bad sweep_points 1 "huge.yaml:3:3: error: the grid has over 100000 points (the limit; --max-points N raises it)" -- \
  sweep "$lim/huge.yaml" --out "$lim/huge"
[ -e "$lim/huge" ] && fail "the refused sweep created its folder" || pass
printf 'simulate: bicycle_1dof\nfixed: {t_end: 0.02}\ngrid:\n  d: [0.6, 0.61, 0.62]\n' >"$lim/three.yaml"
bad sweep_max_points 1 "over 2 points" -- sweep "$lim/three.yaml" --out "$lim/three" --max-points 2
printf 'simulate: bicycle_1dof\nfixed: {t_end: 0.02}\npoints: [{d: 0.6}, {d: 0.61}, {d: 0.62}]\n' >"$lim/list.yaml"
bad sweep_max_points_list 1 "points: 3 points, over the limit of 2" -- sweep "$lim/list.yaml" --out "$lim/l" --max-points 2
if "$biodyn" sweep "$lim/three.yaml" --out "$lim/three" --max-points 3 >/dev/null 2>"$tmp/err"; then
  pass
else
  fail "sweep of 3 points with --max-points 3: $(tail -1 "$tmp/err")"
fi

# --- 4. A failed run keeps the complete earlier result. ------------------
keep="$tmp/keep"
mkdir -p "$keep"
"$biodyn" simulate four_bar --t-end 0.5 --out "$keep/run.csv" >/dev/null
cp "$keep/run.csv" "$keep/ref.csv"
cp "$keep/run.png" "$keep/ref.png"
bad failed_simulate 1 "(this run's rows are in $keep/run.partial.csv; $keep/run.csv is left as it was)" -- \
  simulate four_bar --t-end 0.5 --interval 0 --max-rows 20 --out "$keep/run.csv"
if cmp -s "$keep/run.csv" "$keep/ref.csv" && cmp -s "$keep/run.png" "$keep/ref.png" &&
  [ "$(wc -l <"$keep/run.partial.csv")" -eq 21 ] && [ -z "$(temporaries "$keep")" ]; then
  pass
else
  fail "a failed simulate changed the earlier result or wrote no 20-row partial file: $(ls "$keep")"
fi
"$biodyn" simulate four_bar --t-end 0.5 --out "$keep/run.csv" >/dev/null
[ -e "$keep/run.partial.csv" ] && fail "a complete run left the stale partial file" || pass
di "$keep/di.yaml"
"$biodyn" optimize "$keep/di.yaml" --out "$keep/di" --progress no >/dev/null 2>&1
cp "$keep/di.json" "$keep/di.ref"
di "$keep/stop.yaml" "solver: {max_iterations: 2}"
"$biodyn" optimize "$keep/stop.yaml" --out "$keep/di" --progress no >/dev/null 2>&1
if cmp -s "$keep/di.json" "$keep/di.ref" && grep -q '"converged": false' "$keep/di.partial.json" &&
  /usr/bin/python3 -c "import json, sys; f = json.load(open(sys.argv[1]))['files']; assert f[0] == sys.argv[2] and f[-1] == sys.argv[1], f" \
    "$keep/di.partial.json" "$keep/di.partial.csv" && [ -s "$keep/di.partial.png" ]; then
  pass
else
  fail "a non-converged optimize replaced the earlier result: $(ls "$keep")"
fi

# --- 5. Kills. -----------------------------------------------------------
# A long simulate (a row per step), killed once it has written: SIGTERM
# leaves no temporary, and neither signal touches the earlier result.
writing() { [ -n "$(find "$keep" -name 'run.csv.tmp*' -size +100k)" ]; }
for sig in TERM KILL; do
  "$biodyn" simulate four_bar --t-end 1e8 --interval 0 --max-rows 1e12 --out "$keep/run.csv" >/dev/null 2>&1 &
  pid=$!
  background+=("$pid")
  if ! wait_for 20 writing; then
    fail "kill simulate ($sig): it wrote no temporary"
  fi
  kill -$sig $pid
  wait $pid 2>/dev/null
  status=$?
  if [ $status -ne $((128 + $(kill -l $sig))) ]; then
    fail "kill simulate ($sig): exit status $status"
  elif [ $sig = TERM ] && [ -n "$(temporaries "$keep")" ]; then
    fail "kill simulate (SIGTERM): temporaries left: $(temporaries "$keep")"
  elif ! "$biodyn" simulate four_bar --t-end 0.5 --out "$keep/again.csv" >/dev/null 2>&1 ||
    ! cmp -s <(tail -n +2 "$keep/run.csv") <(tail -n +2 "$keep/again.csv"); then
    fail "kill simulate ($sig): the earlier result changed"
  else
    pass
  fi
  rm -f "$keep"/run.csv.tmp*
done

# Killed while gnuplot draws a long animation: gnuplot goes too (SIGTERM:
# stopped by the handler; SIGKILL: it dies with its parent), and SIGTERM
# leaves no temporary.
has_child() { [ -n "$(descendants "$1")" ]; }
for sig in TERM KILL; do
  "$biodyn" simulate bicycle_1dof --t-end 10 --out "$keep/anim.csv" --animation "$keep/anim.gif" >/dev/null 2>&1 &
  pid=$!
  background+=("$pid")
  wait_for 60 has_child $pid || fail "kill during the animation ($sig): gnuplot never started"
  children=$(descendants $pid)
  kill -$sig $pid
  wait $pid 2>/dev/null
  left=""
  for c in $children; do wait_for 10 eval "! alive $c" || left="$left $c"; done
  if [ -n "$left" ]; then
    fail "kill during the animation ($sig): gnuplot left running:$left"
    kill -KILL $left 2>/dev/null
  elif [ $sig = TERM ] && [ -n "$(temporaries "$keep")" ]; then
    fail "kill during the animation (SIGTERM): temporaries left: $(temporaries "$keep")"
  elif [ -e "$keep/anim.csv" ] || [ -e "$keep/anim.gif" ]; then
    fail "kill during the animation ($sig): a result of the killed run appeared"
  else
    pass
  fi
  rm -f "$keep"/anim.*
done

# A sweep of slow points (a simulation with its gnuplot each), two at a
# time, killed while points run: every child goes, with their temporaries.
cat >"$tmp/slow.yaml" <<'EOF'
name: slow
simulate: bicycle_1dof
fixed: {t_end: 60}
grid:
  d: [0.6, 0.605, 0.61, 0.615]
EOF
running_points() { [ "$(descendants "$1" | wc -l)" -ge 2 ]; }
for sig in TERM KILL; do
  dir="$tmp/sweep_$sig"
  "$biodyn" sweep "$tmp/slow.yaml" --out "$dir" --jobs 2 >/dev/null 2>&1 &
  pid=$!
  background+=("$pid")
  wait_for 30 running_points $pid || fail "kill sweep ($sig): no points started"
  sleep 0.3
  children=$(descendants $pid)
  kill -$sig $pid
  wait $pid 2>/dev/null
  status=$?
  left=""
  for c in $children; do wait_for 10 eval "! alive $c" || left="$left $c"; done
  if [ $status -ne $((128 + $(kill -l $sig))) ]; then
    fail "kill sweep ($sig): exit status $status"
  elif [ -n "$left" ]; then
    fail "kill sweep ($sig): children left:$left"
    kill -KILL $left 2>/dev/null
  elif [ $sig = TERM ] && [ -n "$(temporaries "$dir"; find "$dir" -name '*.out')" ]; then
    fail "kill sweep (SIGTERM): temporaries left: $(temporaries "$dir")"
  elif [ -n "$(temporaries "$dir"/points/*/)" ]; then
    fail "kill sweep ($sig): the points left temporaries: $(temporaries "$dir"/points/*/)"
  else
    pass
  fi
  # The restart finishes, and clears what the killed sweep left.
  if "$biodyn" sweep "$tmp/slow.yaml" --out "$dir" --jobs 2 >/dev/null 2>"$tmp/err" &&
    [ "$(grep -c ',ok,' "$dir/table.csv")" -eq 4 ] && [ -z "$(temporaries "$dir")" ]; then
    pass
  else
    fail "restart after kill ($sig): $(tail -1 "$tmp/err") $(temporaries "$dir")"
  fi
done

# --- 6. One sweep per folder. --------------------------------------------
dir="$tmp/locked"
"$biodyn" sweep "$tmp/slow.yaml" --out "$dir" --jobs 1 >/dev/null 2>&1 &
pid=$!
background+=("$pid")
wait_for 30 running_points $pid || wait_for 10 test -d "$dir/points"
bad second_sweep 1 "$dir is in use by another sweep (process $pid); wait for it to finish or give another --out" -- \
  sweep "$tmp/slow.yaml" --out "$dir"
bad other_shard_count 1 "$dir is in use by another sweep (process $pid)" -- \
  sweep "$tmp/slow.yaml" --out "$dir" --shard 1/2
kill -TERM $pid
wait $pid 2>/dev/null
# Shards of one count share a folder.
dir="$tmp/shared"
"$biodyn" sweep "$tmp/slow.yaml" --out "$dir" --shard 1/2 --jobs 1 >/dev/null 2>"$tmp/shard1.err" &
pid=$!
background+=("$pid")
wait_for 30 running_points $pid
if "$biodyn" sweep "$tmp/slow.yaml" --out "$dir" --shard 2/2 --jobs 1 >/dev/null 2>"$tmp/shard2.err" &&
  wait $pid && "$biodyn" sweep --merge "$dir" --out "$tmp/merged.csv" 2>/dev/null &&
  [ "$(grep -c ',ok,' "$tmp/merged.csv")" -eq 4 ]; then
  pass
else
  fail "two shards in one folder: $(tail -1 "$tmp/shard1.err") $(tail -1 "$tmp/shard2.err")"
fi

echo "check_outputs: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
