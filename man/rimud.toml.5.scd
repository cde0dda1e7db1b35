rimud.toml(5)

# NAME

rimud.toml - configuration file of rimud

# SYNOPSIS

_/etc/rimud/rimud.toml_

*rimud --config* _FILE_

*rimud --check-config* _FILE_

# DESCRIPTION

*rimud*(8) reads one TOML file. Every key is optional: an empty file, or no *--config* at
all, is the default installation of the RIMU protocol: seven nodes on the cone at 100 Hz,
CAN identifiers 0x101 to 0x107 on *can0*, a noise sigma of 0.01 m/s^2, the health socket at
_/run/rimud/rimud.sock_.

*rimud --check-config* _FILE_ validates the file and prints the effective configuration:
every default written out and every node resolved (its CAN identifier, axis, sigma and
source). The printed text is itself a valid configuration that loads to the same values.

The example installed as _/etc/rimud/rimud.toml_ shows every key commented out at its
default, so that an unedited file follows *rimud*'s defaults across upgrades; only
*[[source]]* needs editing.

# ERRORS

Unknown keys, wrong types, values out of range, duplicate nodes, duplicate CAN identifiers,
a node carried by two sources or by none, and unusable sources are errors, never ignored.
Each names the file, the line and the key, as compilers do:

	rimud.toml:12: fdi.persistence_k: 6 is above fdi.persistence_n = 5 (k of the last n epochs)

All the problems of a file are listed (up to 50), and *rimud* exits 78 (EX_CONFIG). An
integer is accepted where a real number is expected, not the other way round. Geometries the
fault detection could not monitor are refused too: a node on the same (or the opposite) axis
as another, or a node no parity relation involves. Array indices in messages (*source[0]*,
*node[2]*) count from 0.

# [imu]

*node_count* = _integer_
	The nodes 1 to _N_, 4 to 16 (default 7).

*sample_rate_hz* = _number_
	The nodes' nominal sample rate, 1 to 1000 (default 100.0).

# [alignment]

*epoch_rate_hz* = _number_
	The rate of the common epoch grid the fault detection runs on, 1 to 1000 (default:
	*imu.sample_rate_hz*).

*latency_budget_us* = _integer_
	How long an epoch waits for late nodes before it goes out with them missing, 0 to
	1000000 and at most 128 sample periods (default 20000). Under one sample period is a
	setup warning: microseconds, not milliseconds.

*stale_after_periods* = _integer_
	Sample periods without a sample before a node is stale, 1 to 10000 (default 3).

# [can]

*base_id* = _integer_
	Node _k_ is at CAN identifier *base_id* + _k_ unless its *[[node]]* *can_id* says
	otherwise; 0 to 0x7FF, and *base_id* + *node_count* at most 0x7FF (default 0x100).

# [geometry]

*cone_half_angle_deg* = _number_
	The half angle of the cone the nodes' axes lie on in degrees, 2 to 90 (default 54.74;
	under 2 is refused as an angle in radians): node _k_'s axis is [sin a cos t, sin a sin t, cos a] with t = 2 pi (k-1)/n. Any
	node's axis can be replaced with *[[node]]* *axis*.

# [noise]

*sigma_mps2* = _number_
	The white-noise sigma of every node without its own *sigma_mps2*, above 0 and at most
	1000 (default 0.01).

# [fdi]

*detector* = _string_
	How per-epoch evidence becomes a latched fault: *sequential* (the default), *epsa* or
	*modified-epsa*.

The former key method is refused (its value was overwritten by *detector*, which fixes
the parity method: *sequential* and *epsa* run EPSA, *modified-epsa* runs Modified-EPSA).

*false_alarm_probability* = _number_
	Per parity group, per epoch, of the per-epoch core; above 0 and at most 0.5 (default
	0.05).

*dsd_threshold_sigma* = _number_
	Modified-EPSA's threshold T2, in sigmas, 0 to 1000 (default 3.0).

*persistence_k* = _integer_
	The epsa detectors latch a sensor named in *persistence_k* of the last *persistence_n*
	epochs; 1 to 64 and at most *persistence_n* (default 3).

*persistence_n* = _integer_
	1 to 64 (default 5).

*flat_line_epochs* = _integer_
	Bit-identical values for this many epochs mean a stuck sensor; 0 disables the check, at
	most 1000000 (default 50).

*estimate_noise_online* = _boolean_
	Scale the configured sigmas from healthy parity, bounded (default false).

*bias_time_constant_epochs* = _integer_
	The time constant of the slow bias tracking, in epochs; 0 turns it off, at most
	100000000 (default 2000).

*bias_limit_mps2* = _number_
	Each sensor's bias budget: a sensor is faulty, with reason *bias_drift*, only when no
	biases within it explain what the tracking sees (the part the parity sees) and it
	alone can be the one beyond; above 0 and at most 1000 (default 0.03). On the
	seven-node cone a lone sensor's bias is latched at about 3.1 times the budget (a
	neighbour could be the one beyond until then).

# [fdi.sequential]

The sequential detector's settings.

*false_detection_per_epoch* = _number_
	Above 0 and at most 0.5 (default 1e-8).

*consistency_probability* = _number_
	Above 0 and at most 0.5 (default 1e-3).

*decision_margin* = _number_
	The unexplained parity by which the isolated set must beat every other, 0 to 1000
	(default 13.8).

*pair_penalty* = _number_
	Extra unexplained parity charged to a pair, 0 to 1000 (default 10.0).

# [[source]]

One table per CAN interface or serial adapter. No *[[source]]* at all means one socketcan
source *can0* carrying every node. With more than one source, each lists its *nodes* and
every node is carried by exactly one; two sources may not read the same interface or port,
nor share a name. A key that does not belong to the source's kind is an error.

*kind* = _string_
	*socketcan* (the default) or *slcan*; *virtual* reads records from a FIFO (the daemon's
	tests and benchmarks).

*interface* = _string_
	socketcan: the network interface, 1 to 15 characters (default: the *name*). Its bit rate
	is set with *ip link* (*rimud-can@.service*).

*port* = _string_
	slcan: the serial device (_/dev/ttyUSB0_); required for slcan.

*baud* = _integer_
	slcan: the serial speed, 8N1, 300 to 12000000 (default 115200).

*bitrate* = _integer_
	slcan: the CAN bit rate set with the adapter's *Sn* command: 10000, 20000, 50000,
	100000, 125000, 250000, 500000, 800000 or 1000000 (default 1000000).

*path* = _string_
	virtual: the FIFO the records are read from; required for virtual.

*name* = _string_
	Used in STATS, HEALTH *bus*, the logs and the recorder's interface column; 1 to 64 of
	A-Z a-z 0-9 \_ - . : / (default: the interface, or the port's or path's file name).

*nodes* = _array of integers_
	The nodes this source carries (default: all, when there is one source). Frames of nodes
	that arrive on a source that does not carry them are counted and not used.

# [[node]]

Only for nodes that differ from the defaults.

*id* = _integer_
	The node number, 1 to *node_count*; each at most once. Required.

*can_id* = _integer_
	The 11-bit CAN identifier, 0 to 0x7FF (default *base_id* + *id*); two nodes may not
	share one.

*axis* = _array of 3 numbers_
	The sensitive axis in the body frame, normalised (default: the cone's).

*sigma_mps2* = _number_
	This node's white-noise sigma, above 0 and at most 1000 (default *noise.sigma_mps2*).

# [socket]

*enabled* = _boolean_
	Serve the health socket (default true). A replay serves one only with *--socket*.

*path* = _string_
	The Unix socket's path, 1 to 107 bytes (default _/run/rimud/rimud.sock_); *--socket*
	overrides it.

*mode* = _integer or string_
	The permission bits of the socket file, 0 to 0o777 (default 0o660, or "0660").

*group* = _string_
	The group of the socket file (default "": the process's group).

*tcp_port* = _integer_
	A loopback-only TCP listener, 0 to 65535 (default 0: off).

*admin_groups* = _array of strings_
	Groups whose members may reset a sensor's latched fault (*rimuctl reset*); root always
	may (default []).

*max_clients* = _integer_
	Concurrent clients, 1 to 65536 (default 256).

*max_clients_per_user* = _integer_
	Concurrent clients of one unprivileged uid, 1 to 65536 (default 32, or *max_clients*
	when that is smaller). Every TCP client counts as the one user "tcp"; root and the
	members of *admin_groups* are exempt.

*admin_reserve* = _integer_
	Of *max_clients*, the last slots only root and the members of *admin_groups* may take,
	0 to 65535 and below *max_clients* (default 8, or an eighth of *max_clients* when that is
	smaller). TCP clients cannot take them.

*idle_timeout_s* = _integer_
	A client that is not watching and sends nothing for this many seconds gets an ERROR
	(reason *idle*) and is closed, 1 to 86400 (default 60). A watcher is never idle.

A client refused at the door (*max_clients*, *max_clients_per_user*, the reserve) gets an
ERROR in place of the VERSION greeting, and is closed.

# [recorder]

*enabled* = _boolean_
	Record frames and health changes (default false). Enabled with both paths empty is an
	error.

*frames_path* = _string_
	Every received frame as a candump log; "" for none (default
	_/var/lib/rimud/frames.log_).

*frames_max_bytes* = _integer_
	Rotate past this size, 4096 to 2^40; applies to the journal too (default 67108864, 64
	MiB).

*frames_keep* = _integer_
	Rotated files kept: _path.1_ (the newest) to _path.N_, 1 to 1000 (default 4).

*journal_path* = _string_
	Every health change as a JSON Lines HEALTH object; "" for none (default
	_/var/lib/rimud/health.jsonl_).

*flush_interval_ms* = _integer_
	Both files are written out at least this often, 1 to 1000 (default 1000): a crash loses
	at most this much.

Both files replay with *rimud --replay*. They are reopened on SIGHUP.

# [metrics]

*listen* = _string_
	Serve Prometheus metrics at http://_ADDRESS_:_PORT_/metrics, *"127.0.0.1:9464"* or
	*"[::1]:9464"* (default "": off). Only a loopback address (127.0.0.0/8, ::1): the
	endpoint has no authentication. Port 0 to 65535; with 0 the kernel picks one and
	*rimud* logs it. A replay serves metrics too when its *--config* sets this.

# [daemon]

*user* = _string_
	Started as root: become this user (and its groups) once the sources and the socket are
	open (default ""). Under systemd the unit's *User=* has done it already.

# EXAMPLE

```
[imu]
sample_rate_hz = 1000

[alignment]
latency_budget_us = 5000

[[source]]
interface = "can0"
nodes = [1, 2, 3, 4]

[[source]]
kind = "slcan"
port = "/dev/ttyUSB0"
nodes = [5, 6, 7]

[[node]]
id = 6
sigma_mps2 = 0.02

[socket]
admin_groups = ["rimud-admin"]

[recorder]
enabled = true
```

# FILES

_/etc/rimud/rimud.toml_
	The configuration *rimud.service* starts *rimud* with.

_/usr/share/doc/rimud/configuration.md_
	The same keys, with the reasons for their bounds.

# SEE ALSO

*rimud*(8), *rimuctl*(1)
