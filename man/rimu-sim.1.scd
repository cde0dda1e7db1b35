rimu-sim(1)

# NAME

rimu-sim - write what the sensor nodes of a redundant IMU would put on the bus during a scenario

# SYNOPSIS

*rimu-sim* _SCENARIO.toml_ *-o* _LOG_ [*--truth* _TRUTH.json_] [*--slcan* _STREAM_ [*--slcan-timestamps*]] [*--seed* _N_] [*--duration-s* _S_] [*--rate-hz* _R_]

*rimu-sim* _SCENARIO.toml_ *--check*

# DESCRIPTION

*rimu-sim* simulates the sensor nodes of the RIMU protocol during a scenario described in a
TOML file (motion, the nodes' clocks and noise, bus events and faults) and writes the candump
log a host would record, optionally the byte stream a serial slcan adapter would send, and a
truth file saying what was simulated and which health state a correct daemon ends each node
in. *rimud --replay* plays the log back (*rimud*(8)).

Outputs appear whole or not at all: the whole scenario, its trajectory CSV included, is read
and checked before any output is opened; each output is written to a temporary file beside
its target and renamed over it only when everything succeeded. A target that exists and is
not a regular file (_/dev/null_, a FIFO) is written in place. The same scenario and seed
always give the same output.

# OPTIONS

_SCENARIO.toml_
	The scenario file. Unknown keys and tables are errors; every message names the file, the
	line, the table and the key.

*-h*, *--help*
	Print a summary of the options and exit.

*-o*, *--output* _LOG_
	The candump log to write (*-* for standard output). Required unless *--check*.

*--truth* _FILE_
	Write the truth file (JSON): the scenario's faults, when each becomes detectable, and
	each node's expected final state.

*--slcan* _FILE_
	Write the slcan (Lawicel) byte stream of the same frames.

*--slcan-timestamps*
	Append the adapter's 4-hex-digit millisecond timestamp to each slcan frame.

*--seed* _N_
	The seed of every random draw (default: the scenario's *seed*, else 1).

*--duration-s* _S_
	Replace the scenario's *duration_s*; checked like it.

*--rate-hz* _R_
	Replace the scenario's *rate_hz*; checked like it.

*--check*
	Only read and check the scenario, print a one-line summary, write nothing.

# ENVIRONMENT

*RIMU_REAL_DATA_DIR*
	The real-data folder (shared/real-data beside the repository) that a scenario's
	*[motion]* *real_data_csv* path is relative to. A scenario with *real_data_csv* and no
	such variable is refused (65), naming it.

# SCENARIO KEYS FOR REAL FLIGHTS

*[motion]* *real_data_csv* = _PATH_
	Instead of *trajectory_csv*: a trajectory CSV under *RIMU_REAL_DATA_DIR*.

*[motion]* *trajectory_axes* = ["y", "z", "x"]
	The CSV column each body axis takes, *-* in front to flip; a rotation only.

*[motion]* *loop* = "seamless" | "gap", *loop_gap_s* = _S_
	Repeat the trajectory for as long as the scenario lasts; with "gap", _S_ seconds from its
	last row back to its first.

*[sensors]* *bandwidth_hz* = _HZ_
	The nodes' output filter (2nd-order Butterworth, (0, 500] Hz) applied to a trajectory's
	continuous specific force before the nodes sample it.

# EXIT STATUS

*0*
	Success.

*2*
	Usage error: an unknown option, a missing argument, *-o* missing, an option value out of
	range, two outputs on one path or an output on the scenario file.

*65*
	The scenario or its trajectory CSV is wrong (EX_DATAERR): an unknown key, a wrong type,
	an impossible value, an inconsistency, a malformed CSV line.

*66*
	The scenario file or its CSV cannot be opened (EX_NOINPUT).

*70*
	An internal error (EX_SOFTWARE).

*73*
	An output cannot be created (EX_CANTCREAT).

*74*
	Writing or renaming an output failed (EX_IOERR).

# EXAMPLES

Simulate a scenario and replay it through the daemon:

	rimu-sim bias.toml -o bias.log --truth bias.truth.json

	rimud --replay bias.log --speed max

Check a scenario without writing anything:

	rimu-sim bias.toml --check

# SEE ALSO

*rimud*(8), *rimu-mc*(1), *rimu-align*(1), *candump*(1); the scenario format in
_docs/sim.md_ of the rimud source
