#!/usr/bin/env bash
# What /metrics scrapes cost the loop that runs the pipeline (docs/performance.md, "Metrics
# scrapes"): daemon_bench's live case (7 nodes at 1 kHz in real time over a socketpair into
# the pipeline on one io_context, the health socket and the metrics server on the same loop)
# without a scraper and with one fetching /metrics at 10 Hz, interleaved at random so the
# shared machine's load falls on both alike; and the cost of rendering one page.
#
#   bash bench/daemon/metrics_scrape_cost.sh [BUILD_DIR] [REPETITIONS]
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
reps=${2:-5}
bench=$build/bench/daemon/daemon_bench
[[ -x $bench ]] || { echo "metrics_scrape_cost.sh: $bench not built (cmake --build $build --target daemon_bench)" >&2; exit 2; }
"$bench" --benchmark_filter='MetricsRender' --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true
"$bench" --benchmark_filter='LiveVirtualSocketpair/seconds:10/watcher:0/' --benchmark_repetitions="$reps" \
  --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
