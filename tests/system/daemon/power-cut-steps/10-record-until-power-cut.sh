#!/bin/sh
# Issue 17, boot 1: rimud records a healthy log played at real time onto an ext4 disk
# ($SYSTEM_DISK, made by the host, kept across boots), rotating every 64 KiB, flushing every
# second; 8 s in, a marker frame dates the moment and the host cuts the power (QEMU killed:
# no shutdown, no sync, the guest's page cache lost). The next step, in boot 2, reads what
# the disk kept. The marker's time (candump's stamp, the clock rimud stamps frames with)
# goes to boot 2 as the power cut's note.
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"
log="$SYSTEM_FILES/healthy_static_15s.log"
disk=/mnt/blackbox

mkdir -p "$disk"
if ! out="$(mount -t ext4 "$SYSTEM_DISK" "$disk" 2>&1)"; then
  fail mount "mount -t ext4 $SYSTEM_DISK $disk: $out"
  exit 1
fi
pass mount "$SYSTEM_DISK on $disk: $(grep " $disk " /proc/mounts)"

# The marker's candump, filtered to 7FF, listens from the start (a filtered socket is listed
# in rcvlist_sff, not rcvlist_all).
candump -L -n 1 "$VCAN,7FF:7FF" >marker.log &
marker_pid=$!; track "$marker_pid"
marker_listening() {
  cat /proc/net/can/rcvlist_sff /proc/net/can/rcvlist_fil 2>/dev/null | awk -v d="$VCAN" '$1 == d { f = 1 } END { exit !f }'
}
wait_for 10 marker_listening || fail listeners "the marker's candump not on $VCAN"

write_rimud_config rimud-vcan.toml rimud.toml
printf '\n[recorder]\nenabled = true\nframes_path = "%s"\njournal_path = "%s"\nflush_interval_ms = 1000\nframes_max_bytes = 65536\nframes_keep = 100\n' \
  "$disk/frames.log" "$disk/health.jsonl" >>rimud.toml
if ! start_rimud rimud.toml cut; then
  rimud_failed_to_start cut
  exit 1
fi
wait_for 10 receivers_at_least "$VCAN" 1 || fail listener "rimud not on $VCAN"
canplayer -I "$log" "$VCAN=can0" &
track $!
sleep 8
# The marker is the one frame of the run that is not a sample (the log holds node samples
# only): once rimud's STATS count it, rimud has read every frame before it (the cut then
# measures the recorder, not how far a guest slowed down by a loaded host lets rimud fall
# behind the bus).
cansend "$VCAN" 7FF#4355540A
background_wait "$marker_pid" 10
marker=$(awk '{ print substr($1, 2, length($1) - 2); exit }' marker.log)
wait_for 20 stats_at_least /frames/not_samples 1 ||
  fail marker_read "rimud's STATS did not count the marker within 20 s"
check marker "marker frame at $marker (read by rimud), $(count_lines "$disk/frames.log") lines in the newest file before the cut" -- [ -n "$marker" ]
host_request power-cut "$marker"
# The host kills the machine now; nothing below runs unless it did not.
sleep 60
fail power-cut "the machine still runs 60 s after asking the host to cut its power"
