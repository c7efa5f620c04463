#!/usr/bin/env bash
# Strong and weak scaling of the domain decomposition over ranks x threads (R x T in
# {1x1, 1x2, 2x1} on this 2-core machine), interleaved round by round: strong on BCCA
# aggregates of 2^14 and 2^16 at the start of compression, weak with 2^12 particles per rank.
# Prints one JSON line per run (dustdem bench --json: particle-steps/s, bytes sent per rank
# per step, seconds in communication, imbalance) and the medians; with --plot FILE also a
# figure. Measures; asserts nothing. Stop other work first (these VMs drift by 30 %).
#   bash bench/scaling.sh [BUILD_DIR] [ROUNDS] [--plot FILE]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
rounds=${2:-3}
plot=
[ "${3:-}" = --plot ] && plot=$4
dustdem=$build/dustdem
cache=bench/cache
mkdir -p "$cache"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for n in 4096 8192 16384 65536; do
  [ -f "$cache/agg_${n}_s11.h5" ] || "$dustdem" aggregate --n $n --seed 11 -o "$cache/agg_${n}_s11.h5" --force > /dev/null 2>&1
done
echo "== $(date -u +%Y-%m-%dT%H:%MZ) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2) x $(nproc)"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
run() {  # kind n ranks threads steps
  local kind=$1 n=$2 r=$3 t=$4 steps=$5
  OMP_NUM_THREADS=$t mpirun --oversubscribe --bind-to none -np "$r" "$dustdem" bench "$cache/agg_${n}_s11.h5" --steps "$steps" \
    --threads "$t" --json | /usr/bin/python3 -c "import json,sys; d=json.load(sys.stdin); print(json.dumps({'kind': sys.argv[1], **d}))" "$kind" |
    tee -a "$out"
}
for _ in $(seq "$rounds"); do
  for rt in "1 1" "1 2" "2 1"; do
    set -- $rt
    run strong 16384 "$1" "$2" 1500
    run strong 65536 "$1" "$2" 400
  done
  run weak 4096 1 1 3000
  run weak 8192 2 1 3000
done
/usr/bin/python3 - "$out" "$plot" <<'PY'
import json, statistics as st, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
groups = {}
for r in rows:
    groups.setdefault((r["kind"], r["n"], r["ranks"], r["threads"]), []).append(r)
print(f"{'kind':6} {'N':>6} {'R x T':>6} {'particle-steps/s':>17} {'per core':>10} {'bytes/rank/step':>16} {'comm s':>7} {'imbalance':>9}")
table = []
for (kind, n, ranks, threads), rs in sorted(groups.items()):
    rate = st.median(x["particle_steps_per_s"] for x in rs)
    by = st.median(x["bytes_sent_per_rank_step"] for x in rs)
    cs = st.median(x["communication_seconds"] / x["seconds"] for x in rs)
    imb = st.median(x["imbalance"] for x in rs)
    table.append((kind, n, ranks, threads, rate))
    print(f"{kind:6} {n:>6} {ranks:>2} x {threads:<2} {rate:17.4g} {rate / (ranks * threads):10.4g} {by:16.4g} {100 * cs:6.1f}% {imb:9.3f}")
if sys.argv[2]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 3.5))
    labels = []
    for i, (kind, n, ranks, threads, rate) in enumerate(table):
        ax.bar(i, rate / 1e7, color={"strong": "tab:blue", "weak": "tab:orange"}[kind])
        labels.append(f"{kind}\n{n}\n{ranks}x{threads}")
    ax.set_xticks(range(len(table)), labels, fontsize=7)
    ax.set_ylabel("particle-steps/s [1e7]")
    ax.set_title("dustdem scaling, ranks x threads (this 2-core machine)", fontsize=9)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)
    print("figure:", sys.argv[2])
PY
