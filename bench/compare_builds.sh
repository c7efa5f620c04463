#!/usr/bin/env bash
# Paired, alternating runs of two dustdem builds on one workload (these VMs drift by 30 % from
# minute to minute, so only side-by-side pairs are compared). Prints every run, the median
# particle-steps/s of each build, the median of the per-pair ratios and the median time per phase.
#   bash bench/compare_builds.sh OLD_DUSTDEM NEW_DUSTDEM AGG_OR_CKPT.h5 [THREADS] [ROUNDS] [STEPS]
# A checkpoint (ckpt_*.h5) is benchmarked as a compressed state (dustdem bench --checkpoint).
# OLD_ARGS / NEW_ARGS (environment) add bench options to one side, e.g. the same binary twice:
#   OLD_ARGS=--scalar-kernel bash bench/compare_builds.sh build/dustdem build/dustdem AGG 1 5
set -euo pipefail
old=$1 new=$2 input=$3 threads=${4:-1} rounds=${5:-5} steps=${6:-1000}
extra=()
case "$(basename "$input")" in ckpt_*) extra=(--checkpoint) ;; esac
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for _ in $(seq "$rounds"); do
  for side in old new; do
    if [ $side = old ]; then b=$old; args=${OLD_ARGS:-}; else b=$new; args=${NEW_ARGS:-}; fi
    # shellcheck disable=SC2086  # the extra bench options are words
    "$b" bench "$input" "${extra[@]}" $args --steps "$steps" --threads "$threads" --json 2>/dev/null |
      /usr/bin/python3 -c "import json,sys; d=json.load(sys.stdin); print(json.dumps({'build': sys.argv[1], **d}))" "$side" >> "$out"
  done
done
/usr/bin/python3 - "$out" <<'PY'
import json, statistics as st, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
old, new = "old", "new"
a = [r for r in rows if r["build"] == old]
b = [r for r in rows if r["build"] == new]
rate = lambda rs: [r["particle_steps_per_s"] for r in rs]
print(f"threads {a[0]['threads']}, n {a[0]['n']}, {a[0]['steps']} steps per run, {len(a)} pairs")
print("old ps/s", " ".join(f"{x:.3g}" for x in rate(a)), f"median {st.median(rate(a)):.4g}")
print("new ps/s", " ".join(f"{x:.3g}" for x in rate(b)), f"median {st.median(rate(b)):.4g}")
ratios = [y / x for x, y in zip(rate(a), rate(b))]
print("pair ratios new/old", " ".join(f"{x:.3f}" for x in ratios), f"median {st.median(ratios):.3f}")
phases = list(a[0]["phase_seconds"]) + [p for p in b[0]["phase_seconds"] if p not in a[0]["phase_seconds"]]
for phase in phases:  # the union: two builds may time different phases
    pa = st.median(r["phase_seconds"].get(phase, 0.0) for r in a)
    pb = st.median(r["phase_seconds"].get(phase, 0.0) for r in b)
    print(f"  {phase:<20} old {pa:7.3f} s  new {pb:7.3f} s")
PY
