#!/usr/bin/env bash
# Multi-host test 2: random loss of LOSS % (default 10) of the Ethernet frames on `control`'s link
# (both directions, nftables numgen in the switch's bridge forward hook, so IP fragments are lost
# as on a real link; tbf at 100 Mbit/s on the port). Cyclone site profile. Every cloud must
# still reach the recorder on `control` intact (the same bytes as a recorder on `compute` next to
# the publisher got). Prints the delivery latency (control receive - compute receive) with and
# without loss and the slowdown. The simulator plays at real time (speed 1): at x4 a sweep comes
# every 0.5 s and, with the clouds' keep-last-1 QoS, a cloud still being repaired on the lossy
# link is replaced by the next one (measured: 1 of 4 lost at 10 %).
#   test_loss.sh BIN_DIR SOURCE_DIR WORK_DIR [LOSS]      (exit 77 = SKIP)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/netns.sh"
mh_init "$1" "$2" "$3"
loss="${4:-10}"
for b in pitsense-sim pitsense-timesync pitsense-pose pitsense-assembler pitsense-recorder; do
  [[ -x "$MH_BIN/$b" ]] || { echo "FAIL: $MH_BIN/$b not built"; exit 1; }
done
mh_configs
export MH_SPEED=1
mh_topology_up
mh_rate control 100mbit
mh_cyclone_site_xml "$MH_WORK/cyclone-site.xml"
# MH_MAX_MESSAGE=14720B: the same test with Cyclone's default message size (for comparison)
[[ -n "${MH_MAX_MESSAGE:-}" ]] && sed -i "s|<MaxMessageSize>[^<]*<|<MaxMessageSize>$MH_MAX_MESSAGE<|" "$MH_WORK/cyclone-site.xml"
echo "Cyclone site profile: $(grep -o '<MaxMessageSize>[^<]*' "$MH_WORK/cyclone-site.xml" | cut -c17-) messages, $(grep -o '<FragmentSize>[^<]*' "$MH_WORK/cyclone-site.xml" | cut -c15-) fragments"
for h in sensors compute control; do declare "MH_DDS_$h=--dds cyclone --dds-xml $MH_WORK/cyclone-site.xml"; done

fail=0
declare -A MEAN=()
run() {   # TAG LOSS
  local tag="$1" pct="$2"
  mh_loss control "$pct"
  mkdir -p "$MH_WORK/$tag-local-rec"
  mh_spawn "$tag-local" compute "$MH_BIN/pitsense-recorder" --out "$MH_WORK/$tag-local-rec" $MH_DDS_compute
  mh_pipeline_start "$tag" sensors compute control
  sleep 3
  mh_pipeline_sim "$tag" sensors || { echo "FAIL: simulator ($tag)"; fail=1; }
  mh_wait_clouds "$tag-local" "$MH_KIND" 3 30 > /dev/null
  # Control must catch up with compute before anything stops: under load the last cloud can
  # still be in repair on the lossy link after a few quiet seconds.
  local n; n=$(mh_wait_match "$tag" "$tag-local" "$MH_KIND" 4 60)
  local drops; drops=$(mh_counters | sed -n '2,3p' | awk '{s += $3} END {print s + 0}')
  mh_pipeline_stop "$tag"; mh_stop "$tag-local"
  mh_loss control 0
  mh_sums "$tag-local" "$MH_KIND" > "$MH_WORK/$tag-local.sums"
  mh_sums "$tag" "$MH_KIND" > "$MH_WORK/$tag.sums"
  if [[ $(wc -l < "$MH_WORK/$tag-local.sums") -lt 2 ]] || ! cmp -s "$MH_WORK/$tag-local.sums" "$MH_WORK/$tag.sums"; then
    echo "FAIL: $tag: clouds at control differ from those at compute"
    diff "$MH_WORK/$tag-local.sums" "$MH_WORK/$tag.sums" | head -6; fail=1
  fi
  # latency per cloud: receive time at control - receive time at compute (same stamp)
  local stats
  stats=$(awk -F, -v k="$MH_KIND" 'NR == FNR { if ($1 == k) t[$3] = $5; next }
      $1 == k && ($3 in t) { d = ($5 - t[$3]) / 1e6; s += d; n++; if (d > m) m = d }
      END { if (n) printf "%.1f %.1f %d", s / n, m, n; else print "-1 -1 0" }' \
      "$MH_WORK/$tag-local-rec/clouds.csv" "$MH_WORK/$tag-rec/clouds.csv")
  read -r mean max cnt <<< "$stats"
  MEAN[$tag]=$mean
  echo "FIGURE loss.$tag: ${pct}% frame loss, $n $MH_KIND clouds intact at control ($cnt timed), latency mean $mean ms max $max ms, frames dropped $drops"
}

run clean 0
run lossy "$loss"
awk -v a="${MEAN[clean]}" -v b="${MEAN[lossy]}" 'BEGIN { if (a > 0) printf "FIGURE loss.slowdown: %.1fx (mean latency %.1f ms -> %.1f ms)\n", b / a, a, b }'
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
