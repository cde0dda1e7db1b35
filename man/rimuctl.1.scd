rimuctl(1)

# NAME

rimuctl - query and control a running rimud over its health socket

# SYNOPSIS

*rimuctl* [*--socket* _PATH_] [*--timeout* _SECONDS_] _COMMAND_ [_OPTIONS_]

*rimuctl report* _LOG_ *-o* _PNG_ [*-c* _CONFIG_] [*--rimud* _PATH_] [*--size* _WxH_] [*--keep*]

# DESCRIPTION

*rimuctl* connects to the health socket of *rimud*(8), sends one request and prints the
reply: as a table or flat *key = value* lines for a person, or with *--json* as the JSON
object *rimud* sent, one per line, for a script. The global options may also follow the
command. *report* needs no running *rimud*: it replays a recorded log itself.

# OPTIONS

*-h*, *--help*
	Print a summary of the options (after a command: of that command's options) and exit.

*--socket* _PATH_
	The health socket of *rimud* (default _/run/rimud/rimud.sock_).

*--timeout* _SECONDS_
	How long to wait for each reply, a number above 0 (default 5).

# COMMANDS

*health* [*--json*]
	Per-sensor health now. A summary (epoch, time, detector, the sensors by state), the
	fault view, the specific force with its 1-sigma, the bus (its worst level, then each
	source's state, its level when not ok and its error), any setup *WARNING* lines, then a
	row per sensor: its number and CAN identifier (hex), state (unhealthy states, and states
	this *rimuctl* does not know, in capitals), reason, confidence (0 to 1), whether it was
	in use in the epoch, its sigma (m/s^2), the fault magnitude (with *+/-* its 1-sigma when
	*rimud* reports one), the tracked bias, since when, and the estimated onset when
	reported. The identifiers and sigmas come from a *?CONFIG* request on the same
	connection (*-* when *rimud* gives none). With *--json*, the HEALTH object.

*watch* [*--json*] [*--epochs* _N_] [*--count* _N_]
	Follow health: a line per change of any sensor's state or reason, of the fault
	capability, or of a source's bus state; unhealthy sensors carry their reason and fault
	magnitude (*3:FAULTY(parity_single 0.1058 +/- 0.0040)*), and a bus that is not ok is
	appended. *--epochs* _N_ also prints one epoch in _N_ (0, the default: changes only);
	*--count* _N_ stops after _N_ objects (0, the default: never). With *--json*, each
	HEALTH object. When *rimud* closes the connection (a replay that ended, a daemon that
	stopped) *watch* says so and exits 3.

*stats* [*--json*]
	Counters, grouped: the epoch counters on one line; frames, drops, latency (us), the
	server, the replay or recorder each as a section; the bus as in *health*; the sources
	one column each (by name) and the nodes one column each (node 1 to _N_, as in *health*),
	a row per counter. With *--json*, the STATS object.

*config* [*--json*]
	The configuration *rimud* is running with, as *table.key value* lines, CAN identifiers
	in hex (as *rimud --check-config* prints them), the sources and the nodes one column
	each. With *--json*, the CONFIG object.

*reset* _N_
	Clear the latched fault of sensor _N_ (from 1). Only root and the members of
	*socket.admin_groups* (*rimud.toml*(5)) may. The sensor is then *settling*
	(*not_judged*, confidence 0) until its next epoch judges it.

*report* _LOG_ *-o* _PNG_ [*-c* _CONFIG_] [*--rimud* _PATH_] [*--size* _WxH_] [*--keep*]
	A post-flight report of the candump log _LOG_ as a PNG image: *rimuctl* runs
	*rimud --replay* _LOG_ *--speed max --epoch-csv* (so the report is what *rimud* itself
	computes) and draws the CSV with *gnuplot*(1) (its pngcairo terminal), one panel per
	concern: each sensor's state over time, the fault estimates, the tracked bias
	estimates, and the detection statistics over their thresholds against the line at 1.
	*rimud*'s summary, and its refusal of a file that is no candump log, pass through on
	standard error.

	*-o*, *--output* _PNG_
		The image to write. Required.

	*-c*, *--config* _CONFIG_
		The configuration *rimud* replays with (*rimud --config*); a log of an installation
		other than the default needs its own.

	*--rimud* _PATH_
		The *rimud* binary to run (default: the one beside *rimuctl*, else the one on
		*PATH*).

	*--size* _WxH_
		The image size in pixels (default 1200x1400).

	*--keep*
		Keep the epoch CSV and the gnuplot script beside the image (for _flight.png_:
		_flight.csv_ and _flight.gp_), to plot again or edit.

# EXIT STATUS

*0*
	Done (for *watch*: *--count* objects printed).

*1*
	*rimud* refused the request or reported an error (its ERROR message is printed); for
	*report*, the replay failed or gave no epochs.

*2*
	*rimud* could not be reached (no socket, permission, no greeting or reply within
	*--timeout*, closed before answering), or sent something *rimuctl* cannot read; for
	*report*, *rimud* or *gnuplot* cannot be run.

*3*
	*watch* only: *rimud* closed the connection after the watch had started (its replay
	ended, or it stopped or restarted). The message says after how many objects.

*64*
	A usage error (EX_USAGE): no command, an unknown option or command, a missing or bad
	argument (*reset 0*, *--timeout 0*). The reason and the usage are printed.

# EXAMPLES

	rimuctl health

	rimuctl watch --json --count 10 | jq .sensors

	rimuctl --socket /tmp/rimud.sock stats

	sudo rimuctl reset 3

	rimuctl report /var/lib/rimud/frames.log -o flight.png --keep

# SEE ALSO

*rimud*(8), *rimud.toml*(5), *gnuplot*(1); the protocol of the health socket in
_/usr/share/doc/rimud/protocol.md_
