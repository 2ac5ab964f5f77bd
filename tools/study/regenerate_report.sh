#!/usr/bin/env bash
# Regenerates a committed study report from the trials kept beside it:
#   tools/study/regenerate_report.sh [--cli PATH] FOLDER [RUN_NAME]
# FOLDER holds run.json, trials.jsonl.zst and sessions.jsonl (docs/study/*); the report
# (report.md, report.json, the plots) is written back into FOLDER. RUN_NAME is the run folder
# the page names (default: out/NAME), never a path of this machine.
set -euo pipefail
cli=mechsearch
if [ "${1:-}" = "--cli" ]; then cli=$2; shift 2; fi
folder=${1:?usage: regenerate_report.sh [--cli PATH] FOLDER [RUN_NAME]}
name=${2:-out/$(basename "$folder")}
for f in run.json trials.jsonl.zst; do
  [ -f "$folder/$f" ] || { echo "regenerate_report: $folder/$f: missing" >&2; exit 1; }
done
folder=$(cd "$folder" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/$name"
cp "$folder/run.json" "$work/$name/"
[ -f "$folder/sessions.jsonl" ] && cp "$folder/sessions.jsonl" "$work/$name/"
zstd -dcq "$folder/trials.jsonl.zst" > "$work/$name/trials.jsonl"
# the command the page names, kept from the page it replaces
command=$(sed -n 's/^- command: `\(.*\)`$/\1/p' "$folder/report.md" 2>/dev/null | head -1 || true)
cd "$work"
args=(study report "$name" --out "$work/report")
[ -n "$command" ] && args+=(--command "$command")
"$cli" "${args[@]}"
cp "$work"/report/* "$folder/"
echo "regenerate_report: $folder"
