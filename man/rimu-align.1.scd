rimu-align(1)

# NAME

rimu-align - align a candump log of RIMU sensor nodes onto a common epoch grid

# SYNOPSIS

*rimu-align* [*--nodes* _N_] [*--sample-rate* _HZ_] [*--epoch-rate* _HZ_] [*--latency-budget-ms* _MS_] [*--id-base* _ID_] [*--interface* _NAME_] [*--no-summary*] _LOG_

# DESCRIPTION

*rimu-align* reads a candump log (*candump -l*), decodes the sensor nodes' frames, aligns
their samples on a common epoch grid with each frame's own timestamp as the time, exactly as
*rimud*(8) does, and prints one line per epoch on standard output:

	1700000003.000000000 5.345757 5.074385 - 7.037800 5.802272 5.090250 5.277435 FFMFFFF

the epoch's host time in seconds, each node's specific force in m/s^2 (*-* when the epoch has
no value for it), then one letter per node: *F* fresh, *M* missing, *S* stale, *I* invalid. A
comment line naming the columns comes first.

On standard error: per-node counters and clock estimates, the frame counts, and each invalid
log line as _file:line: reason: text_.

# OPTIONS

_LOG_
	The candump log to read.

*-h*, *--help*
	Print a summary of the options and exit.

*--nodes* _N_
	The number of nodes, 1 to 16 (default 7).

*--sample-rate* _HZ_
	The nodes' nominal sample rate (default 100).

*--epoch-rate* _HZ_
	The output rate (default: the sample rate).

*--latency-budget-ms* _MS_
	How long an epoch waits for late nodes before it goes out with them missing (default 20).

*--id-base* _ID_
	The CAN identifier base: node _k_ is at _ID_ + _k_ (default 0x100).

*--interface* _NAME_
	Only frames from this interface (for example *can0*).

*--no-summary*
	Do not print the per-node counters on standard error.

# EXIT STATUS

*0*
	The log was aligned.

*1*
	The log cannot be read, or a setting is bad (the reason is printed).

*2*
	A usage error: _LOG_ missing, an unknown option, a value that is not a number (the
	reason and the usage are printed).

# EXAMPLES

	rimu-align --sample-rate 1000 --latency-budget-ms 5 flight.log > epochs.txt

# SEE ALSO

*rimud*(8), *rimu-sim*(1), *candump*(1)
