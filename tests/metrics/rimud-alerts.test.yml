# `promtool test rules` for docs/examples/rimud-alerts.yml: each alert fires on the series
# that should raise it, after its `for:`, and stays silent on a healthy rimud.
rule_files:
  - ../../docs/examples/rimud-alerts.yml
evaluation_interval: 15s
tests:
  - interval: 15s
    input_series:
      - series: 'rimud_sensor_state{job="rimud",instance="imu:9464",sensor="3",node="0x103",state="faulty"}'
        values: '0 0 1 1 1 1'
      - series: 'rimud_sensor_state{job="rimud",instance="imu:9464",sensor="1",node="0x101",state="faulty"}'
        values: '0 0 0 0 0 0'
      - series: 'rimud_sensor_state{job="rimud",instance="imu:9464",sensor="5",node="0x105",state="stale"}'
        values: '0 1 1 1 1 1 1 1'
      - series: 'rimud_fdi_capability{job="rimud",instance="imu:9464",capability="detection_only"}'
        values: '0 0 0 1 1 1 1'
      - series: 'rimud_bus_state{job="rimud",instance="imu:9464",source="can0",state="ok"}'
        values: '1 1 1 1 1 1 1 1'
      - series: 'rimud_kernel_drops_total{job="rimud",instance="imu:9464",source="can0"}'
        values: '0 0 0 0 4 4 4 4'
      - series: 'up{job="rimud",instance="imu:9464"}'
        values: '1 1 1 1 1 1 1 1'
    alert_rule_test:
      - eval_time: 15s
        alertname: RimudSensorFaulty
        exp_alerts: []
      - eval_time: 30s
        alertname: RimudSensorFaulty
        exp_alerts:
          - exp_labels:
              severity: critical
              job: rimud
              instance: imu:9464
              sensor: "3"
              node: "0x103"
              state: faulty
            exp_annotations:
              summary: "IMU sensor 3 (node 0x103) isolated as faulty on imu:9464"
              description: "rimud excludes it from FDI until it is reset (rimuctl reset 3)."
      - eval_time: 45s
        alertname: RimudSensorNotReporting
        exp_alerts: []
      - eval_time: 75s
        alertname: RimudSensorNotReporting
        exp_alerts:
          - exp_labels:
              severity: warning
              job: rimud
              instance: imu:9464
              sensor: "5"
              node: "0x105"
              state: stale
            exp_annotations:
              summary: "IMU sensor 5 (node 0x105) is stale on imu:9464"
      - eval_time: 60s
        alertname: RimudRedundancyLost
        exp_alerts: []
      - eval_time: 90s
        alertname: RimudRedundancyLost
        exp_alerts:
          - exp_labels:
              severity: critical
              job: rimud
              instance: imu:9464
              capability: detection_only
            exp_annotations:
              summary: "rimud on imu:9464 can no longer isolate a fault (detection_only)"
      - eval_time: 105s
        alertname: RimudBusNotOk
        exp_alerts: []
      - eval_time: 90s
        alertname: RimudKernelDrops
        exp_alerts:
          - exp_labels:
              severity: warning
              job: rimud
              instance: imu:9464
              source: can0
            exp_annotations:
              summary: "the kernel dropped frames of can0 on imu:9464"
      - eval_time: 105s
        alertname: RimudDown
        exp_alerts: []
  - interval: 15s
    input_series:
      - series: 'up{job="rimud",instance="imu:9464"}'
        values: '1 0 0 0 0 0 0'
      - series: 'rimud_bus_state{job="rimud",instance="imu:9464",source="can0",state="ok"}'
        values: '1 0 0 0'
    alert_rule_test:
      - eval_time: 45s
        alertname: RimudDown
        exp_alerts: []
      - eval_time: 90s
        alertname: RimudDown
        exp_alerts:
          - exp_labels:
              severity: critical
              job: rimud
              instance: imu:9464
            exp_annotations:
              summary: "rimud's metrics endpoint on imu:9464 does not answer"
      - eval_time: 45s
        alertname: RimudBusNotOk
        exp_alerts:
          - exp_labels:
              severity: warning
              job: rimud
              instance: imu:9464
              source: can0
              state: ok
            exp_annotations:
              summary: "CAN source can0 on imu:9464 is not ok"
