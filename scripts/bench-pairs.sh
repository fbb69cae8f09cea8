#!/usr/bin/env bash
# Two builds of sheer side by side: `bench --json` of OLD and NEW alternated PAIRS times (the
# order flipped every other pair, so a machine that drifts favours neither), then per stage both
# binaries' medians, the median of the pairs' NEW / OLD ratios and how many pairs NEW won. On a
# shared machine the same binary's frame can move by a third from one run to the next; a gain
# shows as a ratio below 1 in most pairs, not as one run's number.
#
#   scripts/bench-pairs.sh [-n PAIRS] OLD_SHEER NEW_SHEER [sheer bench options]
#   cp build/sheer /tmp/sheer-old; ...change, rebuild...; scripts/bench-pairs.sh /tmp/sheer-old build/sheer --frames 20
set -euo pipefail
pairs=6
if [ "${1:-}" = "-n" ]; then
  pairs=$2
  shift 2
fi
if [ $# -lt 2 ] || ! [ "$pairs" -ge 1 ] 2>/dev/null; then
  echo "usage: $0 [-n PAIRS] OLD_SHEER NEW_SHEER [sheer bench options]" >&2
  exit 2
fi
old=$1 new=$2
shift 2
for b in "$old" "$new"; do
  [ -x "$b" ] || { echo "$0: $b is not an executable" >&2; exit 2; }
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# One run: its per-stage medians as "stage value" lines
run() {
  if ! "$1" bench --json "${@:2}" >"$out/json" 2>"$out/err"; then
    echo "$0: $1 bench failed:" >&2
    cat "$out/err" >&2
    exit 1
  fi
  awk '/"median_ms"/ { inside = 1; next } inside && /}/ { inside = 0 }
       inside { gsub(/[",:]/, " "); print $1, $2 }' "$out/json"
}
for i in $(seq "$pairs"); do
  if [ $((i % 2)) -eq 1 ]; then
    run "$old" "$@" >"$out/old.$i"
    run "$new" "$@" >"$out/new.$i"
  else
    run "$new" "$@" >"$out/new.$i"
    run "$old" "$@" >"$out/old.$i"
  fi
done

echo "$pairs pairs of \`bench $*\` (ms; old then new, pair by pair)"
for stage in cloth refresh build trace shade resolve frame; do
  for i in $(seq "$pairs"); do
    echo "$(awk -v s="$stage" '$1 == s { print $2 }' "$out/old.$i") $(awk -v s="$stage" '$1 == s { print $2 }' "$out/new.$i")"
  done | awk -v stage="$stage" '
    function median(a, n,    i, j, t) {
      for (i = 2; i <= n; i++) for (j = i; j > 1 && a[j - 1] > a[j]; j--) { t = a[j]; a[j] = a[j - 1]; a[j - 1] = t }
      return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
    }
    { n++; r[n] = $1 > 0 ? $2 / $1 : 1; won += $2 < $1; olds = olds sep sprintf("%.1f", $1);
      news = news sep sprintf("%.1f", $2); sep = " / " }
    END { printf "%-8s %s -> %s   median ratio %.3f, new faster in %d of %d\n", stage, olds, news, median(r, n), won, n }'
done
