rimud(8)

# NAME

rimud - fault detection and isolation daemon for a redundant IMU

# SYNOPSIS

*rimud* [*--config* _FILE_] [*--socket* _PATH_]

*rimud* *--check-config* _FILE_

*rimud* *--replay* _LOG_ [*--speed* _PACE_] [*--config* _FILE_] [*--socket* _PATH_ [*--hold*]] [*--epoch-csv* _FILE_]

# DESCRIPTION

*rimud* reads the sensor nodes of a redundant inertial measurement unit (single-axis MEMS
accelerometers on a cone, four to sixteen of them, seven by default) over SocketCAN or a
serial slcan adapter, aligns their timestamps on a common epoch grid, runs Modified-EPSA
double-fault detection and isolation on every epoch, and serves per-sensor health over a
local socket (a line protocol of JSON objects: HEALTH, STATS, CONFIG; see *rimuctl*(1)).

Everything runs in one thread. A frame carries its kernel receive time, and the processing
reads no clock of its own, so a replay of a recorded log is the live daemon run on the log's
timestamps: the same log always gives the same output.

With *--replay*, *rimud* plays a recorded file back instead of reading the bus. A candump
log (*candump -l*, or the recorder's frames file) goes through the same pipeline as live
frames; a health journal (the recorder's JSON Lines file, recognised by its first line
starting with *{*) is played back as recorded. The health timeline goes to standard output
as JSON Lines, one HEALTH object per change and the final one last; a summary of lines,
frames, epochs, changes and malformed lines goes to standard error.

A FIFO or a pipe (*--replay /dev/stdin*) is not looked into, since that would consume its
beginning: it is read as a candump log, so a flight of any length replays without a file
(*rimu-sim* _SCENARIO_ *-o - | rimud --replay /dev/stdin --speed max*). While the pipe is
empty, the socket of *--socket* is not answered.

A file with lines but not one candump log line among them is not a log: *rimud* exits 65,
says what the file looks like (candump's screen format, Vector ASC, slcan ASCII, CSV, PCAN
TRC, binary, ...) and what to do, and quotes its first three refused lines.

# OPTIONS

*-h*, *--help*
	Print a summary of the options and exit.

*--version*
	Print the version and exit.

*--config* _FILE_
	Read the configuration from _FILE_ (TOML, *rimud.toml*(5)). Without it the built-in
	defaults apply: seven nodes on the cone at 100 Hz on *can0*, the socket at
	_/run/rimud/rimud.sock_.

*--check-config* _FILE_
	Validate _FILE_ and print its effective configuration (every default written out, every
	node resolved) as TOML; exit 0, or 78 with every problem listed. Excludes *--config*,
	*--replay* and *--socket*.

*--replay* _LOG_
	Run the pipeline on the candump log _LOG_, or play back the health journal _LOG_, instead
	of reading the configured sources. _LOG_ may be a FIFO or a pipe (_/dev/stdin_), read as
	a candump log.

*--speed* _PACE_
	Replay pace: *1* (the default) as recorded, _N_ for _N_ times faster, *max* as fast as
	possible. Needs *--replay*.

*--socket* _PATH_
	Serve the health socket at _PATH_ instead of the configured *socket.path*. With
	*--replay*, serve the socket during the replay (watchers see the changes at the replay's
	pace; only this Unix socket, never the configured TCP port).

*--hold*
	With *--replay* and *--socket*: keep serving the socket after the log ends, until SIGTERM
	or SIGINT.

*--epoch-csv* _FILE_
	With *--replay* of a candump log: also write every epoch as a CSV row to _FILE_ (created
	or truncated): the time since the first epoch, the sensors in use, the parity statistic
	of all sensors in use and its threshold, the sequential detector's evidence over its
	threshold, and per sensor its state (0 ok, 1 suspect, 2 faulty, 3 stale, 4 invalid),
	fault estimate, bias estimate and evidence. A health journal has no epochs: refused with
	64. *rimuctl report* draws its post-flight report from this file.

# SIGNALS

*SIGTERM*, *SIGINT*
	Stop: the sources are closed, the final HEALTH object is journalled, the recorder is
	flushed, the socket is closed and removed, and *rimud* exits 0. During a replay, end it
	as if the log had ended.

*SIGHUP*
	Reopen the recorder's files (after *logrotate*(8) moved them) and read the configuration
	file again. A changed file is reported on standard error and in the systemd status; it
	applies at the next start. An invalid one has its errors printed and the running
	configuration is kept.

# SYSTEMD

Under *rimud.service* *rimud* runs as *Type=notify*: *READY=1* is sent once the sources are
started and the socket listens, and *WATCHDOG=1* from the epoch loop, so a stalled pipeline
is what the watchdog sees. The socket may be passed by *rimud.socket* (socket activation).
*rimud-can@.service* brings a CAN interface up at the nodes' bit rate before *rimud* starts:
*systemctl enable rimud-can@can0*. Started as root with *daemon.user* set, *rimud* drops to
that user once its sources and socket are open.

# EXIT STATUS

*0*
	Normal end: a replay read to its end, a daemon stopped by a signal.

*64*
	Usage error (EX_USAGE).

*65*
	The replay file holds no candump log line (EX_DATAERR); what it looks like is printed.

*66*
	The replay input cannot be opened (EX_NOINPUT).

*69*
	The health socket cannot be served (EX_UNAVAILABLE).

*70*
	An internal error (EX_SOFTWARE).

*73*
	The *--epoch-csv* file cannot be created (EX_CANTCREAT).

*74*
	Writing the *--epoch-csv* file failed (EX_IOERR).

*78*
	Configuration error (EX_CONFIG); every problem is printed as _file:line: key: message_.

# FILES

_/etc/rimud/rimud.toml_
	The configuration *rimud.service* starts *rimud* with (*rimud.toml*(5)).

_/run/rimud/rimud.sock_
	The health socket (by default).

_/var/lib/rimud/frames.log_, _/var/lib/rimud/health.jsonl_
	The recorder's files, when *recorder.enabled* is set: every received frame as a candump
	log, and every health change as JSON Lines. Both replay with *--replay*.

_/usr/share/doc/rimud/_
	The protocol of the health socket (protocol.md), every configuration key
	(configuration.md), and the daemon's design (daemon.md).

# EXAMPLES

Validate a configuration before restarting the service:

	rimud --check-config /etc/rimud/rimud.toml

Replay a recorded log as fast as possible and print the health changes:

	rimud --replay /var/lib/rimud/frames.log --speed max

Replay a log at its own pace and serve the socket to *rimuctl watch*:

	rimud --replay flight.log --socket /tmp/rimud.sock --hold

Replay a simulated flight through a pipe, and write its epochs as CSV:

	rimu-sim SCENARIO -o - | rimud --replay /dev/stdin --speed max --epoch-csv flight.csv

# SEE ALSO

*rimuctl*(1), *rimud.toml*(5), *rimu-sim*(1), *rimu-mc*(1), *rimu-align*(1), *candump*(1),
*systemd.service*(5)
