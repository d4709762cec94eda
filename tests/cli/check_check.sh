#!/usr/bin/env bash
# biodyn check: every shipped model (models/*.yaml, by name) and every test
# model file passes; --json parses and carries the text's verdicts; a check
# that cannot be made (no generator for the second derivation) fails with
# exit 1 and a summary naming it; bad inputs give one line and exit 1.
# Usage: check_check.sh BIODYN
set -uo pipefail
biodyn=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
passed=0 failed=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
pass() { passed=$((passed + 1)); }
export BIODYN_CACHE_DIR=$tmp/cache  # the second derivations are compiled afresh

# Every shipped model by name, and the test models as files: --json parses,
# six checks, each passed with its figure within its tolerance.
models=()
for f in "$src"/models/*.yaml; do models+=("$(basename "$f" .yaml)"); done
models+=("$src/tests/consumer/spring_mass.yaml" "$src/tests/bad_models/valid/base.yaml")
for m in "${models[@]}"; do
  start=$(date +%s.%N)
  if "$biodyn" check "$m" --samples 10 --json >"$tmp/out.json" 2>"$tmp/err"; then pass; else fail "check $m: exit $? ($(cat "$tmp/err"))"; fi
  end=$(date +%s.%N)
  if python3 - "$tmp/out.json" <<'PY'; then pass; else fail "check $m --json"; fi
import json, sys
d = json.load(open(sys.argv[1]))
names = [c["name"] for c in d["checks"]]
assert names == ["derivations", "augmented_system", "velocity_map", "energy_rate", "loops_along_motion",
                 "branch_along_motion"], names
assert d["status"] == "ok" and d["states"]["valid"] == 10, d
for c in d["checks"]:
    assert c["passed"] is True and c["status"] in ("ok", "not_applicable"), c
    if c["status"] == "ok":
        assert (c["value"] <= c["tolerance"]) if c["bound"] == "upper" else (c["value"] > c["tolerance"]), c
print("%-18s %s" % (d["model"], "  ".join("%s %.2g" % (c["name"], c["value"]) for c in d["checks"] if c["status"] == "ok")))
PY
  echo "  ($(echo "$end - $start" | bc) s)"
done

# The text report: one line per check, the verdict last.
"$biodyn" check four_bar >"$tmp/text" 2>&1 && pass || fail "check four_bar (text): exit $?"
[ "$(grep -c ' PASS ' "$tmp/text")" -eq 6 ] && pass || fail "text report: $(cat "$tmp/text")"
tail -1 "$tmp/text" | grep -q '^all 6 checks pass$' && pass || fail "text report's last line: $(tail -1 "$tmp/text")"
# The same seed gives the same figures; --seed changes them.
"$biodyn" check four_bar >"$tmp/text2" 2>&1
cmp -s "$tmp/text" "$tmp/text2" && pass || fail "two runs with the default seed differ"
"$biodyn" check four_bar --seed 7 >"$tmp/text3" 2>&1
! cmp -s "$tmp/text" "$tmp/text3" && pass || fail "--seed 7 gives the same report as seed 1"

# No generator for the second derivation of a built-in model: that check fails, the rest pass,
# exit 1 and a summary line naming the failed check.
BIODYN_GEN=/bin/false "$biodyn" check four_bar --samples 5 --json >"$tmp/nogen.json" 2>"$tmp/nogen.err"
status=$?
[ "$status" -eq 1 ] && pass || fail "check without a generator: exit $status, expected 1"
grep -qx 'biodyn: error: four_bar fails check derivations' "$tmp/nogen.err" && pass || fail "summary: $(cat "$tmp/nogen.err")"
python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert d["status"] == "failed"
c = {c["name"]: c for c in d["checks"]}
assert not c["derivations"]["passed"] and c["derivations"]["status"] == "unavailable", c["derivations"]
assert all(v["passed"] for k, v in c.items() if k != "derivations")
' "$tmp/nogen.json" && pass || fail "check without a generator: $(cat "$tmp/nogen.json")"

# Bad inputs: one line on stderr, exit 1 (2 for a malformed command line).
bad() {
  local expect=$1 pattern=$2
  shift 2
  "$biodyn" check "$@" >"$tmp/bad.out" 2>"$tmp/bad.err"
  local status=$?
  [ "$status" -eq "$expect" ] && [ "$(wc -l <"$tmp/bad.err")" -eq 1 ] && grep -q -e "$pattern" "$tmp/bad.err" && pass ||
    fail "check $*: exit $status, stderr '$(cat "$tmp/bad.err")', expected exit $expect and '$pattern'"
}
bad 1 "unknown model 'no_such_model'" no_such_model
bad 1 "model file '$tmp/none.yaml' not found" "$tmp/none.yaml"
bad 1 "is a folder" "$tmp/"
bad 1 "--samples: expected a whole number from 1" four_bar --samples 0
bad 1 "--samples: 'many' is not a finite number" four_bar --samples many
bad 1 "--seed: expected a whole number" four_bar --seed 1.5
bad 1 "--motion-time: expected a positive time" four_bar --motion-time -1
bad 2 "no model given"
bad 2 "unknown option '--sample'" four_bar --sample 3
printf 'name: broken\nsegments: [\n' >"$tmp/broken.yaml"
bad 1 "broken.yaml:.*: error:" "$tmp/broken.yaml"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
