#!/usr/bin/env bash
# check_planted.sh PLANTED KIND REPORT: runs the planted defect KIND and
# passes only when the sanitizer stopped it (non-zero exit, "not stopped"
# never printed) with REPORT on stderr.
set -uo pipefail
out=$("$1" "$2" 2>&1)
rc=$?
if [[ $out == *"not stopped"* || $rc -eq 0 ]]; then
  echo "FAIL: the planted $2 defect ran on (exit $rc): the sanitizers do not halt on the first report"
  echo "$out"
  exit 1
fi
if [[ $out != *"$3"* ]]; then
  echo "FAIL: the planted $2 defect stopped (exit $rc) without the report '$3'"
  echo "$out"
  exit 1
fi
echo "ok: the planted $2 defect stopped with '$3' (exit $rc)"
