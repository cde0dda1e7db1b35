# Example Prometheus alerting rules for rimud's /metrics (docs/daemon.md, "Metrics").
# Load with `rule_files: [rimud-alerts.yml]`; tests/metrics/rimud-alerts.test.yml checks them
# with `promtool test rules`. The thresholds are starting points: tune the `for:` durations to
# how long your system may fly on fewer sensors before someone must know.
groups:
  - name: rimud
    rules:
      - alert: RimudSensorFaulty
        # Latched until a ?RESET: one alert per isolated sensor for as long as it is excluded.
        expr: rimud_sensor_state{state="faulty"} == 1
        labels:
          severity: critical
        annotations:
          summary: "IMU sensor {{ $labels.sensor }} (node {{ $labels.node }}) isolated as faulty on {{ $labels.instance }}"
          description: "rimud excludes it from FDI until it is reset (rimuctl reset {{ $labels.sensor }})."

      - alert: RimudSensorNotReporting
        # Stale (no data) or invalid (the node flags its own samples): excluded, not blamed.
        expr: rimud_sensor_state{state=~"stale|invalid"} == 1
        for: 1m
        labels:
          severity: warning
        annotations:
          summary: "IMU sensor {{ $labels.sensor }} (node {{ $labels.node }}) is {{ $labels.state }} on {{ $labels.instance }}"

      - alert: RimudRedundancyLost
        # Four sensors or fewer in use: a further fault can no longer be isolated.
        expr: rimud_fdi_capability{capability=~"detection_only|none"} == 1
        for: 30s
        labels:
          severity: critical
        annotations:
          summary: "rimud on {{ $labels.instance }} can no longer isolate a fault ({{ $labels.capability }})"

      - alert: RimudBusNotOk
        expr: rimud_bus_state{state="ok"} == 0
        for: 30s
        labels:
          severity: warning
        annotations:
          summary: "CAN source {{ $labels.source }} on {{ $labels.instance }} is not ok"

      - alert: RimudKernelDrops
        expr: increase(rimud_kernel_drops_total[5m]) > 0
        labels:
          severity: warning
        annotations:
          summary: "the kernel dropped frames of {{ $labels.source }} on {{ $labels.instance }}"

      - alert: RimudDown
        expr: up{job="rimud"} == 0
        for: 1m
        labels:
          severity: critical
        annotations:
          summary: "rimud's metrics endpoint on {{ $labels.instance }} does not answer"
